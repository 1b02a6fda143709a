"""Segment distances against python-fcl; the paper's test against the exact one; the conveyor."""

import fcl
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from workspace.filters import _kernel_collision
from workspace.filters.collision import paper_collides, segment_conveyor_distance, segment_distance
from workspace.robots.geometry import PARALLEL_EPS
from workspace.robots.robot import Conveyor


def _capsule(p, q, radius):
    """An fcl capsule around segment pq (fcl's capsules lie along local z, centred)."""
    d = q - p
    length = np.linalg.norm(d)
    z = d / length if length > 0 else np.array([0.0, 0.0, 1.0])
    # a rotation taking e_z to z (Rodrigues); the antiparallel case by a half turn about x
    v = np.cross([0.0, 0.0, 1.0], z)
    c = z[2]
    if c < -1 + 1e-12:
        R = np.diag([1.0, -1.0, -1.0])
    else:
        V = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        R = np.eye(3) + V + V @ V / (1 + c)
    return fcl.CollisionObject(fcl.Capsule(radius, length), fcl.Transform(R, (p + q) / 2))


def _pairs(rng, n):
    """Random segment pairs, a quarter of them in each awkward family."""
    P1, Q1, P2, Q2 = (rng.uniform(-1, 1, (n, 3)) for _ in range(4))
    k = n // 6
    # parallel (random offsets along and across)
    Q2[:k] = P2[:k] + (Q1[:k] - P1[:k]) * rng.uniform(-2, 2, (k, 1))
    # collinear, overlapping or not
    t = rng.uniform(-1.5, 1.5, (k, 2))
    P2[k : 2 * k] = P1[k : 2 * k] + (Q1[k : 2 * k] - P1[k : 2 * k]) * t[:, :1]
    Q2[k : 2 * k] = P1[k : 2 * k] + (Q1[k : 2 * k] - P1[k : 2 * k]) * t[:, 1:]
    # crossing: segment 2 passes through a point of segment 1
    s = rng.uniform(0, 1, (k, 1))
    X = P1[2 * k : 3 * k] + (Q1[2 * k : 3 * k] - P1[2 * k : 3 * k]) * s
    P2[2 * k : 3 * k] = X - (Q2[2 * k : 3 * k] - X)
    # degenerate: the first, the second or both of zero length
    Q1[3 * k : 4 * k] = P1[3 * k : 4 * k]
    Q2[4 * k : 5 * k] = P2[4 * k : 5 * k]
    Q1[4 * k : 5 * k : 2] = P1[4 * k : 5 * k : 2]
    return P1, Q1, P2, Q2


def test_segment_distance_against_fcl(rng):
    P1, Q1, P2, Q2 = _pairs(rng, 3000)
    d = segment_distance(P1, Q1, P2, Q2)
    dk = np.empty(len(d))
    _kernel_collision.segment_distance_kernel(P1, Q1, P2, Q2, PARALLEL_EPS, dk)
    np.testing.assert_allclose(dk, d, rtol=1e-12, atol=1e-12)
    r = 1e-3
    checked = 0
    for i in range(len(d)):
        got = fcl.distance(
            _capsule(P1[i], Q1[i], r), _capsule(P2[i], Q2[i], r), fcl.DistanceRequest(), fcl.DistanceResult()
        )
        if got > 1e-9:
            assert d[i] == pytest.approx(got + 2 * r, abs=1e-6), i
            checked += 1
        else:  # fcl reports contact: the segments are within 2 r
            assert d[i] < 2 * r + 1e-6, i
    assert checked > 1800  # the rest touch: crossing and overlapping collinear pairs


def test_segment_distance_hand_cases():
    o = np.zeros(3)
    ex, ey, ez = np.eye(3)
    assert segment_distance(o, ex, ez, ez + ey) == pytest.approx(1.0)  # skew, ends
    assert segment_distance(o, ex, 2 * ex, 3 * ex) == pytest.approx(1.0)  # collinear, apart
    assert segment_distance(o, 2 * ex, ex + ey, 3 * ex + ey) == pytest.approx(1.0)  # parallel overlap
    assert segment_distance(o, o, ey, ey) == pytest.approx(1.0)  # two points
    assert segment_distance(o, 2 * ex, ex - ey, ex + ey) == pytest.approx(0.0)  # crossing


def test_paper_test_never_adds_and_misses_end_cases(rng):
    P1, Q1, P2, Q2 = _pairs(rng, 4000)
    reach = 0.3
    exact = segment_distance(P1, Q1, P2, Q2) < reach
    paper = paper_collides(P1, Q1, P2, Q2, reach)
    assert not (paper & ~exact).any()
    assert (exact & ~paper).sum() > 100  # it misses many
    # the classic miss: closest points at a segment's end (a "T" just short of touching)
    p1, q1 = np.array([0.0, 0, 0]), np.array([1.0, 0, 0])
    p2, q2 = np.array([1.05, -1, 0.02]), np.array([1.05, 1, 0.02])
    assert segment_distance(p1, q1, p2, q2) < 0.1
    assert not paper_collides(p1, q1, p2, q2, 0.1)


def _region_distance_by_search(p, q, con):
    """Distance of segment pq's y-z projection to the conveyor section, by 1-D minimisation."""
    lo, hi = con.y_center - con.half_width, con.y_center + con.half_width

    def dist(s):
        y, z = p[1:] + s * (q[1:] - p[1:])
        return np.hypot(max(lo - y, y - hi, 0.0), max(con.top_z - z, 0.0))

    # the distance is convex along the segment, so a bounded search finds its minimum
    res = minimize_scalar(dist, bounds=(0, 1), method="bounded", options={"xatol": 1e-12})
    return min(res.fun, dist(0.0), dist(1.0))


def test_conveyor_distance_against_search(rng):
    con = Conveyor()
    P = np.column_stack([rng.uniform(-500, 500, 600), rng.uniform(-600, 600, 600), rng.uniform(800, 1300, 600)])
    Q = P + rng.normal(scale=300, size=P.shape)
    # segments across the belt, both ends beside it: nearly level (under a millimetre of fall, either way) or
    # level half a millimetre into it; nearly vertical beside its edges
    k = 60
    P[:k, 1], Q[:k, 1] = -400.0, 400.0
    P[:k, 2] = con.top_z + rng.uniform(-20, 60, k)
    Q[:k, 2] = P[:k, 2] + rng.uniform(-0.9, 0.9, k)
    P[k : k + 10, 2] = Q[k : k + 10, 2] = con.top_z + 0.5
    P[k : k + 10, 1], Q[k : k + 10, 1] = -400.0, 400.0
    side = np.where(rng.uniform(size=k) < 0.5, -1.0, 1.0) * con.half_width
    P[2 * k : 3 * k, 1] = side + rng.uniform(-30, 30, k)
    Q[2 * k : 3 * k, 1] = P[2 * k : 3 * k, 1] + rng.uniform(-0.9, 0.9, k)
    P[2 * k : 3 * k, 2], Q[2 * k : 3 * k, 2] = con.top_z - 100.0, con.top_z + rng.uniform(-50, 50, k)
    # short segments (under a millimetre) and points, near the belt's corners
    corner = np.column_stack([np.zeros(k), side, np.full(k, con.top_z)])
    P[3 * k : 4 * k] = corner + rng.normal(scale=3.0, size=(k, 3))
    Q[3 * k : 4 * k] = P[3 * k : 4 * k] + rng.normal(scale=0.3, size=(k, 3))
    Q[3 * k : 4 * k : 3] = P[3 * k : 4 * k : 3]
    d = segment_conveyor_distance(P, Q, con)
    ref = np.array([_region_distance_by_search(p, q, con) for p, q in zip(P, Q)])
    np.testing.assert_allclose(d, ref, atol=1e-6)
    assert (d == 0).sum() > 50 and (d > 0).sum() > 50
    # the same in the compiled kernel
    dk = [_kernel_collision.conveyor_dist(p[1], p[2], q[1], q[2], -250.0, 250.0, 1050.0) for p, q in zip(P, Q)]
    np.testing.assert_allclose(dk, d, atol=1e-9)


def test_capsule_and_conveyor_answers_equal_the_distances(rng):
    """The compiled plate and conveyor tests answer "closer than reach" as the numpy distances do, on segments
    placed about their closed-form shortcuts' thresholds: the z gap and the 2-D gap to a plate, the height above
    the belt (a shortcut that rejected a segment within reach, or let one through, would disagree here)."""
    from workspace.filters.plates import segment_cylinder_distance

    n = 3000
    centre, radius, z_lo, z_hi, reach = np.array([15.0, -20.0]), 60.0, 900.0, 930.0, 10.0
    P = np.column_stack([rng.uniform(-200, 200, (n, 2)), rng.uniform(700, 1100, n)])
    Q = P + rng.normal(scale=150, size=P.shape)
    k = n // 3
    # whole segments over the plate at a z gap of about reach above or below it (to 1e-7 mm or to 1 mm)
    dz = reach + rng.uniform(-1.0, 1.0, k) * np.array([1e-7, 1.0])[rng.integers(0, 2, k)]
    sign = rng.choice([-1.0, 1.0], k)
    P[:k, :2] = centre + rng.uniform(-0.3, 0.3, (k, 2)) * radius
    Q[:k, :2] = centre + rng.uniform(-0.3, 0.3, (k, 2)) * radius
    top = np.where(sign > 0, z_hi + dz, z_lo - dz)
    P[:k, 2] = top + sign * rng.uniform(0, 100, k)
    Q[:k, 2] = top + sign * rng.uniform(0, 100, k)
    P[:k, 2] = np.where(rng.uniform(size=k) < 0.5, top, P[:k, 2])  # one end exactly at the gap
    # segments whose 2-D closest point lies about reach outside the disc, at the plate's height
    ang = rng.uniform(0, 2 * np.pi, k)
    u = np.column_stack([np.cos(ang), np.sin(ang)])
    off = rng.uniform(-1.0, 1.0, (k, 1)) * np.array([1e-7, 0.5])[rng.integers(0, 2, (k, 1))]
    foot = centre + u * (radius + reach + off)
    along = np.column_stack([-u[:, 1], u[:, 0]]) * rng.uniform(50, 200, (k, 1))
    P[k : 2 * k, :2], Q[k : 2 * k, :2] = foot - along, foot + along
    P[k : 2 * k, 2], Q[k : 2 * k, 2] = rng.uniform(z_lo, z_hi, k), rng.uniform(z_lo, z_hi, k)
    d = segment_cylinder_distance(P, Q, centre, radius, z_lo, z_hi)
    got = np.array(
        [_kernel_collision.capsule_enters_cylinder(*p, *q, reach, *centre, radius, z_lo, z_hi) for p, q in zip(P, Q)]
    )
    sure = np.abs(d - reach) > 1e-8  # rounding decides the rest
    assert (got[sure] == (d[sure] < reach)).all()
    assert got.sum() > 100 and (~got).sum() > 100 and (np.abs(d[: 2 * k] - reach) < 1e-6).sum() > 500

    # the conveyor: segments ending about reach above the belt's top
    con = Conveyor(y_center=40.0)
    params = _kernel_collision_params(con)
    Y = rng.uniform(-400, 400, (n, 2))
    near = rng.uniform(-1.0, 1.0, n) * np.array([1e-7, 1.0])[rng.integers(0, 2, n)]
    Z = np.column_stack([rng.uniform(700, 1200, n), con.top_z - reach + near])
    Z[: n // 2] = Z[: n // 2, ::-1]
    d = segment_conveyor_distance(
        np.column_stack([np.zeros(n), Y[:, 0], Z[:, 0]]), np.column_stack([np.zeros(n), Y[:, 1], Z[:, 1]]), con
    )
    got = np.array([_kernel_collision.near_conveyor(y[0], z[0], y[1], z[1], params, reach) for y, z in zip(Y, Z)])
    sure = np.abs(d - reach) > 1e-8
    assert (got[sure] == (d[sure] < reach)).all() and got.sum() > 100 and (~got).sum() > 100


def _kernel_collision_params(con):
    """The conveyor as the compiled kernels take it."""
    from workspace.filters._kernel_classify import ConveyorParams

    return ConveyorParams(True, con.y_center - con.half_width, con.y_center + con.half_width, con.top_z)


def test_offset_pairs_equal_their_segment_distances(rng):
    """The parallelogram rods' shared-setup test against seg_dist of each moved pair (and so, through seg_dist,
    against python-fcl): skew, parallel and crossing pairs, one or two offsets on the first segment, a point
    segment, and reaches about each pair's own distance."""
    from workspace.filters._kernel_rods import offsets_near

    n = 4000
    P1, Q1, P2, Q2 = (rng.uniform(-1, 1, (n, 3)) for _ in range(4))
    k = n // 4
    Q2[:k] = P2[:k] + (Q1[:k] - P1[:k]) * rng.uniform(-2, 2, (k, 1))  # parallel
    Q1[k : k + 50] = P1[k : k + 50]  # a point
    O1, O2 = rng.normal(scale=0.3, size=(n, 3)), rng.normal(scale=0.3, size=(n, 3))
    two = rng.uniform(size=n) < 0.5
    O1[~two & (rng.uniform(size=n) < 0.5)] = 0.0
    D1, D2 = Q1 - P1, Q2 - P2
    pairs = [(s1, s2) for s1 in (1.0, -1.0) for s2 in (1.0, -1.0)]
    dist = np.full(n, np.inf)
    for t in range(n):
        for s1, s2 in pairs if two[t] else pairs[:2]:
            a, b = P1[t] + s1 * O1[t], P2[t] + s2 * O2[t]
            d = _kernel_collision.seg_dist(*a, *(a + D1[t]), *b, *(b + D2[t]), PARALLEL_EPS)
            dist[t] = min(dist[t], d)
    reach = dist * np.where(rng.uniform(size=n) < 0.5, 1 + 1e-9, 1 - 1e-9)  # just above or just below
    got = np.array(
        [
            offsets_near(*P1[t], *D1[t], *O1[t], *P2[t], *D2[t], *O2[t], bool(two[t]), reach[t], PARALLEL_EPS)
            for t in range(n)
        ]
    )
    np.testing.assert_array_equal(got, dist < reach)
    assert 0.3 < got.mean() < 0.7
