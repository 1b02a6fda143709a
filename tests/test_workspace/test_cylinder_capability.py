"""What the drives guarantee inside a cylinder (workspace.design.cylinder_capability) against references written
here: the rotations a verified range was checked at, the least figures over a cylinder's points and rotations by a
loop over robot_capability, a redundant robot's forces none, and the guarantee in words."""

from types import SimpleNamespace

import numpy as np
import pytest
from helpers import cylinder_points, record_run

from workspace import Robot
from workspace.design.cylinder_capability import capability_words, least_capability, spaced_rotations, worst_capability
from workspace.robots.capability import POSE_KEYS, robot_capability


@pytest.mark.parametrize(
    "alpha, step, want",
    [
        ((0.0, 45.0), None, [0.0, 45.0]),  # no spacing: the samples alone
        ((45.0, 0.0), 15.0, [0.0, 15.0, 30.0, 45.0]),
        ((0.0, 10.0), 4.0, [0.0, 10 / 3, 20 / 3, 10.0]),  # 3 gaps of 3.33 <= 4: evenly
        ((-30.0, 0.0, 45.0), 20.0, [-30.0, -15.0, 0.0, 15.0, 30.0, 45.0]),  # each gap on its own
        ((0.0, 8.0), 2.0, [0.0, 2.0, 4.0, 6.0, 8.0]),  # exactly the step: no extra angle
        ((7.0,), 1.0, [7.0]),
    ],
)
def test_the_rotations_a_range_was_verified_at(alpha, step, want):
    np.testing.assert_allclose(spaced_rotations(alpha, step), want, rtol=0, atol=1e-12)


def _cyl(**kw):
    return SimpleNamespace(**({"step_mm": 40.0, "diameter_mm": 120.0, "center_mm": (0.0, 0.0), "z_top_mm": 840.0,
                               "z_bottom_mm": 880.0} | kw))  # fmt: skip


def _least_by_loop(robot, pts, angles_deg):
    least = {}
    for a in np.radians(angles_deg):
        cap = robot_capability(robot, np.column_stack([pts, np.full(len(pts), a)])).to_dict()
        for k in POSE_KEYS:
            if k in cap:
                least[k] = min(least.get(k, np.inf), float(np.min(cap[k])))
    return least


@pytest.mark.parametrize("center, piece", [((0.0, 0.0), None), ((40.0, -80.0), 7)])
def test_the_least_figures_over_the_cylinder_and_its_rotations(center, piece, monkeypatch):
    # (in pieces of 7 poses: the least of every piece, not of the last one)
    import functools

    from workspace.design import cylinder_capability
    from workspace.runs.grid import pose_pieces

    if piece is not None:
        monkeypatch.setattr(cylinder_capability, "pose_pieces", functools.partial(pose_pieces, size=piece))
    robot = Robot.paper()
    cyl = _cyl(center_mm=center)
    angles = [-30.0, 0.0, 15.0, 30.0]
    got = worst_capability(cyl, robot, angles, workers=1)
    pts = cylinder_points(cyl, robot)
    assert len(pts) == 2 * 9  # 9 points per layer (radius 60 mm, 40 mm apart), 2 layers
    want = _least_by_loop(robot, pts, angles)
    assert set(got) == set(POSE_KEYS) == set(want)
    for k in POSE_KEYS:
        assert got[k] == pytest.approx(want[k], rel=1e-12), k
    # one rotation fewer can only leave the least figures as large or larger
    fewer = worst_capability(cyl, robot, angles[1:], workers=1)
    assert all(fewer[k] >= got[k] for k in POSE_KEYS)


def test_the_least_figures_of_some_poses():
    robot = Robot.paper()
    poses = np.array([[0.0, 0.0, 850.0, 0.0], [100.0, -50.0, 900.0, 0.3]])
    got = least_capability(robot, poses[None])  # any leading shape: (1, 2, 4)
    want = _least_by_loop(robot, poses[:1, :3], [0.0])
    other = _least_by_loop(robot, poses[1:, :3], [np.degrees(0.3)])
    for k in POSE_KEYS:
        assert got[k] == pytest.approx(min(want[k], other[k]), rel=1e-12)


def test_a_redundant_robots_forces_are_none():
    doc = Robot.paper().to_dict()
    doc["geometry"]["base_angles_deg"] = [0.0, 72.0, 144.0, 216.0, 288.0]
    doc["geometry"]["platform_offsets_deg"] = [15.0, -15.0, 15.0, -15.0, 15.0]
    five = Robot.from_dict(doc)
    got = worst_capability(_cyl(), five, [0.0], workers=1)
    assert got["tool_force_N"] is None and got["tool_torque_Nm"] is None  # not computed: none, never NaN
    assert got["tool_speed_m_s"] > 0
    some = least_capability(five, [[0.0, 0.0, 850.0, 0.0]])
    assert some["tool_force_N"] is None and some["tool_speed_m_s"] > 0
    words = capability_words(got)
    assert words.startswith("the drives guarantee inside it, in every direction: at least ")
    assert " N" not in words and "deg/s about z" in words


def test_the_guarantee_in_words():
    cap = {
        "tool_speed_m_s": 2.0844,
        "tool_force_N": 237.93,
        "tool_rotation_speed_deg_s": 1284.2,
        "tool_torque_Nm": 33.77,
    }
    assert capability_words(cap) == (
        "the drives guarantee inside it, in every direction: at least 2.08 m/s, 237.9 N, 1284 deg/s about z, "
        "33.77 N m about z"
    )
    delta3 = {"tool_speed_m_s": 3.5, "tool_force_N": 120.0}
    assert capability_words(delta3, "in the cylinder") == (
        "the drives guarantee in the cylinder, in every direction: at least 3.5 m/s, 120 N"
    )
    assert capability_words(None) == "" and capability_words({}) == ""


def test_the_executor_is_told_where(monkeypatch):
    from workspace.design import cylinder_capability

    told = record_run(monkeypatch, cylinder_capability)
    client, pool = object(), object()
    worst_capability(_cyl(), Robot.paper(), [0.0], workers=3, client=client, pool=pool, quiet=True)
    worst_capability(_cyl(), Robot.paper(), [0.0])
    assert told[0] == {"workers": 3, "client": client, "pool": pool, "quiet": True}
    assert told[1] == {"workers": 1, "client": None, "pool": None, "quiet": False}  # here, with a bar, unless told
