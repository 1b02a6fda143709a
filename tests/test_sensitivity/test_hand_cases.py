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


@pytest.mark.parametrize("method", METHODS)
def test_a_differential_couples_translation_and_rotation(method):
    # theta1 = x + phi, theta2 = x - phi (two actuators share both coordinates). Drawn in (x, phi), the
    # box |theta_i| <= 1 is the diamond |x| + |phi| <= 1 and the unit 2-ball the disc x^2 + phi^2 <= 1/2,
    # so the worst |x| (phi free) is 1 at phi = 0, and 1/sqrt(2); the same for phi
    K = np.array([[1.0, 1.0], [1.0, -1.0]])
    s = kinematic_sensitivity(K, rotation=[1], translation=[0], method=method)
    for kind in ("p", "r"):
        assert s[f"sigma_{kind}_inf_inf"] == pytest.approx(1.0, rel=1e-8)
        assert s[f"sigma_{kind}_inf_2"] == pytest.approx(1.0, rel=1e-8)
        assert s[f"sigma_{kind}_2_inf"] == pytest.approx(1 / np.sqrt(2.0), rel=1e-8)
        assert s[f"sigma_{kind}_2_2"] == pytest.approx(1 / np.sqrt(2.0), rel=1e-8)


@pytest.mark.parametrize("method", METHODS)
def test_a_rotation_actuator_that_moves_the_tool(method):
    # theta1 = x + 2 phi, theta2 = phi: the second actuator's error turns the platform and, through the
    # first chain, shifts it: x = theta1 - 2 theta2. Worst |x|: theta = (1, -1), 3; in the 2-ball,
    # the norm of the row (1, -2), sqrt 5. The rotation alone: |phi| = |theta2| <= 1.
    K = np.array([[1.0, 2.0], [0.0, 1.0]])
    s = kinematic_sensitivity(K, rotation=[1], translation=[0], method=method)
    assert s["sigma_p_inf_inf"] == pytest.approx(3.0, rel=1e-8)
    assert s["sigma_p_inf_2"] == pytest.approx(3.0, rel=1e-8)
    assert s["sigma_p_2_2"] == pytest.approx(np.sqrt(5.0), rel=1e-8)
    assert s["sigma_p_2_inf"] == pytest.approx(np.sqrt(5.0), rel=1e-8)
    for key in ("sigma_r_inf_inf", "sigma_r_inf_2", "sigma_r_2_2", "sigma_r_2_inf"):
        assert s[key] == pytest.approx(1.0, rel=1e-8)


@pytest.mark.parametrize("method", METHODS)
def test_a_planar_robot_whose_rotation_shifts_both_axes(method):
    # x = theta1 + theta3, y = theta2 + theta3, phi = theta3: the third actuator turns the platform and
    # shifts it along (1, 1). Box: the worst is theta = (1, 1, 1): (x, y) = (2, 2), so ||.||_inf = 2
    # and ||.||_2 = 2 sqrt 2. 2-ball: a row's norm, sqrt 2; sigma_max of J_p = [[1, 0, 1], [0, 1, 1]],
    # whose J_p J_p^T = [[2, 1], [1, 2]] has eigenvalues 3 and 1: sqrt 3, at theta ~ (1, 1, 2).
    J = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    s = kinematic_sensitivity(np.linalg.inv(J), rotation=[2], translation=[0, 1], method=method)
    assert s["sigma_p_inf_inf"] == pytest.approx(2.0, rel=1e-8)
    assert s["sigma_p_inf_2"] == pytest.approx(2 * np.sqrt(2.0), rel=1e-8)
    assert s["sigma_p_2_inf"] == pytest.approx(np.sqrt(2.0), rel=1e-8)
    assert s["sigma_p_2_2"] == pytest.approx(np.sqrt(3.0), rel=1e-8)
    for key in ("sigma_r_inf_inf", "sigma_r_inf_2", "sigma_r_2_2", "sigma_r_2_inf"):
        assert s[key] == pytest.approx(1.0, rel=1e-8)


def _vertices_by_hand(K):
    """Every vertex of {x : |K x| <= 1}: n constraints made active (k_i . x = +-1), solved, kept if feasible; a
    subset of rows is singular when, each row normalised, its condition number is above 1e10 (whatever the rows'
    scales).

    Written here with plain loops, apart from sensitivity.vertices, to hold it to account.
    """
    import itertools

    m, n = K.shape
    out = []
    for rows in itertools.combinations(range(m), n):
        A = K[list(rows)]
        if np.linalg.cond(A / np.linalg.norm(A, axis=1)[:, None]) > 1e10:
            continue
        for signs in itertools.product((-1.0, 1.0), repeat=n):
            x = np.linalg.solve(A, np.array(signs))
            if np.all(np.abs(K @ x) <= 1 + 1e-9):
                out.append(x)
    return np.array(out)


def _support(K, idx, u):
    """max u . x_idx over the polytope, by scipy's LP (another solver than Clarabel)."""
    from scipy.optimize import linprog

    n = K.shape[1]
    c = np.zeros(n)
    c[idx] = -u
    res = linprog(c, A_ub=np.vstack([K, -K]), b_ub=np.ones(2 * len(K)), bounds=[(None, None)] * n, method="highs")
    assert res.status == 0
    return -res.fun, res.x


@pytest.mark.parametrize("method", METHODS)
def test_redundant_inf_2_against_an_enumeration_written_here(rng, method):
    # 5 and 6 chains on 4 coordinates, and a 4-chain planar case: (inf, 2) by the hand enumeration,
    # and the support function (scipy's LP in many directions) as an independent lower bound
    for m, n, rot in ((5, 4, [3]), (6, 4, [3]), (4, 2, [1]), (4, 3, [2])):
        for _ in range(4):
            K = rng.normal(size=(m, n))
            trans = [j for j in range(n) if j not in rot]
            V = _vertices_by_hand(K)
            s = kinematic_sensitivity(K, rotation=rot, translation=trans, method=method)
            for kind, idx in (("p", trans), ("r", rot)):
                exact = np.linalg.norm(V[:, idx], axis=1).max()
                assert s[f"sigma_{kind}_inf_2"] == pytest.approx(exact, rel=1e-9)
                assert s[f"sigma_{kind}_inf_inf"] == pytest.approx(np.abs(V[:, idx]).max(), rel=1e-9)
                # the LP's optimum in the direction of the worst vertex attains it: the value is not above the truth
                best = V[np.argmax(np.linalg.norm(V[:, idx], axis=1))][idx]
                value, x = _support(K, idx, best / np.linalg.norm(best))
                assert value == pytest.approx(exact, rel=1e-7)
                dirs = rng.normal(size=(40, len(idx)))
                dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
                assert max(_support(K, idx, u)[0] for u in dirs) <= exact * (1 + 1e-9)


def test_the_candidate_vertices_are_one_of_each_pair_once(rng):
    # polytope_vertices' promise: every vertex among its candidates up to sign, one of each +-pair, each once; for a
    # square K all 2^(n-1) candidates are vertices (J s, s a sign vector with s_0 = +1), for m > n there are
    # C(m, n) 2^(n-1) candidates and the feasible ones are the hand enumeration's vertices, half of them
    import math

    from sensitivity import polytope_vertices

    for m, n in ((1, 1), (2, 2), (3, 3), (4, 4), (5, 4), (6, 4), (4, 3)):
        K = rng.normal(size=(m, n))
        X, valid = polytope_vertices(K)
        assert X.shape == ((math.comb(m, n) if m > n else 1) * 2 ** (n - 1), n) and valid.shape == X.shape[:1]
        V = _vertices_by_hand(K)
        found = X[valid]
        assert 2 * len(found) == len(V)  # the hand enumeration has both of each pair
        both = np.vstack([found, -found])
        # each hand vertex is one of the candidates, and no candidate is found twice (nor with its opposite)
        assert all(np.isclose(both, v, rtol=0, atol=1e-9).all(axis=1).sum() == 1 for v in V)
        if m == n:
            assert valid.all()
            np.testing.assert_allclose(K @ found.T, np.sign(K @ found.T), atol=1e-9)  # every row active


def test_the_enumeration_is_refused_past_its_candidates_limit():
    # C(m, n) 2^(n-1) candidates per pose: 29 x 4 (190,008) is enumerated, 30 x 4 (219,240) refused, with the count
    # in words
    from sensitivity import SensitivityError, polytope_vertices
    from sensitivity.vertices import MAX_CANDIDATES

    assert MAX_CANDIDATES == 200_000
    K = np.random.default_rng(1).normal(size=(30, 4))
    X, valid = polytope_vertices(K[:29])
    assert X.shape == (190_008, 4) and valid.any()
    with pytest.raises(SensitivityError, match=r"^vertex enumeration for m=30, n=4 needs 219,240 candidates per pose, "
                       r"more than 200,000$"):  # fmt: skip
        polytope_vertices(K)


@pytest.mark.parametrize("scale", [1e-4, 1.0, 1e4])
def test_a_redundant_K_repeated_or_scaled_has_the_polytopes_sigmas(rng, scale):
    # K x c has the polytope of K shrunk by 1 / c: every sigma divided by c; a row repeated leaves the polytope as
    # it is (its subsets with both copies are singular, and left out whatever K's scale)
    K = rng.normal(size=(5, 4))
    trans, rot = [0, 1, 2], [3]
    base = kinematic_sensitivity(K, rotation=rot, translation=trans)
    twice = np.vstack([K, K[2:3]])
    for got in (kinematic_sensitivity(K * scale, rotation=rot, translation=trans),
                kinematic_sensitivity(twice * scale, rotation=rot, translation=trans)):  # fmt: skip
        for key in ("sigma_p_inf_2", "sigma_p_inf_inf", "sigma_r_inf_2", "sigma_r_inf_inf"):
            assert got[key] == pytest.approx(base[key] / scale, rel=1e-9)


def test_each_poses_vertices_are_its_own_whatever_the_others_scale(rng):
    # a stack of one redundant K at three scales (1e-4, 1, 1e4): each pose's candidates are K's, divided by its
    # scale, and the same ones are vertices (the singular-subset test is relative to each subset's own rows)
    from sensitivity import polytope_vertices

    K = rng.normal(size=(6, 4))
    X, valid = polytope_vertices(K)
    scales = np.array([1e-4, 1.0, 1e4])
    Xs, valids = polytope_vertices(K[None] * scales[:, None, None])
    for s, Xk, vk in zip(scales, Xs, valids):
        np.testing.assert_array_equal(vk, valid)
        np.testing.assert_allclose(Xk[vk] * s, X[valid], rtol=1e-9)


def test_the_vertices_are_enumerated_in_blocks_that_hold_their_limit(rng, monkeypatch):
    # vertex_sigmas takes the poses in blocks whose candidates' K x (C(m, n) 2^(n-1) candidates of m entries) holds
    # at most BLOCK_ENTRIES entries, as many poses as that allows; blocks of one pose give the same sigmas
    from sensitivity import vertices

    Ks = rng.normal(size=(7, 6, 4))
    idx = np.array([0, 1, 2])
    whole = vertices.vertex_sigmas(Ks, idx)
    sizes = []
    real = vertices._vertices

    def recorded(K):
        sizes.append(len(K))
        return real(K)

    monkeypatch.setattr(vertices, "_vertices", recorded)
    per_pose = 15 * 8 * 6  # C(6, 4) 2^3 candidates, 6 entries each
    for limit, expected in ((3 * per_pose + 1, [3, 3, 1]), (per_pose, [1] * 7), (1, [1] * 7), (10**9, [7])):
        monkeypatch.setattr(vertices, "BLOCK_ENTRIES", limit)
        sizes.clear()
        got = vertices.vertex_sigmas(Ks, idx)
        assert sizes == expected
        np.testing.assert_allclose(got, whole, rtol=1e-14)


def test_rows_of_very_different_scales_keep_every_vertex(rng):
    # actuator errors of very different sizes scale K's rows by 1e-8 to 1e8: a subset of rows is singular or not
    # whatever its rows' scales, so the vertices are those of the hand enumeration (its subsets' rows normalised)
    from sensitivity import polytope_vertices

    for _ in range(20):
        K = rng.normal(size=(6, 4)) * 10 ** rng.uniform(-8, 8, (6, 1))
        ref = _vertices_by_hand(K)
        X, valid = polytope_vertices(K)
        found = np.vstack([X[valid], -X[valid]])
        # the same points, but for nearly coincident vertices (1e-5 apart, relatively) that one side counts once
        assert len(ref) > 0 and all(np.isclose(found, v, rtol=1e-4, atol=0).all(axis=1).any() for v in ref)
        assert all(np.isclose(ref, v, rtol=1e-4, atol=0).all(axis=1).any() for v in found)
