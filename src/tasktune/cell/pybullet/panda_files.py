"""The Panda of pybullet_data, prepared once per machine so that it loads in milliseconds.

Every execution builds its world anew (sim/cell.py), robot included. pybullet_data's URDF takes
~0.1 s to load, almost all of it in its visual meshes and in the convex hulls of its 4,000-vertex
collision meshes. Derived here, in code, from pybullet_data's own files: each collision mesh reduced
to the vertices of its convex hull (the shape PyBullet collides with, so the same geometry), and two
URDFs that share those meshes: one without visual shapes for executions, and one with pybullet_data's
visual meshes for executions that are watched (GUI, camera). The files go to a cache directory
named after a hash of their sources, written atomically, so concurrent processes agree on them.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
from functools import lru_cache
from pathlib import Path

import numpy as np

from .bullet import pybullet_data

FORMAT = 1  # bump when what is derived changes
SOURCE = Path(pybullet_data.getDataPath()) / "franka_panda"
CACHE_ENV = "TASKTUNE_CACHE"


def cache_root() -> Path:
    """TASKTUNE_CACHE, else $XDG_CACHE_HOME/tasktune, else ~/.cache/tasktune."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "tasktune"


def _sources() -> list[Path]:
    return [SOURCE / "panda.urdf", *sorted((SOURCE / "meshes" / "collision").glob("*.obj"))]


def _fingerprint() -> str:
    digest = hashlib.sha256(f"format {FORMAT}".encode())
    for path in _sources():
        digest.update(path.name.encode() + path.read_bytes())
    return digest.hexdigest()[:16]


def _obj_vertices(path: Path) -> np.ndarray:
    return np.array([[float(v) for v in line.split()[1:4]] for line in path.read_text().splitlines()
                     if line.startswith("v ")])


def write_hull(source: Path, target: Path) -> int:
    """The convex hull of a mesh's vertices as an OBJ (its vertices and triangles); returns its size."""
    from scipy.spatial import ConvexHull

    vertices = _obj_vertices(source)
    hull = ConvexHull(vertices)
    number = {int(j): i + 1 for i, j in enumerate(hull.vertices)}
    lines = ["v " + " ".join(repr(float(c)) for c in vertex) for vertex in vertices[hull.vertices]]
    lines += ["f " + " ".join(str(number[int(j)]) for j in simplex) for simplex in hull.simplices]
    target.write_text("\n".join(lines) + "\n")
    return len(hull.vertices)


def _derive(directory: Path) -> None:
    meshes = directory / "meshes" / "collision"
    meshes.mkdir(parents=True)
    for mesh in (SOURCE / "meshes" / "collision").glob("*.obj"):
        write_hull(mesh, meshes / mesh.name)
    urdf = (SOURCE / "panda.urdf").read_text()
    (directory / "panda-collision.urdf").write_text(re.sub(r"\s*<visual>.*?</visual>", "", urdf, flags=re.S))
    # visual meshes stay pybullet_data's own, named by absolute path
    visual = urdf.replace("package://meshes/visual/", f"{SOURCE / 'meshes' / 'visual'}/")
    (directory / "panda-visual.urdf").write_text(visual)


@lru_cache(maxsize=None)
def _directory() -> Path:
    root = cache_root()
    directory = root / f"panda-{_fingerprint()}"
    if not (directory / "panda-visual.urdf").is_file():
        root.mkdir(parents=True, exist_ok=True)
        scratch = Path(tempfile.mkdtemp(prefix=".panda-", dir=root))
        try:
            _derive(scratch)
            try:
                os.rename(scratch, directory)  # atomic; another process may have been first
            except OSError:
                if not (directory / "panda-visual.urdf").is_file():
                    raise
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
    return directory


def panda_urdf(visual: bool = False) -> str:
    """The path of the derived Panda URDF, with pybullet_data's visual shapes or without any."""
    return str(_directory() / ("panda-visual.urdf" if visual else "panda-collision.urdf"))
