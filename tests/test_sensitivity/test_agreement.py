"""Two independent methods for every sensitivity: closed forms against convex programs."""

import numpy as np
import pytest
from helpers import random_K, random_poses
from hypothesis import given, settings
from hypothesis import strategies as st

from sensitivity import SIGMA_KEYS, kinematic_sensitivity, support_lower_bound
from sensitivity.closed import closed_kernel, closed_numpy
from workspace import Robot

ROT, TRANS = [3], [0, 1, 2]
TOL = 1e-7


def _assert_agree(a, b, tol=TOL):
    assert set(a) == set(b)
    for key in a:
        ok = np.isfinite(a[key])
        assert ok.all(), key
        rel = np.abs(a[key] - b[key]) / np.abs(b[key])
        assert rel.max() <= tol, (key, rel.max())


@pytest.mark.slow
def test_closed_vs_convex_on_thousands_of_robot_poses(robot, rng):
    P = random_poses(rng, 2000, robot)
    K = robot.inverse_jacobian(P)
    closed = kinematic_sensitivity(K, ROT, TRANS, method="closed")
    convex = kinematic_sensitivity(K, ROT, TRANS, method="convex")
    assert (convex.status == "ok").all(), set(convex.status.tolist())
    assert (closed.status == "ok").all()
    _assert_agree(closed, convex)


@pytest.mark.parametrize("m", [5, 6])
def test_redundant_robot_closed_vs_convex(rng, m):
    # a robot with m > 4 chains: K is m x 4, closed forms use H = (K^T K)^-1 and
    # vertex enumeration; the convex method solves the LP/SOCP/SDP on the same K
    phi = np.radians(np.arange(m) * 360.0 / m)
    delta = np.radians([15.0 if i % 2 == 0 else -15.0 for i in range(m)])
    robot = Robot(base_angles=tuple(phi), platform_offsets=tuple(delta))
    P = random_poses(rng, 300, Robot.paper())
    K = robot.inverse_jacobian(P)
    K = K[~np.isnan(K).any(axis=(-2, -1))]
    assert K.shape[1:] == (m, 4) and len(K) > 150
    closed = kinematic_sensitivity(K, ROT, TRANS, method="closed")
    convex = kinematic_sensitivity(K, ROT, TRANS, method="convex")
    assert (convex.status == "ok").all()
    _assert_agree(closed, convex)


@pytest.mark.parametrize("m, n, rot", [(5, 4, [3]), (6, 4, [3]), (4, 3, [2]), (6, 6, [3, 4, 5])])
def test_random_K_closed_vs_convex(rng, m, n, rot):
    K = random_K(rng, (60,), m, n)
    trans = [j for j in range(n) if j not in rot]
    closed = kinematic_sensitivity(K, rot, trans, method="closed")
    convex = kinematic_sensitivity(K, rot, trans, method="convex")
    assert (convex.status == "ok").all()
    _assert_agree(closed, convex)


def test_kernel_equals_numpy_closed_forms(robot, rng):
    # the compiled kernel against plain batched numpy (SVD, eigvalsh, einsum vertices)
    P = random_poses(rng, 20000, robot)
    K = robot.inverse_jacobian(P)
    rot, trans = np.array(ROT), np.array(TRANS)
    a, nan_a, sing_a = closed_kernel(K, rot, trans)
    b, nan_b, sing_b = closed_numpy(K, rot, trans)
    assert not nan_a.any() and not sing_a.any() and not nan_b.any() and not sing_b.any()
    _assert_agree(a, b, tol=1e-10)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(2, 6),
    nrot=st.integers(0, 3),
    seed=st.integers(0, 2**32 - 1),
)
def test_kernel_equals_numpy_any_square(n, nrot, seed):
    nrot = min(nrot, n - 1)
    rng = np.random.default_rng(seed)
    K = random_K(rng, (25,), n, n, cond=100.0)
    rot = list(range(n - nrot, n))
    trans = list(range(n - nrot))
    a, _, _ = closed_kernel(K, np.array(rot, dtype=int), np.array(trans))
    b, _, _ = closed_numpy(K, np.array(rot, dtype=int), np.array(trans))
    _assert_agree(a, b, tol=1e-9)


def test_single_pose_is_scalar(robot):
    K = robot.inverse_jacobian([0, 0, 850, 0])
    s = kinematic_sensitivity(K, ROT, TRANS)
    c = kinematic_sensitivity(K, ROT, TRANS, method="convex")
    assert list(s) == list(SIGMA_KEYS)
    for key in s:
        assert np.ndim(s[key]) == 0 and np.ndim(c[key]) == 0
        assert abs(s[key] - c[key]) <= TOL * s[key]


def test_support_function_lower_bound_approaches_vertex_value(robot, rng):
    P = random_poses(rng, 5, robot)
    K = robot.inverse_jacobian(P)
    exact = kinematic_sensitivity(K, ROT, TRANS)["sigma_p_inf_2"]
    prev = np.zeros(len(K))
    for count in (6, 60, 600):
        u = rng.normal(size=(count, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        lb = support_lower_bound(K, TRANS, u)
        assert (lb <= exact * (1 + 1e-8)).all()
        prev = np.maximum(prev, lb)
    assert (prev >= 0.97 * exact).all()  # 600 directions on the sphere come within 3 %
    # in the direction of the maximising vertex the LP attains the exact value
    from sensitivity import polytope_vertices

    Ks = K[0]
    X, valid = polytope_vertices(Ks)
    best = X[valid][np.argmax(np.linalg.norm(X[valid][:, :3], axis=1))][:3]
    lb = support_lower_bound(Ks, TRANS, (best / np.linalg.norm(best))[None])
    assert lb == pytest.approx(exact[0], rel=1e-7)
