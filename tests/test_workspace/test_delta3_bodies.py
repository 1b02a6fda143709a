"""A delta3's filters: the parallelograms' rods as bodies against python-fcl (links, plates, tool, conveyor), the
joint limits from the chain's points pose by pose, the compiled and the numpy classification as one, and the
parallelogram's width deciding collisions."""

import dataclasses

import fcl
import numpy as np
import pytest
from fcl_bodies import capsule, collide, conveyor_box, forearm_segments, self_collision_by_fcl

from workspace import Robot
from workspace.filters.classify import classify, classify_numpy
from workspace.robots.geometry import chain_axes
from workspace.robots.robot import Bodies, Conveyor, Limits


def _poses(rng, n, lo=500.0, hi=1500.0, xy=850.0):
    return np.column_stack([rng.uniform(-xy, xy, (n, 2)), rng.uniform(lo, hi, n)])


def _points(robot, P):
    jac = robot.jacobians(P)
    return jac, chain_axes(robot)[2]


#: (bodies, parallelogram width): each case collides at some poses and not at others
CASES = {
    "file": (Bodies(arm_radius=30.0, forearm_radius=10.0, platform_disc_radius=30.0), 110.0),
    "narrow": (Bodies(arm_radius=30.0, forearm_radius=10.0, platform_disc_radius=30.0), 75.0),
    "clearance": (Bodies(arm_radius=45.0, forearm_radius=8.0, platform_disc_radius=30.0, clearance=6.0), 75.0),
    "plates": (
        Bodies(
            arm_radius=25.0, forearm_radius=8.0, platform_disc_radius=30.0, base_plate_radius=500.0, tool_length=500.0
        ),
        100.0,
    ),
    "tool": (Bodies(platform_disc_radius=30.0, tool_length=600.0, tool_radius=40.0), 90.0),
}


@pytest.mark.parametrize("bodies, width", CASES.values(), ids=CASES.keys())
def test_self_collisions_against_fcl(rng, bodies, width):
    robot = dataclasses.replace(Robot.delta3(), bodies=bodies, forearm_width=width)
    P = _poses(rng, 300)
    P[::3, 2] = rng.uniform(150.0, 500.0, len(P[::3]))  # high, where arms rise towards the base
    jac, A = _points(robot, P)
    ok = jac["reachable"] & ~jac["serial_singular"]
    fast, numpy = classify(robot, P)["link_collision"], classify_numpy(robot, P)["link_collision"]
    X = np.column_stack([P, np.zeros(len(P))])
    expected = np.array(
        [bool(k) and self_collision_by_fcl(robot, x, A, B, C) for x, B, C, k in zip(X, jac["B"], jac["C"], ok)]
    )
    np.testing.assert_array_equal(fast, expected)
    np.testing.assert_array_equal(numpy, expected)
    assert 5 < expected.sum() < ok.sum() - 5, (expected.sum(), ok.sum())  # both outcomes


def _conveyor_by_fcl(robot, p, A, B, C) -> bool:
    con, bod = robot.conveyor, robot.bodies
    box = conveyor_box(con)
    bodies = [capsule(A[i], B[i], bod.arm_radius) for i in range(3)]
    bodies += [capsule(b, c, bod.forearm_radius) for i in range(3) for b, c in forearm_segments(robot, i, B[i], C[i])]
    bodies.append(fcl.CollisionObject(fcl.Cylinder(bod.platform_disc_radius, bod.platform_thickness), fcl.Transform(p)))
    bodies.append(capsule(p, p + [0, 0, bod.tool_length - bod.tool_radius], bod.tool_radius))
    return any(collide(b, box) for b in bodies)


@pytest.mark.parametrize(
    "conveyor", [Conveyor(top_z=1300.0), Conveyor(y_center=-350.0, half_width=200.0, top_z=1250.0)]
)
def test_the_conveyor_against_fcl_boxes(rng, conveyor):
    robot = dataclasses.replace(Robot.delta3(), conveyor=conveyor, forearm_width=200.0)
    P = _poses(rng, 400, 900.0, 1450.0)
    jac, A = _points(robot, P)
    ok = jac["reachable"] & ~jac["serial_singular"]
    fast, numpy = classify(robot, P)["conveyor_collision"], classify_numpy(robot, P)["conveyor_collision"]
    expected = np.array(
        [bool(k) and _conveyor_by_fcl(robot, p, A, B, C) for p, B, C, k in zip(P, jac["B"], jac["C"], ok)]
    )
    np.testing.assert_array_equal(fast, expected)
    np.testing.assert_array_equal(numpy, expected)
    assert 20 < expected.sum() < ok.sum() - 20


def test_the_rods_width_decides():
    # narrow parallelograms put their rods against the platform plate, wide ones against the next chain's: the
    # centre line (width 0) is no model of either
    rng = np.random.default_rng(11)
    P = _poses(rng, 3000)
    base = dataclasses.replace(Robot.delta3(), bodies=Bodies(forearm_radius=10.0, platform_disc_radius=40.0))
    share = {
        w: classify(dataclasses.replace(base, forearm_width=w), P)["link_collision"].mean() for w in (0, 60, 100, 150)
    }
    assert (
        share[0] > 0.8 and share[150] > 0.8
    )  # within 10 mm of the 40 mm plate; rods crossing (the rest: out of reach)
    assert share[60] > 10 * share[100] and share[100] < 0.01


def test_joint_limits_pose_by_pose(rng):
    limits = Limits(theta_min=-0.3, theta_max=0.9, elbow_min=0.6, tilt_max=0.5)
    robot = dataclasses.replace(Robot.delta3(), limits=limits)
    P = _poses(rng, 1500)
    jac, A = _points(robot, P)
    ok = jac["reachable"] & ~jac["serial_singular"]
    want = []
    for k, theta, B, C in zip(ok, jac["theta"], jac["B"], jac["C"]):
        if not k:
            want.append(False)
            continue
        inside = True
        for i in range(3):
            arm, rod = A[i] - B[i], C[i] - B[i]
            elbow = np.arccos(arm @ rod / np.linalg.norm(arm) / np.linalg.norm(rod))
            w = np.array([-np.sin(robot.base_angles[i]), np.cos(robot.base_angles[i]), 0.0])
            tilt = abs(np.arcsin(rod @ w / np.linalg.norm(rod)))  # the rods' ball joints' cone
            inside &= limits.theta_min <= theta[i] <= limits.theta_max and elbow >= limits.elbow_min
            inside &= tilt <= limits.tilt_max
        want.append(bool(inside))
    want = np.array(want)
    np.testing.assert_array_equal(classify(robot, P)["within_limits"], want)
    np.testing.assert_array_equal(classify_numpy(robot, P)["within_limits"], want)
    assert 50 < want.sum() < ok.sum() - 50


def test_the_classification_takes_points_or_alpha_zero():
    robot, P = Robot.delta3(), np.array([[0.0, 0.0, 1000.0], [300.0, 200.0, 1200.0]])
    a = classify(robot, P, with_K=True)
    b = classify(robot, np.column_stack([P, np.zeros(2)]), with_K=True)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert a["K"].shape == (2, 3, 3) and a["collision_free"].all()
    np.testing.assert_allclose(a["K"], robot.inverse_jacobian(P), rtol=1e-13)


@pytest.mark.parametrize("width", [40.0, 100.0, 160.0, 240.0])
def test_the_compiled_rods_skip_no_collision(rng, width):
    # the compiled test skips a link's rods when it is farther than its reach plus half the width from their
    # centre line: on many poses of narrow to wide parallelograms, the same masks as the numpy path, which
    # measures every pair
    robot = dataclasses.replace(Robot.delta3(), forearm_width=width)
    P = _poses(rng, 4000, lo=300.0, hi=1700.0, xy=1100.0)
    fast, numpy = classify(robot, P), classify_numpy(robot, P)
    for name in ("link_collision", "collision_free"):
        np.testing.assert_array_equal(fast[name], numpy[name], err_msg=name)
    if width >= 160.0:
        assert fast["link_collision"].sum() > 50  # the wide ones collide, near the platform
