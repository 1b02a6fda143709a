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
    (PAPER.replace("forearm_mm", "forarm_mm"), "did you mean `forearm_mm`"),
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
    (PAPER + "[bodies]\narm_radius = 30.0\n", "did you mean `arm_radius_mm`"),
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
    with pytest.raises(RobotFileError, match="at least 4 chains"):
        Robot(base_angles=(0.0, 1.0, 2.0), platform_offsets=(0.0, 0.0, 0.0))
    with pytest.raises(RobotFileError, match="elbow"):
        Robot(elbow="sideways")
    with pytest.raises(RobotFileError, match="characteristic_length"):
        Robot(characteristic_length=math.nan)
