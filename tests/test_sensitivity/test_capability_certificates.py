"""The capability's convex programs and their certificates (sensitivity.capability): the values of the SOCPs and LPs
against their closed answers on rows of very different scales, and each certificate against solutions changed
after the solver (a primal a little off, a dual a little off, a dual scaled, no dual at all)."""

import numpy as np
import pytest

from sensitivity import capability as module
from sensitivity._conic import Stack


def _changed(monkeypatch, change):
    """The capability's programs solved as usual, then their solution (status, x, z) changed by
    ``change(status, x, z, first)``, ``first`` the index in x of pose 0's first variable."""

    class Changed(Stack):
        def ball_socps(self, *args):
            self.vars, rows = super().ball_socps(*args)
            return self.vars, rows

        def polytope_lps(self, *args):
            self.vars, rows = super().polytope_lps(*args)
            return self.vars, rows

        def statics_lps(self, *args):
            self.vars, *rest = super().statics_lps(*args)  # s (B,): block 0 is pose 0's first axis
            return (self.vars, *rest)

        def solve(self):
            status, x, z = super().solve()
            return change(status, x.copy(), z.copy(), self.vars.reshape(-1)[0])

    monkeypatch.setattr(module, "Stack", Changed)


def _rows(rng):
    """Two poses of three rows in 3-D: pose 0's rows of scales 1, 1e-9 and 0 (a joint that no translation moves),
    pose 1's of scales 1e3, 1 and 1e-3."""
    C = rng.normal(size=(2, 3, 3))
    C[0] *= np.array([1.0, 1e-9, 0.0])[:, None]
    C[1] *= np.array([1e3, 1.0, 1e-3])[:, None]
    return C


def test_the_ball_maxima_are_the_rows_norms_at_every_scale(rng):
    # max C_p . u over the unit ball is |C_p|: each row solved at its own scale, a zero row's maximum 0
    C = _rows(rng)
    value, ok = module._ball_maxima(C)
    np.testing.assert_allclose(value, np.linalg.norm(C, axis=-1), rtol=1e-7, atol=0)
    assert ok.dtype == bool and ok.all()


def test_the_axis_lps_are_one_over_the_largest_entry_at_every_scale(rng):
    # max s with |A_j s| <= 1 entry by entry is 1 / max |A_j|: each row at its own scale
    A = _rows(rng)[:, :2]  # (no zero row: that LP is unbounded)
    value, ok = module._axis_lps(A)
    np.testing.assert_allclose(value, 1.0 / np.abs(A).max(-1), rtol=1e-7, atol=0)
    assert ok.all()


def test_an_unbounded_axis_lp_is_not_certified():
    # a row of zeros (an axis along which no joint moves: K singular): any s is feasible, so no number, and no
    # exception (an unbounded block leaves its whole stack without an optimum: alone here)
    value, ok = module._axis_lps(np.array([[[1.0, 2.0], [0.0, 0.0]]]))
    np.testing.assert_array_equal(ok, [False])


def _first_primal_off(status, x, z, first):
    x[first] *= 1 + 1e-6  # one variable of one block: its pose only
    return status, x, z


def _duals_off(status, x, z, first):
    return status, x, z + 1e-6


def _duals_doubled(status, x, z, first):
    return status, x, 2.0 * z


def _no_duals(status, x, z, first):
    return status, x, np.zeros_like(z)


@pytest.mark.parametrize(
    "change, expected",
    [
        (_first_primal_off, [False, True]),  # one pose's point off the ball, or off its LP's optimum: that pose
        (_duals_off, [False, False]),  # the duality gap opens everywhere
    ],
)
@pytest.mark.parametrize("program", ["_ball_maxima", "_axis_lps"])
def test_a_solution_a_little_off_is_not_certified(rng, monkeypatch, change, expected, program):
    C = _rows(rng)[:, :2]
    _changed(monkeypatch, change)
    _, ok = getattr(module, program)(C)
    np.testing.assert_array_equal(ok, expected)


def test_the_lps_certificate_holds_for_any_multiples_of_its_duals_and_needs_them(rng, monkeypatch):
    # weak duality's bound sum(mu) / g is the same for mu scaled: doubled duals still certify; without duals
    # (g = 0) nothing is bounded, so nothing is certified
    A = _rows(rng)[:, :2]
    _changed(monkeypatch, _duals_doubled)
    value, ok = module._axis_lps(A)
    assert ok.all()
    np.testing.assert_allclose(value, 1.0 / np.abs(A).max(-1), rtol=1e-7, atol=0)
    _changed(monkeypatch, _no_duals)
    _, ok = module._axis_lps(A)
    assert not ok.any()


def _statics(rng):
    """Two poses' K (4 x 4) and torque bounds, the closed forms' force along each axis of ``cols`` (N, 4)."""
    from helpers import random_K

    K = random_K(rng, (2,), 4, 4, cond=20.0)
    effort = np.array([1.0, 3.0, 10.0, 30.0])
    J = np.linalg.inv(K)
    return K, effort, 1.0 / np.abs(J / effort).max(-1)


@pytest.mark.parametrize("with_J", [True, False])
def test_the_statics_lps_are_the_closed_forms_force_along_each_axis(rng, with_J):
    # max s with K^T tau = s e_j, |tau_i| <= effort_i is 1 / max_i |J_ji| / effort_i; with J given only for the
    # scale, or without it (a looser scale): the same answer
    K, effort, expected = _statics(rng)
    cols = np.arange(4)
    value, ok = module._statics_lps(K, effort, cols, np.linalg.inv(K) if with_J else None)
    np.testing.assert_allclose(value, expected, rtol=1e-7)
    assert ok.all()


@pytest.mark.parametrize(
    "change, expected",
    [(_first_primal_off, [False, True]), (_duals_off, [False, False]), (_duals_doubled, [True, True])],
)
def test_the_statics_certificate(rng, monkeypatch, change, expected):
    # pose 0's first value a little off: that pose alone is not certified; the duals a little off: none is; the
    # duals doubled: the bound lambda / (lambda . E) is the same, so both still are
    K, effort, values = _statics(rng)
    _changed(monkeypatch, change)
    got, ok = module._statics_lps(K, effort, np.arange(4), np.linalg.inv(K))
    np.testing.assert_array_equal(ok, expected)
    if all(expected):
        np.testing.assert_allclose(got, values, rtol=1e-7)


def test_an_axis_no_torque_reaches_holds_no_force():
    # K's first column zero (no joint moves with x, so K^T tau has no x part): a force along x is held by no
    # torque, max s = 0, certified; the other axes as the closed forms of K without that column give them
    K = np.array([[0.0, 1.0, 0.2, 0.1], [0.0, 0.3, 1.0, 0.0], [0.0, 0.0, 0.5, 1.0], [0.0, 0.2, 0.0, 0.7]])
    value, ok = module._statics_lps(K[None], np.ones(4), np.arange(4), None)
    assert ok.all() and abs(value[0, 0]) < 1e-12
    # along y, z, alpha: the LP max s, K^T tau = s e_j, |tau| <= 1 over the three equations that bind (scipy's)
    from scipy.optimize import linprog

    for j in (1, 2, 3):
        e = np.zeros(4)
        e[j] = 1.0
        A_eq = np.column_stack([K.T, -e])  # K^T tau - s e_j = 0
        res = linprog(np.r_[np.zeros(4), -1.0], A_eq=A_eq, b_eq=np.zeros(4), bounds=[(-1, 1)] * 4 + [(None, None)])
        assert res.status == 0 and value[0, j] == pytest.approx(-res.fun, rel=1e-7)
