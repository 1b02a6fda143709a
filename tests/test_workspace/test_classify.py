"""The workspace filters: against a slow per-pose oracle (python-fcl), symmetries, the paper's misses."""

import math
from dataclasses import replace

import fcl
import numpy as np
import pytest
from fcl_bodies import conveyor_box, self_collision_by_fcl
from test_collision import _capsule

from workspace import Robot
from workspace.filters.classify import MASK_COLUMNS, classify, classify_numpy
from workspace.robots.robot import Conveyor
from workspace.runs.grid import Grid


def _slow_masks(robot, pose):
    """One pose, plainly: math for the IK and limits, fcl for every distance."""
    x, y, z, al = pose
    P = np.array([x, y, z])
    A, B, C, ok_limits = [], [], [], True
    lim, bod, con = robot.limits, robot.bodies, robot.conveyor
    for phi, delta in zip(robot.base_angles, robot.platform_offsets):
        u = np.array([math.cos(phi), math.sin(phi), 0.0])
        w = np.array([-math.sin(phi), math.cos(phi), 0.0])
        Ai = robot.R * u
        Ci = P + robot.r * np.array([math.cos(phi + delta + al), math.sin(phi + delta + al), 0.0])
        D = Ci - Ai
        dx, dz = D @ u, D[2]
        k = (D @ D + robot.a**2 - robot.b**2) / (2 * robot.a)
        rho = math.hypot(dx, dz)
        if abs(k) > rho:
            return dict.fromkeys(MASK_COLUMNS, False)
        theta = math.atan2(dz, dx) - math.acos(k / rho)
        Bi = Ai + robot.a * (math.cos(theta) * u + math.sin(theta) * np.array([0, 0, 1.0]))
        tangent = robot.a * (-math.sin(theta) * u + math.cos(theta) * np.array([0, 0, 1.0]))
        if abs((Ci - Bi) @ tangent) < 1e-8 * robot.a * robot.b:
            return dict.fromkeys(MASK_COLUMNS, False)
        elbow = math.acos((Ai - Bi) @ (Ci - Bi) / (robot.a * robot.b))
        tilt = math.asin((Ci - Bi) @ w / robot.b)
        ok_limits &= lim.theta_min <= theta <= lim.theta_max and elbow >= lim.elbow_min
        ok_limits &= abs(tilt) <= lim.tilt_max
        A.append(Ai), B.append(Bi), C.append(Ci)
    links = [[_capsule(A[i], B[i], bod.arm_radius), _capsule(B[i], C[i], bod.forearm_radius)] for i in range(len(A))]
    # the robot touching itself: links, plates and tool (tests/fcl_bodies.py, from docs/model.md's pairs)
    link = self_collision_by_fcl(robot, pose, np.array(A), np.array(B), np.array(C))
    conv = False
    if con.enabled:
        box = conveyor_box(con)
        bodies = [o for pair in links for o in pair]
        bodies.append(
            fcl.CollisionObject(
                fcl.Cylinder(bod.platform_disc_radius, bod.platform_thickness), fcl.Transform(np.eye(3), P)
            )
        )
        bodies.append(_capsule(P, P + [0, 0, bod.tool_length - bod.tool_radius], bod.tool_radius))
        for o in bodies:
            conv |= fcl.distance(o, box, fcl.DistanceRequest(), fcl.DistanceResult()) < 0
    return {
        "reachable": True,
        "within_limits": ok_limits,
        "link_collision": link,
        "conveyor_collision": conv,
        "collision_free": ok_limits and not link and not conv,
    }


def _check_against_slow(robot, P):
    fast = classify(robot, P)
    ref = classify_numpy(robot, P)
    for name in MASK_COLUMNS:
        np.testing.assert_array_equal(fast[name], ref[name], err_msg=name)
    slow = [_slow_masks(robot, p) for p in P]
    for name in MASK_COLUMNS:
        np.testing.assert_array_equal(fast[name], [s[name] for s in slow], err_msg=name)
    return fast


@pytest.mark.slow
def test_classification_against_slow_loop_on_coarse_grid(robot):
    # a 74 mm grid (no coordinate lands on a limit or a conveyor face exactly) at two alphas
    g = Grid.from_bounds(74.0, (-800, 800), (-800, 800), (300, 1200), np.radians([10.0, 80.0]))
    P = np.concatenate([g.poses(c).reshape(-1, 4) for c in g.chunks()])
    P = P[np.isfinite(robot.ik(P)).all(-1)]
    fast = _check_against_slow(robot, P)
    for name in MASK_COLUMNS:  # every mask takes both values on this grid
        assert 0 < fast[name].sum() < len(P) or name == "reachable", name


def test_classification_near_the_conveyor_and_links(robot, rng):
    # poses low over the belt, and high with large rotations, where the rarer filters act
    n = 300
    low = np.column_stack(
        [
            rng.uniform(-600, 600, n),
            rng.uniform(-600, 600, n),
            rng.uniform(850, 1150, n),
            rng.uniform(-1.6, 1.6, n),
        ]
    )
    high = np.column_stack(
        [
            rng.uniform(-650, 650, n),
            rng.uniform(-650, 650, n),
            rng.uniform(100, 700, n),
            rng.uniform(1.3, 1.6, n),
        ]
    )
    P = np.concatenate([low, high])
    P = P[np.isfinite(robot.ik(P)).all(-1)]
    fast = _check_against_slow(robot, P)
    assert fast["conveyor_collision"].sum() > 10
    assert fast["link_collision"].sum() > 10


def _masks_on(robot, alpha_deg, step=40.0):
    g = Grid.from_bounds(step, (-760, 760), (-760, 760), (400, 1200), np.radians([alpha_deg]))
    out = classify(robot, g.poses(g.chunks(10**9)[0]))
    return out  # arrays (z, y, x)


@pytest.mark.parametrize("alpha", [0.0, 30.0])
def test_symmetries(alpha):
    # the paper robot (offsets +15, -15, +15, -15 at 0, 90, 180, 270 deg) maps onto itself
    # under the half turn about z, and under the mirror y = x with alpha -> -alpha
    free = Robot(conveyor=Conveyor(enabled=False))
    a, b = _masks_on(free, alpha), _masks_on(free, -alpha)
    for name in MASK_COLUMNS:
        m = a[name]
        np.testing.assert_array_equal(m, m[:, ::-1, ::-1], err_msg=f"half turn {name}")
        np.testing.assert_array_equal(m, np.swapaxes(b[name], 1, 2), err_msg=f"mirror {name}")
    # the conveyor (along x, centred) keeps the half turn only
    c = _masks_on(Robot.paper(), alpha)
    for name in MASK_COLUMNS:
        np.testing.assert_array_equal(c[name], c[name][:, ::-1, ::-1], err_msg=f"half turn {name}")
    assert c["conveyor_collision"].any()
    assert not np.array_equal(c["conveyor_collision"], np.swapaxes(c["conveyor_collision"], 1, 2))


def test_paper_test_misses_a_collision_end_to_end(robot):
    # somewhere in the workspace the exact test finds a link collision the paper's
    # projection test does not see: the closest points are at a segment's end
    g = Grid.from_bounds(20.0, (-700, 700), (-700, 700), (400, 1200), np.radians([90.0]))
    P = g.poses(g.chunks(10**9)[0]).reshape(-1, 4)
    exact = classify(robot, P)
    paper = classify(robot, P, collision_method="paper")
    assert not (paper["link_collision"] & ~exact["link_collision"]).any()
    missed = exact["link_collision"] & ~paper["link_collision"]
    assert missed.any()
    pose = P[np.flatnonzero(missed)[0]]
    assert _slow_masks(robot, pose)["link_collision"]  # the fcl oracle agrees it is a collision
    # and a pose the paper's test would let the robot take, though two links touch
    usable = missed & paper["collision_free"]
    assert usable.any() and not exact["collision_free"][usable].any()


def test_clearance_and_switches(robot):
    g = Grid.from_bounds(60.0, (-700, 700), (-700, 700), (400, 1200), np.radians([90.0]))
    P = g.poses(g.chunks(10**9)[0]).reshape(-1, 4)
    base = classify(robot, P)
    wider = classify(replace(robot, bodies=replace(robot.bodies, clearance=20.0)), P)
    assert (wider["link_collision"] >= base["link_collision"]).all()
    assert wider["link_collision"].sum() > base["link_collision"].sum()
    off = classify(replace(robot, conveyor=Conveyor(enabled=False)), P)
    assert not off["conveyor_collision"].any()
    np.testing.assert_array_equal(off["link_collision"], base["link_collision"])


def test_the_masks_come_with_K(robot, rng):
    # one IK per pose in the pipeline: the classification's K is the IK kernel's (to rounding)
    n = 4000
    P = np.column_stack(
        [rng.uniform(-900, 900, n), rng.uniform(-900, 900, n), rng.uniform(0, 1400, n), rng.uniform(-2, 2, n)]
    )
    st = classify(robot, P, with_K=True)
    reach = st["reachable"]
    assert 0 < reach.sum() < n
    np.testing.assert_allclose(st["K"][reach], robot.inverse_jacobian(P[reach]), rtol=1e-12, atol=1e-18)
    assert np.isnan(st["K"][~reach]).all()
    plain = classify(robot, P)
    for name in MASK_COLUMNS:
        np.testing.assert_array_equal(plain[name], st[name])
    with pytest.raises(ValueError, match="with_K"):
        classify(robot, P, with_K="yes")
