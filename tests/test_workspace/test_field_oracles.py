"""Every field of the robot file changes a result, and the change is computed here, apart from the code:

* the conveyor (enabled, off-centre, its width and top) and the bodies that meet it (arms, forearms,
  platform disc, tool) against python-fcl boxes, capsules and cylinders;
* the link radii and the clearance against python-fcl capsule distances;
* the paper's projection test (``--collision paper``) written here from docs/model.md;
* the joint limits (range, elbow fold, forearm tilt) from the chain's points, pose by pose.

The poses come from the robot's IK (its points A, B, C), which the kinematics tests check on their own.
"""

import dataclasses

import fcl
import numpy as np
import pytest
from helpers import random_poses

from workspace import Robot
from workspace.classify import classify, classify_numpy
from workspace.geometry import chain_axes
from workspace.kinematics import jacobians
from workspace.robot import Bodies, Conveyor, Limits


def _frame_along(p, q):
    """A rotation taking local z onto q - p."""
    d = q - p
    z = d / np.linalg.norm(d)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _capsule(p, q, radius):
    return fcl.CollisionObject(
        fcl.Capsule(radius, np.linalg.norm(q - p)), fcl.Transform(_frame_along(p, q), (p + q) / 2)
    )


def _collide(a, b) -> bool:
    return fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()) > 0


def _points(robot, poses):
    jac = jacobians(robot, poses)
    _, _, A = chain_axes(robot)
    return jac, A


def _conveyor_by_fcl(robot, pose, B, C, A) -> bool:
    """Does an arm, a forearm, the platform disc or the tool enter the conveyor (an fcl box 1e6 mm along x)?"""
    con, bod = robot.conveyor, robot.bodies
    if not con.enabled:
        return False
    depth = 1e5
    box = fcl.CollisionObject(
        fcl.Box(1e6, 2 * con.half_width, depth),
        fcl.Transform(np.eye(3), [pose[0], con.y_center, con.top_z + depth / 2]),
    )
    P = np.asarray(pose[:3], dtype=float)
    bodies = [_capsule(A[i], B[i], bod.arm_radius) for i in range(len(A))]
    bodies += [_capsule(B[i], C[i], bod.forearm_radius) for i in range(len(A))]
    bodies.append(fcl.CollisionObject(fcl.Cylinder(bod.platform_disc_radius, bod.platform_thickness), fcl.Transform(P)))
    bodies.append(_capsule(P, P + [0, 0, bod.tool_length - bod.tool_radius], bod.tool_radius))
    return any(_collide(b, box) for b in bodies)


CONVEYORS = [
    (Conveyor(), Bodies()),  # the paper's
    (Conveyor(y_center=180.0), Bodies()),  # off-centre: one side only
    (Conveyor(y_center=-240.0, half_width=120.0, top_z=980.0), Bodies()),
    (Conveyor(y_center=60.0, half_width=400.0, top_z=1120.0), Bodies()),
    (Conveyor(enabled=False), Bodies()),
    # a belt the platform reaches beside it, and larger platform and tool: every body's own test bites
    (Conveyor(top_z=900.0), Bodies(platform_disc_radius=260.0, platform_thickness=60.0, tool_radius=45.0)),
    (Conveyor(y_center=-100.0, top_z=900.0), Bodies(tool_length=220.0)),
]


@pytest.mark.parametrize("conveyor, bodies", CONVEYORS, ids=[f"case{i}" for i in range(len(CONVEYORS))])
def test_the_conveyor_against_fcl_boxes(rng, conveyor, bodies):
    robot = dataclasses.replace(Robot.paper(), conveyor=conveyor, bodies=bodies)
    poses = random_poses(rng, 400, robot)
    poses[:, 2] = rng.uniform(700, 1150, len(poses))  # near the belt, where it matters
    poses[::2, 1] = rng.uniform(-650, 650, len(poses[::2]))  # and beside it
    jac, A = _points(robot, poses)
    ok = jac["reachable"] & ~jac["serial_singular"]
    fast = classify(robot, poses)["conveyor_collision"]
    numpy = classify_numpy(robot, poses)["conveyor_collision"]
    expected = np.array(
        [_conveyor_by_fcl(robot, p, B, C, A) if k else False for p, B, C, k in zip(poses, jac["B"], jac["C"], ok)]
    )
    np.testing.assert_array_equal(fast, expected)
    np.testing.assert_array_equal(numpy, expected)
    if conveyor.enabled:
        assert 20 < expected.sum() < ok.sum() - 20, expected.sum()  # both outcomes, many times


def test_an_off_centre_conveyor_is_not_its_mirror(rng):
    # the belt at y = +180 and at y = -180 remove different poses (a mirrored bound in a kernel would pass
    # every symmetric test)
    poses = random_poses(rng, 600, Robot.paper())
    poses[:, 2] = rng.uniform(800, 1150, len(poses))
    left, right = (dataclasses.replace(Robot.paper(), conveyor=Conveyor(y_center=y)) for y in (180.0, -180.0))
    a, b = classify(left, poses)["conveyor_collision"], classify(right, poses)["conveyor_collision"]
    assert (a != b).sum() > 20
    # a pose far on the +y side meets the belt at +180 and clears the one at -180
    far = poses[:, 1] > 300
    assert a[far].sum() > b[far].sum()


@pytest.mark.parametrize(
    "bodies",
    [
        Bodies(),
        Bodies(arm_radius=55.0, forearm_radius=35.0),
        Bodies(arm_radius=10.0, forearm_radius=8.0, clearance=40.0),
    ],
    ids=["paper", "thick", "clearance"],
)
def test_link_collisions_against_fcl_capsules(rng, bodies):
    robot = dataclasses.replace(Robot.paper(), bodies=bodies)
    poses = random_poses(rng, 300, robot)
    jac, A = _points(robot, poses)
    ok = jac["reachable"] & ~jac["serial_singular"]
    fast = classify(robot, poses)["link_collision"]
    radius = (bodies.arm_radius, bodies.forearm_radius)
    expected = []
    for B, C, k in zip(jac["B"], jac["C"], ok):
        if not k:
            expected.append(False)
            continue
        links = [[(A[i], B[i]), (B[i], C[i])] for i in range(robot.m)]
        hit = False
        for i in range(robot.m):
            for j in range(i + 1, robot.m):
                for u in (0, 1):
                    for v in (0, 1):
                        (p1, q1), (p2, q2) = links[i][u], links[j][v]
                        # capsules grown by half the clearance each collide iff the links are closer than it
                        g = bodies.clearance / 2
                        hit |= _collide(_capsule(p1, q1, radius[u] + g), _capsule(p2, q2, radius[v] + g))
        expected.append(hit)
    np.testing.assert_array_equal(fast, np.array(expected))
    assert np.array(expected).any() or bodies == Bodies()


def _paper_test(p1, q1, p2, q2, reach):
    """The paper's projection test, from docs/model.md's words (not from workspace.collision)."""
    d1, d2 = q1 - p1, q2 - p2
    n = np.cross(d1, d2)
    if np.linalg.norm(n) ** 2 <= 1e-12 * np.dot(d1, d1) * np.dot(d2, d2):  # parallel
        t = [np.dot(p - p2, d2) / np.dot(d2, d2) for p in (p1, q1)]
        if max(t) < 0 or min(t) > 1:
            return False
        off = (p1 - p2) - d2 * np.dot(p1 - p2, d2) / np.dot(d2, d2)
        return np.linalg.norm(off) < reach
    # project segment 1 onto the plane through segment 2 with normal n, and intersect two 2-D segments
    nh = n / np.linalg.norm(n)
    e1 = d2 / np.linalg.norm(d2)
    e2 = np.cross(nh, e1)

    def flat(p):
        return np.array([np.dot(p - p2, e1), np.dot(p - p2, e2)])

    a, b, c, d = flat(p1), flat(q1), flat(p2), flat(q2)
    # a + s (b - a) = c + t (d - c)
    M = np.column_stack([b - a, c - d])
    s, t = np.linalg.solve(M, c - a)
    if not (0 <= s <= 1 and 0 <= t <= 1):
        return False
    return abs(np.dot(p1 - p2, nh)) < reach


@pytest.mark.parametrize("radius", [(30.0, 15.0), (60.0, 40.0)])
def test_the_papers_collision_test_against_its_words(rng, radius):
    robot = dataclasses.replace(Robot.paper(), bodies=Bodies(arm_radius=radius[0], forearm_radius=radius[1]))
    poses = random_poses(rng, 300, robot)
    jac, A = _points(robot, poses)
    ok = jac["reachable"] & ~jac["serial_singular"]
    fast = classify(robot, poses, collision_method="paper")["link_collision"]
    expected = []
    for B, C, k in zip(jac["B"], jac["C"], ok):
        links = [[(A[i], B[i]), (B[i], C[i])] for i in range(robot.m)]
        hit = False
        for i in range(robot.m):
            for j in range(i + 1, robot.m):
                for u in (0, 1):
                    for v in (0, 1):
                        (p1, q1), (p2, q2) = links[i][u], links[j][v]
                        hit |= _paper_test(p1, q1, p2, q2, radius[u] + radius[v])
        expected.append(bool(k and hit))
    np.testing.assert_array_equal(fast, np.array(expected))
    exact = classify(robot, poses)["link_collision"]
    assert not (fast & ~exact).any()  # it never adds a collision ...
    if radius == (60.0, 40.0):
        assert (exact & ~fast).any()  # ... and it misses some


LIMITS = [
    Limits(),
    Limits(theta_min=np.radians(-20.0), theta_max=np.radians(70.0)),
    Limits(elbow_min=np.radians(45.0)),
    Limits(tilt_max=np.radians(20.0)),
]


@pytest.mark.parametrize("limits", LIMITS, ids=["paper", "range", "elbow", "tilt"])
def test_joint_limits_pose_by_pose(rng, limits):
    robot = dataclasses.replace(Robot.paper(), limits=limits)
    poses = random_poses(rng, 500, robot)
    jac, A = _points(robot, poses)
    ok = jac["reachable"] & ~jac["serial_singular"]
    fast = classify(robot, poses)["within_limits"]
    _, w, _ = chain_axes(robot)
    expected = []
    for theta, B, C, k in zip(jac["theta"], jac["B"], jac["C"], ok):
        good = bool(k)
        for i in range(robot.m):
            if not good:
                break
            ba, bc = A[i] - B[i], C[i] - B[i]
            elbow = np.degrees(np.arccos(np.dot(ba, bc) / (np.linalg.norm(ba) * np.linalg.norm(bc))))
            tilt = np.degrees(abs(np.arcsin(np.dot(bc, w[i]) / np.linalg.norm(bc))))
            good = (
                np.degrees(limits.theta_min) <= np.degrees(theta[i]) <= np.degrees(limits.theta_max)
                and elbow >= np.degrees(limits.elbow_min)
                and tilt <= np.degrees(limits.tilt_max)
            )
        expected.append(good)
    expected = np.array(expected)
    np.testing.assert_array_equal(fast, expected)
    assert 20 < expected.sum() < ok.sum() - 20 or limits == Limits()  # the limit bites
