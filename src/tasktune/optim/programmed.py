"""The programmed parameters, executed once and not tuned: the baseline every table starts from
(what the operator's program does with the scenario's errors)."""

from __future__ import annotations

from .base import Optimizer


class Programmed(Optimizer):
    name = "programmed"

    @property
    def exhausted(self) -> bool:
        return bool(self.history)

    def _ask(self, n):
        raise RuntimeError("the programmed parameters are proposed once")

    def _tell(self, candidates, trials):
        pass
