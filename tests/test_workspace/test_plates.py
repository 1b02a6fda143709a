"""The plates' numpy reference (workspace.filters.plates) piece by piece: each distance and test against hand cases
and a dense sampling of the segment written here, and against the compiled kernel's twin."""

import dataclasses
import warnings

import numpy as np
import pytest
from helpers import random_poses

from workspace import Robot
from workspace.filters import _kernel_collision
from workspace.filters.plates import beyond, body_collision, cylinder_distance, rises_into, segment_cylinder_distance
from workspace.robots.geometry import chain_axes
from workspace.robots.kinematics import jacobians
from workspace.robots.robot import Bodies

CENTRE, RADIUS, Z_LO, Z_HI = np.array([10.0, -20.0]), 50.0, 100.0, 130.0


def _sampled(p, q, n=20001):
    """A segment's points at n even parameters, shape (n, 3)."""
    return p + (q - p) * np.linspace(0.0, 1.0, n)[:, None]


def _distance_by_hand(x):
    """Distance of points (..., 3) to the test's cylinder, by cases: beside it, above or below it, or at a rim."""
    rho = np.hypot(x[..., 0] - CENTRE[0], x[..., 1] - CENTRE[1])
    out_r = np.maximum(rho - RADIUS, 0.0)
    out_z = np.where(x[..., 2] < Z_LO, Z_LO - x[..., 2], np.where(x[..., 2] > Z_HI, x[..., 2] - Z_HI, 0.0))
    return np.sqrt(out_r**2 + out_z**2)


@pytest.mark.parametrize(
    "point, distance",
    [
        ((10.0, -20.0, 115.0), 0.0),  # on the axis, inside
        ((10.0 + 49.0, -20.0, 101.0), 0.0),  # inside, near a rim
        ((10.0 + 80.0, -20.0, 115.0), 30.0),  # beside it: radially
        ((10.0, -20.0 - 70.0, 120.0), 20.0),  # beside it along y
        ((10.0, -20.0, 90.0), 10.0),  # above it (smaller z): axially
        ((10.0 + 20.0, -20.0, 137.0), 7.0),  # below it, within its radius
        ((10.0 + 53.0, -20.0 + 0.0, 134.0), 5.0),  # off a rim: 3-4-5
        ((10.0, -20.0 - 56.0, 92.0), 10.0),  # off the other rim: 6-8-10
    ],
)
def test_the_distance_to_a_solid_cylinder_by_hand(point, distance):
    got = cylinder_distance(np.array(point), CENTRE, RADIUS, Z_LO, Z_HI)
    assert got == pytest.approx(distance, abs=1e-12)


def test_the_distance_of_segments_is_the_least_of_their_points(rng):
    # random segments near the cylinder, a third of them through it, a third parallel to its axis, and one of
    # zero length: the golden section against the least distance of 20,001 points written here
    n = 300
    P = np.column_stack([CENTRE + rng.uniform(-120, 120, (n, 2)), rng.uniform(40, 190, n)])
    Q = P + rng.normal(scale=80.0, size=(n, 3))
    k = n // 3
    Q[:k] = np.column_stack([CENTRE + rng.uniform(-30, 30, (k, 2)), rng.uniform(105, 125, k)])  # ends inside
    Q[k : 2 * k, :2] = P[k : 2 * k, :2]  # vertical
    Q[-1] = P[-1]
    got = segment_cylinder_distance(P, Q, CENTRE, RADIUS, Z_LO, Z_HI)
    ref = np.array([_distance_by_hand(_sampled(p, q)).min() for p, q in zip(P, Q)])
    # the sampling is within (segment length / 20,000) of the least distance, above it
    length = np.linalg.norm(Q - P, axis=1)
    assert (got <= ref + 1e-9).all() and (ref - got <= length / 20000 + 1e-9).all()
    assert (got[:k] == 0).all() and (got > 0).sum() > n // 3
    assert got[-1] == pytest.approx(_distance_by_hand(P[-1]), abs=1e-12)


def test_the_distance_of_a_segment_that_passes_a_rim_by_hand():
    # a horizontal segment at z = 90 (10 mm above the top face), passing 40 mm from the axis: 10 mm; and one at
    # the plate's mid-height passing 60 mm from the axis: 10 mm; and one whose nearest point is an end: 5 mm
    P = np.array([[-200.0, 20.0, 90.0], [-200.0, 40.0, 115.0], [10.0 + 53.0, -20.0, 134.0]])
    Q = np.array([[200.0, 20.0, 90.0], [200.0, 40.0, 115.0], [10.0 + 153.0, -20.0, 234.0]])
    got = segment_cylinder_distance(P, Q, CENTRE, RADIUS, Z_LO, Z_HI)
    np.testing.assert_allclose(got, [10.0, 10.0, 5.0], atol=1e-9)


def test_the_part_of_a_segment_beyond_a_length_from_its_start():
    p = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [5.0, 5.0, 5.0]])
    q = np.array([[30.0, 40.0, 0.0], [1.0, 2.0, 4.0], [5.0, 5.0, 5.0]])
    start, end = beyond(p, q, 10.0)
    # 10 mm along a 50 mm segment (3-4-5); a 1 mm segment is shorter than 10: only its end; a point: itself
    np.testing.assert_allclose(start, [[6.0, 8.0, 0.0], [1.0, 2.0, 4.0], [5.0, 5.0, 5.0]], atol=1e-12)
    np.testing.assert_array_equal(end, q)
    start, _ = beyond(p[:1], q[:1], 50.0)  # exactly the segment's length: its end
    np.testing.assert_allclose(start, q[:1], atol=1e-12)


def test_an_arm_rises_into_the_base_plate_where_its_points_do(rng):
    # shoulders on the plate's underside (z = 0), inside and outside its radius; arms rising steeply or at a
    # slant (inwards, outwards, across), level, falling, and falling by less than a millimetre
    radius, thickness = 100.0, 15.0
    n = 400
    ang = rng.uniform(0, 2 * np.pi, n)
    r = rng.uniform(60.0, 140.0, n)
    A = np.column_stack([r * np.cos(ang), r * np.sin(ang), np.zeros(n)])
    D = rng.normal(scale=120.0, size=(n, 3))
    D[: n // 4, 2] = -np.abs(D[: n // 4, 2]) * 0.2  # rising at a slant, so the plate's radius decides
    D[n // 4 : n // 4 + 20, 2] = 0.0  # level, in the plane z = 0: not strictly inside
    D[n // 4 + 20 : n // 4 + 40, 2] = rng.uniform(0.01, 0.9, 20)  # falling by less than a millimetre
    D[n // 4 + 40 : n // 4 + 80, :2] = -A[n // 4 + 40 : n // 4 + 80, :2] * rng.uniform(0.2, 2.0, (40, 1))  # inwards
    B = A + D
    got = rises_into(A, B, radius, thickness)
    # the sampled points (at most 0.03 mm apart across) decide where the nearest is more than 0.1 mm in or out
    margin = np.array([_entry_margin(a, b, radius, thickness) for a, b in zip(A, B)])
    ref = margin > 0
    sure = np.abs(margin) > 0.1
    assert sure.sum() > 0.9 * n
    np.testing.assert_array_equal(got[sure], ref[sure])
    assert 40 < got.sum() < n - 40 and not got[n // 4 : n // 4 + 40].any()
    # the compiled twin
    kern = [_kernel_collision.rises_into(a[0], a[1], *(b - a), radius, thickness) for a, b in zip(A, B)]
    np.testing.assert_array_equal(got, kern)


def _entry_margin(a, b, radius, thickness):
    """How far inside the plate's radius the segment's point nearest the axis among those strictly within its
    thickness (-thickness < z < 0) is, in mm (negative: it stays out by that much; -inf: no point within)."""
    x = _sampled(a, b)
    within = (x[:, 2] < 0) & (x[:, 2] > -thickness)
    return radius - np.hypot(x[within, 0], x[within, 1]).min(initial=np.inf)


def test_an_arm_from_inside_the_plates_radius_rises_into_it_by_hand():
    # a shoulder 40 mm from the axis under a 100 mm plate: rising at once into it, whatever the direction outwards;
    # falling, or level, it does not; a shoulder at 120 mm rising straight up stays outside; rising inwards at a
    # slant it enters once it is within 100 mm of the axis and above z = 0 (at 20 mm in x it has risen 5 mm); one
    # at the plate's radius rising straight up runs along its side
    A = np.array(
        [[40.0, 0.0, 0.0]] * 4 + [[120.0, 0.0, 0.0]] * 4 + [[100.0, 0.0, 0.0], [40.0, 0.0, 0.0], [100.5, 0.0, 0.0]]
    )
    B = np.array(
        [
            [300.0, 0.0, -10.0],  # rising outwards
            [40.0, 0.0, 300.0],  # falling
            [300.0, 0.0, 0.0],  # level
            [40.0, 0.0, 0.2],  # falling by 0.2 mm
            [120.0, 0.0, -300.0],  # straight up, outside the radius
            [0.0, 0.0, -30.0],  # inwards, 1 mm up for each 4 mm in: 5 mm up at x = 100, within the 15 mm plate
            [0.0, 0.0, -300.0],  # inwards, steeply: above the plate's top (z = -15) before x = 114
            [105.0, 0.0, -5.0],  # inwards, ending in the plate's thickness at 105 mm: it would enter beyond its end
            [100.0, 0.0, -50.0],  # straight up along the plate's side: on its surface, not inside
            [40.0, 0.0, -50.0],  # straight up from inside the radius
            [99.7, 0.0, -5.0],  # nearly straight up, 0.8 mm inwards: from outside the radius to inside it
        ]
    )
    got = rises_into(A, B, 100.0, 15.0)
    np.testing.assert_array_equal(got, [True, False, False, False, False, True, False, False, False, True, True])


def test_a_level_or_zero_length_arm_answers_without_a_warning():
    # its rise (0) divides the plate's thickness: numpy's warnings are silenced where that is meant
    A = np.array([[40.0, 0.0, 0.0], [40.0, 0.0, 0.0]])
    B = np.array([[300.0, 0.0, 0.0], [40.0, 0.0, 0.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = rises_into(A, B, 100.0, 15.0)
    np.testing.assert_array_equal(got, [False, False])


def test_the_bodies_of_a_grid_of_poses_are_those_of_its_poses_one_by_one(rng):
    # body_collision takes poses of any shape (..., 4): a 3 x 4 x 5 grid gives its poses' answers in their places
    # plates the arms and forearms meet: a wide base plate, a platform plate to the joints, a long tool
    bodies = Bodies(platform_disc_radius=130.0, base_plate_radius=600.0, tool_length=420.0, tool_radius=30.0)
    robot = dataclasses.replace(Robot.paper(), bodies=bodies)
    poses = random_poses(rng, 200, robot)
    poses[::2, 2] = rng.uniform(150.0, 450.0, 100)  # high, where arms rise towards the base
    jac = jacobians(robot, poses)
    ok = jac["reachable"]
    poses, B, C = poses[ok][:60], jac["B"][ok][:60], jac["C"][ok][:60]
    flat = body_collision(robot, poses, B, C)
    assert 5 < flat.sum() < len(flat) - 5
    grid = body_collision(robot, poses.reshape(3, 4, 5, 4), B.reshape(3, 4, 5, 4, 3), C.reshape(3, 4, 5, 4, 3))
    np.testing.assert_array_equal(grid, flat.reshape(3, 4, 5))


def test_an_arm_through_the_platform_plate_is_a_collision():
    # no robot within its reach brings an arm to its own platform, so the links are placed here by hand: chain 0's
    # arm aimed at the plate's rim, passing at 32 mm (inside the arm's 30 mm radius and 5 mm clearance) or 40 mm from
    # it (outside), the forearms short and far from the plate, no base plate and a tool too small to touch anything;
    # against the distance of the arm's 20,001 sampled points to the plate
    bodies = Bodies(base_plate_radius=0.0, tool_length=1e-3, tool_radius=1e-3, clearance=5.0)
    robot = dataclasses.replace(Robot.paper(), bodies=bodies)
    _, _, A = chain_axes(robot)
    P = np.array([0.0, 0.0, 500.0, 0.0])
    plate = (
        P[:2],
        bodies.platform_disc_radius,
        P[2] - bodies.platform_thickness / 2,
        P[2] + bodies.platform_thickness / 2,
    )
    B = A + np.array([0.0, 0.0, 50.0])  # every elbow 50 mm below its shoulder
    poses, Bs = [], []
    for gap in (32.0, 40.0):
        Bk = B.copy()
        # chain 0's arm from its shoulder down to the plate's mid-height, ending `gap` outside its rim
        rim = A[0, :2] / np.linalg.norm(A[0, :2]) * (bodies.platform_disc_radius + gap)
        Bk[0] = [rim[0], rim[1], P[2]]
        poses.append(P)
        Bs.append(Bk)
    poses, Bs = np.array(poses), np.array(Bs)
    Cs = Bs + np.array([0.0, 0.0, 1.0])  # 1 mm forearms, each from its elbow
    got = body_collision(robot, poses, Bs, Cs)
    least = [cylinder_distance(_sampled(A[0], b[0]), *plate).min() for b in Bs]
    np.testing.assert_allclose(least, [32.0, 40.0], atol=1e-6)
    np.testing.assert_array_equal(got, [True, False])


def _least_distance(p1, q1, p2, q2, n=4001):
    """The least distance between segments p1 q1 and p2 q2: from n points of the first, each to its nearest point of
    the second (projected and clipped), so at most half the first's spacing above the truth."""
    a = _sampled(p1, q1, n)
    d = q2 - p2
    t = np.clip(((a - p2) @ d) / (d @ d), 0.0, 1.0)
    return np.linalg.norm(a - (p2 + t[:, None] * d), axis=1).min()


def test_the_tool_against_links_placed_by_hand(rng):
    # the tool is a capsule from P down to tool_length below it (its segment ends a radius above its lowest point);
    # links placed by hand around it (inside a robot's reach the tool meets only a forearm's end at the platform),
    # the other chains' links far above it, no base plate and a platform plate too small to touch anything: a pose
    # collides where an arm or a forearm comes closer to the tool's segment than the two radii and the clearance
    bodies = Bodies(base_plate_radius=0.0, platform_disc_radius=1e-3, tool_length=200.0, tool_radius=20.0,
                    clearance=3.0, arm_radius=2.0, forearm_radius=15.0)  # fmt: skip
    robot = dataclasses.replace(Robot.paper(), bodies=bodies)
    assert robot.forearm_width == 0.0 and np.allclose(robot.base_angles, np.radians([0, 90, 180, 270]))
    _, _, A = chain_axes(robot)
    P = np.array([0.0, 0.0, 500.0])
    tip = P + [0.0, 0.0, 180.0]  # the segment's end: 200 mm less the radius
    arm_reach, fore_reach = 20.0 + 2.0 + 3.0, 20.0 + 15.0 + 3.0
    n = 120
    B = np.broadcast_to(A + [0.0, 0.0, 50.0], (n + 4, 4, 3)).copy()
    C = B + [0.0, 0.0, 1.0]
    # chain 0's elbow and platform joint at random around the tool
    B[:n, 0] = np.column_stack([rng.uniform(-70, 70, (n, 2)), rng.uniform(440, 740, n)])
    u = rng.normal(size=(n, 3))
    C[:n, 0] = B[:n, 0] + 120.0 * u / np.linalg.norm(u, axis=1, keepdims=True)
    C[:n, 0, 2] = np.maximum(C[:n, 0, 2], 350.0)  # (not through the tiny platform plate at P: kept off it below)
    # chain 2's forearm (its shoulder at x = -R) by hand: upright beside the tip 0.4 mm within reach (a tool turned
    # by a millimetre would miss it), 1.5 mm within reach (a clearance taken off would miss it), and lying 5 mm
    # below the tool's lowest point (a tool a diameter longer would meet it)
    for k, (x, z0, z1) in enumerate(((-(fore_reach - 0.4), 670.0, 690.0), (-(fore_reach - 1.5), 600.0, 620.0))):
        B[n + k, 2], C[n + k, 2] = [x, 0.0, z0], [x, 0.0, z1]
    B[n + 2, 2], C[n + 2, 2] = [-60.0, 0.0, tip[2] + fore_reach + 5.0], [60.0, 0.0, tip[2] + fore_reach + 5.0]
    # and chain 3's (its shoulder at y = -R) upright beside the tip on the -y side, 0.4 mm within reach
    B[n + 3, 3], C[n + 3, 3] = [0.0, -(fore_reach - 0.4), 670.0], [0.0, -(fore_reach - 0.4), 690.0]
    poses = np.tile(np.r_[P, 0.0], (n + 4, 1))
    got = body_collision(robot, poses, B, C)
    arm = np.array([min(_least_distance(a, b, P, tip) for a, b in zip(A, bk)) for bk in B])
    fore = np.array([min(_least_distance(b, c, P, tip) for b, c in zip(bk, ck)) for bk, ck in zip(B, C)])
    np.testing.assert_allclose(
        fore[n:], [fore_reach - 0.4, fore_reach - 1.5, fore_reach + 5.0, fore_reach - 0.4], atol=1e-6
    )
    assert (arm[n:] > arm_reach + 5).all()
    sure = (np.abs(arm - arm_reach) > 0.2) & (np.abs(fore - fore_reach) > 0.2)  # (the sampling is 0.1 mm apart)
    expected = (arm < arm_reach) | (fore < fore_reach)
    assert sure.sum() > 0.9 * n and 10 < expected[sure].sum() < sure.sum() - 10
    assert ((arm < arm_reach) & ~(fore < fore_reach))[sure].sum() >= 3  # some by the arm alone
    np.testing.assert_array_equal(got[sure], expected[sure])
    np.testing.assert_array_equal(got[n:], [True, True, False, True])


def test_the_base_plate_against_bodies_placed_by_hand():
    # a base plate of radius 300 mm from z = -20 up to 0 (z down), against bodies placed by hand, one at a time (the
    # others far below it): a forearm crossing its thickness inside its radius, passing its rim within or beyond
    # reach, or level below it just beyond reach; the tool through it, beside it, or by its rim within reach;
    # against cylinder distances of the sampled segments (the platform plate: the next test)
    bodies = Bodies(base_plate_radius=300.0, base_plate_thickness=20.0, platform_disc_radius=100.0,
                    platform_thickness=30.0, tool_length=200.0, tool_radius=20.0, clearance=5.0)  # fmt: skip
    robot = dataclasses.replace(Robot.paper(), bodies=bodies)
    _, _, A = chain_axes(robot)
    base = (np.zeros(2), 300.0, -20.0, 0.0)
    far_B = A + [0.0, 0.0, 400.0]  # every elbow 400 mm below its shoulder, each forearm 1 mm
    rows = []

    def pose(P, forearm=None):
        B, C = far_B.copy(), far_B + [0.0, 0.0, 1.0]
        if forearm is not None:
            B[0], C[0] = forearm
        rows.append((np.r_[P, 0.0], B, C))

    low = [0.0, 0.0, 800.0]  # a platform far below the plate, its tool too
    reach = bodies.forearm_radius + 5.0
    pose(low, ([150.0, 0.0, 30.0], [150.0, 0.0, -60.0]))  # 0: a forearm up through the plate
    pose(low, ([300.0 + reach - 1.0, 0.0, 30.0], [300.0 + reach - 1.0, 0.0, -60.0]))  # 1: by its rim, within reach
    pose(low, ([300.0 + reach + 1.0, 0.0, 30.0], [300.0 + reach + 1.0, 0.0, -60.0]))  # 2: beyond reach
    pose(low, ([-100.0, 0.0, reach + 0.5], [100.0, 0.0, reach + 0.5]))  # 3: a forearm level below it, 0.5 beyond
    pose([0.0, 0.0, -150.0])  # 4: the platform above the plate, its tool down through it
    pose([450.0, 0.0, -150.0])  # 5: the same beside the plate (the tool 150 mm from its rim)
    pose([324.0 / np.sqrt(2), -324.0 / np.sqrt(2), -150.0])  # 6: the tool by its rim, 24 mm off (reach 25)
    poses, B, C = (np.array(v) for v in zip(*rows))
    fore = [cylinder_distance(_sampled(b[0], c[0]), *base).min() for b, c in zip(B, C)]
    tool = [cylinder_distance(_sampled(p[:3], p[:3] + [0.0, 0.0, 180.0]), *base).min() for p in poses]
    np.testing.assert_allclose(fore[:4], [0.0, reach - 1.0, reach + 1.0, reach + 0.5], atol=1e-9)
    assert min(fore[4:]) > 300 and min(tool[:4]) > 20.0 + 5.0
    np.testing.assert_allclose(tool[4:], [0.0, 150.0, 24.0], atol=1e-9)
    np.testing.assert_array_equal(body_collision(robot, poses, B, C), [True, True, False, False, True, False, True])


@pytest.mark.parametrize(
    "where, clearance, hit",
    [
        ((0.0, 18.0), 5.0, True),  # the platform plate 3 mm below the base plate, within the clearance
        ((0.0, 19.95), 5.0, True),  # 4.95 mm below it
        ((0.0, 22.0), 5.0, False),  # 7 mm below it
        ((0.0, -5.0), 5.0, True),  # the two overlap
        ((0.0, -37.0), 5.0, True),  # above it (its bottom at z = -22), 2 mm off its top face (z = -20)
        ((0.0, -45.0), 5.0, False),  # 10 mm off its top face
        ((350.0, 10.0), 5.0, True),  # through its rim (the two overlap by 50 mm)
        ((395.0, 10.0), 5.0, True),  # beside it at the same height, overlapping by 5 mm
        ((404.0, 10.0), 5.0, True),  # 4 mm apart
        ((404.95, 10.0), 5.0, True),  # 4.95 mm apart
        ((406.0, 10.0), 5.0, False),  # 6 mm apart
        ((400.5, 10.0), 0.0, False),  # 0.5 mm apart with no clearance
        ((399.5, 10.0), 0.0, True),  # overlapping by 0.5 mm
        ((0.0, 15.5), 0.0, False),  # 0.5 mm below it with no clearance
        ((0.0, 14.5), 0.0, True),  # 0.5 mm into it
        ((0.0, 18.0, 1.0), 5.0, True),  # a base plate 1 mm wide still meets it 3 mm below
        ((0.0, 18.0, 0.0), 5.0, False),  # no base plate (radius 0) meets nothing
    ],
)
def test_the_platform_plate_against_the_base_plate(where, clearance, hit):
    # the base plate (radius 300 unless `where` gives a third number) from z = -20 up to 0 (z down), the platform
    # plate of radius 100 and thickness 30 centred on P, at -30 deg from the x axis (between two arms), P at the
    # distance `where[0]` from the axis and height `where[1]`; the tool too small to touch anything, the links far
    # below: by hand from the two solids
    r, z, radius = (*where, 300.0)[:3]
    bodies = Bodies(base_plate_radius=radius, base_plate_thickness=20.0, platform_disc_radius=100.0,
                    platform_thickness=30.0, tool_length=1e-3, tool_radius=1e-3, clearance=clearance)  # fmt: skip
    robot = dataclasses.replace(Robot.paper(), bodies=bodies)
    _, _, A = chain_axes(robot)
    P = np.array([r * np.cos(np.radians(-30.0)), r * np.sin(np.radians(-30.0)), z, 0.0])
    B = A + [0.0, 0.0, 400.0]
    assert body_collision(robot, P[None], B[None], (B + [0.0, 0.0, 1.0])[None])[0] == hit
