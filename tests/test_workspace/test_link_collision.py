"""Links of different chains touching (workspace.filters.collision.link_collision), each method against a verdict
written here pair by pair: the exact one by python-fcl's capsules, the paper's projection test (and its variant
with the capsules' ends) by the closest points of the two lines found by least squares; single forearm rods (the
4-RUU robot) and a delta3's parallelograms of two rods."""

import dataclasses

import fcl
import numpy as np
import pytest
from test_collision import _capsule

from workspace import Robot
from workspace.filters.collision import link_collision, segment_distance
from workspace.robots.geometry import PARALLEL_EPS, chain_axes


def _paper_by_hand(p1, q1, p2, q2, reach, ext1=0.0, ext2=0.0) -> bool:
    d1, d2 = q1 - p1, q2 - p2
    n = np.cross(d1, d2)
    a, e = d1 @ d1, d2 @ d2
    u2 = ext2 / np.sqrt(e)
    if not n @ n > PARALLEL_EPS * a * e:  # parallel: segment 1's ends as parameters of line 2 (longer by ext1)
        t0, t1 = (p1 - p2) @ d2 / e, (q1 - p2) @ d2 / e
        w = ext1 / np.sqrt(e)
        overlap = max(t0, t1) + w >= -u2 and min(t0, t1) - w <= 1 + u2
        gap = np.linalg.norm((p1 - p2) - ((p1 - p2) @ d2 / e) * d2)
        return bool(overlap and gap < reach)
    (s, t), *_ = np.linalg.lstsq(np.column_stack([d1, -d2]), p2 - p1, rcond=None)
    u1 = ext1 / np.sqrt(a)
    meets = -u1 <= s <= 1 + u1 and -u2 <= t <= 1 + u2
    return bool(meets and np.linalg.norm(p1 + s * d1 - (p2 + t * d2)) < reach)


def _links(robot, B, C):
    """Each chain's links as (p, q, radius): the upper arm A-B, then its forearm's rods (B-C, or B-C moved by
    +- half the forearm's width along the actuated axis)."""
    _, w, A = chain_axes(robot)
    h = robot.forearm_width / 2
    out = []
    for i in range(len(A)):
        rods = [(B[i], C[i])] if h == 0 else [(B[i] + s * h * w[i], C[i] + s * h * w[i]) for s in (1, -1)]
        out.append([(A[i], B[i], robot.bodies.arm_radius)] + [(p, q, robot.bodies.forearm_radius) for p, q in rods])
    return out


def _verdict(robot, B, C, method) -> bool:
    links = _links(robot, B, C)
    request, result = fcl.DistanceRequest(), fcl.DistanceResult()
    for i in range(len(links)):
        for j in range(i + 1, len(links)):
            for p1, q1, r1 in links[i]:
                for p2, q2, r2 in links[j]:
                    reach = r1 + r2 + robot.bodies.clearance
                    if method == "exact":
                        got = fcl.distance(_capsule(p1, q1, r1), _capsule(p2, q2, r2), request, result)
                        hit = got < robot.bodies.clearance
                    elif method == "paper":
                        hit = _paper_by_hand(p1, q1, p2, q2, reach)
                    else:
                        hit = _paper_by_hand(p1, q1, p2, q2, reach, r1, r2)
                    if hit:
                        return True
    return False


def _configurations(robot, rng, n):
    """Elbows and platform points of n made-up configurations (not closed chains: the test is of the links alone),
    crowded near the axis so that some links touch and some do not."""
    _, _, A = chain_axes(robot)
    m = len(A)
    up = rng.normal(size=(n, m, 3))
    B = A + robot.upper_arm * up / np.linalg.norm(up, axis=-1, keepdims=True)
    C = rng.uniform(-120, 120, (n, m, 3)) + np.array([0.0, 0.0, 700.0])
    # some forearms parallel to another chain's (the projection test's parallel branch)
    C[: n // 5, 1] = B[: n // 5, 1] + (C[: n // 5, 0] - B[: n // 5, 0]) * rng.uniform(0.5, 1.5, (n // 5, 1))
    return B, C


@pytest.mark.parametrize("method", ["exact", "paper", "paper-ends"])
@pytest.mark.parametrize("name", ["paper", "delta3"])
def test_links_touch_as_each_method_says_pair_by_pair(method, name, rng):
    robot = Robot.paper() if name == "paper" else Robot.delta3()
    robot = dataclasses.replace(robot, bodies=dataclasses.replace(robot.bodies, clearance=5.0))
    if name == "delta3":
        assert robot.forearm_width > 0  # its parallelograms: two rods each
    B, C = _configurations(robot, rng, 150)
    got = link_collision(robot, B, C, method)
    want = np.array([_verdict(robot, B[t], C[t], method) for t in range(len(B))])
    np.testing.assert_array_equal(got, want)
    assert 0.1 < want.mean() < 0.9  # both verdicts met
    assert link_collision(robot, B[:3], C[:3]).tolist() == [_verdict(robot, B[t], C[t], "exact") for t in range(3)]


@pytest.mark.parametrize("scale", [1.0, 300.0])
@pytest.mark.parametrize("ends", [False, True])
def test_the_projection_test_pair_by_pair(ends, scale, rng):
    """paper_collides on its own, vectorised, against _paper_by_hand pair by pair: skew, parallel (offset along
    their line about each other's ends), collinear and crossing pairs, with the capsules' ends counted or not;
    in units and at a robot's size in mm (where "parallel" must be relative to the segments' lengths)."""
    from test_collision import _pairs

    from workspace.filters.collision import paper_collides

    n = 3000
    P1, Q1, P2, Q2 = _pairs(rng, n)
    k = n // 6
    # parallel pairs side by side, segment 2 starting about where segment 1 ends (within the extensions)
    d = Q1[:k] - P1[:k]
    across = np.cross(d, rng.normal(size=(k, 3)))
    across *= rng.uniform(0.0, 0.4, (k, 1)) / np.linalg.norm(across, axis=-1, keepdims=True)
    P2[:k] = P1[:k] + d * rng.uniform(0.8, 1.3, (k, 1)) + across
    Q2[:k] = P2[:k] + d * rng.choice([-1.0, 1.0], (k, 1)) * rng.uniform(0.3, 1.0, (k, 1))
    reach = rng.uniform(0.05, 0.5, n)
    ext1, ext2 = (rng.uniform(0.0, 0.3, n) if ends else np.zeros(n) for _ in range(2))
    P1, Q1, P2, Q2, reach, ext1, ext2 = (scale * v for v in (P1, Q1, P2, Q2, reach, ext1, ext2))
    got = paper_collides(P1, Q1, P2, Q2, reach, ext1, ext2)
    with np.errstate(divide="ignore", invalid="ignore"):  # the point pairs' 0 / 0, as the module's own
        want = [_paper_by_hand(P1[t], Q1[t], P2[t], Q2[t], reach[t], ext1[t], ext2[t]) for t in range(n)]
    np.testing.assert_array_equal(got, want)
    assert 0.1 < got[:k].mean() < 0.9 and 0.05 < got.mean() < 0.9  # both verdicts, the parallel ones too


def test_the_projection_test_at_its_exact_edges():
    """Integer pairs whose closest points fall exactly on a segment's end, and parallel pairs whose projections
    meet exactly at an end: the ends count (closed intervals), and the gap must be below the reach, not equal."""
    from workspace.filters.collision import paper_collides

    def hit(p1, q1, p2, q2, reach):
        return bool(paper_collides(*(np.array(v, dtype=float) for v in (p1, q1, p2, q2)), reach))

    o, x = (0, 0, 0), (1, 0, 0)
    assert hit(o, x, (0, -1, 1), (0, 1, 1), 1.5)  # s = 0 exactly, t = 1/2, the gap 1
    assert hit((-1, 0, 0), o, (0, -1, 1), (0, 1, 1), 1.5)  # s = 1 exactly
    assert hit((0, -1, 1), (0, 1, 1), o, x, 1.5) and hit((0, -1, 1), (0, 1, 1), (-1, 0, 0), o, 1.5)  # t = 0, 1
    assert not hit(o, x, (0, -1, 1), (0, 1, 1), 1.0)  # the gap equal to the reach: no collision
    # parallel, the projections meeting at one point (t = 0, then t = 1), the lines 1 apart
    assert hit(o, x, (1, 1, 0), (2, 1, 0), 1.5) and hit((2, 0, 0), (3, 0, 0), (1, 1, 0), (2, 1, 0), 1.5)
    assert not hit(o, x, (1, 1, 0), (2, 1, 0), 1.0)


def test_capsules_that_touch_do_not_collide():
    """Two forearms crossing at right angles with a gap of exactly the reach (30 mm: two radii of 15 mm, no
    clearance; every number an integer, so the distance comes out exact): touching is not colliding. One bit
    closer, they collide. Every other pair of links is metres apart."""
    robot = Robot.paper()
    assert 2 * robot.bodies.forearm_radius + robot.bodies.clearance == 30.0
    B = np.array([[2000.0, 1000.0, 2000.0], [1000.0, 2000.0, 2030.0], [-2000.0, 0.0, 2000.0], [0.0, -2000.0, 2000.0]])
    C = np.array([[2000.0, 3000.0, 2000.0], [3000.0, 2000.0, 2030.0], [-2000.0, 0.0, 3000.0], [0.0, -2000.0, 3000.0]])
    assert float(segment_distance(B[0], C[0], B[1], C[1])) == 30.0
    for method in ("exact", "paper", "paper-ends"):
        assert not link_collision(robot, B, C, method), method
        closer = B.copy(), C.copy()
        for X in closer:
            X[1, 2] = np.nextafter(2030.0, 0.0)
        assert link_collision(robot, *closer, method), method
