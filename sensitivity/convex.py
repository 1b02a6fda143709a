"""Exact convex formulations of the sensitivities, solved with Clarabel.

The formulations of docs/model.md, on the block-scaled ``Ks = K diag(d)`` (``x = d y``):

* (inf, inf): an LP per coordinate j, ``max y_j  s.t.  -1 <= Ks y <= 1``;
* (2, inf): an SOCP per coordinate j, ``max y_j  s.t.  ||Ks y||_2 <= 1``;
* (2, 2): an SDP per kind, ``min t  s.t.  [[Ks^T Ks, E], [E^T, t I]] >= 0``,
  whose optimum is sigma^2.  By the Schur complement lemma (``Ks^T Ks`` is
  positive definite) this LMI holds iff ``t Ks^T Ks - E E^T >= 0``, and again
  (on the other coordinates' block) iff ``t S - I >= 0`` with S the Schur
  complement of the other coordinates in ``Ks^T Ks``: what we hand to Clarabel
  is a k x k cone (k = 3 for the 3T1R translation) instead of
  (n + k) x (n + k), with none of the stalls we saw with the larger form
  (:func:`_sdp_data`).  For a single coordinate (the 3T1R rotation) f = 2
  and f = inf coincide, so (2, 2) is the SOCP's value and (inf, 2) the LP's;
* (inf, 2) is not convex: exact by vertex enumeration (:mod:`.vertices`); the
  LPs of the support function in many directions
  (:func:`support_lower_bound`) give a lower bound that approaches it.

Speed: no modelling layer to compile.  The LPs of many poses are stacked into
one sparse block-diagonal conic program (the optimum of independent problems
summed is each one's optimum), their SOCPs into another, and each is handed to
Clarabel directly.  So are the SDPs, 16 poses per stack, each block normalised to
order 1 first: the stack's stopping rule bounds the sum of the blocks' gaps,
and only blocks of one scale make that bound each one's (measured: per-block
errors of 1e-6 under a "Solved" status without it, 1e-10 with it).
Honesty: after the solve each block is checked on its own (its primal
feasibility and its duality gap, from Clarabel's primal ``x`` and dual ``z``);
a pose whose blocks do not all pass, or whose solve did not end ``Solved``, is
flagged and its values are NaN.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._conic import SQRT2, Stack, svec_order
from ._validate import as_jacobians, block_scaling, column_list, nan_and_rank, power_scaled, real_array
from .errors import RankDeficientError, SensitivityError
from .result import status_from_masks
from .vertices import vertex_sigmas

#: Poses per stacked Clarabel problem: large enough to amortise the solver's
#: set-up, small enough that one hard pose does not slow many others.
CHUNK = 16

#: Poses per stacked SDP problem (measured on the paper's robot: 16 is the fastest of
#: 16, 64, 128 and 512, about 4,400 SDPs per second against 2,100 one at a time).
SDP_CHUNK = 16

#: A block passes its certificate when its duality gap and its primal
#: infeasibility are below this, relative to max(1, |value|).
CERT_TOL = 1e-8


def _rel(err, value):
    return np.abs(err) / np.maximum(1.0, np.abs(value))


class StackSolution(NamedTuple):
    """The LPs and SOCPs of a chunk of poses, solved in two stacked problems (one of each kind)."""

    lp: np.ndarray  # (N, n) optimal y_j of each coordinate's LP
    socp: np.ndarray  # (N, n) optimal y_j of each coordinate's SOCP
    Y: np.ndarray  # (N, n, n) the SOCP maximisers as columns (the SDP's basis)
    Y_lp: np.ndarray  # (N, n, n) the LP maximisers as columns
    passed: np.ndarray  # bool (N,), every block of the pose passed its certificate
    status: str  # Clarabel's status for the stacks ("Solved" only if both ended so)

    def take(self, keep) -> StackSolution:
        """The poses ``keep`` (a mask or index array) of the chunk."""
        return StackSolution(
            self.lp[keep], self.socp[keep], self.Y[keep], self.Y_lp[keep], self.passed[keep], self.status
        )


def _stack_lp_socp(Ks) -> StackSolution:
    """Solve every coordinate's LP and SOCP for a chunk of poses (N, m, n), stacked (a stack of each)."""
    N, m, n = Ks.shape
    eye = np.broadcast_to(np.eye(n), (N, n, n))
    # the LPs and the SOCPs in two stacks: each stack takes as many interior-point iterations
    # as its hardest block, and the LPs need fewer than the SOCPs (measured: 6% faster in all)
    lps, socps = Stack(), Stack()
    x_lp, r_lp = lps.polytope_lps(Ks, eye)
    x_so, r_so = socps.ball_socps(Ks, eye)
    status, x, z = lps.solve()
    status_so, x_s, z_s = socps.solve()
    status = status if status != "Solved" else status_so
    diag = np.arange(n)
    passed = np.ones(N, dtype=bool)

    y = x[x_lp]  # (N, n, n): the solution of LP j is y[:, j, :]
    y_lp = np.swapaxes(y, -1, -2)
    lp = y[:, diag, diag]
    infeas = np.abs(np.einsum("kri,kji->kjr", Ks, y)).max(-1) - 1.0
    gap = z[r_lp].sum(-1) - lp  # dual objective minus primal, per block
    passed &= ((_rel(infeas, lp) <= CERT_TOL) & (_rel(gap, lp) <= CERT_TOL)).all(-1)

    y = x_s[x_so]
    so = y[:, diag, diag]
    infeas = np.linalg.norm(np.einsum("kri,kji->kjr", Ks, y), axis=-1) - 1.0
    gap = z_s[r_so][..., 0] - so
    passed &= ((_rel(infeas, so) <= CERT_TOL) & (_rel(gap, so) <= CERT_TOL)).all(-1)
    return StackSolution(lp, so, np.swapaxes(y, -1, -2), y_lp, passed, status)


class SDPSolution(NamedTuple):
    """The (2, 2) SDP of one pose."""

    t: float  # the optimum, sigma^2 in the scaled units
    x: np.ndarray  # (n,) a maximiser in the scaled coordinates (from the dual matrix), up to its length
    passed: bool  # primal and dual feasible, gap within CERT_TOL
    status: str  # Clarabel's status


def _sdp_one(Ks1, idx, Y) -> SDPSolution:
    """Solve the (2, 2) SDP of one pose (the program of :func:`_sdp_data`).

    Parameters
    ----------
    Ks1 : (m, n) block-scaled K of the pose
    idx : coordinates of the kind
    Y : (n, n) SOCP maximisers as columns
    """
    A, B, X = _sdp_data(Ks1[None], idx, Y[None])
    t, Z, status = _sdp_solve(A, B)
    # at the optimum Z = w w^T, and x = X w maximises (an eigenvector: any length, any sign)
    x = X[0] @ np.linalg.eigh(Z[0])[1][:, -1] if np.isfinite(Z).all() else np.full(Ks1.shape[1], np.nan)
    return SDPSolution(float(t[0]), x, bool(_sdp_certified(t, A, B, Z)[0]), status)


def _sdp_stack(Ks, idx, Y):
    """Solve the (2, 2) SDPs of a chunk of poses (N, m, n) in one stacked problem.

    Each block is first normalised (``A / max|A|``, ``B / max|B|``, so that every
    block's optimum is of order 1): the stack's stopping rule bounds the sum of
    the blocks' gaps, and with blocks of one scale that bounds each one's (without
    it, errors of 1e-6 under "Solved"; with it, 1e-10).  Each block is then
    certified on its own, as :func:`_sdp_one` does, and the stack must end "Solved".

    Returns
    -------
    t : (N,) the optima, sigma^2 in the scaled units
    passed : bool (N,), the block's certificate
    status : Clarabel's status for the stack
    """
    A, B, _ = _sdp_data(Ks, idx, Y)
    na = np.abs(A).max(axis=(1, 2))
    nb = np.abs(B).max(axis=(1, 2))
    An, Bn = A / na[:, None, None], B / nb[:, None, None]
    tn, Z, status = _sdp_solve(An, Bn)
    passed = _sdp_certified(tn, An, Bn, Z) & (status == "Solved")
    return tn * nb / na, passed, status


def _sdp_data(Ks, idx, Y):
    """The (2, 2) SDP of each pose as ``min t  s.t.  t A - B >= 0`` over the kind's k coordinates.

    With ``A0 = Ks^T Ks``, ``t A0 - E E^T >= 0`` holds iff ``t S - I >= 0``, where
    ``S = A0_pp - A0_po A0_oo^-1 A0_op`` is the Schur complement of the other
    coordinates o (A0_oo is positive definite; their best values for given x_p are
    ``x_o = -A0_oo^-1 A0_op x_p``): a k x k cone instead of n x n.  It is posed
    in the basis ``Q`` of the kind's SOCP maximisers (their rows p, ``x_p = Q w``),
    a congruence that leaves the optimum unchanged but gives Clarabel a matrix
    ``Q^T S Q`` with unit diagonal: near singular poses it converges where in the
    plain coordinates it stalls (measured: "InsufficientProgress" and 1e-2 errors
    at kappa ~ 1e4, "Solved" to 1e-9 in the SOCP basis).

    Returns
    -------
    A, B : (N, k, k), ``Q^T S Q`` and ``Q^T Q``
    X : (N, n, k), the maximiser of the pose from the SDP's w: ``x = X w``
    """
    n = Ks.shape[-1]
    p = np.asarray(idx)
    o = np.setdiff1d(np.arange(n), p)
    Q = Y[:, p][:, :, p]
    Kp = Ks[..., p]
    X = np.zeros(Ks.shape[:-2] + (n, len(p)))
    X[:, p, :] = Q
    if len(o):
        # S = R^T R with R = K_p less its projection on the span of K_o (by a QR of K_o): a Gram
        # matrix, as accurate as K_p is, where A0_pp - A0_po A0_oo^-1 A0_op would cancel digits
        Qo, Ro = np.linalg.qr(Ks[..., o])
        proj = np.swapaxes(Qo, -1, -2) @ Kp
        Kp = Kp - Qo @ proj
        X[:, o, :] = -np.linalg.solve(Ro, proj) @ Q
    M = Kp @ Q
    return np.swapaxes(M, -1, -2) @ M, np.swapaxes(Q, -1, -2) @ Q, X


def _sdp_solve(A, B):
    """The SDPs of A, B (N, n, n) in one stack: t (N,), the dual matrices Z (N, n, n), Clarabel's status.

    t and Z are NaN when Clarabel gave no solution at all (a panic).
    """
    N, n, _ = A.shape
    st = Stack()
    tv, rows, _ = st.gram_sdps(A, B)
    status, x, z = st.solve()
    if not np.isfinite(x).all() or not np.isfinite(z).all():
        return np.full(N, np.nan), np.full((N, n, n), np.nan), status
    return x[tv], _smat(z[rows], n), status


def _sdp_certified(t, A, B, Z) -> np.ndarray:
    """Each block's certificate (bool (N,)): primal feasibility ``t A - B >= 0``, dual feasibility
    ``Z >= 0`` and ``<A, Z> = 1``; then ``<B, Z> <= optimum <= t`` and the gap bounds the error."""
    passed = np.zeros(len(t), dtype=bool)
    ok = np.isfinite(t) & np.isfinite(Z).all(axis=(1, 2))
    if not ok.any():
        return passed
    t, A, B, Z = t[ok], A[ok], B[ok], Z[ok]
    scale = np.maximum(1.0, np.abs(t)) * np.abs(A).max(axis=(1, 2))
    primal = np.linalg.eigvalsh(t[:, None, None] * A - B)[:, 0] >= -CERT_TOL * scale
    dual = (np.linalg.eigvalsh(Z)[:, 0] >= -CERT_TOL * np.abs(Z).max(axis=(1, 2))) & (
        np.abs(np.sum(A * Z, axis=(1, 2)) - 1) <= CERT_TOL
    )
    gap = t - np.sum(B * Z, axis=(1, 2))
    passed[ok] = primal & dual & (_rel(gap, t) <= CERT_TOL)
    return passed


def _smat(v, n):
    """Inverse of Clarabel's svec: the symmetric n x n matrices of the rows of v (..., n (n + 1) / 2)."""
    iu, ju = svec_order(n)
    vals = v / np.where(iu == ju, 1.0, SQRT2)
    M = np.zeros(vals.shape[:-1] + (n, n))
    M[..., iu, ju] = vals
    M[..., ju, iu] = vals
    return M


def solve_lp_socp(Ks, sel):
    """The LPs and SOCPs of the poses ``sel`` of Ks, stacked: a list of (poses, StackSolution).

    The stack's stopping rule bounds the sum of the blocks' gaps, not each one's:
    the certified poses are kept, the others (all, if the stack failed) are solved
    one at a time.
    """
    out = _stack_lp_socp(Ks[sel])
    if len(sel) == 1 or (out.status == "Solved" and out.passed.all()):
        return [(sel, out)]
    keep = out.passed if out.status == "Solved" else np.zeros(len(sel), dtype=bool)
    return [(sel[keep], out.take(keep))] + [(sel[[i]], _stack_lp_socp(Ks[sel[[i]]])) for i in np.flatnonzero(~keep)]


def convex_values(K: np.ndarray, rot: np.ndarray, trans: np.ndarray, chunk: int = CHUNK):
    """The eight sensitivities from the convex programs (and vertex enumeration).

    Parameters
    ----------
    K : ndarray, shape (..., m, n)
    rot, trans : validated index arrays
    chunk : poses per stacked Clarabel problem

    Returns
    -------
    values : dict name -> ndarray (...)
    status : ndarray of str (...)
    """
    batch = K.shape[:-2]
    m, n = K.shape[-2:]
    Kf, p = power_scaled(K.reshape((-1, m, n)))  # exact; every sigma of K is 2^-p that of Kf
    nan, singular, Kc = nan_and_rank(Kf)
    groups = [(kind, g) for kind, g in (("p", trans), ("r", rot)) if len(g)]
    d = block_scaling(Kc, [g for _, g in groups])
    Ks = Kc * d[:, None, :]
    N = Kf.shape[0]
    values = {}
    for kind, _ in groups:
        for c in ("2", "inf"):
            for f in ("2", "inf"):
                values[f"sigma_{kind}_{c}_{f}"] = np.full(N, np.nan)
    status = status_from_masks(nan, singular).astype(object)  # solver flags are longer
    good = np.flatnonzero(~nan & ~singular)

    def flag(sel, passed, st):
        bad = sel[~np.asarray(passed)]
        if len(bad):
            status[bad] = "certificate" if st == "Solved" else f"solver:{st}"

    lp = np.full((N, n), np.nan)
    so = np.full((N, n), np.nan)
    Y = np.full((N, n, n), np.nan)
    for start in range(0, len(good), chunk):
        sel = good[start : start + chunk]
        for s_, sol in solve_lp_socp(Ks, sel):
            lp[s_], so[s_], Y[s_] = sol.lp, sol.socp, sol.Y
            flag(s_, sol.passed, sol.status)
    for kind, g in groups:
        dk = d[good, g[0]]
        values[f"sigma_{kind}_inf_inf"][good] = dk * lp[good][:, g].max(-1)
        values[f"sigma_{kind}_2_inf"][good] = dk * so[good][:, g].max(-1)
        if len(g) == 1:  # one coordinate: f = 2 and f = inf coincide
            values[f"sigma_{kind}_2_2"][good] = dk * so[good][:, g[0]]
            values[f"sigma_{kind}_inf_2"][good] = dk * lp[good][:, g[0]]
            continue
        todo = good[status[good] == "ok"]
        for start in range(0, len(todo), SDP_CHUNK):
            sel = todo[start : start + SDP_CHUNK]
            t, passed, st = _sdp_stack(Ks[sel], g, Y[sel])
            values[f"sigma_{kind}_2_2"][sel] = d[sel, g[0]] * np.sqrt(t)
            for k in sel[~passed]:  # a block the stack did not certify: on its own
                sdp = _sdp_one(Ks[k], g, Y[k])
                values[f"sigma_{kind}_2_2"][k] = d[k, g[0]] * np.sqrt(sdp.t)
                flag(np.array([k]), [sdp.passed], sdp.status)
        inf2, _ = vertex_sigmas(Ks[good], g)
        values[f"sigma_{kind}_inf_2"][good] = dk * inf2
    for key in values:
        values[key] = np.ldexp(values[key], -p)
        values[key][singular] = np.inf
        values[key][~np.isin(status, ["ok", "singular"])] = np.nan
        values[key] = values[key].reshape(batch)
    return values, status.reshape(batch)


def support_lower_bound(K, idx, directions: np.ndarray) -> np.ndarray:
    """Lower bound on sigma_{., inf, 2} from the support function of the polytope.

    ``max_u max { u . x_idx : ||K x||_inf <= 1 }`` over the given unit
    directions u: each inner problem is an LP; the bound approaches the exact
    (vertex) value as the directions fill the sphere.

    Parameters
    ----------
    K : ndarray, shape (..., m, n), full column rank, finite
    idx : index list of the coordinates measured (translation or rotation)
    directions : ndarray, shape (P, len(idx)), unit vectors

    Returns
    -------
    ndarray, shape (...), in the units of K's columns ``idx``
    """
    K = as_jacobians(K)
    batch = K.shape[:-2]
    m, n = K.shape[-2:]
    idx = column_list(idx, "idx", n)
    if len(idx) == 0:
        raise SensitivityError("`idx` must list at least one column")
    nan, singular, _ = nan_and_rank(K)
    if nan.any():
        raise SensitivityError("`K` has NaN entries; the support LPs need every pose")
    if singular.any():
        raise RankDeficientError("`K` is not of full column rank: the support LPs are unbounded")
    U = real_array(directions, "directions")
    if U.ndim != 2 or U.shape[1] != len(idx) or len(U) == 0:
        raise SensitivityError(f"`directions` must have shape (P, {len(idx)}) with P >= 1; got {U.shape}")
    if not np.isfinite(U).all() or not np.allclose(np.linalg.norm(U, axis=1), 1.0, rtol=1e-9):
        raise SensitivityError("`directions` must be finite unit vectors")
    Kf = K.reshape((-1, m, n))
    d = block_scaling(Kf, [idx])
    Ks = Kf * d[:, None, :]
    C = np.zeros((Kf.shape[0], len(U), n))
    C[:, :, idx] = U[None]
    out = np.empty(Kf.shape[0])
    for start in range(0, Kf.shape[0], CHUNK):
        sel = slice(start, start + CHUNK)
        st = Stack()
        xv, _ = st.polytope_lps(Ks[sel], C[sel])
        status, x, _ = st.solve()
        if status != "Solved":
            out[sel] = np.nan
            continue
        y = x[xv]  # (N, P, n)
        out[sel] = np.einsum("kpi,kpi->kp", C[sel], y).max(-1) * d[sel, idx[0]]
    return out.reshape(batch)
