"""tasktune: find the execution parameters of robot tasks by trial and error in simulation.

Importing it is light (`import tasktune.spec` loads no Gymnasium, torch, Optuna or PyBullet) and still
registers the Gymnasium ids (ENV_IDS): at once when Gymnasium is already loaded, else as soon as it is.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import sys

from .rl.ids import ENV_IDS

__all__ = ["ENV_IDS"]


class _RegisterWhenGymnasiumLoads(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Wraps Gymnasium's loader once: after `gymnasium` executes, tasktune's ids are registered."""

    def __init__(self):
        self._finding = False
        self._loader = None

    def find_spec(self, fullname, path, target=None):
        if fullname != "gymnasium" or self._finding:
            return None
        self._finding = True
        try:
            spec = importlib.util.find_spec(fullname)
        finally:
            self._finding = False
        if spec is None or spec.loader is None:
            return None
        self._loader, spec.loader = spec.loader, self
        return spec

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module) -> None:
        module.__loader__ = module.__spec__.loader = self._loader  # Gymnasium sees its own loader
        self._loader.exec_module(module)
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        importlib.import_module("tasktune.rl.registration")


if "gymnasium" in sys.modules:
    importlib.import_module("tasktune.rl.registration")
else:
    sys.meta_path.insert(0, _RegisterWhenGymnasiumLoads())
