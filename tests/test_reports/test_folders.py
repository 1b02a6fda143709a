"""Output folders as a careless user meets them: reruns, other commands' folders, two runs at once,
read-only folders, full disks, symlinks, and exit codes that tell the truth."""

import json
import os
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main
from reports.report import build_report
from workspace import Robot
from workspace.runs.folder import MANIFEST

ROOT = Path(__file__).resolve().parents[2]
SMALL = dict(
    step=60.0, alpha=np.radians([0.0]), zs=(850.0,), slice_step=60.0, workers=1, quiet=True, certificate_poses=50
)
WS = ["workspace", "--step", "40", "--alpha", "0,90", "--workers", "1", "--quiet"]

#: Runs the command line (argv[3:]), holding still, with its folder locked, before it saves
#: chunk number argv[2] (from 0) until the file named by argv[1] exists: what the test does
#: meanwhile (a second run, a disk filling up) lands at the same point on any machine.
PAUSED = """
import os, sys, time
import workspace.runs.checkpoint as checkpoint
real, go, wait_at, saved = checkpoint.ChunkStore.save, sys.argv[1], int(sys.argv[2]), []
def save(self, i, result):
    while len(saved) == wait_at and not os.path.exists(go):
        time.sleep(0.01)
    real(self, i, result)
    saved.append(i)
checkpoint.ChunkStore.save = save
from reports.cli import main
sys.exit(main(sys.argv[3:]))
"""


def _paused(go, wait_at, *args):
    return subprocess.Popen(
        [sys.executable, "-c", PAUSED, str(go), str(wait_at), *map(str, args)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "reports.cli", *map(str, args)], capture_output=True, check=False, cwd=ROOT
    )


def _ours(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


@contextmanager
def _mounted(target: Path, *options):
    """Mount a tmpfs or a bind at ``target`` for the test (root only; skipped elsewhere)."""
    target.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["mount", *options, str(target)], capture_output=True, check=False)
    if done.returncode != 0:
        pytest.skip(f"cannot mount here (needs root): {done.stderr.decode().strip()}")
    try:
        yield target
    finally:
        subprocess.run(["umount", "-l", str(target)], check=False)


@contextmanager
def _read_only(tmp_path: Path, name="ro"):
    src = tmp_path / f"{name}-src"
    src.mkdir()
    with _mounted(tmp_path / name, "--bind", str(src)) as target:
        if subprocess.run(["mount", "-o", "remount,bind,ro", str(target)], check=False).returncode != 0:
            pytest.skip("cannot remount read-only here")
        yield target


# -- other commands' folders (reruns that keep the user's files: test_report.py) ----------
def test_workspace_refuses_another_commands_folder(tmp_path, capsys):
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / MANIFEST).write_text(json.dumps({"kind": "report", "identity": None, "files": ["workspace.nc"]}))
    (rep / "workspace.nc").write_bytes(b"the report's")
    legacy = tmp_path / "legacy"
    legacy.mkdir()
    (legacy / "summary.json").write_text(json.dumps({"robot": Robot.paper().to_dict()}))
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "cfw.csv").write_text("my own table")
    for folder, message in (
        (rep, "deltasens report"),
        (mine, "holds no deltasens outputs"),
        (legacy, "holds no deltasens outputs"),  # a report written before manifests: not workspace's either
    ):
        code = main([*WS, "--out", str(folder)])
        err = capsys.readouterr().err
        assert code == 2 and message in err and err.count("\n") == 1, err
    assert (rep / "workspace.nc").read_bytes() == b"the report's"
    assert sorted(p.name for p in legacy.iterdir()) == ["summary.json"]
    assert (mine / "cfw.csv").read_text() == "my own table"
    assert sorted(p.name for p in mine.iterdir()) == ["cfw.csv"]  # nothing left behind


def test_report_refuses_a_workspace_folder(tmp_path, capsys):
    ws = tmp_path / "ws"
    ws.mkdir()
    (ws / MANIFEST).write_text(json.dumps({"kind": "workspace", "identity": None, "files": []}))
    code = main(["report", "--step", "60", "--alpha", "0", "--quiet", "--out", str(ws)])
    err = capsys.readouterr().err
    assert code == 2 and "`deltasens workspace`" in err and err.count("\n") == 1, err


# -- one run per folder -----------------------------------------------------------------
def _wait_for_lock(folder: Path, proc, timeout=60.0):
    deadline = time.time() + timeout
    while time.time() < deadline and not (folder / ".deltasens.lock").exists():
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.02)


@pytest.mark.slow
@pytest.mark.parametrize("second", ["workspace", "report"])
def test_a_second_run_into_a_busy_folder_exits_2(tmp_path, second):
    # a workspace run holds the folder (paused before its first chunk); a second run of either
    # command into it exits 2 at once, and the first run's files are those of an undisturbed run
    report = [
        "report",
        "--step",
        "60",
        "--alpha",
        "0",
        "--z",
        "850",
        "--slice-step",
        "60",
        "--workers",
        "1",
        "--quiet",
        "--certificate-poses",
        "50",
    ]
    busy, go = tmp_path / "busy", tmp_path / "go"
    first = _paused(go, 0, *WS, "--out", busy)
    try:
        _wait_for_lock(busy, first)
        done = _cli(*(WS if second == "workspace" else report), "--out", busy)
    finally:
        go.touch()
    assert first.wait(timeout=300) == 0, first.stderr.read()
    err = done.stderr.decode()
    assert done.returncode == 2 and "in use by another deltasens run" in err and f"pid {first.pid}" in err, err
    assert err.count("\n") == 1
    alone = tmp_path / "alone"
    assert _cli(*WS, "--out", alone).returncode == 0
    names = [n for n in _ours(alone) if not n.startswith(".deltasens")]
    assert names == [n for n in _ours(busy) if not n.startswith(".deltasens")]
    for name in names:
        assert (busy / name).read_bytes() == (alone / name).read_bytes(), name


# -- faults of the file system ------------------------------------------------------------
def test_read_only_folder_is_a_one_line_fault(tmp_path):
    with _read_only(tmp_path) as ro:
        for args in (
            [*WS, "--out", ro / "out"],
            ["slice", "--z", "850", "--index", "dexterity", "--out", ro / "m.png"],
        ):
            done = _cli(*args)
            err = done.stderr.decode()
            assert done.returncode == 1 and ("Read-only" in err or "permission" in err), err
            assert err.count("\n") == 1 and "Traceback" not in err


def test_a_full_disk_is_found_before_the_sweep(tmp_path):
    with _mounted(tmp_path / "small", "-t", "tmpfs", "-o", "size=64k", "tmpfs") as small:
        done = _cli(*WS, "--out", small / "out")
        err = done.stderr.decode()
        assert done.returncode == 1 and "not enough space" in err and err.count("\n") == 1, err
        assert not (small / "out").exists()


@pytest.mark.slow
def test_disk_full_during_the_run_keeps_the_chunks(tmp_path):
    # the check before work passes; then, with two of four chunks saved, the disk fills up
    args = ["workspace", "--step", "40", "--alpha", "0,30,60,90", "--workers", "1"]
    alone = tmp_path / "alone"
    assert _cli(*args, "--quiet", "--out", alone).returncode == 0
    with _mounted(tmp_path / "disk", "-t", "tmpfs", "-o", "size=64m", "tmpfs") as disk:
        out, go = disk / "out", tmp_path / "go"
        run = _paused(go, 2, *args, "--quiet", "--out", out)
        try:
            _wait_for_saved(out, 2, run)
            with open(disk / "filler", "wb") as f:  # someone else's download takes the rest
                try:
                    while True:
                        f.write(b"x" * (1 << 20))
                        f.flush()
                except OSError:
                    pass
        finally:
            go.touch()
        assert run.wait(timeout=120) == 1
        err = run.stderr.read().decode()
        assert "No space left" in err and err.count("\n") == 1 and "Traceback" not in err, err
        assert not (out / "workspace.nc").exists() and not (out / "cfw.csv").exists()
        (saved,) = out.glob(".deltasens-chunks-*")
        assert sorted(p.name for p in saved.iterdir()) == ["chunk-000000.npz", "chunk-000001.npz"]
        (disk / "filler").unlink()
        again = _cli(*args, "--out", out)
        assert again.returncode == 0 and b"resuming: 2 of 4" in again.stderr, again.stderr
        for name in ("workspace.nc", "cfw.csv"):
            assert (out / name).read_bytes() == (alone / name).read_bytes(), name
        assert not list(out.glob(".deltasens-chunks-*"))


def _wait_for_saved(folder: Path, count: int, proc, timeout=60.0):
    deadline = time.time() + timeout
    while time.time() < deadline and len(list(folder.glob(".deltasens-chunks-*/chunk-*.npz"))) < count:
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.02)


def _default(robot):
    from workspace.runs.grid import default_bounds

    return default_bounds(robot, np.radians([0.0, 90.0]))


def test_slice_output_checked_before_work(tmp_path):
    adir = tmp_path / "adir.png"
    adir.mkdir()
    for target, message in ((tmp_path / "missing" / "m.png", "does not exist"), (adir, "is a folder")):
        done = _cli("slice", "--z", "850", "--index", "dexterity", "--out", target)
        err = done.stderr.decode()
        assert done.returncode == 2 and message in err and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir.png"] and not any(adir.iterdir())


def test_a_symlinked_folder_is_written_through(tmp_path):
    # the link is followed and stays a link, run after run (it used to be replaced by a folder)
    target = tmp_path / "real"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    for _ in range(2):
        done = _cli(*[a for a in WS if a != "--quiet"], "--out", link)
        assert done.returncode == 0 and b"is a symlink" in done.stderr, done.stderr
        assert link.is_symlink() and (target / "workspace.nc").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]


# -- exit codes ---------------------------------------------------------------------------------
def test_a_bug_shows_its_traceback_and_exit_1(capsys, monkeypatch):
    import reports.pose as pose

    def broken(*args, **kwargs):
        raise ValueError("attempt to get argmax of an empty sequence")  # not an input error: a bug

    monkeypatch.setattr(pose, "pose_report", broken)
    code = main(["pose", "0", "0", "850", "0"])
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" in err and "this is a bug in deltasens" in err


def test_ascii_terminal_gets_the_result(tmp_path):
    env = {**os.environ, "PYTHONIOENCODING": "ascii"}
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "reports.cli",
            "slice",
            "--z",
            "850",
            "--index",
            "dexterity",
            "--step",
            "40",
            "--out",
            str(tmp_path / "m.png"),
        ],
        capture_output=True,
        env=env,
        cwd=ROOT,
        check=False,
    )
    assert done.returncode == 0 and (tmp_path / "m.png").exists(), done.stderr


@pytest.mark.slow
def test_a_robot_with_no_collision_free_pose_gets_its_report(tmp_path):
    robot = Robot(elbow="in")
    summary = build_report(robot, tmp_path / "rep", **SMALL)
    assert sum(r["collision_free"] for r in summary["cfw"]) == 0
    assert sum(r["theoretical"] for r in summary["cfw"]) > 0  # it reaches poses: they all collide or break a limit
    assert "no collision-free pose" in (tmp_path / "rep" / "report.md").read_text()


@pytest.mark.parametrize(
    "args, message",
    [
        (["workspace", "--alpha", "0,0,90"], "twice"),
        (["report", "--alpha", "0,0,90"], "twice"),
        (["report", "--z", "850,850"], "twice"),
        (["report", "--slice-step", "5000"], "fewer than 2 points"),
        (["report", "--out", ""], "folder name"),
    ],
)
def test_more_bad_options_refused_before_work(capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code = main([*args, "--quiet"] + ([] if "--out" in args else ["--out", str(tmp_path / "o")]))
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "o").exists()


def test_given_bounds_are_used_as_given(monkeypatch, capsys, tmp_path):
    import workspace.runs.grid as grid

    def no_scan(*args, **kwargs):
        raise AssertionError("the bounds were all given: no scan")

    monkeypatch.setattr(grid, "default_bounds", no_scan)
    code = main([*WS, "--x=-300,300", "--y=-300,300", "--z=600,900", "--out", str(tmp_path / "o")])
    assert code == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert f"wrote {tmp_path / 'o' / 'workspace.nc'}" in out and "//" not in out


def test_the_current_folder_is_a_folder(tmp_path, monkeypatch):
    # `--out .` used to fail with "PosixPath('.') has an empty name"
    from workspace.runs.folder import OutputFolder

    monkeypatch.chdir(tmp_path)
    with OutputFolder(".", "report") as folder:
        assert folder.path == tmp_path.resolve()
        stage = folder.staging()
        (stage / "a.txt").write_text("x")
        folder.install(stage, ["a.txt"])
    assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST, "a.txt"]


def test_a_slice_outside_the_workspace_says_it_is_blank(tmp_path):
    done = _cli("slice", "--z", "5000", "--index", "dexterity", "--step", "50", "--out", tmp_path / "m.png")
    assert done.returncode == 0 and b"no pose is reachable at z = 5000 mm" in done.stderr
    assert (tmp_path / "m.png").exists()


def test_a_manifest_naming_files_outside_the_folder_is_refused(tmp_path, capsys):
    # a corrupted (or crafted) manifest must never make a rerun delete a file outside its folder
    outside = tmp_path / "precious.txt"
    outside.write_text("keep me")
    folder = tmp_path / "ws"
    folder.mkdir()
    for bad in ("../precious.txt", str(outside), ".deltasens.lock"):
        (folder / MANIFEST).write_text(json.dumps({"kind": "workspace", "identity": None, "files": [bad]}))
        code = main([*WS, "--out", str(folder)])
        err = capsys.readouterr().err
        assert code == 2 and "is not a deltasens manifest" in err, err
    assert outside.read_text() == "keep me"


@pytest.mark.slow  # a whole report (about 50 s); the folder's legacy rule itself: test_folder_rules.py
def test_a_report_written_before_manifests_is_rerun_in_place(tmp_path):
    # the legacy folder of a report: its named files are taken as the report's, replaced by a rerun; a
    # file of the user's beside them stays
    legacy = tmp_path / "legacy"
    (legacy / "figures").mkdir(parents=True)
    (legacy / "summary.json").write_text(json.dumps({"robot": Robot.paper().to_dict()}))
    (legacy / "report.md").write_text("old")
    (legacy / "figures" / "eta.png").write_bytes(b"old")
    (legacy / "NOTES.txt").write_text("mine")
    build_report(Robot.paper(), legacy, **SMALL)
    assert (legacy / "NOTES.txt").read_text() == "mine"
    assert (legacy / "report.md").read_text() != "old" and (legacy / "figures" / "eta.png").read_bytes() != b"old"
    assert json.loads((legacy / MANIFEST).read_text())["kind"] == "report"
    other = legacy.parent / "other"
    other.mkdir()
    (other / "summary.json").write_text(json.dumps({"robot": {"name": "someone else's"}}))
    with pytest.raises(ValueError, match="different robot"):
        build_report(Robot.paper(), other, **SMALL)


# -- the folder's rules, one by one, without a sweep (the fast subset holds them too) ------------------
def _install(path, kind, names, contents=None, identity=None):
    from workspace.runs.folder import OutputFolder

    with OutputFolder(path, kind, identity=identity) as folder:
        stage = folder.staging()
        for n in names:
            (stage / n).parent.mkdir(parents=True, exist_ok=True)
            (stage / n).write_text((contents or {}).get(n, n))
        folder.install(stage, names)
        return folder


def test_a_rerun_drops_its_own_stale_files_and_keeps_the_users(tmp_path):
    out = tmp_path / "o"
    _install(out, "usable", ["a.txt", "sub/b.txt", "gone.txt"])
    (out / "NOTES.txt").write_text("mine")
    (out / "sub" / "mine.txt").write_text("mine too")
    _install(out, "usable", ["a.txt", "sub/b.txt"], {"a.txt": "new"})
    names = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert names == [MANIFEST, "NOTES.txt", "a.txt", "sub/b.txt", "sub/mine.txt"]  # gone.txt was ours: gone
    assert (out / "a.txt").read_text() == "new" and (out / "NOTES.txt").read_text() == "mine"
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["files"] == ["a.txt", "sub/b.txt"] and manifest["kind"] == "usable"
    assert manifest["stamps"]["a.txt"][0] == 3  # the size of "new"


def test_the_folder_rules_one_by_one(tmp_path):
    from workspace.errors import FolderBusyError, ParameterError
    from workspace.runs.folder import OutputFolder

    out = tmp_path / "o"
    _install(out, "usable", ["a.txt"], identity={"name": "r1"})
    with pytest.raises(ParameterError, match="holds the outputs of `deltasens usable`"):
        _install(out, "workspace", ["a.txt"])
    with pytest.raises(ParameterError, match="different robot"):
        _install(out, "usable", ["a.txt"], identity={"name": "r2"})
    (out / "b.txt").write_text("mine")
    with OutputFolder(out, "usable", identity={"name": "r1"}) as folder:
        with pytest.raises(ParameterError, match="'b.txt', which deltasens did not write"):
            folder.refuse_overwriting(["a.txt", "b.txt"])
        folder.refuse_overwriting(["a.txt"])  # ours: fine
        with pytest.raises(FolderBusyError, match="in use by another deltasens run"):
            OutputFolder(out, "usable", identity={"name": "r1"}).open()
    (out / "a.txt").write_text("edited")
    with OutputFolder(out, "usable", identity={"name": "r1"}) as folder:
        with pytest.raises(ParameterError, match="'a.txt', which was changed since deltasens wrote it"):
            folder.refuse_overwriting(["a.txt"])
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    (fresh / "x").write_text("mine")
    with pytest.raises(ParameterError, match="holds no deltasens outputs"):
        OutputFolder(fresh, "usable").open()
    # a claim of a run that failed before anything of its own was written is withdrawn
    empty = tmp_path / "empty"
    folder = OutputFolder(empty, "usable")
    folder.open()
    assert (empty / MANIFEST).exists()
    folder.close()
    assert not empty.exists()
