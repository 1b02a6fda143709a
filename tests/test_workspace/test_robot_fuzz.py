"""Fuzzing the robot-file loader: every input is a robot or a RobotFileError, never anything else."""

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from workspace import Robot, RobotFileError

PAPER = (Path(__file__).parents[2] / "workspace" / "robots" / "paper.toml").read_bytes()


def _load(tmp_path, data: bytes):
    p = tmp_path / "fuzz.toml"
    p.write_bytes(data)
    try:
        robot = Robot.from_toml(p)
    except RobotFileError as exc:
        msg = str(exc)
        assert msg.startswith("robot") and "\n" not in msg
        return None
    assert isinstance(robot, Robot) and robot.m >= 4
    return robot


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(0, len(PAPER)))
def test_truncated_files(tmp_path, cut):
    _load(tmp_path, PAPER[:cut])


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(flips=st.lists(st.tuples(st.integers(0, len(PAPER) - 1), st.integers(0, 255)), min_size=1, max_size=4))
def test_byte_flipped_files(tmp_path, flips):
    data = bytearray(PAPER)
    for pos, value in flips:
        data[pos] = value
    _load(tmp_path, bytes(data))


VALUES = st.one_of(
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=5),
    st.lists(st.floats(-400, 400), max_size=7),
    st.lists(st.text(max_size=2), max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


@settings(max_examples=400, deadline=None)
@given(
    section=st.sampled_from(["geometry", "limits", "bodies", "conveyor", "indices"]),
    key=st.sampled_from(
        [
            "base_radius_mm",
            "forearm_mm",
            "base_angles_deg",
            "platform_offsets_deg",
            "elbow",
            "theta_min_deg",
            "elbow_min_deg",
            "arm_radius_mm",
            "clearance_mm",
            "tool_length_mm",
            "enabled",
            "width_mm",
            "top_z_mm",
            "characteristic_length_mm",
        ]
    ),
    value=VALUES,
)
def test_any_value_in_any_field(section, key, value):
    doc = Robot.paper().to_dict()
    doc[section] = dict(doc[section])
    doc[section][key] = value
    try:
        robot = Robot.from_dict(doc)
    except RobotFileError as exc:
        assert "\n" not in str(exc)
        return
    assert robot.m >= 4 and robot.forearm > 0
