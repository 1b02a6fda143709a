"""Bad input, singular K and solver failures: clear errors or flagged values, never garbage."""

import numpy as np
import pytest
from helpers import random_K, starve_clarabel

from sensitivity import (
    RankDeficientError,
    SensitivityError,
    condition_number,
    convex,
    dexterity,
    kinematic_sensitivity,
    kinetostatic_indices,
    manipulability,
    polytope_vertices,
    support_lower_bound,
    svd_approximations,
)
from workspace.filters.classify import classify


@pytest.mark.parametrize(
    "K, rot, trans, message",
    [
        (np.ones(4), [3], [0, 1, 2], "shape"),
        (np.ones((3, 4)), [3], [0, 1, 2], "at least as many rows"),
        (np.eye(4), [2], [0, 1, 2], "must not share"),
        (np.eye(4), [3], [0, 1], "every one of the 4 columns"),
        (np.eye(4), [4], [0, 1, 2], "in 0..3"),
        (np.eye(4), [3.5], [0, 1, 2], "integer"),
        (np.full((4, 4), np.inf), [3], [0, 1, 2], "infinite"),
        ([["a"] * 4] * 4, [3], [0, 1, 2], "numbers"),
    ],
)
def test_bad_input_messages(K, rot, trans, message):
    with pytest.raises(SensitivityError, match=message):
        kinematic_sensitivity(K, rot, trans)


def test_bad_method():
    with pytest.raises(ValueError, match="method"):
        kinematic_sensitivity(np.eye(4), [3], [0, 1, 2], method="svd")
    with pytest.raises(ValueError, match="length"):
        dexterity(np.eye(4), [3], length=0.0)


def _singular_batch(rng):
    K = random_K(rng, (5,), 4, 4)
    K[2, :, 3] = K[2, :, 0] * 7.0  # column 3 a multiple of column 0
    K[4] = np.nan
    return K


@pytest.mark.parametrize("method", ["closed", "convex"])
def test_singular_K_raises_or_is_flagged(rng, method):
    K = _singular_batch(rng)
    with pytest.raises(RankDeficientError, match=r"batch index \(2,\)"):
        kinematic_sensitivity(K, [3], [0, 1, 2], method=method)
    s = kinematic_sensitivity(K, [3], [0, 1, 2], method=method, on_singular="inf")
    assert s.status.tolist() == ["ok", "ok", "singular", "ok", "nan_input"]
    for key in s:
        assert np.isinf(s[key][2]) and np.isnan(s[key][4]) and np.isfinite(s[key][[0, 1, 3]]).all()
    assert np.isinf(manipulability(K)[2]) and dexterity(K, [3], 150.0)[2] == 0.0
    assert np.isnan(manipulability(K)[4])
    approx = svd_approximations(K, [3], [0, 1, 2])
    assert all(np.isinf(v[2]) and np.isnan(v[4]) for v in approx.values())


def test_noise_column_counts_as_zero():
    # a rotation column of pure rounding noise must not be equilibrated into a
    # "well-conditioned" K (regression: the delta = 0 robot's central pose)
    K = np.array(
        [
            [-1.6e-3, 0, 2.2e-3, 1e-33],
            [0, -1.6e-3, 2.2e-3, -2e-33],
            [1.6e-3, 0, 2.2e-3, 3e-33],
            [0, 1.6e-3, 2.2e-3, 0.0],
        ]
    )
    s = kinematic_sensitivity(K, [3], [0, 1, 2], on_singular="inf")
    assert s.status == "singular"


def test_solver_failure_is_flagged_not_reported(rng, monkeypatch):
    starve_clarabel(monkeypatch)  # no program can finish: every pose is a solver failure
    s = kinematic_sensitivity(random_K(rng, (4,), 4, 4), [3], [0, 1, 2], method="convex")
    assert all(st.startswith("solver:") for st in s.status)
    for key in ("sigma_p_2_2", "sigma_p_2_inf", "sigma_p_inf_inf", "sigma_r_inf_inf"):
        assert np.isnan(s[key]).all()


def test_stacked_blocks_that_fail_their_certificate_are_solved_alone(robot, monkeypatch):
    # regression: a stack of 64 poses ended "Solved" while 27 of its blocks had gaps
    # above CERT_TOL (the stopping rule bounds their sum); those poses are re-solved
    real = convex._stack_lp_socp
    calls = []

    def flaky(Ks):
        sol = real(Ks)
        calls.append(len(Ks))
        if len(Ks) > 1:
            passed = sol.passed.copy()
            passed[::2] = False  # pretend every other block missed its certificate
            sol = sol._replace(passed=passed)
        return sol

    monkeypatch.setattr(convex, "_stack_lp_socp", flaky)
    K = robot.inverse_jacobian([[0, 0, 850, 0], [50, 20, 800, 0.3], [-80, 40, 900, -0.2], [10, 10, 700, 0.1]])
    s = kinematic_sensitivity(K, [3], [0, 1, 2], method="convex")
    assert calls == [4, 1, 1]  # the stack, then poses 0 and 2 alone
    assert (s.status == "ok").all()
    ref = kinematic_sensitivity(K, [3], [0, 1, 2])
    for key in s:
        np.testing.assert_allclose(s[key], ref[key], rtol=1e-7)


ROT, TRANS = [3], [0, 1, 2]
#: every public function of the engine, called with K and otherwise good arguments
PUBLIC = {
    "kinematic_sensitivity": lambda K: kinematic_sensitivity(K, ROT, TRANS),
    "kinetostatic_indices": lambda K: kinetostatic_indices(K, ROT, TRANS, 150.0),
    "manipulability": manipulability,
    "condition_number": lambda K: condition_number(K, ROT, 150.0),
    "dexterity": lambda K: dexterity(K, ROT, 150.0),
    "svd_approximations": lambda K: svd_approximations(K, ROT, TRANS),
    "polytope_vertices": polytope_vertices,
    "support_lower_bound": lambda K: support_lower_bound(K, TRANS, np.eye(3)),
}


@pytest.mark.parametrize("name", sorted(PUBLIC))
@pytest.mark.parametrize(
    "K, message",
    [
        (np.diag([1.0, 2.0, 3.0, np.inf]), "infinite"),
        (np.eye(4) * (1 + 1j), "complex"),
        (np.eye(4, dtype=bool), "booleans"),
        ([["a"] * 4] * 4, "numbers"),
        (np.ones(4), "shape"),
    ],
)
def test_every_public_function_refuses_bad_K(name, K, message):
    with pytest.raises(SensitivityError, match=message):
        PUBLIC[name](K)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: kinematic_sensitivity(np.eye(4), [True], TRANS), "integer column indices"),
        (lambda: kinematic_sensitivity(np.eye(4), "3", TRANS), "integer column indices"),
        (lambda: kinematic_sensitivity(np.eye(4), [3.0], TRANS), "integer column indices"),
        (lambda: kinematic_sensitivity(np.eye(4), ROT, TRANS, method="svd"), "`method`"),
        (lambda: kinematic_sensitivity(np.eye(4), ROT, TRANS, on_singular="nan"), "`on_singular`"),
        (lambda: kinetostatic_indices(np.eye(4), ROT, TRANS, 150.0, unscaled="yes"), "`unscaled`"),
        (lambda: dexterity(np.eye(4), ROT, length="a"), "`length`"),
        (lambda: dexterity(np.eye(4), ROT, length=True), "`length`"),
        (lambda: condition_number(np.eye(4), [9], 1.0), "0..3"),
        (lambda: support_lower_bound(np.eye(4), [7], np.eye(1)), "in 0..3"),
        (lambda: support_lower_bound(np.eye(4), TRANS, np.ones((2, 3))), "unit vectors"),
        (lambda: support_lower_bound(np.eye(4), TRANS, np.eye(2)), "shape"),
    ],
)
def test_bad_arguments_are_named(call, message):
    with pytest.raises(SensitivityError, match=message):
        call()


def test_singular_K_has_no_polytope():
    K = np.eye(4)
    K[:, 3] = K[:, 0]
    for call in (polytope_vertices, lambda K: support_lower_bound(K, TRANS, np.eye(3))):
        with pytest.raises(RankDeficientError, match="full column rank"):
            call(K)
    with pytest.raises(RankDeficientError) as err:
        polytope_vertices(K)
    assert str(err.value) == "`K` is not of full column rank: its polytope {x : ||K x||_inf <= 1} is unbounded"


def test_robot_indices_refuse_an_unknown_method(robot):
    with pytest.raises(ValueError, match="`method`"):
        robot.indices([0, 0, 850, 0], method="svd")
    with pytest.raises(ValueError, match="`collision_method`"):
        classify(robot, [0, 0, 850, 0], collision_method="fast")
