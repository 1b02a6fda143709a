"""What a careless user broke (round 3), one test per case, by kind: wrong numbers, data loss, crashes
and hangs, messages that did not say what happened.  Each kind has cases beyond the ones first reported
(marked "beyond")."""

import json
import os
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main

ROOT = Path(__file__).resolve().parents[2]
WS = ["workspace", "--step", "60", "--alpha", "0", "--workers", "1", "--quiet"]

ROBOT = """name = "{name}"
[geometry]
base_radius_mm = 300.0
platform_radius_mm = 150.0
upper_arm_mm = 370.0
forearm_mm = 810.0
base_angles_deg = {phi}
platform_offsets_deg = {delta}
"""

TASK = """robot = "paper"
[vary]
upper_arm_mm = [330.0, 420.0]
[task]
alpha_deg = [0.0]
max_position_error_mm = 1.0
step_mm = {step}
[objectives]
maximize = ["cylinder_volume_l"]
[search]
population = {population}
generations = {generations}
"""


def _robot(tmp_path, name="r", phi="[0.0, 90.0, 180.0, 270.0]", delta="[15.0, -15.0, 15.0, -15.0]", text=None):
    path = tmp_path / f"{name}.toml"
    path.write_text(text if text is not None else ROBOT.format(name=name, phi=phi, delta=delta))
    return path


def _task(tmp_path, step=80.0, population=4, generations=1):
    path = tmp_path / "task.toml"
    path.write_text(TASK.format(step=step, population=population, generations=generations))
    return path


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _strict_json(text):
    def refuse(name):
        raise ValueError(f"{name} in JSON")

    return json.loads(text, parse_constant=refuse)


# -- wrong numbers --------------------------------------------------------------------------------
def test_coinciding_chains_are_a_singular_robot_not_a_healthy_pose(tmp_path, capsys):
    robot = _robot(tmp_path, phi="[0.0, 0.0, 0.0, 0.0]")
    code, out, _ = _run(capsys, "pose", 0, 0, 850, 0, "--robot", robot, "--json")
    res = _strict_json(out)
    assert code == 0 and res["singular"] and res["parallel_singular"] and res["status"] == "singular"
    assert res["position_error_mm"] is None and res["J"] is None
    code, out, _ = _run(capsys, "pose", 0, 0, 850, 0, "--robot", robot)
    assert "singular: yes (parallel" in out and "tool position error" not in out


def test_a_huge_angle_is_the_rotation_it_names(capsys):
    ref = _strict_json(_run(capsys, "pose", 0, 0, 850, 0, "--json")[1])
    huge = _strict_json(_run(capsys, "pose", 0, 0, 850, 1e300, "--json")[1])  # the double 1e300 is 0 mod 360
    assert huge["theta_deg"] == ref["theta_deg"] and huge["pose"]["alpha_mod_360_deg"] == 0.0
    ten = _strict_json(_run(capsys, "pose", 0, 0, 850, 10, "--json")[1])
    turns = _strict_json(_run(capsys, "pose", 0, 0, 850, 730, "--json")[1])
    assert turns["theta_deg"] == ten["theta_deg"] and turns["sigma_p_inf_2"] == ten["sigma_p_inf_2"]
    assert "(that is 10 deg)" in _run(capsys, "pose", 0, 0, 850, 730)[1]


def test_chain_angles_beyond_a_turn_name_their_direction(tmp_path, capsys):
    # beyond: the robot file's angles are directions too (360 + phi is phi, bit for bit)
    from workspace import Robot

    turned = Robot.from_toml(_robot(tmp_path, phi="[360.0, 450.0, 540.0, 630.0]", delta="[375.0, -375.0, 15.0, -15.0]"))
    paper = Robot.paper()
    assert turned.base_angles == paper.base_angles and turned.platform_offsets == paper.platform_offsets


@pytest.mark.parametrize("value", ["1e300", "3601", "-7", "1e-12"])
def test_absurd_error_budgets_are_refused_without_warnings(tmp_path, capsys, value):
    text = _robot(tmp_path).read_text() + f"\n[actuators]\nerror_arcsec = {value}\n"
    robot = _robot(tmp_path, "budget", text=text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, out, err = _run(capsys, "pose", 0, 0, 850, 0, "--robot", robot)
    assert code == 2 and "actuators.error_arcsec" in err and "[1e-09, 3600]" in err and err.count("\n") == 1, err


# -- data loss ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def optimized(tmp_path_factory):
    base = tmp_path_factory.mktemp("opt")
    task = _task(base)
    out = base / "out"
    assert main(["optimize", str(task), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    return base, task, out


def _snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


@pytest.mark.parametrize("mine", ["designs/17.toml", "figures/design-9.png", "designs/notes.txt"])
def test_optimize_never_overwrites_a_file_among_its_numbered_outputs(optimized, tmp_path, capsys, mine):
    import shutil

    base, _, out = optimized
    folder = tmp_path / "again"
    shutil.copytree(out, folder)
    (folder / mine).parent.mkdir(exist_ok=True)
    (folder / mine).write_text("my own design")
    before = _snapshot(folder)
    bigger = _task(tmp_path, population=20)  # a larger front could number a design 17
    code, _, err = _run(capsys, "optimize", bigger, "--out", folder, "--workers", "1", "--quiet")
    assert code == 2 and mine in err and "did not write" in err and err.count("\n") == 1, err
    assert _snapshot(folder) == before


def test_a_design_file_the_user_edited_is_theirs(optimized, tmp_path, capsys):
    # beyond: a file deltasens wrote and the user changed since is not replaced (nor deleted) by a rerun
    import shutil

    base, task, out = optimized
    folder = tmp_path / "edited"
    shutil.copytree(out, folder)
    (folder / "designs" / "1.toml").write_text((folder / "designs" / "1.toml").read_text() + "# my tweak\n")
    before = _snapshot(folder)
    code, _, err = _run(capsys, "optimize", task, "--out", folder, "--workers", "1", "--quiet")
    assert code == 2 and "designs/1.toml" in err and "was changed since deltasens wrote it" in err, err
    assert _snapshot(folder) == before


def test_an_edited_output_of_workspace_is_kept(tmp_path, capsys):
    # beyond: the same rule for a top-level file (cfw.csv annotated by hand)
    out = tmp_path / "ws"
    assert _run(capsys, *WS, "--out", out)[0] == 0
    (out / "cfw.csv").write_text((out / "cfw.csv").read_text() + "my note\n")
    code, _, err = _run(capsys, *WS, "--out", out)
    assert code == 2 and "'cfw.csv', which was changed since deltasens wrote it" in err, err
    assert (out / "cfw.csv").read_text().endswith("my note\n")


@pytest.mark.parametrize("name", ["slice.png", "mine.pdf", "mine.svg"])
def test_slice_replaces_its_own_file_and_never_the_users(tmp_path, capsys, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    args = ["slice", "--z", "850", "--index", "dexterity", "--step", "60"] + (
        [] if name == "slice.png" else ["--out", name]
    )
    Path(name).write_bytes(b"my own picture")
    code, _, err = _run(capsys, *args)
    assert code == 2 and "was not written by deltasens slice" in err and err.count("\n") == 1, err
    assert Path(name).read_bytes() == b"my own picture"
    Path(name).unlink()
    assert _run(capsys, *args)[0] == 0
    first = Path(name).read_bytes()
    assert _run(capsys, *args)[0] == 0  # a rerun replaces its own file: the same bytes
    assert Path(name).read_bytes() == first
    assert sorted(os.listdir(tmp_path)) == [name]  # no temporary file left beside it


def test_a_users_file_among_the_report_figures_is_refused(tmp_path, capsys):
    # beyond: the report's figures are named by the heights and rotations asked for
    out = tmp_path / "rep"
    args = ["report", "--step", "80", "--alpha", "0", "--z", "850", "--slice-step", "80", "--workers", "1", "--quiet"]
    args += ["--certificate-poses", "20", "--out", str(out)]
    assert _run(capsys, *args)[0] == 0
    (out / "figures" / "mine.png").write_bytes(b"mine")
    code, _, err = _run(capsys, *args)
    assert code == 2 and "figures/mine.png" in err, err
    assert (out / "figures" / "mine.png").read_bytes() == b"mine"


def test_a_folder_of_an_interrupted_optimize_is_not_taken_by_usable(tmp_path, capsys):
    task = _task(tmp_path)
    out = tmp_path / "opt"
    import workspace.design.synthesis as synthesis

    real = synthesis.EvaluationLog.put

    def killed(self, key, ev):
        real(self, key, ev)
        raise KeyboardInterrupt

    synthesis.EvaluationLog.put = killed
    try:
        code, _, err = _run(capsys, "optimize", task, "--out", out, "--workers", "1", "--quiet")
    finally:
        synthesis.EvaluationLog.put = real
    assert code == 130 and "finished evaluations are kept" in err and "chunks" not in err, err
    code, _, err = _run(capsys, "usable", "--step", "80", "--alpha", "0", "--workers", "1", "--quiet", "--out", out)
    assert code == 2 and "holds the outputs of `deltasens optimize`" in err, err
    code, _, err = _run(capsys, "optimize", task, "--out", out, "--workers", "1", "--quiet")
    assert code == 0, err


def test_stale_chunks_of_an_abandoned_run_are_removed_with_a_note(tmp_path, capsys):
    out = tmp_path / "ws"
    stale = out / ".deltasens-chunks-0123456789abcdef"
    stale.mkdir(parents=True)
    (stale / "chunk-000000.npz").write_bytes(b"x" * 2048)
    (out / ".deltasens-manifest.json").write_text(json.dumps({"kind": "workspace", "identity": None, "files": []}))
    code, _, err = _run(capsys, *[a for a in WS if a != "--quiet"], "--out", out)
    assert code == 0 and "removed the saved chunks of 1 interrupted run" in err, err
    assert not list(out.glob(".deltasens-chunks-*"))


# -- crashes and hangs ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv, flag",
    [
        (["slice", "--z", "850", "--index", "dexterity", "--step", "0.001"], "--step"),
        (["report", "--step", "60", "--slice-step", "1e-3", "--quiet"], "--slice-step"),
        (["usable", "--alpha=0,1e-12,...,1", "--quiet"], "--alpha"),
        (["workspace", "--alpha=0,1e-6,...,90", "--quiet"], "--alpha"),
        (["workspace", "--x=-1e300,1e300", "--y=0,1", "--z=1,2", "--step", "1", "--quiet"], "--step"),  # beyond
        (["usable", "--workers", "1000000", "--quiet"], "--workers"),  # beyond: a fork bomb
    ],
)
def test_every_size_is_checked_before_any_work(tmp_path, capsys, monkeypatch, argv, flag):
    import time

    monkeypatch.chdir(tmp_path)
    start = time.perf_counter()
    code, _, err = _run(capsys, *argv)
    assert code == 2 and err.startswith(f"deltasens: error: {flag}: ") and err.count("\n") == 1, err
    assert "limit" in err or "memory" in err, err
    assert time.perf_counter() - start < 20  # refused at once, not after minutes of work
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize(
    "fields, where",
    [
        (dict(step=1e-6), "task.step_mm"),
        (dict(population=10_000_000_000), "search.population"),
        (dict(population=1000, generations=10_000), "search.generations"),  # beyond: their product
    ],
)
def test_a_task_too_large_is_refused_when_read(tmp_path, capsys, fields, where):
    code, _, err = _run(capsys, "optimize", _task(tmp_path, **fields), "--out", tmp_path / "o", "--quiet")
    assert code == 2 and f"`{where}`" in err and err.count("\n") == 1, err
    assert not (tmp_path / "o").exists()


#: Runs the command line (argv[2:]) and sends itself SIGINT at the moment named by argv[1]:
#: "finaliser": inside an object's __del__ during the final write (where Python drops the
#: KeyboardInterrupt, printing "Exception ignored"), "install": while the outputs are moved in.
INTERRUPTED = """
import gc, os, signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)  # a run in the foreground (see test_resume.DRIVER)
import workspace.runs.dataset as dataset, workspace.runs.folder as folder
when = sys.argv[1]
class Finaliser:
    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)
real_csv, real_replace = dataset.write_csv, folder.os.replace
def write_csv(rows, path):
    if when == "finaliser":
        Finaliser()  # dropped at once: its __del__ runs, and the interrupt it raises is lost there
    real_csv(rows, path)
def replace(a, b):
    if when == "install" and str(b).endswith("cfw.csv") and ".deltasens-partial" not in str(b):  # not the staging
        os.kill(os.getpid(), signal.SIGINT)
    real_replace(a, b)
dataset.write_csv = write_csv
import workspace.runs.study as study
study.write_csv = write_csv
folder.os.replace = replace
from reports.cli import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.slow
def test_an_interrupt_lost_in_a_finaliser_still_stops_the_run(tmp_path):
    out = tmp_path / "ws"
    cut = subprocess.run([sys.executable, "-c", INTERRUPTED, "finaliser", *WS, "--out", str(out)], capture_output=True)
    assert cut.returncode == 130, cut.stderr
    assert (
        cut.stderr.decode().count("\n") == 1 and b"interrupted" in cut.stderr and b"Exception ignored" not in cut.stderr
    )
    assert not (out / "workspace.nc").exists() and list(out.glob(".deltasens-chunks-*/chunk-*.npz"))
    whole = tmp_path / "whole"
    assert main([*WS, "--out", str(whole)]) == 0
    assert main([*WS, "--out", str(out)]) == 0  # resumes
    for name in ("workspace.nc", "cfw.csv"):
        assert (out / name).read_bytes() == (whole / name).read_bytes()


@pytest.mark.slow
def test_an_interrupt_during_the_install_waits_for_it_and_says_the_run_finished(tmp_path):
    out = tmp_path / "ws"
    done = subprocess.run([sys.executable, "-c", INTERRUPTED, "install", *WS, "--out", str(out)], capture_output=True)
    assert done.returncode == 0, done.stderr
    assert b"it finished first, and every output is complete" in done.stderr and b"error" not in done.stderr
    assert (out / "workspace.nc").exists() and (out / "cfw.csv").exists()
    manifest = json.loads((out / ".deltasens-manifest.json").read_text())
    assert manifest["files"] == ["cfw.csv", "workspace.nc"]


@pytest.mark.slow
@pytest.mark.parametrize("argv", [["pose", "0", "0", "850", "0", "--worst-case"], ["workspace", "--help"]])
def test_a_closed_stdout_ends_the_program_quietly(argv):
    r, w = os.pipe()
    os.close(r)  # nobody reads: the first write meets a closed pipe
    try:
        proc = subprocess.run([sys.executable, "-m", "reports.cli", *argv], stdout=w, stderr=subprocess.PIPE, cwd=ROOT)
    finally:
        os.close(w)
    assert proc.returncode in (141, 0) and proc.stderr == b"", proc.stderr  # argparse's help exits 0 by itself
    if argv[0] == "pose":
        assert proc.returncode == 141


@pytest.mark.slow
def test_a_closed_stdout_while_head_reads_one_line():
    # the shell pipe of the report: `deltasens pose ... --worst-case | head -1`
    done = subprocess.run(
        f"{sys.executable} -m reports.cli pose 0 0 850 0 --worst-case | head -1; echo rc=${{PIPESTATUS[0]}}",
        shell=True,
        executable="/bin/bash",
        capture_output=True,
        cwd=ROOT,
    )
    lines = done.stdout.decode().splitlines()
    assert lines[0].startswith("robot 'paper'") and lines[1] in ("rc=0", "rc=141") and done.stderr == b""


# -- messages that say what happened ------------------------------------------------------------------
@pytest.mark.parametrize("command", ["workspace", "usable", "report"])
def test_a_negative_bound_after_a_flag_is_a_value(tmp_path, capsys, command):
    x = "--x" if command != "report" else "--x"
    argv = [command, x, "-300,300", "--y", "-300,300", "--step", "100", "--alpha", "0", "--workers", "1", "--quiet"]
    argv += ["--z" if command != "report" else "--z-bounds", "700,900", "--out", str(tmp_path / command)]
    if command == "report":
        argv += ["--z", "800", "--slice-step", "100", "--certificate-poses", "10"]
    code, _, err = _run(capsys, *argv)
    assert code == 0, err
    code, out, err = _run(capsys, "pose", "-1e2", "-0.5e2", "850", "-10", "--json")  # beyond: exponents
    res = _strict_json(out)
    assert code == 0 and res["pose"]["x_mm"] == -100.0 and res["pose"]["y_mm"] == -50.0


def test_uncertified_poses_are_counted_by_usable_and_workspace(tmp_path, capsys, monkeypatch):
    from helpers import starve_clarabel

    starve_clarabel(monkeypatch)  # no program can finish: every kept pose is uncertified
    common = ["--step", "100", "--alpha", "0", "--x=-100,100", "--y=-100,100", "--z=800,900", "--workers", "1"]
    code, out, err = _run(capsys, "usable", *common, "--method", "convex", "--out", tmp_path / "u", "--quiet")
    doc = _strict_json((tmp_path / "u" / "usable.json").read_text())
    assert code == 0 and doc["not_certified_poses"] == 18 and doc["points_removed_by_uncertified"] == 18
    assert "18 collision-free poses were not certified" in out and "removed 18 grid points" in out
    assert doc["diameter_mm"] is None and doc["reason"] == "no usable point"
    code, out, err = _run(capsys, "workspace", *common, "--method", "convex", "--out", tmp_path / "w", "--quiet")
    csv_rows = (tmp_path / "w" / "cfw.csv").read_text().splitlines()
    assert code == 0 and csv_rows[0].endswith(",not_certified") and csv_rows[1].endswith(",18")
    assert "uncertified" in out.splitlines()[1] and "18 collision-free poses were not certified" in out


def test_undefined_figures_are_empty_null_or_dash(tmp_path, capsys):
    # a region the robot does not reach: eta and the GCI are undefined, and so is the cylinder
    far = ["--step", "50", "--alpha", "0", "--x=2000,2100", "--y=0,50", "--z=100,150", "--workers", "1", "--quiet"]
    code, out, _ = _run(capsys, "workspace", *far, "--out", tmp_path / "w")
    assert code == 0 and "nan" not in out.lower() and " - " in out and "-: undefined" in out
    row = (tmp_path / "w" / "cfw.csv").read_text().splitlines()[1].split(",")
    assert row[-3:] == ["", "", ""]  # eta_links, eta_links_conveyor, gci
    code, out, _ = _run(capsys, "usable", *far, "--out", tmp_path / "u", "--json")
    doc = _strict_json(out)
    assert doc["diameter_mm"] is None and doc["height_mm"] is None and doc["reason"] == "no usable point"
    assert "nan" not in (tmp_path / "u" / "usable.json").read_text().lower()


def test_quiet_keeps_the_results_and_says_nothing_else(tmp_path, capsys):
    code, out, err = _run(
        capsys, "usable", "--step", "80", "--alpha", "0", "--workers", "1", "--quiet", "--out", tmp_path
    )
    assert code == 0 and out.startswith("usable cylinder:") and err == ""


def test_usable_says_it_follows_a_symlink(tmp_path, capsys):
    target = tmp_path / "target"
    target.mkdir()
    (tmp_path / "link").symlink_to(target)
    code, _, err = _run(capsys, "usable", "--step", "80", "--alpha", "0", "--workers", "1", "--out", tmp_path / "link")
    assert code == 0 and "is a symlink: writing into" in err and (target / "usable.json").exists()


def test_a_busy_folder_names_the_flag(tmp_path, capsys):
    from workspace.runs.folder import OutputFolder

    with OutputFolder(tmp_path / "busy", "usable"):
        code, _, err = _run(capsys, "usable", "--step", "80", "--alpha", "0", "--out", tmp_path / "busy")
    assert code == 2 and err.startswith("deltasens: error: --out: ") and "in use by another deltasens run" in err


def test_a_robot_file_with_a_byte_order_mark_reads(tmp_path, capsys):
    robot = _robot(tmp_path)
    robot.write_bytes(b"\xef\xbb\xbf" + robot.read_bytes())
    code, out, err = _run(capsys, "pose", 0, 0, 850, 0, "--robot", robot, "--json")
    assert code == 0 and _strict_json(out)["status"] == "ok", err


def test_a_share_of_a_joint_error_does_not_read_as_an_exponent():
    from reports.pose import pattern

    assert pattern([-0.5, 1.0, -1.0, 0.25]) == "-0.5 e1 +e2 -e3 +0.25 e4"


def test_convex_pose_keeps_what_does_not_depend_on_the_solver(capsys, monkeypatch):
    from helpers import starve_clarabel

    starve_clarabel(monkeypatch)
    code, out, _ = _run(capsys, "pose", 0, 0, 850, 0, "--method", "convex", "--json")
    res = _strict_json(out)
    assert code == 0 and res["status"].startswith("solver:") and res["sigma_p_inf_2"] is None
    assert res["K"] is not None and res["J"] is not None and res["kappa"] > 1 and res["manipulability"] > 0
    text = _run(capsys, "pose", 0, 0, 850, 0, "--method", "convex")[1]
    assert "not certified here" in text and "nan" not in text.lower()


def test_labels_say_which_rotations_were_checked(tmp_path, capsys):
    # two samples ask for the range between them: verified there, and the label says at what spacing
    code, out, _ = _run(
        capsys, "usable", "--step", "80", "--alpha", "0,90", "--workers", "1", "--quiet", "--out", tmp_path / "a"
    )
    doc = json.loads((tmp_path / "a" / "usable.json").read_text())
    step = doc["alpha_verified_step_deg"]
    assert code == 0 and 0 < step <= 2 and f"rotation 0 to 90 deg (verified every {step:.3g} deg)" in out
    # one angle is one angle
    code, out, _ = _run(
        capsys, "usable", "--step", "80", "--alpha", "45", "--workers", "1", "--quiet", "--out", tmp_path / "b"
    )
    doc = json.loads((tmp_path / "b" / "usable.json").read_text())
    assert code == 0 and "rotation 45 deg," in out and "verified" not in out and doc["alpha_verified_step_deg"] is None


@pytest.mark.slow
def test_optimize_on_a_full_disk_names_the_file(tmp_path):
    from test_folders import _mounted

    with _mounted(tmp_path / "small", "-t", "tmpfs", "-o", "size=24k", "tmpfs") as small:
        task = _task(tmp_path, population=8, generations=3)
        done = subprocess.run(
            [sys.executable, "-m", "reports.cli", "optimize", str(task), "--out", str(small / "o"), "--workers", "1"],
            capture_output=True,
            cwd=ROOT,
        )
    err = done.stderr.decode().strip().splitlines()
    assert done.returncode == 1 and str(small / "o") in err[-1] and "No space left on device" in err[-1], err


@pytest.mark.slow
def test_a_run_started_with_sigint_ignored_keeps_it_ignored(tmp_path):
    # the suite's flake: started in the background of a non-interactive shell (SIGINT ignored), a run
    # that signals itself goes on to the end; that is the launcher's choice, and it is kept
    driver = "import os, signal, sys\nfrom reports.cli import main\nos.kill(os.getpid(), signal.SIGINT)\n"
    driver += "sys.exit(main(sys.argv[1:]))"
    out = tmp_path / "ws"
    ignoring = (
        "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); os.execv(sys.argv[1], sys.argv[1:])"
    )
    done = subprocess.run(
        [sys.executable, "-c", ignoring, sys.executable, "-c", driver, *WS, "--out", str(out)], capture_output=True
    )
    assert done.returncode == 0 and done.stderr == b"" and (out / "cfw.csv").exists()


@pytest.mark.parametrize("length", ["1e-300", "1e30"])
def test_the_characteristic_length_is_a_length_of_the_robots_size(tmp_path, capsys, length):
    # beyond: L of 1e-30 or 1e30 mm made a healthy pose "singular" (L entered the singularity test),
    # and 1e-300 crashed the text output (kappa beyond the range of doubles)
    text = _robot(tmp_path).read_text() + f"\n[indices]\ncharacteristic_length_mm = {length}\n"
    code, _, err = _run(capsys, "pose", 0, 0, 850, 0, "--robot", _robot(tmp_path, "L", text=text))
    assert code == 2 and "indices.characteristic_length_mm" in err and "times the platform radius" in err, err


def test_singularity_does_not_depend_on_the_characteristic_length(robot):
    from dataclasses import replace

    from workspace.robots.indices import robot_indices

    poses = np.array([[0, 0, 850, 0.0], [100, -50, 700, 0.3], [0, 0, 850, np.radians(90.0)]])
    ref = robot_indices(robot, poses)
    for L in (robot.platform_radius * 1e-6, 1.0, robot.platform_radius * 1e6):
        other = robot_indices(replace(robot, characteristic_length=L), poses)
        np.testing.assert_array_equal(other["parallel_singular"], ref["parallel_singular"])
        np.testing.assert_array_equal(other["sigma_p_inf_2"], ref["sigma_p_inf_2"])


@pytest.mark.slow
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_to_the_whole_process_group_gives_one_line(tmp_path, sig, code, word):
    # a terminal's Ctrl-C reaches every process of the group, workers included: 20-70 lines of their
    # tracebacks came first; SIGTERM left the staging folder and the lock behind, and said nothing
    import time

    out = tmp_path / "ws"
    cmd = [
        sys.executable,
        "-c",
        "import signal, sys\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "from reports.cli import main\nsys.exit(main(sys.argv[1:]))",
    ]
    cmd += ["workspace", "--step", "20", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT, start_new_session=True)
    deadline = time.time() + 120
    while not list(out.glob(".deltasens-chunks-*/chunk-*.npz")) and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code and err.decode().count("\n") == 1 and word in err.decode(), err.decode()
    assert not (out / ".deltasens-partial").exists() and not (out / ".deltasens.lock").exists()


def _children(pid: int) -> list[int]:
    return [int(k) for k in subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()]


def _workers_of(pid: int) -> list[int]:
    """The local workers of the run ``pid``: the children of its fork server (workspace.runs.fork_server), or
    its spawned children where it spawns them."""
    found = []
    for k in _children(pid):
        cmdline = Path(f"/proc/{k}/cmdline").read_bytes()
        if b"spawn_main" in cmdline:
            found.append(k)
        elif b"multiprocessing.forkserver" in cmdline:
            found += _children(k)
    return found


@pytest.mark.slow
def test_a_worker_killed_mid_run_stops_it_with_one_line_and_the_rerun_resumes(tmp_path):
    # the pool's clean-up after a dead worker sent SIGTERM to the others, which ignore it: the run hung for
    # good (a worker killed for lack of memory, or one that a group's signal stopped while it started)
    import time

    out = tmp_path / "ws"
    cmd = [sys.executable, "-m", "reports.cli", "workspace", "--step", "30", "--alpha", "0,30,60,90"]
    cmd += ["--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT, start_new_session=True)
    deadline = time.time() + 120
    while not list(out.glob(".deltasens-chunks-*/chunk-*.npz")) and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    workers = _workers_of(proc.pid)
    assert workers, "the run's workers were not found"
    os.kill(workers[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1 and err.decode().count("\n") == 1, err.decode()
    assert "a worker process died" in err.decode() and "finished chunks are kept for a rerun" in err.decode()
    saved = len(list(out.glob(".deltasens-chunks-*/chunk-*.npz")))
    assert saved >= 1 and not (out / ".deltasens.lock").exists()
    again = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert again.returncode == 0 and (out / "workspace.nc").exists(), again.stderr
    assert f"deltasens: resuming: {saved} of" in again.stderr, again.stderr


# -- found by a careless-user probe of this round's fixes ------------------------------------------------
def test_tiny_errors_are_not_printed_as_zero(tmp_path, capsys):
    text = _robot(tmp_path).read_text() + "\n[actuators]\nerror_arcsec = 1e-9\n"
    code, out, _ = _run(capsys, "pose", 0, 0, 850, 0, "--robot", _robot(tmp_path, "tiny", text=text))
    line = next(s for s in out.splitlines() if s.startswith("with every joint"))
    assert code == 0 and "1e-09 arcsec" in line and "0.0 um" not in line and "e-09 um" in line, line
    ref = _strict_json(_run(capsys, "pose", 0, 0, 850, 0, "--json")[1])["position_error_mm"]
    res = _strict_json(_run(capsys, "pose", 0, 0, 850, 0, "--robot", tmp_path / "tiny.toml", "--json")[1])
    assert res["position_error_mm"] == pytest.approx(ref * 1e-9 / 7, rel=1e-12)


def test_per_joint_errors_read_as_joints_not_chains(tmp_path, capsys):
    text = _robot(tmp_path).read_text() + "\n[actuators]\nerror_arcsec = [7.0, 7.0, 7.0, 70.0]\n"
    robot = _robot(tmp_path, "mixed", text=text)
    out = _run(
        capsys,
        "usable",
        "--robot",
        robot,
        "--step",
        "80",
        "--alpha",
        "0",
        "--workers",
        "1",
        "--quiet",
        "--out",
        tmp_path / "u",
    )[1]
    assert "actuator errors 7, 7, 7, 70 arcsec (joints 1 to 4)" in out and "[7.0, 70.0]" not in out


def test_a_one_layer_cylinder_says_it_has_no_height():
    from helpers import usable_set as _set

    from workspace import Robot
    from workspace.design.usable import cylinder_of

    mask = np.zeros((3, 9, 9), dtype=bool)
    mask[1, 2:7, 2:7] = True
    cyl = cylinder_of(_set(mask), Robot.paper(), [0.0], min_diameter_mm=20.0)
    assert cyl.height_mm == 0 and "(a single grid layer: no height)" in cyl.datasheet()
    point = np.zeros((3, 9, 9), dtype=bool)
    point[1, 4, 4] = True
    one = cylinder_of(_set(point), Robot.paper(), [0.0])
    assert (one.diameter_mm, one.height_mm) == (0, 0)
    assert "(a single grid point)" in one.datasheet() and "layer" not in one.datasheet()


def test_every_command_refuses_a_folder_deltasens_never_wrote(tmp_path, capsys, monkeypatch):
    # `workspace --out /` wrote /workspace.nc beside the system's files: only `report` refused such a folder
    monkeypatch.chdir(tmp_path)
    Path("my_notes.txt").write_text("mine")
    for argv in ([*WS, "--out", "."], ["usable", "--step", "80", "--alpha", "0", "--out", "."]):
        code, _, err = _run(capsys, *argv)
        assert code == 2 and "holds no deltasens outputs" in err and err.count("\n") == 1, err
    assert sorted(os.listdir(".")) == ["my_notes.txt"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["workspace", "--step", "1e308"], "at most 1e+12 mm"),  # an OverflowError traceback
        (["usable", "--step", "5000", "--alpha", "0"], "fewer than 2 points across the workspace"),
        (["slice", "--z", "850", "--index", "dexterity", "--step", "1e5"], "fewer than 2 points"),  # a one-point map
        (["report", "--step", "1e5", "--alpha", "0"], "--step: "),  # blamed --slice-step, which was not given
        (["slice", "--z", "850", "--index", "dexterity", "--out", ""], "an empty string"),
        (["pose", "0", "0", "850", "0", "--robot", ""], "expected a file name"),
        (["pose", "0", "0", "850", "0", "--robot", "/dev/zero"], "larger than 1 MiB"),  # ate memory forever
    ],
)
def test_more_bad_values_get_one_line(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = _run(capsys, *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


@pytest.mark.parametrize("index", ["position_error_mm", "orientation_error_deg"])
def test_slice_draws_the_tool_errors(tmp_path, capsys, index):
    code, _, err = _run(capsys, "slice", "--z", "850", "--index", index, "--step", "60", "--out", tmp_path / "m.png")
    assert code == 0 and (tmp_path / "m.png").stat().st_size > 1000, err  # a KeyError traceback


def test_the_robot_files_own_limits(tmp_path, capsys):
    cases = {
        'name = "rob\\u0000ot"': "printable",  # crashed h5py later
        "base_angles_deg = [" + ", ".join(f"{15.0 * i}" for i in range(25)) + "]": "at most 24 chains",
    }
    for change, message in cases.items():
        text = _robot(tmp_path).read_text()
        text = (
            text.replace('name = "r"', change)
            if change.startswith("name")
            else text.replace("base_angles_deg = [0.0, 90.0, 180.0, 270.0]", change).replace(
                "platform_offsets_deg = [15.0, -15.0, 15.0, -15.0]",
                "platform_offsets_deg = [" + ", ".join(["15.0", "-15.0"] * 12 + ["15.0"]) + "]",
            )
        )
        code, _, err = _run(capsys, "pose", 0, 0, 850, 0, "--robot", _robot(tmp_path, "x", text=text))
        assert code == 2 and message in err and err.count("\n") == 1, (change, err)


def test_the_python_api_names_a_bad_argument():
    from workspace import ParameterError, Robot, RobotFileError, usable_cylinder
    from workspace.robots.robot import Bodies, Conveyor

    cases = [
        (lambda: Robot.from_toml(None), RobotFileError, "expected a file name"),
        (lambda: Robot.from_dict([1]), RobotFileError, "robot document"),
        (lambda: usable_cylinder(None, alpha_deg=[0], step=60), ParameterError, "`robot`"),
        (lambda: Bodies(arm_radius=-5), RobotFileError, "bodies.arm_radius"),
        (lambda: Bodies(arm_radius=float("nan")), RobotFileError, "bodies.arm_radius"),
        (lambda: Conveyor(half_width=-1), RobotFileError, "conveyor.half_width"),
        (lambda: Robot(base_radius=True), RobotFileError, "base_radius"),
        (lambda: Robot(base_angles="0123"), RobotFileError, "base_angles"),
        (lambda: Robot(actuator_error="7"), RobotFileError, "actuator_error"),
    ]
    for call, kind, message in cases:
        with pytest.raises(kind, match=message):
            call()
    assert Robot(base_radius=np.float32(300)).base_radius == 300.0  # a numpy number is a number


def test_no_warning_reaches_the_user(tmp_path, capsys):
    common = ["--step", "80", "--alpha", "0", "--workers", "1", "--quiet"]
    code, _, err = _run(capsys, "usable", *common, "--max-rotation-error", "1e308", "--out", tmp_path / "u")
    assert code == 0 and err == "", err  # "RuntimeWarning: overflow encountered in cast"


@pytest.mark.slow
def test_a_narrow_report_of_a_robot_named_in_katakana_says_nothing_but_its_line(tmp_path):
    text = _robot(tmp_path).read_text().replace('name = "r"', 'name = "ロボット"')
    text += "\n[actuators]\nerror_arcsec = [7.0, 7.0, 7.0, 70.0]\n"
    robot = _robot(tmp_path, "kana", text=text)
    argv = ["report", "--robot", str(robot), "--step", "60", "--alpha", "0", "--z", "850", "--slice-step", "60"]
    argv += [
        "--certificate-poses",
        "5",
        "--z-bounds=840,840",
        "--workers",
        "1",
        "--quiet",
        "--out",
        str(tmp_path / "r"),
    ]
    done = subprocess.run([sys.executable, "-m", "reports.cli", *argv], capture_output=True, cwd=ROOT)
    assert done.returncode == 0 and done.stderr == b"", done.stderr.decode()[-2000:]  # glyph and zlim warnings
    assert "within the grid bounds given" in done.stdout.decode() or "largest collision-free" in done.stdout.decode()
    md = (tmp_path / "r" / "report.md").read_text()
    assert "carry no second scale here" in md and "7, 7, 7, 70 arcsec (joints 1 to 4)" in md
    _strict_json((tmp_path / "r" / "summary.json").read_text())


@pytest.mark.slow
def test_a_full_stdout_is_named():
    done = subprocess.run(
        f"{sys.executable} -m reports.cli pose 0 0 850 0 > /dev/full", shell=True, capture_output=True, cwd=ROOT
    )
    assert done.returncode == 1 and done.stderr == b"deltasens: error: standard output: No space left on device\n"


def test_check_commands_give_numbers_exactly(tmp_path):
    from reports.cli import usable_command
    from workspace.design.task_file import load_task

    path = _task(tmp_path, step=55.5555555)
    path.write_text(path.read_text().replace("alpha_deg = [0.0]", "alpha_deg = [-10.0, 45.0]"))
    cmd = usable_command(load_task(path), "designs/1.toml", 55.5555555)
    assert "--step 55.5555555 " in cmd and "--alpha -10,45" in cmd
    from reports.cli import build_parser

    args = build_parser().parse_args(cmd.split()[1:])  # it reads back, negative angle and all
    assert args.step == 55.5555555 and args.alpha == "-10,45"


def test_minus_zero_is_zero(capsys):
    out = _run(capsys, "pose", "-0", "-0.0", "850", "-0")[1]
    assert out.splitlines()[0].startswith("robot 'paper': pose x = 0 mm, y = 0 mm, z = 850 mm (z down), alpha = 0 deg")


def test_slice_counts_its_uncertified_poses(tmp_path, capsys, monkeypatch):
    # beyond: every command that uses convex values says how many were not certified
    from helpers import starve_clarabel

    starve_clarabel(monkeypatch)
    argv = ["slice", "--z", "850", "--index", "sigma_p_inf_2", "--step", "200", "--method", "convex"]
    code, out, _ = _run(capsys, *argv, "--out", tmp_path / "m.png")
    assert code == 0 and "poses were not certified by the convex programs: they are blank" in out, out
