"""Actuator error bounds and the worst case: hand-derived cases, scalings, feasibility on random K."""

import numpy as np
import pytest
from helpers import random_K

from sensitivity import SIGMA_KEYS, SensitivityError, kinematic_sensitivity, worst_case

METHODS = ["closed", "convex"]


@pytest.mark.parametrize("method", METHODS)
def test_diagonal_K_with_error_bounds_by_hand(method):
    # theta_i = k_i x_i: joint i off by e_i moves coordinate i by e_i / k_i
    k = np.array([0.002, 0.004, 0.001, 0.5])
    e = np.array([1e-4, 2e-4, 1e-4, 3e-4])
    s = kinematic_sensitivity(np.diag(k), [3], [0, 1, 2], method=method, actuator_error=e)
    dx = e / k  # 0.05, 0.05, 0.1 mm and 6e-4 rad
    assert s["sigma_p_inf_inf"] == pytest.approx(0.1, rel=1e-8)
    assert s["sigma_p_inf_2"] == pytest.approx(np.sqrt(0.05**2 + 0.05**2 + 0.1**2), rel=1e-8)
    assert s["sigma_p_2_2"] == pytest.approx(0.1, rel=1e-8)  # one joint's budget spent on the worst axis
    assert s["sigma_r_inf_inf"] == pytest.approx(6e-4, rel=1e-8)
    w = worst_case(np.diag(k), [3], [0, 1, 2], "sigma_p_inf_2", actuator_error=e, method=method)
    # every translation joint at its bound, the platform error (0.05, 0.05, 0.1) up to signs
    np.testing.assert_allclose(np.abs(w.actuator[:3]), e[:3], rtol=1e-9)
    np.testing.assert_allclose(np.abs(w.platform[:3]), dx[:3], rtol=1e-9)
    w = worst_case(np.diag(k), [3], [0, 1, 2], "sigma_p_2_2", actuator_error=e, method=method)
    # the whole 2-norm budget on joint 3 (x_z = 0.1 mm); the others still
    np.testing.assert_allclose(w.platform, [0, 0, 0.1, 0], atol=1e-9)
    np.testing.assert_allclose(w.actuator, [0, 0, 1e-4, 0], atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_planar_worst_case_by_hand(method):
    # J = K^-1 = [[1, 0, 0], [-1, 1, 0], [0, 0, 1/2]]; the worst box corner for ||p||_2 is s = (1, -1, *)
    K = np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])
    w = worst_case(K, [2], [0, 1], "sigma_p_inf_2", method=method)
    assert w.value == pytest.approx(np.sqrt(5.0), rel=1e-8)
    np.testing.assert_allclose(w.platform[:2], [-1.0, 2.0], rtol=1e-8)  # its largest component positive
    np.testing.assert_allclose(w.actuator[:2], [-1.0, 1.0], rtol=1e-8)
    w = worst_case(K, [2], [0, 1], "sigma_p_inf_inf", method=method)
    assert w.value == pytest.approx(2.0, rel=1e-8)  # row (-1, 1): s = (-1, 1)
    np.testing.assert_allclose(w.platform[1], 2.0, rtol=1e-8)


@pytest.mark.parametrize("method", METHODS)
def test_a_scalar_bound_scales_the_per_radian_sigma(rng, method):
    K = random_K(rng, (6,), 4, 4)
    base = kinematic_sensitivity(K, [3], [0, 1, 2], method=method)
    e = 3.4e-5
    scaled = kinematic_sensitivity(K, [3], [0, 1, 2], method=method, actuator_error=e)
    for key in base:
        np.testing.assert_allclose(scaled[key], e * base[key], rtol=1e-7 if method == "convex" else 1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_per_actuator_bounds_are_the_sigma_of_the_weighted_K(rng, method):
    K = random_K(rng, (6,), 5, 4)
    e = np.array([1e-5, 3e-5, 2e-5, 5e-6, 4e-5])
    got = kinematic_sensitivity(K, [3], [0, 1, 2], method=method, actuator_error=e)
    ref = kinematic_sensitivity(np.diag(1 / e) @ K, [3], [0, 1, 2], method=method)
    for key in ref:
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-7 if method == "convex" else 1e-12)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("m", [4, 6])
def test_worst_case_is_feasible_and_attains_the_sigma(rng, method, m):
    K = random_K(rng, (5,), m, 4)
    e = rng.uniform(1e-5, 5e-5, m)
    sig = kinematic_sensitivity(K, [3], [0, 1, 2], actuator_error=e)
    for key in SIGMA_KEYS:
        w = worst_case(K, [3], [0, 1, 2], key, actuator_error=e, method=method)
        assert (w.status == "ok").all(), (key, w.status)
        _, kind, c, f = key.split("_")
        ratio = w.actuator / e
        bound = np.abs(ratio).max(-1) if c == "inf" else np.linalg.norm(ratio, axis=-1)
        assert (bound <= 1 + 1e-7).all() and (bound >= 1 - 1e-7).all(), key  # on the boundary
        np.testing.assert_allclose(np.einsum("kij,kj->ki", K, w.platform), w.actuator, rtol=1e-9, atol=1e-15)
        sub = w.platform[:, [0, 1, 2]] if kind == "p" else w.platform[:, [3]]
        norm = np.linalg.norm(sub, axis=-1) if f == "2" else np.abs(sub).max(-1)
        np.testing.assert_allclose(norm, sig[key], rtol=1e-7)  # the pattern causes the worst error itself
        np.testing.assert_allclose(w.value, sig[key], rtol=1e-7)
        if c == "inf" and method == "closed":  # a vertex: at least n joints exactly at their bound
            assert ((np.abs(np.abs(ratio) - 1) < 1e-9).sum(-1) >= 4).all(), key


def test_worst_case_refuses_bad_arguments():
    K = np.eye(4)
    with pytest.raises(SensitivityError, match="`key`"):
        worst_case(K, [3], [0, 1, 2], "sigma_q_2_2")
    with pytest.raises(SensitivityError, match="rotation"):
        worst_case(K, [], [0, 1, 2, 3], "sigma_r_2_2")
    for bad in (0.0, -1e-5, [1e-5] * 3, np.inf, "a", True):
        with pytest.raises(SensitivityError, match="actuator_error"):
            kinematic_sensitivity(K, [3], [0, 1, 2], actuator_error=bad)


def test_singular_worst_case_is_unbounded():
    K = np.eye(4)
    K[:, 3] = K[:, 0]
    w = worst_case(K, [3], [0, 1, 2], "sigma_r_2_2")
    assert w.status == "singular" and np.isinf(w.value) and np.isnan(w.platform).all()
