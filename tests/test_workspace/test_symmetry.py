"""The half-turn symmetry (workspace/robots/symmetry.py, docs/model.md section 14).

* which robots have it: the chains' angles, offsets, actuator errors and drives, and the conveyor, by hand;
* the mathematics it rests on, checked without it: a robot 1e-11 rad from symmetric (so the symmetry is not
  used) has, at a pose and at its half turn, the same masks and the same numbers to 1e-6;
* what evaluate_poses makes of it: the numbers of a pose and its half turn equal to the last bit, and those of
  the representative pose as computed without the symmetry;
* the seeded search evaluates one point of each pair and gives the same answer as without (and, on a robot
  without the symmetry, still the full sweep's answer, bit for bit).
"""

import dataclasses
import math

import numpy as np
import pytest
from test_seeded import WHOLE_SET, _task, built

from workspace.design import seeded
from workspace.design.grown import box, grown, swept
from workspace.filters.evaluate import evaluate_poses
from workspace.robots.drives import Drives
from workspace.robots.indices import robot_indices
from workspace.robots.robot import Conveyor, Robot
from workspace.robots.symmetry import canonical, half_turn_pairs, has_half_turn, symmetric_axis
from workspace.units import from_degrees


def _poses(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack(
        [rng.uniform(-400, 400, n), rng.uniform(-400, 400, n), rng.uniform(500, 1000, n), rng.uniform(-1, 2, n)]
    )


def _turned(P):
    Q = P.copy()
    Q[:, :2] *= -1
    return Q


def _two_alike_at_zero(paper):
    """The paper's robot with a fifth chain alike its first, at 0 deg: two alike chains at 0 deg, one at 180."""
    d = paper.platform_offsets[0]
    return dataclasses.replace(
        paper,
        base_angles=(0.0, 0.0, math.pi / 2, math.pi, 3 * math.pi / 2),
        platform_offsets=(d, d, -d, d, -d),
        actuator_error=paper.actuator_error[:1] * 5,
        drives=Drives().for_chains(5),
    )


def test_which_robots_have_the_half_turn():
    paper = Robot.paper()
    assert half_turn_pairs(paper) == (2, 3, 0, 1)
    assert half_turn_pairs(Robot.delta3()) is None  # three chains at 120 deg
    d = paper.platform_offsets
    assert not has_half_turn(dataclasses.replace(paper, platform_offsets=(d[0], d[1], d[2], d[0])))
    # chains at 45, 135, 225, 315 deg (a half turn of 180 deg maps 45 onto 225): the pattern only matters
    turned = dataclasses.replace(paper, base_angles=tuple(from_degrees([45.0, 135.0, 225.0, 315.0]).tolist()))
    assert half_turn_pairs(turned) == (2, 3, 0, 1)
    # listed in another order: the pairs follow the angles
    shuffled = dataclasses.replace(
        paper,
        base_angles=tuple(from_degrees([0.0, 180.0, 90.0, 270.0]).tolist()),
        platform_offsets=(0.2, 0.2, -0.1, -0.1),
    )
    assert half_turn_pairs(shuffled) == (1, 0, 3, 2)
    # the conveyor must lie on the axis, or be off
    assert not has_half_turn(dataclasses.replace(paper, conveyor=Conveyor(y_center=10.0)))
    assert has_half_turn(dataclasses.replace(paper, conveyor=Conveyor(enabled=False, y_center=10.0)))
    # one chain's actuator error, or its drive, unlike its pair's
    e = paper.actuator_error
    assert not has_half_turn(dataclasses.replace(paper, actuator_error=(e[0], e[1], 2 * e[2], e[3])))
    assert has_half_turn(dataclasses.replace(paper, actuator_error=(e[0], 2 * e[1], e[2], 2 * e[3])))
    speeds = paper.drives.max_speed
    slow = Drives(max_speed=(speeds[0] / 2, speeds[1], speeds[2], speeds[3]))
    assert not has_half_turn(dataclasses.replace(paper, drives=slow))
    # an angle 1e-9 rad off is not a pair (ANGLE_TOL is 1e-12)
    phi = list(paper.base_angles)
    phi[2] += 1e-9
    assert not has_half_turn(dataclasses.replace(paper, base_angles=tuple(phi)))
    # six chains at 60 deg, offsets alternating: chain i pairs with i + 3
    six = dataclasses.replace(
        paper,
        base_angles=tuple(from_degrees(np.arange(6) * 60.0).tolist()),
        platform_offsets=(0.1, -0.1, 0.1, -0.1, 0.1, -0.1),
        actuator_error=paper.actuator_error[:1] * 6,
        drives=Drives().for_chains(6),
    )
    assert half_turn_pairs(six) is None  # 0.1 at 0 deg, -0.1 at 180 deg: not alike
    six = dataclasses.replace(six, platform_offsets=(0.1, -0.1, 0.2, 0.1, -0.1, 0.2))
    assert half_turn_pairs(six) == (3, 4, 5, 0, 1, 2)
    # each chain's image is a chain of its own: two alike chains at 0 deg and one at 180 deg is no pairing (a
    # review found the first match taken twice: (3, 3, 4, 0, 2), and x < 0 given the wrong numbers)
    d = paper.platform_offsets[0]
    five = _two_alike_at_zero(paper)
    assert half_turn_pairs(five) is None
    twice = dataclasses.replace(five, base_angles=(0.0, 0.0, math.pi, math.pi, math.pi / 2), platform_offsets=(d,) * 5)
    assert half_turn_pairs(twice) is None  # the fifth chain has no image
    four = dataclasses.replace(paper, base_angles=(0.0, 0.0, math.pi, math.pi), platform_offsets=(d,) * 4)
    assert half_turn_pairs(four) == (2, 3, 0, 1)  # two at each end: a pairing


def test_the_canonical_poses():
    paper = Robot.paper()
    P = np.array([[3.0, -2.0, 700.0, 0.1], [-3.0, 2.0, 700.0, 0.1], [0.0, -5.0, 700.0, 0.2], [0.0, 5.0, 7e2, 0.2],
                  [0.0, 0.0, 800.0, 0.3], [-0.0, -0.0, 800.0, 0.3], [np.nan, 1.0, 700.0, 0.0]])  # fmt: skip
    kept = P.copy()
    X = canonical(paper, P)
    assert np.array_equal(P, kept, equal_nan=True)  # the caller's poses are not changed
    assert X[:6].tolist() == [[3.0, -2.0, 700.0, 0.1], [3.0, -2.0, 700.0, 0.1], [0.0, 5.0, 700.0, 0.2],
                              [0.0, 5.0, 700.0, 0.2], [0.0, 0.0, 800.0, 0.3], [0.0, 0.0, 800.0, 0.3]]  # fmt: skip
    assert not np.signbit(X[2:6, 0]).any() and not np.signbit(X[4:6, 1]).any()  # never -0: one representative
    assert np.isnan(X[6, 0])
    # no symmetry: the poses as they are
    off = dataclasses.replace(paper, conveyor=Conveyor(y_center=10.0))
    assert np.array_equal(canonical(off, P), P, equal_nan=True)
    with pytest.raises(Exception, match="poses"):
        canonical(paper, np.zeros((3, 2)))


def test_symmetric_axes():
    assert symmetric_axis(np.arange(-5, 6) * 40.0)
    assert not symmetric_axis(np.arange(-5, 5) * 40.0)
    assert not symmetric_axis(np.arange(11) * 40.0)


def _nearly(robot):
    """The robot with one chain's offset 1e-11 rad off (ANGLE_TOL is 1e-12): no symmetry to use, the same robot
    to 1e-11 (the numbers near a singularity move by up to a thousand times that)."""
    d = list(robot.platform_offsets)
    d[0] += 1e-11
    out = dataclasses.replace(robot, platform_offsets=tuple(d))
    assert not has_half_turn(out)
    return out


MASKS = ("reachable", "singular", "theoretical", "within_limits", "link_collision", "conveyor_collision",
         "collision_free")  # fmt: skip
NUMBERS = ("position_error_mm", "orientation_error_deg", "nonlinear_position_error_mm",
           "nonlinear_orientation_error_deg", "sigma_p_inf_2", "sigma_r_2_2", "dexterity", "manipulability",
           "tool_speed_m_s", "tool_force_N", "tool_torque_Nm")  # fmt: skip


def _agree(a, b, rtol):
    for name in MASKS:
        assert np.array_equal(a[name], b[name]), name
    for name in NUMBERS:
        if name in a:
            assert np.allclose(a[name], b[name], rtol=rtol, atol=0, equal_nan=True), name


def test_the_field_is_symmetric_without_the_symmetry():
    # the claim itself, computed pose by pose on both sides of the axis, with nothing taken from the symmetry
    robot = _nearly(Robot.paper())
    P = _poses(3000)
    a = evaluate_poses(robot, P, dtype=np.float64)
    b = evaluate_poses(robot, _turned(P), dtype=np.float64)
    assert a["collision_free"].sum() > 300 and (a["conveyor_collision"].sum() > 30)  # the sample meets both
    _agree(a, b, rtol=1e-6)


def test_a_robot_whose_chains_do_not_pair_is_evaluated_as_it_is():
    # the review's robot: two alike chains at 0 deg, one at 180 deg; its indices at x < 0 are its own (no half
    # turn taken), equal to those of the pose-by-pose reference (robot_indices)
    paper = Robot.paper()
    five = _two_alike_at_zero(paper)
    X = np.array([[-120.0, -60.0, 800.0, 0.2], [120.0, 60.0, 800.0, 0.2]])
    got = evaluate_poses(five, X, indices_on="theoretical", dtype=np.float64, capability=False)
    ref = robot_indices(five, X)
    for name in ("sigma_p_2_2", "sigma_r_2_2", "dexterity"):
        assert np.allclose(got[name], ref[name], rtol=1e-12), name
    assert not np.isclose(got["sigma_p_2_2"][0], got["sigma_p_2_2"][1], rtol=1e-3)  # the two differ: no symmetry


def test_evaluate_poses_gives_a_pose_and_its_half_turn_one_set_of_numbers():
    paper = Robot.paper()
    P = _poses(2000, seed=1)
    a = evaluate_poses(paper, P, dtype=np.float64)
    b = evaluate_poses(paper, _turned(P), dtype=np.float64)
    for name in a:
        assert np.array_equal(a[name], b[name], equal_nan=True), name  # to the last bit
    # and they are the representative's, as the robot without the symmetry gives them to 1e-6
    c = evaluate_poses(_nearly(paper), canonical(paper, P), dtype=np.float64)
    _agree(a, c, rtol=1e-6)


def _search_counting(monkeypatch, symmetric):
    """seeded's evaluations counted (poses handed to evaluate_poses), the pair dedupe on or off."""
    counted = [0]
    real = seeded.evaluate_poses

    def counting(robot, poses, **kw):
        counted[0] += len(poses)
        return real(robot, poses, **kw)

    monkeypatch.setattr(seeded, "evaluate_poses", counting)
    if not symmetric:
        monkeypatch.setattr(seeded._Search, "symmetric", property(lambda self: False))
    return counted


@pytest.mark.parametrize(
    "design, step",
    [((226.001, 454.907, 873.315, 23.6129), 40.0), ((367.976, 377.374, 804.356, 22.5909), 40.0),
     ((215.152, 305.062, 681.382, 9.1054), 20.0), ((302.364, 487.616, 657.664, 28.4595), 40.0)],
)  # fmt: skip
def test_the_search_evaluates_one_of_each_pair_and_gives_the_same_answer(monkeypatch, design, step):
    # three designs of the example's front (two at its search's step, one at the re-check's) and one the task
    # finds too small
    task = _task(step)
    x, robot, sizes = built(task, design)
    assert has_half_turn(robot)
    answers, poses = [], []
    for symmetric in (True, False):
        with monkeypatch.context() as mp:
            counted = _search_counting(mp, symmetric)
            answers.append(grown(task, robot, x, step, sizes))
            poses.append(counted[0])
    assert answers[0] == answers[1]  # the whole evaluation: values, cylinder, every error, bit for bit
    assert answers[0].feasible == (design[0] != 302.364)
    # fewer: the lattice and the flood come in pairs, and so does a cylinder on the axis (this one at 20 mm is
    # found after candidates off it)
    assert poses[0] < (0.6 if step == 40.0 else 0.8) * poses[1], poses


def test_without_the_symmetry_the_search_still_gives_the_full_sweeps_answer():
    # the conveyor off the axis: no half turn, every pose evaluated; seeded and swept agree bit for bit
    task = _task(40.0)
    rng = np.random.default_rng(5)
    found = 0
    for _ in range(4):
        x, robot, sizes = built(task, tuple(rng.uniform(task.lower, task.upper)))
        robot = dataclasses.replace(robot, conveyor=Conveyor(y_center=35.0))
        assert not has_half_turn(robot)
        s = grown(task, robot, x, 40.0, sizes)
        f = swept(task, robot, x, 40.0, sizes, box(robot, 40.0, from_degrees(task.alpha_deg)))
        assert s.feasible == f.feasible
        if f.feasible:
            found += 1
            assert s.values == f.values
            assert {k: v for k, v in s.cylinder.items() if k not in WHOLE_SET} == {
                k: v for k, v in f.cylinder.items() if k not in WHOLE_SET
            }
    assert found >= 1
