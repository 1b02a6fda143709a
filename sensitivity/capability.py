"""Kinetostatic capability: the tool speeds and forces bounded joint speeds and torques guarantee (docs/model.md 18).

The companions of the sensitivities.  With ``thetadot = K xdot`` and the statics of virtual work
(``tau . thetadot = w . xdot`` for every motion, so ``K^T tau = w`` and, K square, ``tau = J^T w`` with
``J = K^-1``), at a pose and with the other coordinates held still:

* ``speed``: the largest tool speed reached **in every direction** of the translation with every joint rate
  within its bound, ``min over unit u of max {s : |K_i . (s u)| <= omega_i for all i}``
  ``= 1 / max_i |K_i,t|_2 / omega_i`` (K_i,t: row i of K on the translation columns);
* ``speed_axes``: the largest along each translation axis j, ``1 / max_i |K_ij| / omega_i``;
* ``rotation_speed``: the largest about each rotation axis, the same on its column;
* ``force``: the largest tool force (no moment) held **in every direction** with every joint torque within its
  bound, ``1 / max_i |J_t,i|_2 / tau_i`` (J_t,i: column i of J on the translation rows);
* ``force_axes``, ``torque``: the largest along each translation axis and about each rotation axis.

Closed forms (:func:`capability` with ``method="closed"``), and convex programs solved with Clarabel
(``"convex"``, on the stacked path of :mod:`sensitivity.convex`): the speeds as the largest joint rate a unit
tool motion needs (an SOCP per row of K for every direction, an LP per axis), the forces as LPs on the statics
themselves, ``max s  s.t.  K^T tau = s e, |tau_i| <= tau_i,max`` (no inverse of K), and for every direction an
SOCP per column of J.  Each block is certified on its own, as the sensitivities' are.  Units are K's: a K in
rad/mm and rad/rad, joint rates in rad/s and torques in N mm give mm/s, rad/s, N and N mm.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _kernel_capability
from ._conic import Stack
from ._validate import as_jacobians, index_sets, nan_and_rank, real_array
from .convex import CERT_TOL, _rel
from .errors import SensitivityError

METHODS = ("closed", "convex")


class Capability(NamedTuple):
    """What the bounded joints guarantee at each pose, shapes (...) or (..., k) per axis, in K's units.

    NaN where K has NaN (or a convex block was not certified); at a parallel singularity (K of lower rank, no J)
    the force in every direction is 0 (some direction is held by no torque), along and about each axis the
    statics' LP's (a unit wrench in K^T's range is still held), and the speeds are K's (inf along an axis no
    joint moves).
    """

    speed: np.ndarray  # (...) in every direction of the translation
    speed_axes: np.ndarray  # (..., t) along each translation column
    rotation_speed: np.ndarray  # (..., r) about each rotation column
    force: np.ndarray  # (...) in every direction (no moment)
    force_axes: np.ndarray  # (..., t)
    torque: np.ndarray  # (..., r) about each rotation column (no force)
    certified: np.ndarray  # bool (...): every convex block passed its certificate (the closed forms: but for the
    # statics' LPs of a singular pose, which may fail theirs)


def _bounds(value, m: int, name: str) -> np.ndarray:
    """One positive bound per joint (one number is every joint's)."""
    arr = real_array(value, name, error=SensitivityError)
    arr = np.broadcast_to(arr, (m,)) if arr.ndim == 0 else arr
    if arr.shape != (m,) or not (np.isfinite(arr).all() and (arr > 0).all()):
        raise SensitivityError(f"`{name}` must be one positive number or one per row of K ({m}); got {value!r}")
    return np.asarray(arr, dtype=float)


def capability(K, rotation, translation, max_rate, max_effort, method: str = "closed") -> Capability:
    """The tool speeds and forces guaranteed by joint rates within ``max_rate`` and torques within ``max_effort``.

    Parameters
    ----------
    K : array_like, shape (..., m, n), ``thetadot = K xdot`` (square for the forces: m > n gives NaN forces)
    rotation, translation : lists of K's rotational / translational column indices
    max_rate : float or (m,): each joint's largest rate (rad/s)
    max_effort : float or (m,): each joint's largest torque (in the units of the platform's effort times rad)
    method : {"closed", "convex"}

    Returns
    -------
    Capability
    """
    K = as_jacobians(K)
    rot, trans = index_sets(K.shape[-1], rotation, translation)
    if len(trans) == 0:
        raise SensitivityError("`translation` must name at least one column of K (the tool's speed is along it)")
    m, n = K.shape[-2:]
    rate = _bounds(max_rate, m, "max_rate")
    effort = _bounds(max_effort, m, "max_effort")
    if method not in METHODS:
        raise SensitivityError(f"`method` must be one of {METHODS}; got {method!r}")
    batch = K.shape[:-2]
    Kf = K.reshape((-1, m, n))
    if method == "convex":
        out = _convex(Kf, rot, trans, rate, effort)
    elif _kernel_capability.HAVE_NUMBA and m == n:
        out = _held_at_singularities(Kf, rot, trans, effort, _compiled(Kf, rot, trans, rate, effort))
    else:
        out = _held_at_singularities(Kf, rot, trans, effort, closed_numpy(Kf, rot, trans, rate, effort))
    return Capability(*(a.reshape(batch + a.shape[1:]) for a in out))


def _held_at_singularities(Kf, rot, trans, effort, out) -> tuple:
    """The closed forms' ``out`` with, at each parallel singularity (square K without J: the force in every
    direction 0), the force along each axis and the torque about each from the statics' LPs, which need no J: a
    unit wrench e_j in K^T's range is still held (0 only outside it).  Such a pose is certified by its LPs, and
    where they fail it has no axis force or torque."""
    speed, speed_axes, rotation_speed, force, force_axes, torque, certified = out
    N, m, n = Kf.shape
    at = np.flatnonzero(force == 0.0) if m == n else np.zeros(0, dtype=int)
    if len(at):
        lp, ok = _statics_lps(Kf[at], effort, np.concatenate([trans, rot]))
        lp[~ok] = np.nan
        force_axes[at], torque[at] = lp[:, : len(trans)], lp[:, len(trans) :]
        certified = certified & ~np.isin(np.arange(N), at[~ok])
    return speed, speed_axes, rotation_speed, force, force_axes, torque, certified


def _compiled(Kf, rot, trans, rate, effort) -> tuple:
    """The closed forms through the compiled kernel (square K)."""
    N = len(Kf)
    speed, force = np.empty(N), np.empty(N)
    speed_axes, force_axes = np.empty((N, len(trans))), np.empty((N, len(trans)))
    rotation_speed, torque = np.empty((N, len(rot))), np.empty((N, len(rot)))
    outs = (speed, speed_axes, rotation_speed, force, force_axes, torque)
    _kernel_capability.capability_kernel(np.ascontiguousarray(Kf), trans, rot, rate, effort, *outs)
    return (*outs, ~np.isnan(speed))


def _inverse(Kf):
    """J = K^-1 of square K (N, n, n) where K has full rank by the engine's test; NaN input and lost rank marked."""
    nan, singular, Kc = nan_and_rank(Kf)
    N, m, n = Kf.shape
    J = np.full((N, n, m), np.nan)  # NaN for a redundant K (m > n): its statics have no single J
    ok = ~nan & ~singular
    if m == n and ok.any():
        J[ok] = np.linalg.inv(Kc[ok])
    return J, nan, singular & (m == n)


def closed_numpy(Kf, rot, trans, rate, effort) -> tuple:
    """The closed forms in batched numpy (the reference; a redundant K's too): Kf (N, m, n), the bounds (m,)."""
    Kd = Kf / rate[:, None]  # row i of K per joint i's rate bound
    with np.errstate(divide="ignore"):  # (an axis no joint moves: inf, reached at no joint rate)
        speed = 1.0 / np.linalg.norm(Kd[:, :, trans], axis=-1).max(-1)
        speed_axes = 1.0 / np.abs(Kd[:, :, trans]).max(-2)
        rotation_speed = 1.0 / np.abs(Kd[:, :, rot]).max(-2)
    J, nan, singular = _inverse(Kf)
    Jd = J / effort[None, None, :]  # column i of J per joint i's torque bound
    with np.errstate(divide="ignore"):
        force = 1.0 / np.linalg.norm(Jd[:, trans, :], axis=-2).max(-1)
        force_axes = 1.0 / np.abs(Jd[:, trans, :]).max(-1)
        torque = 1.0 / np.abs(Jd[:, rot, :]).max(-1)
    # no inverse at a parallel singularity: some direction is held by no torque at all
    forces = [_where(nan, np.nan, _where(singular, 0.0, f)) for f in (force, force_axes, torque)]
    speeds = [_where(nan, np.nan, v) for v in (speed, speed_axes, rotation_speed)]
    return (*speeds, *forces, ~nan)


def _where(mask, fill, values):
    """``values`` (N, ...) with ``fill`` at the poses of ``mask`` (N,)."""
    return np.where(mask.reshape(mask.shape + (1,) * (values.ndim - 1)), fill, values)


def _convex(Kf, rot, trans, rate, effort) -> tuple:
    """The convex programs, stacked over the poses (NaN input skipped) and certified block by block."""
    N, m, n = Kf.shape
    J, nan, singular = _inverse(Kf)
    good = ~nan
    t, r = len(trans), len(rot)
    speed, force = np.full(N, np.nan), np.full(N, np.nan)
    speed_axes, force_axes = np.full((N, t), np.nan), np.full((N, t), np.nan)
    rotation_speed, torque = np.full((N, r), np.nan), np.full((N, r), np.nan)
    certified = np.zeros(N, dtype=bool)
    idx = np.flatnonzero(good)
    if len(idx):
        Kd = Kf[idx] / rate[:, None]
        passed = np.ones(len(idx), dtype=bool)
        # the largest joint rate a unit tool speed needs: per row, max K_i,t . u over |u|_2 <= 1 (an SOCP)
        need, ok = _ball_maxima(Kd[:, :, trans])
        speed[idx], passed = 1.0 / need.max(-1), passed & ok
        # along (about) each axis j: max s with |K_ij s| <= 1 (an LP)
        cols = np.concatenate([trans, rot])
        lp, ok = _axis_lps(np.swapaxes(Kd[:, :, cols], -1, -2))
        speed_axes[idx], rotation_speed[idx], passed = lp[:, :t], lp[:, t:], passed & ok
        if m == n:
            # the statics without an inverse: max s with K^T tau = s e_j, |tau_i| <= tau_i,max (an LP per axis)
            lp, ok = _statics_lps(Kf[idx], effort, cols, J[idx])
            force_axes[idx], torque[idx], passed = lp[:, :t], lp[:, t:], passed & ok
            # every direction: per column i of J, max J_t,i . u / tau_i over |u|_2 <= 1 (an SOCP)
            regular = ~singular[idx]
            fneed = np.zeros((len(idx), m))
            if regular.any():
                Jd = J[idx][regular] / effort[None, None, :]
                fneed[regular], ok = _ball_maxima(np.swapaxes(Jd[:, trans, :], -1, -2))
                passed[regular] &= ok
            with np.errstate(divide="ignore"):
                force[idx] = np.where(regular, 1.0 / fneed.max(-1), 0.0)
        certified[idx] = passed
        bad = idx[~passed]  # a block that failed its certificate gives no number
        for arr in (speed, force, speed_axes, force_axes, rotation_speed, torque):
            arr[bad] = np.nan
    return speed, speed_axes, rotation_speed, force, force_axes, torque, certified


def _ball_maxima(C):
    """max C_p . u over |u|_2 <= 1 for each pose and row p of C (N, P, d), by SOCPs stacked: (values (N, P), passed).

    Each block is solved on C_p / c_p, c_p = sum |C_p| (its value then in [1/sqrt(d), 1]: the blocks of one
    stack of one scale, as the sensitivities' are), and certified there.
    """
    N, P, d = C.shape
    c = np.abs(C).sum(-1, keepdims=True)
    c = np.where(c > 0, c, 1.0)
    Cs = C / c
    stack = Stack()
    x, rows = stack.ball_socps(np.broadcast_to(np.eye(d), (N, d, d)), Cs)
    status, sol, z = stack.solve()
    u = sol[x]  # (N, P, d)
    value = np.einsum("npd,npd->np", Cs, u)
    # (how far u is outside the ball: inside is feasible, e.g. anywhere for a zero row, a joint that no translation
    # moves; the gap bounds how far below the optimum it is)
    infeas = np.maximum(np.linalg.norm(u, axis=-1) - 1.0, 0.0)
    gap = z[rows][..., 0] - value  # the dual's objective minus the primal's
    ok = (status == "Solved") & ((_rel(infeas, value) <= CERT_TOL) & (_rel(gap, value) <= CERT_TOL)).all(-1)
    return value * c[..., 0], ok


def _axis_lps(A):
    """max s with -1 <= A_j s <= 1 for each pose and row j of A (N, k, m): (values (N, k), passed).

    Solved as max s' with |(A_j / c_j) s'| <= 1, c_j = sum |A_j| (s' = c_j s in [1, m]), and certified there by
    weak duality, whatever the solver's status: for multipliers mu+, mu- >= 0 of the rows a_i s <= 1 and
    -a_i s <= 1 with g = sum (mu+_i - mu-_i) a_i > 0, s = s g / g <= sum (mu+_i + mu-_i) / g for every feasible s.
    A row of zeros (an axis no joint moves) bounds nothing: its value is inf, exactly, and it is not sent to the
    solver (an unbounded block would leave its whole stack without an optimum).
    """
    N, k, m = A.shape
    c = np.abs(A).sum(-1)  # (N, k)
    bounded = c > 0
    values = np.full((N, k), np.inf)
    passed = np.ones((N, k), dtype=bool)
    if bounded.any():
        As = A[bounded] / c[bounded][:, None]  # (B, m)
        B = len(As)
        stack = Stack()
        x, rows = stack.polytope_lps(As[:, :, None], np.ones((B, 1, 1)))
        status, sol, z = stack.solve()
        s = sol[x][:, 0, 0]
        infeas = np.maximum(np.abs(As * s[:, None]).max(-1) - 1.0, 0.0)  # (outside the box only, as for the balls)
        mu = np.maximum(z[rows][:, 0], 0.0)  # (B, 2m): the rows +a_i, then -a_i
        g = ((mu[:, :m] - mu[:, m:]) * As).sum(-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where(g > 0, mu.sum(-1) / g, np.inf)
        values[bounded] = s / c[bounded]
        passed[bounded] = np.isfinite(s) & (_rel(infeas, s) <= CERT_TOL) & (_rel(bound - s, s) <= CERT_TOL)
    return values, passed.all(-1)


def _statics_lps(Kf, effort, cols, J=None):
    """max s with K^T tau = s e_j and |tau_i| <= effort_i, for each pose and axis j of ``cols``: (values, passed).

    tau = diag(effort) y with |y_i| <= 1, and s = c s' with c the closed form's value from ``J`` (N, n, m) where it
    is finite, else sum_i |(K^T diag(effort))_ji| (an upper bound, loose near a singularity): every block is then
    of order 1 (the scale only sets the solver's units: the answer and its certificate do not rest on J), and
    certified there by weak duality, whatever the solver's status (a
    pose where two joints bind at once is degenerate, and Clarabel may end it "AlmostSolved"): for any lambda with
    lambda . E = 1, s' = lambda . (A y) = (A^T lambda) . y <= sum_i |(A^T lambda)_i|, taken from the equalities'
    multipliers.
    """
    N, m, n = Kf.shape
    k = len(cols)
    A = np.repeat(np.swapaxes(Kf, -1, -2) * effort[None, None, :], k, axis=0)  # (N k, n, m)
    axis = np.tile(cols, N)
    c = np.abs(A[np.arange(N * k), axis, :]).sum(-1)
    if J is not None:
        with np.errstate(divide="ignore"):
            guess = 1.0 / np.abs(J[:, cols, :] / effort).max(-1).reshape(-1)
        c = np.where(np.isfinite(guess) & (guess > 0), guess, c)
    c = np.where(c > 0, c, 1.0)
    E = np.zeros((N * k, n))
    E[np.arange(N * k), axis] = c
    # each equality divided by its row's size (rows of A y = s' E of one scale; the solution is the same)
    rs = np.abs(A).sum(-1) + np.abs(E)
    rs = np.where(rs > 0, rs, 1.0)
    A, E = A / rs[..., None], E / rs
    stack = Stack()
    s, y, eq, _ = stack.statics_lps(A, E)
    _, sol, z = stack.solve()
    sv, yv = sol[s], sol[y]
    residual = np.abs(np.einsum("bnm,bm->bn", A, yv) - sv[:, None] * E).max(-1)
    infeas = np.maximum(np.abs(yv).max(-1) - 1.0, residual)
    lam = z[eq]  # (N k, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = lam / (lam * E).sum(-1, keepdims=True)
        bound = np.abs(np.einsum("bnm,bn->bm", A, lam)).sum(-1)
    ok = np.isfinite(sv) & np.isfinite(bound) & (_rel(infeas, sv) <= CERT_TOL) & (_rel(bound - sv, sv) <= CERT_TOL)
    # s = 0 (tau = 0) is always feasible: a value the certificate cannot tell from it is 0, no wrench held
    sv = np.where(sv < CERT_TOL, 0.0, sv)
    return (sv * c).reshape(N, k), ok.reshape(N, k).all(-1)
