"""Interrupted runs resume from their saved chunks and end with the same files."""

import signal
import subprocess
import sys

import numpy as np
import pytest

from workspace import Robot
from workspace.checkpoint import ChunkStore, run_key
from workspace.grid import Grid
from workspace.sweep import sweep_arrays, sweep_to_store


def test_sweep_resumes_from_saved_chunks(tmp_path, monkeypatch):
    robot = Robot.paper()
    grid = Grid.from_bounds(50.0, (-700, 700), (-700, 700), (300, 1200), np.radians([0.0, 90.0]))
    ref = sweep_arrays(robot, grid, workers=1, quiet=True)
    store = ChunkStore(tmp_path / "chunks")
    sweep_to_store(robot, grid, store, workers=1, quiet=True)
    n = len(grid.chunks())
    assert store.done() == set(range(n))
    # lose two chunks, as a run killed before finishing them would
    for i in (0, n - 1):
        (store.folder / f"chunk-{i:06d}.npz").unlink()
    import workspace.sweep as sw

    calls = []
    real = sw.evaluate_chunk

    def counting(robot, grid, chunk, **options):
        calls.append(chunk)
        return real(robot, grid, chunk, **options)

    monkeypatch.setattr(sw, "evaluate_chunk", counting)
    sweep_to_store(robot, grid, store, workers=1, quiet=True)
    assert calls == [grid.chunks()[0], grid.chunks()[n - 1]]  # only the lost ones
    for i, (ia, z0, z1) in enumerate(grid.chunks()):
        saved = store.load(i)
        for name in ref:
            np.testing.assert_array_equal(saved[name], ref[name][ia, z0:z1], err_msg=name)


def test_run_key_depends_on_everything(robot):
    g = Grid.from_bounds(50.0, (-700, 700), (-700, 700), (300, 1200), np.radians([0.0]))
    g2 = Grid.from_bounds(40.0, (-700, 700), (-700, 700), (300, 1200), np.radians([0.0]))
    other = Robot(forearm=800.0)
    keys = {
        run_key(robot, g, "exact"),
        run_key(robot, g2, "exact"),
        run_key(other, g, "exact"),
        run_key(robot, g, "paper"),
    }
    assert len(keys) == 4 and run_key(robot, g, "exact") == run_key(Robot.paper(), g, "exact")


ARGS = ["workspace", "--step", "30", "--alpha", "0,30,60,90", "--workers", "1", "--quiet"]

#: Runs the command line and sends itself a signal right after the third chunk is saved:
#: the interruption lands at the same point on any machine, however fast.
DRIVER = """
import os, sys
import workspace.checkpoint as checkpoint
real, saved = checkpoint.ChunkStore.save, []
def save(self, i, result):
    real(self, i, result)
    saved.append(i)
    if len(saved) == 3:
        os.kill(os.getpid(), int(sys.argv[1]))
checkpoint.ChunkStore.save = save
from reports.cli import main
sys.exit(main(sys.argv[2:]))
"""


def _cli(out):
    return [sys.executable, "-m", "reports.cli", *ARGS, "--out", str(out)]


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """The files of an uninterrupted run."""
    out = tmp_path_factory.mktemp("whole")
    assert subprocess.run(_cli(out), capture_output=True, check=False).returncode == 0
    return out


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT, signal.SIGTERM])
def test_killed_workspace_run_resumes_to_identical_files(tmp_path, whole, sig):
    out = tmp_path / "cut"
    cut = subprocess.run(
        [sys.executable, "-c", DRIVER, str(int(sig)), *ARGS, "--out", str(out)], capture_output=True, check=False
    )
    assert cut.returncode == (130 if sig == signal.SIGINT else -sig), cut.stderr
    saved = list(out.glob(".deltasens-chunks-*/chunk-*.npz"))
    assert len(saved) == 3 and not (out / "workspace.nc").exists() and not (out / "cfw.csv").exists()
    if sig == signal.SIGINT:
        assert b"interrupted" in cut.stderr
    done = subprocess.run([a for a in _cli(out) if a != "--quiet"], capture_output=True, check=False)
    assert done.returncode == 0, done.stderr
    assert b"resuming: 3 of" in done.stderr
    for name in ("workspace.nc", "cfw.csv"):
        assert (out / name).read_bytes() == (whole / name).read_bytes(), name
    assert not list(out.glob(".deltasens-chunks-*"))  # the saved chunks are gone once the files are written
