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
