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
            self.vars, self.own_rows = super().ball_socps(*args)
            return self.vars, self.own_rows

        def polytope_lps(self, *args):
            self.vars, self.own_rows = super().polytope_lps(*args)
            return self.vars, self.own_rows

        def statics_lps(self, *args):
            self.vars, *rest = super().statics_lps(*args)  # s (B,): block 0 is pose 0's first axis
            self.torques, self.eq = rest[0], rest[1]  # y (B, m), the equalities' rows (B, n)
            self.args = args  # the blocks' A (B, n, m) and E (B, n) as the solver sees them
            return (self.vars, *rest)

        def solve(self):
            status, x, z = super().solve()
            _changed.stack = self  # (for a change that needs more than block 0's first variable)
            return change(status, x.copy(), z.copy(), self.vars.reshape(-1)[0])

        def block(self):
            """The indices in x of block 0's variables (its s and y for the statics)."""
            v = self.vars.reshape(len(self.vars), -1)[0]
            return np.r_[v, self.torques[0]] if hasattr(self, "torques") else v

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


def test_an_axis_no_joint_moves_is_inf_and_leaves_its_stack_whole():
    # a row of zeros (an axis along which no joint moves: K singular): any s is feasible, inf exactly, certified;
    # it is not sent to the solver, where an unbounded block would leave the whole stack (pose 1 too) without an
    # optimum
    value, ok = module._axis_lps(np.array([[[1.0, 2.0], [0.0, 0.0]], [[0.5, -4.0], [3.0, 1.0]]]))
    np.testing.assert_allclose(value, [[0.5, np.inf], [0.25, 1.0 / 3.0]], rtol=1e-7)
    np.testing.assert_array_equal(ok, [True, True])
    value, ok = module._axis_lps(np.zeros((1, 2, 3)))  # nothing to solve at all
    np.testing.assert_array_equal(value, [[np.inf, np.inf]])
    assert ok.all()


def _first_primal_off(status, x, z, first):
    x[first] *= 1 + 1e-6  # one variable of one block: its pose only
    return status, x, z


def _primal_far(status, x, z, first):
    x *= 1.5  # every point half outside its ball or box (the statics' s and y together: A y = s E still holds)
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
        (_primal_far, [False, False]),  # beyond the optimum (no gap) but outside the feasible set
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
    [
        (_first_primal_off, [False, True]),
        (_duals_off, [False, False]),
        (_duals_doubled, [True, True]),
        (_primal_far, [False, False]),
    ],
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


def _statics_by_scipy(K, effort, j):
    """max s with K^T tau = s e_j, |tau_i| <= effort_i, by scipy's LP (HiGHS)."""
    from scipy.optimize import linprog

    e = np.zeros(K.shape[1])
    e[j] = 1.0
    res = linprog(
        np.r_[np.zeros(len(K)), -1.0],
        A_eq=np.column_stack([K.T, -e]),
        b_eq=np.zeros(K.shape[1]),
        bounds=[(-t, t) for t in effort] + [(None, None)],
    )
    assert res.status == 0
    return -res.fun


SINGULAR = {
    # no joint moves with x (K's first column zero): x is free, a force along y, z or a moment about z is held
    "a zero column": np.array([[0.0, 1.0, 0.2, 0.1], [0.0, 0.3, 1.0, 0.0], [0.0, 0.0, 0.5, 1.0], [0.0, 0.2, 0.0, 0.7]]),
    # two equal rows: K^T's range misses every axis (a x e_1 + b e_2 + c e_3 ... by hand: none of e_j in it)
    "two equal rows": np.array(
        [[1.0, 0.0, 0.0, 0.1], [1.0, 0.0, 0.0, 0.1], [0.0, 1.0, 0.5, 0.0], [0.0, 0.0, 1.0, 0.2]]
    ),
}


@pytest.mark.parametrize("method", ["closed", "convex", "closed without numba"])
def test_at_a_parallel_singularity_each_axis_holds_what_the_statics_allow(method, monkeypatch):
    # no J: the force in every direction is 0, but along an axis whose unit wrench lies in K^T's range a force is
    # still held: the statics' LP (scipy's here) in both methods, in one stack with a regular pose, which keeps
    # its closed forms; an axis no joint moves has an infinite speed; no RuntimeWarning on the way
    import warnings

    from sensitivity.capability import capability

    if method == "closed without numba":  # the numpy reference's path
        monkeypatch.setattr(module._kernel_capability, "HAVE_NUMBA", False)
    regular = np.eye(4) + 0.1
    K = np.stack([SINGULAR["a zero column"], SINGULAR["two equal rows"], regular])
    effort = np.array([3.0, 1.0, 2.0, 5.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cap = capability(K, [3], [0, 1, 2], 2.0, effort, method=method.split()[0])
    assert cap.certified.all()
    J = np.linalg.inv(regular)
    assert cap.force[2] == pytest.approx(1.0 / np.linalg.norm(J[:3] / effort, axis=0).max(), rel=1e-7)
    np.testing.assert_array_equal(cap.force[:2], 0.0)  # some direction is held by no torque
    for p in range(2):
        expected = [_statics_by_scipy(K[p], effort, j) for j in range(4)]
        np.testing.assert_allclose(np.r_[cap.force_axes[p], cap.torque[p]], expected, rtol=1e-7, atol=1e-12)
    assert cap.force_axes[0, 1] > 1.0 and cap.torque[0, 0] > 1.0  # (held: not the 0 of "no J")
    np.testing.assert_array_equal(np.r_[cap.force_axes[1], cap.torque[1]], 0.0)  # exactly: nothing is held
    np.testing.assert_allclose(cap.force_axes[2], 1.0 / np.abs(J[:3] / effort).max(-1), rtol=1e-7)
    assert cap.speed_axes[0, 0] == np.inf and np.isfinite(cap.speed_axes[1:]).all()
    np.testing.assert_allclose(cap.speed_axes[0, 1:], 2.0 / np.abs(K[0, :, 1:3]).max(0), rtol=1e-7)


@pytest.mark.parametrize("method", ["closed", "convex"])
def test_a_redundant_robot_with_an_axis_no_joint_moves(method):
    # five joints, none moving with x: the speed along x is inf (reached at no joint rate), the others the
    # closed forms', the forces not computed (m > n); the numpy path, without a RuntimeWarning of its 1 / 0
    import warnings

    from sensitivity.capability import capability

    K = np.vstack([SINGULAR["a zero column"], [0.0, 0.5, 0.5, 0.5]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cap = capability(K, [3], [0, 1, 2], 2.0, 1.0, method=method)
    assert cap.speed_axes[0] == np.inf and cap.certified
    np.testing.assert_allclose(cap.speed_axes[1:], 2.0 / np.abs(K[:, 1:3]).max(0), rtol=1e-7)
    np.testing.assert_allclose(cap.rotation_speed, [2.0 / np.abs(K[:, 3]).max()], rtol=1e-7)
    assert np.isnan(cap.force)


def test_a_singular_pose_whose_statics_fail_their_certificate_has_no_axis_force(monkeypatch):
    # the closed forms' singular pose takes its axis forces from the LPs: their failed certificate leaves NaN there
    # and the pose uncertified; the speeds (K's own) stay, and a regular pose beside it is untouched
    from sensitivity.capability import capability

    K = np.stack([SINGULAR["a zero column"], np.eye(4) + 0.1])
    _changed(monkeypatch, _duals_off)
    cap = capability(K, [3], [0, 1, 2], 2.0, 1.0)
    np.testing.assert_array_equal(cap.certified, [False, True])
    assert np.isnan(cap.force_axes[0]).all() and np.isnan(cap.torque[0]).all() and cap.force[0] == 0.0
    assert np.isfinite(cap.speed_axes[0, 1:]).all() and np.isfinite(cap.force_axes[1]).all()


def test_the_statics_first_block_outside_its_box_fails_its_pose_alone(rng, monkeypatch):
    # pose 0's first block (s and y scaled 1.5 together: its equalities hold, |y| does not): that pose alone
    K, effort, _ = _statics(rng)

    def far(status, x, z, first):
        x[_changed.stack.block()] *= 1.5
        return status, x, z

    _changed(monkeypatch, far)
    _, ok = module._statics_lps(K, effort, np.arange(4), np.linalg.inv(K))
    np.testing.assert_array_equal(ok, [False, True])


def _duals_that_bound_nothing(status, x, z, first):
    """Multipliers that are not zero but bound nothing: for the axis LPs mu+ = mu- (g = 0, sum(mu) > 0), for the
    statics lambda with lambda . E = 0 (every equality's but the axis's)."""
    st = _changed.stack
    if hasattr(st, "eq"):
        z[st.eq] = (st.args[1] == 0).astype(float)
    else:
        z[:] = 1.0
    return status, x, z


@pytest.mark.parametrize("change", [_no_duals, _duals_that_bound_nothing])
@pytest.mark.parametrize("program", ["_axis_lps", "_statics_lps"])
def test_no_duals_certify_nothing_and_warn_of_nothing(rng, monkeypatch, program, change):
    # without multipliers weak duality bounds nothing (0 / 0 or x / 0 on the way): no pose is certified, and
    # numpy's RuntimeWarnings of those divisions stay inside the certificate
    import warnings

    args = (_rows(rng)[:, :2],) if program == "_axis_lps" else _statics(rng)[:2] + (np.arange(4), None)
    _changed(monkeypatch, change)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, ok = getattr(module, program)(*args)
    assert not ok.any()


def _outside_with_a_matching_dual(status, x, z, first):
    """Every block's point moved outside its feasible set while a feasible dual meets its value (so the gap
    is closed): only the infeasibility part of the certificate can fail it."""
    st = _changed.stack
    if isinstance(st.vars, np.ndarray) and st.vars.ndim == 3 and st.vars.shape[1:] == (1, 1):  # the axis LPs
        v, m = st.vars[:, 0, 0], st.own_rows.shape[-1] // 2
        s = x[v].copy()
        x[v] *= 1.5
        z[st.own_rows[:, 0, :]] += (0.25 * s / m)[:, None]  # mu+ and mu- alike: g the same, sum(mu) / g 1.5 s
    elif hasattr(st, "torques"):  # the statics: s and y together (A y = s E holds), lambda loosened to 1.5 s
        sv, A, E = x[st.vars], *st.args
        x[st.vars] *= 1.5
        x[st.torques] *= 1.5
        lam = z[st.eq]
        lam = lam / (lam * E).sum(-1, keepdims=True)
        other = (E == 0).astype(float)  # directions that keep lambda . E = 1
        lo, hi = np.zeros(len(sv)), np.full(len(sv), 1e3)
        for _ in range(200):  # bisection: |A^T (lambda + t other)|_1 = 1.5 s, rising from s at t = 0
            t = 0.5 * (lo + hi)
            b = np.abs(np.einsum("bnm,bn->bm", A, lam + t[:, None] * other)).sum(-1)
            lo, hi = np.where(b < 1.5 * sv, t, lo), np.where(b < 1.5 * sv, hi, t)
        z[st.eq] = lam + lo[:, None] * other
    else:  # the balls: u moved by half a unit orthogonally to its row (the value kept), |u| = sqrt(1.25)
        u = x[st.vars]
        w = np.cross(u, np.eye(3)[np.argmin(np.abs(u), axis=-1)])
        x[st.vars] = u + 0.5 * w / np.linalg.norm(w, axis=-1, keepdims=True)
    return status, x, z


@pytest.mark.parametrize("program", ["_ball_maxima", "_axis_lps", "_statics_lps"])
def test_a_point_outside_its_set_is_not_certified_even_with_no_gap(rng, monkeypatch, program):
    # the gap alone cannot see it (a dual meets the moved point's value): half outside the ball or box, each pose
    # fails (a certificate that let a point twice the ball's radius or the box's half-width pass would not)
    args = (_rows(rng)[:, :2],) if program != "_statics_lps" else _statics(rng)[:2] + (np.arange(4), None)
    _changed(monkeypatch, _outside_with_a_matching_dual)
    _, ok = getattr(module, program)(*args)
    np.testing.assert_array_equal(ok, [False, False])
