"""Sensitivities computed by hand, inequalities and invariants of docs/model.md."""

import numpy as np
import pytest
from helpers import random_K, random_poses

from sensitivity import kinematic_sensitivity

METHODS = ["closed", "convex"]


@pytest.mark.parametrize("method", METHODS)
def test_diagonal_K(method):
    k = np.array([0.002, 0.004, 0.001, 0.5])  # rad/mm x3, rad/rad
    s = kinematic_sensitivity(np.diag(k), [3], [0, 1, 2], method=method)
    inv = 1.0 / k
    assert s["sigma_p_2_2"] == pytest.approx(1000.0, rel=1e-8)  # max 1/k_p
    assert s["sigma_p_2_inf"] == pytest.approx(1000.0, rel=1e-8)
    assert s["sigma_p_inf_inf"] == pytest.approx(1000.0, rel=1e-8)
    # every actuator at its bound at once: the box corner
    assert s["sigma_p_inf_2"] == pytest.approx(np.sqrt((inv[:3] ** 2).sum()), rel=1e-8)
    for key in ("sigma_r_2_2", "sigma_r_2_inf", "sigma_r_inf_2", "sigma_r_inf_inf"):
        assert s[key] == pytest.approx(2.0, rel=1e-8)


@pytest.mark.parametrize("method", METHODS)
def test_planar_golden_ratio(method):
    # a planar 2T1R K; J = K^-1 = [[1, 0, 0], [-1, 1, 0], [0, 0, 1/2]]
    K = np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])
    s = kinematic_sensitivity(K, rotation=[2], translation=[0, 1], method=method)
    assert s["sigma_p_inf_inf"] == pytest.approx(2.0, rel=1e-8)  # row (-1, 1, 0)
    assert s["sigma_p_2_inf"] == pytest.approx(np.sqrt(2.0), rel=1e-8)
    # J_p J_p^T = [[1, -1], [-1, 2]], lambda_max = (3 + sqrt 5) / 2: sigma = golden ratio
    assert s["sigma_p_2_2"] == pytest.approx((1 + np.sqrt(5.0)) / 2, rel=1e-8)
    assert s["sigma_p_inf_2"] == pytest.approx(np.sqrt(5.0), rel=1e-8)  # s = (1, -1, *)
    assert s["sigma_r_2_2"] == pytest.approx(0.5, rel=1e-8)
    assert s["sigma_r_inf_inf"] == pytest.approx(0.5, rel=1e-8)


@pytest.mark.parametrize("method", METHODS)
def test_redundant_only_compatible_actuator_errors(method):
    # two actuators drive one coordinate: theta = (1, 2) x.  With |theta_i| <= 1 the
    # compatible errors give |x| <= 1/2; "any theta in the box, then least squares"
    # would claim (1 + 2) / 5 = 0.6.  With ||theta||_2 <= 1: |x| <= 1/sqrt(5).
    K = np.array([[1.0], [2.0]])
    s = kinematic_sensitivity(K, rotation=[], translation=[0], method=method)
    assert set(s) == {"sigma_p_2_2", "sigma_p_2_inf", "sigma_p_inf_2", "sigma_p_inf_inf"}
    assert s["sigma_p_inf_inf"] == pytest.approx(0.5, rel=1e-8)
    assert s["sigma_p_inf_2"] == pytest.approx(0.5, rel=1e-8)
    assert s["sigma_p_2_2"] == pytest.approx(1 / np.sqrt(5), rel=1e-8)


def test_redundant_polytope_vertex_by_hand():
    # m = 3, n = 2: rows (1, 0), (0, 1), (1, 1)/1 bound |x| <= 1, |y| <= 1, |x + y| <= 1;
    # the hexagon's vertices (1, 0), (0, 1), (1, -1), ... give max ||(x, y)||_2 = sqrt 2
    K = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    for method in METHODS:
        s = kinematic_sensitivity(K, rotation=[], translation=[0, 1], method=method)
        assert s["sigma_p_inf_2"] == pytest.approx(np.sqrt(2.0), rel=1e-8)
        assert s["sigma_p_inf_inf"] == pytest.approx(1.0, rel=1e-8)


def test_model_inequalities_on_robot_poses(robot, rng):
    P = random_poses(rng, 3000, robot)
    s = kinematic_sensitivity(robot.inverse_jacobian(P), [3], [0, 1, 2])
    m, tiny = 4, 1 + 1e-12
    for kind, nk in (("p", 3), ("r", 1)):
        for f in ("2", "inf"):
            two, inf = s[f"sigma_{kind}_2_{f}"], s[f"sigma_{kind}_inf_{f}"]
            assert (two <= inf * tiny).all() and (inf <= np.sqrt(m) * two * tiny).all()
        for c in ("2", "inf"):
            oinf, o2 = s[f"sigma_{kind}_{c}_inf"], s[f"sigma_{kind}_{c}_2"]
            assert (oinf <= o2 * tiny).all() and (o2 <= np.sqrt(nk) * oinf * tiny).all()
    # a scalar rotation: f = 2 and f = inf coincide, and are norms of the row J_r = row 3 of K^-1
    Jr = np.linalg.inv(robot.inverse_jacobian(P))[:, 3, :]
    for f in ("2", "inf"):
        np.testing.assert_allclose(s[f"sigma_r_2_{f}"], np.linalg.norm(Jr, axis=-1), rtol=1e-10)
        np.testing.assert_allclose(s[f"sigma_r_inf_{f}"], np.abs(Jr).sum(-1), rtol=1e-10)


@pytest.mark.parametrize("method", METHODS)
def test_invariants(rng, method):
    K = random_K(rng, (8,), 5, 4)
    base = kinematic_sensitivity(K, [3], [0, 1, 2], method=method)
    # renumbering the actuators or flipping their sense changes nothing
    perm = rng.permutation(5)
    signs = rng.choice([-1.0, 1.0], size=5)
    other = kinematic_sensitivity(K[:, perm, :] * signs[:, None], [3], [0, 1, 2], method=method)
    for key in base:
        np.testing.assert_allclose(other[key], base[key], rtol=1e-8)
    # measuring translation in metres (x_m = x_mm / 1000): K's columns x 1000,
    # sigma_p / 1000, sigma_r unchanged
    metres = kinematic_sensitivity(K * np.array([1e3, 1e3, 1e3, 1.0]), [3], [0, 1, 2], method=method)
    for key in base:
        factor = 1e-3 if key.startswith("sigma_p") else 1.0
        np.testing.assert_allclose(metres[key], base[key] * factor, rtol=1e-8)
    # a rotation of the platform frame about z mixes x and y: the 2-norm objective
    # sensitivities of translation are unchanged
    c, s_ = np.cos(0.7), np.sin(0.7)
    Rz = np.array([[c, -s_, 0, 0], [s_, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    rotated = kinematic_sensitivity(K @ Rz, [3], [0, 1, 2], method=method)
    for key in ("sigma_p_2_2", "sigma_p_inf_2", "sigma_r_2_2", "sigma_r_inf_inf"):
        np.testing.assert_allclose(rotated[key], base[key], rtol=1e-8)
