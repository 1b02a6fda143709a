"""Manipulability, dexterity and the SVD approximations."""

import numpy as np
import pytest
from helpers import random_K, random_poses

from sensitivity import (
    APPROXIMATES,
    condition_number,
    dexterity,
    kinematic_sensitivity,
    kinetostatic_indices,
    manipulability,
    svd_approximations,
)
from sensitivity.approximations import LOWER, UPPER
from sensitivity.closed import closed_numpy
from sensitivity.indices import kappa_numpy, manipulability_numpy


def test_manipulability_square_and_redundant(rng):
    K = random_K(rng, (50,), 4, 4)
    np.testing.assert_allclose(manipulability(K), 1 / np.abs(np.linalg.det(K)), rtol=1e-10)
    K6 = random_K(rng, (50,), 6, 4)
    H = np.linalg.inv(np.swapaxes(K6, -1, -2) @ K6)
    np.testing.assert_allclose(manipulability(K6), np.sqrt(np.linalg.det(H)), rtol=1e-9)
    np.testing.assert_allclose(manipulability(K), manipulability_numpy(K), rtol=1e-10)


def test_dexterity_against_svd(robot, rng):
    P = random_poses(rng, 5000, robot)
    K = robot.inverse_jacobian(P)
    scale = np.array([1, 1, 1, 1 / robot.r])
    s = np.linalg.svd(K * scale, compute_uv=False)
    kappa = condition_number(K, [3], robot.r)
    np.testing.assert_allclose(kappa, s[:, 0] / s[:, -1], rtol=1e-9)
    np.testing.assert_allclose(kappa, kappa_numpy(K, scale), rtol=1e-9)
    d = dexterity(K, [3], robot.r)
    assert ((d > 0) & (d <= 1)).all()
    np.testing.assert_allclose(d, s[:, -1] / s[:, 0], rtol=1e-9)  # the smallest over the largest singular value


def test_dexterity_hand_and_invariants(rng):
    # K_L = diag(1, 2, 4, 8 / L): kappa = max / min of the diagonal
    L = 4.0
    K = np.diag([1.0, 2.0, 4.0, 8.0])
    assert condition_number(K, [3], L) == pytest.approx(4.0)  # (1, 2, 4, 2)
    assert condition_number(K, [3], 1.0) == pytest.approx(8.0)  # unscaled
    # orthogonal changes of the actuator coordinates leave kappa alone
    K = random_K(rng, (20,), 4, 4)
    Q = np.linalg.qr(rng.normal(size=(4, 4)))[0]
    np.testing.assert_allclose(condition_number(Q @ K, [3], 150.0), condition_number(K, [3], 150.0), rtol=1e-9)


def test_kinetostatic_indices_equal_the_numpy_references(robot, rng):
    # the one-pass kernel against the batched numpy formulations (a different code path)
    P = random_poses(rng, 500, robot)
    K = robot.inverse_jacobian(P)
    out = kinetostatic_indices(K, [3], [0, 1, 2], robot.r)
    values, nan, singular = closed_numpy(K, np.array([3]), np.array([0, 1, 2]))
    assert not nan.any() and not singular.any()
    for key in values:
        np.testing.assert_allclose(out[key], values[key], rtol=1e-9, err_msg=key)
    np.testing.assert_allclose(out["manipulability"], manipulability_numpy(K), rtol=1e-9)
    np.testing.assert_allclose(out["kappa"], kappa_numpy(K, np.array([1, 1, 1, 1 / robot.r])), rtol=1e-8)
    np.testing.assert_allclose(out["kappa_unscaled"], kappa_numpy(K, np.ones(4)), rtol=1e-8)
    assert (out["status"] == "ok").all()


def test_approximation_bounds_and_underestimates(robot, rng):
    P = random_poses(rng, 3000, robot)
    K = robot.inverse_jacobian(P)
    s = kinematic_sensitivity(K, [3], [0, 1, 2])
    a = svd_approximations(K, [3], [0, 1, 2])
    assert set(a) == set(APPROXIMATES)
    tiny = 1 + 1e-12
    for name, kinds in APPROXIMATES.items():
        for t, kind in kinds.items():
            if kind == UPPER:
                assert (a[name] * tiny >= s[t]).all(), (name, t)
            elif kind == LOWER:
                assert (a[name] <= s[t] * tiny).all(), (name, t)
    # the plain SVD shortcut under-estimates the box-bounded sensitivity everywhere:
    # sigma_max(J_p) = sigma_p_2_2 <= sigma_p_inf_2, strictly here
    assert (a["svd_Jp"] < s["sigma_p_inf_2"]).all()
    np.testing.assert_allclose(a["svd_Jp"], s["sigma_p_2_2"], rtol=1e-10)
    np.testing.assert_allclose(a["norm2_Jr"], s["sigma_r_2_2"], rtol=1e-10)


def test_approximation_kinds_on_random_K(rng):
    # every kind claimed holds on random K, square and redundant, well and badly conditioned; a kind said to be
    # "neither" is: it falls on both sides
    for m in (4, 6):
        K = rng.normal(size=(4000, m, 4)) * np.exp(rng.uniform(-3, 3, size=(4000, m, 1)))
        s = kinematic_sensitivity(K, [3], [0, 1, 2])
        a = svd_approximations(K, [3], [0, 1, 2])
        ok = s.ok
        for name, kinds in APPROXIMATES.items():
            for t, kind in kinds.items():
                r = a[name][ok] / s[t][ok]
                if kind == UPPER:
                    assert r.min() >= 1 - 1e-10, (m, name, t)
                elif kind == LOWER:
                    assert r.max() <= 1 + 1e-10, (m, name, t)
                else:
                    assert r.min() < 1 - 1e-3 and r.max() > 1 + 1e-3, (m, name, t)


@pytest.mark.parametrize(
    "Jp, svd, box",
    [
        ([[1, 0.1, 0, 0], [1, 0, 0.1, 0], [1, 0, 0, 0.1]], 1.7349, 1.1),  # svd_Jp above sigma_p_inf_inf
        ([[1, 1, 0, 0], [1, -1, 0, 0], [0, 0, 1, 0]], np.sqrt(2), 2.0),  # ... and below it
    ],
)
def test_svd_Jp_against_the_box_by_hand(Jp, svd, box):
    # J = [J_p; e4]: svd_Jp = sigma_max(J_p); sigma_p_inf_inf = the largest row 1-norm of J_p (each joint at
    # its bound, the signs of that row)
    J = np.vstack([np.array(Jp, dtype=float), [0, 0, 0, 1.0]])
    K = np.linalg.inv(J)
    s = kinematic_sensitivity(K, [3], [0, 1, 2])
    a = svd_approximations(K, [3], [0, 1, 2])
    assert float(a["svd_Jp"]) == pytest.approx(svd, rel=1e-4)
    assert float(s["sigma_p_inf_inf"]) == pytest.approx(box, rel=1e-12)
    assert float(a["svd_J"]) >= float(s["sigma_p_2_2"]) * (1 - 1e-12)


def test_approximations_hand_case():
    K = np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])  # J_p rows (1,0,0), (-1,1,0)
    a = svd_approximations(K, [2], [0, 1])
    assert a["svd_Jp"] == pytest.approx((1 + np.sqrt(5)) / 2)
    assert a["sqrt_m_svd_Jp"] == pytest.approx(np.sqrt(3) * (1 + np.sqrt(5)) / 2)
    assert a["abs_Jp_sum"] == pytest.approx(np.sqrt(1 + 4))
    assert a["norm2_Jr"] == pytest.approx(0.5)
    # sigma_max of the whole J: the row (0, 0, 1/2) is shorter than J_p's, so it is J_p's, the golden ratio ...
    assert a["svd_J"] == pytest.approx((1 + np.sqrt(5)) / 2)
    # ... and a rotation row of 10 (K's rotation entry 0.1) makes it 10, units mixed
    b = svd_approximations(np.diag([1.0, 2.0, 0.1]), [2], [0, 1])
    assert (
        b["svd_J"] == pytest.approx(10.0) and b["svd_Jp"] == pytest.approx(1.0) and b["norm2_Jr"] == pytest.approx(10.0)
    )
    # a singular value by hand: J = [[3, 4], [0, 0]] scaled... K = inv([[3, 4], [0, 5]])
    c = svd_approximations(np.linalg.inv(np.array([[3.0, 4.0], [0.0, 5.0]])), [1], [0])
    # J J^T = [[25, 20], [20, 25]]: eigenvalues 45 and 5
    assert c["svd_J"] == pytest.approx(np.sqrt(45.0)) and c["svd_Jp"] == pytest.approx(5.0)


def test_second_kappa_of_the_same_pass_changes_nothing_else(robot, rng):
    # kappa with and without L from one pass: each bit for bit what its own pass gives
    from sensitivity._kernel_square import HAVE_NUMBA, run_square

    if not HAVE_NUMBA:
        pytest.skip("the compiled kernel is switched off")
    K = robot.inverse_jacobian(random_poses(rng, 300, robot))
    scale = np.array([1, 1, 1, 1 / robot.r])
    both = run_square(K, [3], [0, 1, 2], scale, True, True, np.ones(4))
    one = run_square(K, [3], [0, 1, 2], scale, True, True)
    alone = run_square(K, [3], [0, 1, 2], np.ones(4), True, True)
    np.testing.assert_array_equal(both.sigma, one.sigma)
    np.testing.assert_array_equal(both.kappa, one.kappa)
    np.testing.assert_array_equal(both.kappa2, alone.kappa)
    assert np.isnan(one.kappa2).all() and (both.kappa2 > both.kappa).all()
