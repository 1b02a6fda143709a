"""``deltasens pose``: text, JSON, flags, and one-line errors with exit status 2."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main
from sensitivity import SIGMA_KEYS, kinematic_sensitivity
from workspace import Robot

JSON_KEYS = {
    "theta_deg",
    "K",
    "J",
    *SIGMA_KEYS,
    "manipulability",
    "kappa",
    "kappa_unscaled",
    "dexterity",
    "reachable",
    "singular",
}


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_pose_json_matches_library(capsys, robot):
    code, out, err = run(capsys, "pose", 100, -50, 700, 20, "--json")
    assert code == 0 and err == ""
    res = json.loads(out)
    assert JSON_KEYS <= set(res)
    pose = [100, -50, 700, np.radians(20)]
    K = robot.inverse_jacobian(pose)
    s = kinematic_sensitivity(K, [3], [0, 1, 2])
    for key in SIGMA_KEYS:
        assert res[key] == pytest.approx(float(s[key]), rel=1e-12)
    np.testing.assert_allclose(res["K"], K, rtol=1e-12)
    np.testing.assert_allclose(np.array(res["J"]) @ K, np.eye(4), atol=1e-9)
    np.testing.assert_allclose(res["theta_deg"], np.degrees(robot.ik(pose)))
    assert res["reachable"] is True and res["singular"] is False
    sv = np.linalg.svd(K * [1, 1, 1, 1 / robot.characteristic_length], compute_uv=False)
    assert res["kappa"] == pytest.approx(sv[0] / sv[-1], rel=1e-9)
    assert res["dexterity"] == pytest.approx(sv[-1] / sv[0], rel=1e-9)


def test_pose_text_lists_everything(capsys, robot):
    code, out, _ = run(capsys, "pose", 0, 0, 850, 0)
    assert code == 0
    for word in (
        "theta [deg]",
        "K = J_theta^-1 J_x",
        "J = K^-1",
        *SIGMA_KEYS,
        "mm/rad",
        "rad/rad",
        "manipulability",
        "kappa",
        "1/kappa",
        "unscaled",
        "L = 150 mm",
    ):
        assert word in out, word
    assert f"{np.degrees(robot.ik([0, 0, 850, 0]))[0]:.6f}" in out


def test_convex_method_agrees(capsys):
    _, a, _ = run(capsys, "pose", 50, 80, 900, -10, "--json")
    _, b, _ = run(capsys, "pose", 50, 80, 900, -10, "--json", "--method", "convex")
    a, b = json.loads(a), json.loads(b)
    for key in SIGMA_KEYS:
        assert b[key] == pytest.approx(a[key], rel=1e-7)


def test_unreachable_is_an_answer(capsys):
    code, out, _ = run(capsys, "pose", 0, 0, 3000, 0, "--json")
    res = json.loads(out)
    assert code == 0 and res["reachable"] is False
    assert all(res[k] is None for k in ("theta_deg", "K", "J", *SIGMA_KEYS, "kappa"))


def test_singular_pose_is_an_answer(capsys, tmp_path):
    text = Path(__file__).parents[2].joinpath("workspace", "robots", "paper.toml").read_text()
    p = tmp_path / "no_offsets.toml"
    p.write_text(text.replace("[15.0, -15.0, 15.0, -15.0]", "[0.0, 0.0, 0.0, 0.0]"))
    code, out, _ = run(capsys, "pose", 0, 0, 850, 0, "--robot", p, "--json")
    res = json.loads(out)
    assert code == 0 and res["reachable"] and res["singular"] and res["parallel_singular"]
    assert all(res[k] is None for k in SIGMA_KEYS)
    code, out, _ = run(capsys, "pose", 0, 0, 850, 0, "--robot", p)
    assert "parallel" in out


@pytest.mark.parametrize(
    "args, message",
    [
        (["pose", "0", "0", "850", "abc"], "ALPHA_DEG must be a number"),
        (["pose", "0", "0"], "required"),
        (["pose", "0", "0", "nan", "0"], "Z must be finite"),
        (["pose", "0", "0", "850", "0", "--robot", "/nonexistent.toml"], "cannot read"),
        (["pose", "0", "0", "850", "0", "--method", "svd"], "invalid choice"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_one_line_exit_2(capsys, args, message):
    with pytest.raises(SystemExit) as ex:
        code = main(args)
        raise SystemExit(code)
    out, err = capsys.readouterr()
    assert ex.value.code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_robot_file_exit_2(capsys, tmp_path):
    p = tmp_path / "r.toml"
    p.write_text('name = "x"\n[geometry]\nbase_radius_mm = -3\n')
    code, _, err = run(capsys, "pose", 0, 0, 850, 0, "--robot", p)
    assert code == 2 and "base_radius_mm" in err and err.count("\n") == 1


@pytest.mark.slow
def test_console_script_runs():
    exe = Path(sys.executable).with_name("deltasens")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "reports.cli"]
    out = subprocess.run(cmd + ["pose", "0", "0", "850", "0", "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    K = Robot.paper().inverse_jacobian([0, 0, 850, 0])
    expected = float(kinematic_sensitivity(K, [3], [0, 1, 2])["sigma_p_inf_2"])
    assert json.loads(out.stdout)["sigma_p_inf_2"] == pytest.approx(expected, rel=1e-12)
    bad = subprocess.run(cmd + ["pose", "x"], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1


def test_pose_worst_case(capsys, robot):
    code, out, err = run(capsys, "pose", 0, 0, 850, 90, "--json", "--worst-case")
    assert code == 0 and err == ""
    res = json.loads(out)
    assert res["actuator_error_arcsec"] == [7.0] * 4
    e = 7.0 * np.pi / 180 / 3600
    pose = [0, 0, 850, np.pi / 2]
    K = robot.inverse_jacobian(pose)
    s = kinematic_sensitivity(K, [3], [0, 1, 2], actuator_error=e)
    assert res["position_error_mm"] == pytest.approx(float(s["sigma_p_inf_2"]), rel=1e-12)
    w = res["worst_case"]["sigma_p_inf_2"]
    # every joint at its bound: the pattern names each joint's sign, and it causes the worst error
    assert all(abs(abs(a) - e) < 1e-15 for a in w["actuator_error_rad"])
    assert w["pattern"] == " ".join(f"{'+' if a > 0 else '-'}e{i}" for i, a in enumerate(w["actuator_error_rad"], 1))
    np.testing.assert_allclose(K @ np.array(w["platform_error"]), w["actuator_error_rad"], rtol=1e-9)
    assert np.linalg.norm(w["platform_error"][:3]) == pytest.approx(w["value"], rel=1e-12)
    code, out, _ = run(capsys, "pose", 0, 0, 850, 90, "--worst-case")
    assert "with every joint off by up to 7 arcsec" in out and w["pattern"] in out


def test_pose_states_what_the_drives_guarantee(capsys, tmp_path):
    """`pose` gives the capability of the robot file's drives: in JSON (the 4-RUU's six figures, a delta3's four,
    none where the pose is unreachable), equal to the library's, and in words with their units."""
    from workspace.robots.capability import robot_capability

    code, out, _ = run(capsys, "pose", 120, -40, 880, 25, "--json")
    cap = json.loads(out)["capability"]
    ref = robot_capability(Robot.paper(), [120.0, -40.0, 880.0, np.radians(25.0)])
    assert code == 0 and cap["certified"] and cap["max_speed_deg_s"] == [360.0] * 4
    for key, value in ref.to_dict().items():
        np.testing.assert_allclose(cap[key], value, rtol=1e-12, err_msg=key)
    path = tmp_path / "slow.toml"
    body = Path(__file__).parents[2].joinpath("workspace", "robots", "paper.toml").read_text()
    path.write_text(body.replace("max_speed_deg_s = 360.0", "max_speed_deg_s = 180.0"))
    code, out, _ = run(capsys, "pose", 120, -40, 880, 25, "--json", "--robot", path)
    slow = json.loads(out)["capability"]
    assert slow["tool_speed_m_s"] == pytest.approx(cap["tool_speed_m_s"] / 2)
    assert slow["tool_force_N"] == pytest.approx(cap["tool_force_N"])
    code, out, _ = run(capsys, "pose", 120, -40, 880, 25)
    assert "capability at 360 deg/s and 150 N m per joint" in out and "m/s" in out and " N " in out
    code, out, _ = run(capsys, "pose", 0, 0, 3000, 0, "--json")
    assert json.loads(out)["capability"] is None
    delta3 = Path(__file__).parents[2].joinpath("workspace", "robots", "delta3.toml")
    code, out, _ = run(capsys, "pose", 30, 60, 1000, "--json", "--robot", delta3)
    cap3 = json.loads(out)["capability"]
    assert set(cap3) == {"max_speed_deg_s", "max_torque_Nm", "tool_speed_m_s", "speed_axes_m_s", "tool_force_N",
                         "force_axes_N", "certified"}  # fmt: skip
    # a redundant robot: its speeds, and its forces said not computed (no single J shares a force among 5 drives)
    five = tmp_path / "five.toml"
    five.write_text(
        body.replace("[0.0, 90.0, 180.0, 270.0]", "[0.0, 72.0, 144.0, 216.0, 288.0]").replace(
            "[15.0, -15.0, 15.0, -15.0]", "[15.0, -15.0, 15.0, -15.0, 15.0]"
        )
    )
    code, out, _ = run(capsys, "pose", 0, 0, 900, 0, "--robot", five)
    assert code == 0 and "tool force: not computed for a redundant robot" in out and "m/s" in out
    # and its force map would be empty: slice says why, before work
    code, _, err = run(
        capsys, "slice", "--z", 900, "--index", "tool_force_N", "--robot", five, "--out", tmp_path / "f.png"
    )
    assert code == 2 and "redundant robot's forces are not computed" in err and not (tmp_path / "f.png").exists()
    code, out, _ = run(capsys, "pose", 30, 60, 1000, "--json", "--robot", delta3, "--method", "convex")
    convex = json.loads(out)["capability"]
    assert convex["tool_force_N"] == pytest.approx(cap3["tool_force_N"], rel=1e-7)
