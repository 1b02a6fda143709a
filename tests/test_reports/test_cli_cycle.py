"""``deltasens cycle``: every flag changes the answer as the library says it should, the text and the JSON say
the same, the figure is written, marked and never written over a user's file, and bad input is one line with exit
status 2."""

import json

import numpy as np
import pytest

from reports.cli import main
from reports.cycle import CYCLE_MARK
from reports.figure_file import is_marked
from workspace import Robot
from workspace.motion.pick_place import standard_cycle
from workspace.robots.robot_file import to_toml


def _run(capsys, *args):
    code = main(["cycle", *(str(a) for a in args)])
    out, err = capsys.readouterr()
    return code, out, err


def _json(capsys, *args):
    code, out, err = _run(capsys, *args, "--json")
    assert code == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def base():
    return standard_cycle(Robot.paper())


def test_the_default_cycle_in_json_and_in_words(capsys, base):
    res = _json(capsys)
    assert res["cycle_time_s"] == pytest.approx(base.cycle_time_s, rel=1e-12)
    assert res["path"]["pick_mm"] == [-152.5, 0.0, 930.0] and res["path"]["turn_deg"] == 90
    assert res["limiting"]["joint"] == base.limiting.joint and res["limiting"]["limit"] == base.limiting.limit
    assert np.allclose(res["peak_joint_torque_Nm"], base.peak_torque_Nm)
    prof = res["profile"]
    n = len(prof["t_s"])
    assert all(len(prof[k]) == n for k in prof) and np.all(np.diff(prof["t_s"]) >= 0)
    assert prof["t_s"][-1] == pytest.approx(res["cycle_time_s"], rel=1e-12)
    assert np.abs(prof["tau_Nm"]).max() <= 150 * (1 + 1e-9)
    code, out, err = _run(capsys)
    assert code == 0 and err == ""
    assert f"cycle time {base.cycle_time_s:.3f} s" in out and "limiting: joint" in out
    assert "(the tool tip on the belt)" in out
    code, out, _ = _run(capsys, "--at", "0,300")
    assert code == 0 and "(the tool tip at the belt's height, beside the belt)" in out  # the belt ends at 250


def test_each_flag_changes_the_answer_as_the_library_says(capsys, base, tmp_path):
    robot = Robot.paper()
    cases = {
        ("--payload", "2"): dict(payload_kg=2.0),
        ("--at", "50,-100"): dict(at=(50.0, -100.0)),
        ("--height", "900"): dict(height=900.0),
        ("--turn", "30"): dict(turn_deg=30.0),
        ("--blend", "5"): dict(blend_mm=5.0),
        ("--dwell", "0.1"): dict(dwell_s=0.1),
    }
    for flags, kw in cases.items():
        res = _json(capsys, *flags)
        want = standard_cycle(robot, **{"payload_kg": 0.1, **kw})
        assert res["cycle_time_s"] == pytest.approx(want.cycle_time_s, rel=1e-12), flags
        assert abs(res["cycle_time_s"] - base.cycle_time_s) > 1e-4, flags
    assert _json(capsys, "--at", "50,-100")["path"]["place_mm"] == [202.5, -100.0, 930.0]
    delta = tmp_path / "d3.toml"
    delta.write_text(to_toml(Robot.delta3().to_dict()))
    res = _json(capsys, "--robot", delta)
    assert res["architecture"] == "delta3" and res["path"]["turn_deg"] == 0
    assert res["cycle_time_s"] == pytest.approx(standard_cycle(Robot.delta3()).cycle_time_s, rel=1e-12)
    assert "alpha_deg" not in res["profile"]


def test_the_plot_is_written_marked_and_never_over_a_users_file(capsys, tmp_path):
    out = tmp_path / "cycle.png"
    code, said, err = _run(capsys, "--plot", out)
    assert code == 0 and f"wrote {out}" in said
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and is_marked(out, CYCLE_MARK)
    assert _run(capsys, "--plot", out)[0] == 0  # its own file is replaced
    mine = tmp_path / "mine.png"
    mine.write_bytes(b"\x89PNG\r\n\x1a\n not deltasens's")
    code, _, err = _run(capsys, "--plot", mine)
    assert code == 2 and err.startswith("deltasens: error: --plot:") and "not overwriting" in err
    assert mine.read_bytes().endswith(b"not deltasens's")


@pytest.mark.parametrize(
    "args, words",
    [
        (("--payload", "-1"), "--payload: expected a number of kg"),
        (("--at", "1"), "--at: expected X,Y"),
        (("--at", "3000,0"), "the cycle: the way leaves the workspace at (2847.5, 0.0, 930.0 mm, -45 deg)"),
        (("--height", "990"), "collision with the conveyor"),  # the tool in the belt
        (("--turn", "170"), "the cycle: the drives cannot hold the platform at rest"),
        (("--dwell", "-2"), "--dwell: expected seconds"),
        (("--turn", "500"), "--turn: expected a turn in [0, 180]"),
        (("--blend", "40"), "--blend: expected at least 1 mm and at most the lift"),
        (("--blend", "1e-300"), "--blend: expected at least 1 mm"),
        (("--plot", "x.txt"), "--plot: expected a .png, .svg or .pdf"),
    ],
)
def test_bad_input_is_one_line(capsys, args, words):
    code, out, err = _run(capsys, *args)
    assert code == 2 and out == "" and err.count("\n") == 1 and words in err, err
