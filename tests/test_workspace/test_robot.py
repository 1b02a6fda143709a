"""Robot files: the shipped default, round trips, and every kind of bad input."""

import math
from pathlib import Path

import numpy as np
import pytest

from workspace import Robot, RobotFileError

PAPER = """
name = "paper"
[geometry]
base_radius_mm = 300.0
platform_radius_mm = 150.0
upper_arm_mm = 370.0
forearm_mm = 810.0
base_angles_deg = [0.0, 90.0, 180.0, 270.0]
platform_offsets_deg = [15.0, -15.0, 15.0, -15.0]
elbow = "out"
"""


def write(tmp_path, text, name="robot.toml"):
    p = Path(tmp_path) / name
    p.write_text(text)
    return p


def test_paper_defaults_match_model():
    r = Robot.paper()
    assert (r.R, r.r, r.a, r.b, r.m) == (300.0, 150.0, 370.0, 810.0, 4)
    np.testing.assert_allclose(np.degrees(r.base_angles), [0, 90, 180, 270])
    np.testing.assert_allclose(np.degrees(r.platform_offsets), [15, -15, 15, -15])
    assert r.elbow == "out" and r.characteristic_length == r.r
    assert Robot() == r  # the dataclass defaults are the same robot


def test_repo_file_and_round_trip(tmp_path):
    repo_file = Path(__file__).parents[2] / "workspace" / "robots" / "paper.toml"
    assert Robot.from_toml(repo_file) == Robot.paper()
    assert Robot.from_toml(write(tmp_path, PAPER)) == Robot.paper()
    assert Robot.from_dict(Robot.paper().to_dict()) == Robot.paper()


def test_characteristic_length_optional(tmp_path):
    r = Robot.from_toml(write(tmp_path, PAPER + "[indices]\ncharacteristic_length_mm = 200.0\n"))
    assert r.characteristic_length == 200.0


BAD = [
    (PAPER.replace("forearm_mm = 810.0\n", ""), "missing key `geometry.forearm_mm`"),
    (PAPER.replace("forearm_mm", "forarm_mm"), "did you mean `geometry.forearm_mm`"),
    (PAPER + "colour = 3\n", "unknown key `geometry.colour`"),
    (PAPER.replace('name = "paper"', 'nmae = "paper"'), "did you mean `name`"),
    (PAPER.replace("810.0", '"long"'), "`geometry.forearm_mm`: expected a number"),
    (PAPER.replace("810.0", "-810.0"), "`geometry.forearm_mm`: expected a positive number"),
    (PAPER.replace("370.0", "0.0"), "`geometry.upper_arm_mm`: expected a positive number"),
    (PAPER.replace("810.0", "nan"), "`geometry.forearm_mm`: expected a finite number"),
    (PAPER.replace("810.0", "inf"), "`geometry.forearm_mm`: expected a finite number"),
    (PAPER.replace("810.0", "true"), "`geometry.forearm_mm`: expected a number"),
    (
        PAPER.replace("[0.0, 90.0, 180.0, 270.0]", "[0.0, 120.0, 240.0]").replace(
            "[15.0, -15.0, 15.0, -15.0]", "[15.0, -15.0, 15.0]"
        ),
        "at least 4 chains",
    ),
    (PAPER.replace("[15.0, -15.0, 15.0, -15.0]", "[15.0, -15.0, 15.0]"), "one per chain"),
    (
        PAPER.replace("[0.0, 90.0, 180.0, 270.0]", '[0.0, 90.0, 180.0, "x"]'),
        "`geometry.base_angles_deg[3]`: expected a number",
    ),
    (PAPER.replace("[0.0, 90.0, 180.0, 270.0]", "0.0"), "`geometry.base_angles_deg`: expected a list"),
    (PAPER.replace('elbow = "out"', 'elbow = "up"'), '`geometry.elbow`: expected one of "out", "in"'),
    (PAPER.replace("[geometry]", "[geom]"), "unknown key `geom` (did you mean `geometry`?)"),
    ("indices = 3\n" + PAPER, "`indices`: expected a [table]"),
    (PAPER + "[indices]\ncharacteristic_length_mm = -1.0\n", "`indices.characteristic_length_mm`"),
    ("[geometry\nbase_radius_mm = 3", "not valid TOML"),
    (PAPER + "[limits]\ntheta_min_deg = 120.0\n", "`limits.theta_min_deg`: expected less than"),
    (PAPER + "[limits]\nelbow_min_deg = 200.0\n", "`limits.elbow_min_deg`: expected a number in [0, 180)"),
    (PAPER + "[limits]\nforearm_tilt_max_deg = 0.0\n", "`limits.forearm_tilt_max_deg`"),
    (PAPER + "[limits]\ntheta_max_deg = nan\n", "`limits.theta_max_deg`: expected a finite number"),
    (PAPER + "[bodies]\nclearance_mm = -1.0\n", "`bodies.clearance_mm`: expected a number >= 0"),
    (PAPER + "[bodies]\ntool_length_mm = 5.0\n", "`bodies.tool_length_mm`: expected at least"),
    (PAPER + "[bodies]\narm_radius = 30.0\n", "did you mean `bodies.arm_radius_mm`"),
    (PAPER + "[conveyor]\nenabled = 1\n", "`conveyor.enabled`: expected true or false"),
    (PAPER + "[conveyor]\nwidth_mm = 0.0\n", "`conveyor.width_mm`: expected a positive number"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_robot_file_names_the_field(tmp_path, text, message):
    with pytest.raises(RobotFileError) as err:
        Robot.from_toml(write(tmp_path, text))
    assert message in str(err.value)
    assert "\n" not in str(err.value)
    assert isinstance(err.value, ValueError)


def test_unreadable_and_binary_files(tmp_path):
    with pytest.raises(RobotFileError, match="cannot read"):
        Robot.from_toml(tmp_path / "missing.toml")
    p = tmp_path / "bin.toml"
    p.write_bytes(b"\xff\xfe\x00name")
    with pytest.raises(RobotFileError):
        Robot.from_toml(p)


def test_constructor_validates():
    with pytest.raises(RobotFileError, match="forearm"):
        Robot(forearm=-1.0)
    with pytest.raises(RobotFileError, match="4 to 24 chains"):
        Robot(base_angles=(0.0, 1.0, 2.0), platform_offsets=(0.0, 0.0, 0.0))
    with pytest.raises(RobotFileError, match="4 to 24 chains"):  # 300 chains ran out of memory in the vertices
        Robot(base_angles=tuple(np.linspace(0, 6, 300)), platform_offsets=(0.2, -0.2) * 150)
    with pytest.raises(RobotFileError, match="elbow"):
        Robot(elbow="sideways")
    with pytest.raises(RobotFileError, match="characteristic_length"):
        Robot(characteristic_length=math.nan)


def _paper_text():
    from pathlib import Path

    return Path(__file__).parents[2].joinpath("workspace", "robots", "paper.toml").read_text()


@pytest.mark.parametrize(
    "value, message",
    [
        ("[7.0, 7.0]", r"one number or one per chain \(4\), got 2"),
        ("-7.0", r"numbers of arcsec in \[1e-09, 3600\]"),
        ("[7.0, 0.0, 7.0, 7.0]", r"numbers of arcsec in \[1e-09, 3600\]"),
        ("1e300", r"numbers of arcsec in \[1e-09, 3600\]"),  # it leaked an overflow warning and printed inf mm
        ("3600.5", "beyond 1 deg"),
        ("1e-12", r"\[1e-09, 3600\]"),
        ('"seven"', "expected a number"),
        ("[]", "a number of arcsec or a list"),
        ("nan", "finite"),
    ],
)
def test_actuator_errors_are_checked(tmp_path, value, message):
    from workspace import RobotFileError

    p = tmp_path / "r.toml"
    p.write_text(_paper_text().replace("error_arcsec = 7.0", f"error_arcsec = {value}"))
    with pytest.raises(RobotFileError, match=message) as err:
        Robot.from_toml(p)
    assert "actuators.error_arcsec" in str(err.value)


def test_actuator_errors_one_per_chain_round_trip(tmp_path):
    p = tmp_path / "r.toml"
    p.write_text(_paper_text().replace("error_arcsec = 7.0", "error_arcsec = [5.0, 7.0, 9.0, 7.0]"))
    robot = Robot.from_toml(p)
    np.testing.assert_allclose(np.array(robot.actuator_error) * 180 * 3600 / np.pi, [5, 7, 9, 7])
    assert Robot.from_dict(robot.to_dict()) == robot
    assert robot.to_dict()["actuators"]["error_arcsec"] == [5.0, 7.0, 9.0, 7.0]
    assert Robot.paper().to_dict()["actuators"]["error_arcsec"] == 7.0


def test_accuracy_is_the_worst_box_corner(robot, rng):
    # by hand: the platform error is J (dtheta), dtheta a corner of the box |dtheta_i| <= e_i
    from helpers import random_poses

    e_arcsec = np.array([5.0, 7.0, 9.0, 7.0])
    odd = Robot(actuator_error=tuple(e_arcsec * np.pi / 180 / 3600))
    P = random_poses(rng, 50, robot)
    J = np.linalg.inv(robot.inverse_jacobian(P))
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * 4)).reshape(4, -1).T  # (16, 4)
    corners = np.einsum("kij,vj->kvi", J, signs * odd.actuator_error)
    acc = odd.accuracy(P)
    np.testing.assert_allclose(acc.position_error_mm, np.linalg.norm(corners[..., :3], axis=-1).max(-1), rtol=1e-10)
    np.testing.assert_allclose(acc.orientation_error_deg, np.degrees(np.abs(corners[..., 3]).max(-1)), rtol=1e-10)
    # the uniform default: 7 arcsec times the per-radian sigma
    s = robot.indices(P)
    np.testing.assert_allclose(robot.accuracy(P).position_error_mm, 7 * np.pi / 180 / 3600 * s["sigma_p_inf_2"])
    far = robot.accuracy([[5000.0, 0.0, 850.0, 0.0]])
    assert np.isnan(far.position_error_mm).all()
    flat = Robot(platform_offsets=(0.0, 0.0, 0.0, 0.0)).accuracy([0.0, 0.0, 850.0, 0.0])
    assert np.isinf(flat.position_error_mm)
