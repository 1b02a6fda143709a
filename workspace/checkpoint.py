"""Finished chunks saved as a run goes, so an interrupted run resumes where it stopped.

One ``.npz`` file per chunk (read back with ``allow_pickle=False``), written under
a temporary name and renamed, in a folder named by a key of everything the
results depend on: a run with other arguments never picks up these chunks.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np


def run_key(robot, grid, collision_method: str, method: str = "closed") -> str:
    """A short hash of the robot, the grid, the methods and the package version."""
    try:
        ver = version("deltasens")
    except PackageNotFoundError:  # pragma: no cover
        ver = "unknown"
    doc = {
        "robot": robot.to_dict(),
        "step": grid.step,
        "x": [float(grid.x[0]), float(grid.x[-1])],
        "y": [float(grid.y[0]), float(grid.y[-1])],
        "z": [float(grid.z[0]), float(grid.z[-1])],
        "alpha": [float(a) for a in grid.alpha],
        "chunks": grid.chunks(),
        "method": collision_method,
        "version": ver,
        **({"sensitivity_method": method} if method != "closed" else {}),  # closed keys stay as they were
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


class ChunkStore:
    """The saved chunks of one run, in ``folder``."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def _path(self, i: int) -> Path:
        return self.folder / f"chunk-{i:06d}.npz"

    def done(self) -> set[int]:
        """Indices of the chunks already saved."""
        if not self.folder.is_dir():
            return set()
        return {int(p.stem.split("-")[1]) for p in self.folder.glob("chunk-*.npz")}

    def save(self, i: int, result: dict) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        tmp = self.folder / f".chunk-{i:06d}.part.npz"
        try:
            np.savez(tmp, **result)
            os.replace(tmp, self._path(i))
        finally:
            tmp.unlink(missing_ok=True)  # a full disk leaves no half-written chunk behind

    def load(self, i: int) -> dict:
        with np.load(self._path(i), allow_pickle=False) as data:
            return {name: data[name] for name in data.files}

    def load_one(self, i: int, name: str) -> np.ndarray:
        """One variable of one chunk (an .npz member is read on its own)."""
        with np.load(self._path(i), allow_pickle=False) as data:
            return data[name]

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)
