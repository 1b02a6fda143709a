"""Compiled closed forms for a stack of square ``K`` (numba): every sensitivity, manipulability, kappa.

One pass per pose computes ``J = K^-1``, the rank test, the eight closed-form
sensitivities, ``1/|det K|`` and kappa of the homogenised ``K``.  It is the fast
path of ``method="closed"`` for any square K; the 3T1R shape (4x4, one rotation
column) goes through :mod:`sensitivity._kernel_block` instead, several times
faster.  :mod:`sensitivity.closed` holds the plain-numpy formulation of the same
formulas, and the tests hold the three against each other.  Without numba the
numpy path is used.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import _kernel_block, _kernel_tri
from ._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test HAVE_NUMBA here)
from ._kernel_eigen import eig_max_3, gram_extremes, sym_eig_max
from ._kernel_linalg import (
    ADJUGATE_RCOND,
    MINORS_DET_MIN,
    SAFE_EXPONENT,
    equilibrate,
    equilibrated_det,
    invert,
    invert3,
    invert4,
    ldexp_or_inf,
    rcond,
)
from ._validate import RCOND_MIN
from .result import CODE_NAN_INPUT, CODE_OK, CODE_SINGULAR


@jit
def _scale_exponent(Kt):
    """The power of two to divide K by: 0 unless its largest entry is beyond 2^+-SAFE_EXPONENT."""
    big = 0.0
    for i in range(Kt.shape[0]):
        for j in range(Kt.shape[1]):
            big = max(big, abs(Kt[i, j]))
    if not (big > 0.0) or not (big < np.inf):  # zero, NaN (the NaN test below flags it) or inf
        return 0
    m, p = math.frexp(big)
    return p if abs(p) > SAFE_EXPONENT else 0


@jit
def _set_sigmas(Ji, idx, S, v, out, col):
    """The four closed-form sensitivities of the coordinates ``idx`` from ``J = K^-1``.

    Writes (2,2), (2,inf), (inf,2), (inf,inf) into ``out[col:col+4]``.
    """
    n = Ji.shape[1]
    k = idx.shape[0]
    row1 = 0.0
    row2 = 0.0
    for a in range(k):
        s1 = 0.0
        s2 = 0.0
        for j in range(n):
            x = Ji[idx[a], j]
            s1 += abs(x)
            s2 += x * x
        row1 = max(row1, s1)
        row2 = max(row2, s2)
    out[col + 1] = np.sqrt(row2)
    out[col + 3] = row1
    if k == 1:  # a single coordinate: both objective norms coincide
        out[col] = np.sqrt(row2)
        out[col + 2] = row1
        return
    for a in range(k):
        for b in range(a, k):
            acc = 0.0
            for j in range(n):
                acc += Ji[idx[a], j] * Ji[idx[b], j]
            S[a, b] = acc
            S[b, a] = acc
    out[col] = np.sqrt(max(sym_eig_max(S, k), 0.0))
    # vertices of the box image: J s, s in {-1, 1}^n with s_0 = +1 (the rest by
    # symmetry), visited in Gray-code order so each step flips one column
    for a in range(k):
        acc = 0.0
        for j in range(n):
            acc += Ji[idx[a], j]
        v[a] = acc
    best = 0.0
    for code in range(1 << (n - 1)):
        if code > 0:
            # flip column j+1 where j is the lowest set bit of code; its sign in
            # the new Gray code g tells the direction of the flip
            j = 0
            while not (code >> j) & 1:
                j += 1
            g = code ^ (code >> 1)
            f = -2.0 if (g >> j) & 1 else 2.0
            for a in range(k):
                v[a] += f * Ji[idx[a], j + 1]
        acc = 0.0
        for a in range(k):
            acc += v[a] * v[a]
        best = max(best, acc)
    out[col + 2] = np.sqrt(best)


@jit
def _kappa(G, Ji, colscale, n, d, e, v):
    """kappa = sqrt(lambda_max / lambda_min) of the Gram matrix G (the scaled K^T K, overwritten)."""
    lmax, lmin = gram_extremes(G, n, d, e, v)
    if lmax > 1e4 * lmin:
        # lambda_min from K^T K is only accurate to eps * lambda_max: past
        # kappa = 100 take it as 1 / lambda_max of (K^T K)^-1 = J J^T instead
        for i in range(n):
            for j in range(i, n):
                acc = 0.0
                for r in range(n):
                    acc += Ji[i, r] * Ji[j, r]
                G[i, j] = acc / (colscale[i] * colscale[j])
                G[j, i] = G[i, j]
        lmin = 1.0 / gram_extremes(G, n, d, e, v)[0]
    return np.sqrt(lmax / lmin) if lmin > 0.0 else np.inf


@jit
def _kappa3(G, Ji, colscale, h):
    """kappa of a 3x3 K from the largest eigenvalues alone (Smith's closed form, accurate for the largest):
    lambda_max of the scaled K^T K (``G``) and of its inverse, the scaled J J^T (1 / lambda_min, built in the
    scratch ``h``)."""
    lmax = eig_max_3(G[0, 0], G[1, 1], G[2, 2], G[0, 1], G[0, 2], G[1, 2])
    for i in range(3):
        for j in range(i, 3):
            acc = 0.0
            for r in range(3):
                acc += Ji[i, r] * Ji[j, r]
            h[i, j] = acc / (colscale[i] * colscale[j])
    inv_lmin = eig_max_3(h[0, 0], h[1, 1], h[2, 2], h[0, 1], h[0, 2], h[1, 2])
    return np.sqrt(lmax * inv_lmin) if lmax > 0.0 else np.inf


@jit
def square_kernel(K, rot, trans, colscale, colscale2, do_sigma, do_kappa, do_kappa2, sig, manip, kappa, kappa2, status):
    """All closed-form indices of a stack of square ``K``.

    Parameters
    ----------
    K : (N, n, n) float64
    rot, trans : int arrays, the rotational / translational columns
    colscale : (n,) float64, column factors of the homogenised K (1/L on rotation)
    colscale2 : (n,) float64, those of a second kappa (all 1: kappa with units mixed), if do_kappa2
    sig : (N, 8) out, in the order of ``SIGMA_KEYS``
    manip, kappa, kappa2 : (N,) out
    status : (N,) int8 out: CODE_OK, CODE_NAN_INPUT or CODE_SINGULAR
    """
    N, n, _ = K.shape
    W = np.empty((n, n))
    Ji = np.empty((n, n))
    S = np.empty((n, n))
    G = np.empty((n, n))
    G2 = np.empty((n, n))
    d = np.empty(n)
    e = np.empty(n)
    v = np.empty(n)
    ri = np.empty(n)
    cn = np.empty(n)
    Kw = np.empty((n, n))
    for t in range(N):
        Kt = K[t]
        # far from 1 (beyond 2^+-SAFE_EXPONENT): work on 2^-p K, exactly, so that no product
        # overflows or turns subnormal; the results are scaled back at the end
        p = _scale_exponent(Kt)
        if p != 0:
            for i in range(n):
                for j in range(n):
                    Kw[i, j] = math.ldexp(Kt[i, j], -p)
            Kt = Kw
        # Gram matrix K^T K first: it carries any NaN of K, and kappa needs it scaled
        for i in range(n):
            for j in range(i, n):
                acc = 0.0
                for r in range(n):
                    acc += Kt[r, i] * Kt[r, j]
                S[i, j] = acc
        trace = 0.0
        for j in range(n):
            trace += S[j, j]
        if np.isnan(trace):  # K is finite or NaN (checked before the call)
            status[t] = CODE_NAN_INPUT
            sig[t, :] = np.nan
            manip[t] = np.nan
            kappa[t] = np.nan
            kappa2[t] = np.nan
            continue
        if do_kappa:
            for i in range(n):
                for j in range(i, n):
                    G[i, j] = S[i, j] * colscale[i] * colscale[j]
                    G[j, i] = G[i, j]
        if do_kappa2:  # the second kappa's Gram matrix, before the sigmas reuse S
            for i in range(n):
                for j in range(i, n):
                    G2[i, j] = S[i, j] * colscale2[i] * colscale2[j]
        equilibrate(Kt, ri, cn)
        if n == 4 or n == 3:
            det = invert4(Kt, Ji) if n == 4 else invert3(Kt, Ji)
            rc = rcond(Kt, Ji, ri, cn) if det != 0.0 else 0.0
            # the minors lose digits, or are all rounding noise (rank n - 2 or less): redo by elimination
            if rc < ADJUGATE_RCOND or equilibrated_det(det, ri, cn, n) < MINORS_DET_MIN:
                det = invert(Kt, W, Ji)
                rc = rcond(Kt, Ji, ri, cn) if det != 0.0 else 0.0
        else:
            det = invert(Kt, W, Ji)
            rc = rcond(Kt, Ji, ri, cn) if det != 0.0 else 0.0
        if not (rc >= RCOND_MIN):
            status[t] = CODE_SINGULAR
            sig[t, :] = np.inf
            manip[t] = np.inf
            kappa[t] = np.inf
            kappa2[t] = np.inf
            continue
        status[t] = CODE_OK
        manip[t] = 1.0 / abs(det)
        if do_sigma:
            if trans.shape[0] > 0:
                _set_sigmas(Ji, trans, S, v, sig[t], 0)
            else:
                sig[t, :4] = np.nan
            if rot.shape[0] > 0:
                _set_sigmas(Ji, rot, S, v, sig[t], 4)
            else:
                sig[t, 4:] = np.nan
        if do_kappa:
            kappa[t] = _kappa3(G, Ji, colscale, W) if n == 3 else _kappa(G, Ji, colscale, n, d, e, v)
        if do_kappa2:
            for i in range(n):
                for j in range(i, n):
                    G[i, j] = G2[i, j]
                    G[j, i] = G2[i, j]
            kappa2[t] = _kappa3(G, Ji, colscale2, W) if n == 3 else _kappa(G, Ji, colscale2, n, d, e, v)
        if p != 0:
            # K = 2^p K': J = 2^-p J', so every sigma scales by 2^-p and 1/|det K| by 2^(-n p)
            for c in range(8):
                sig[t, c] = math.ldexp(sig[t, c], -p)
            manip[t] = ldexp_or_inf(manip[t], -n * p)


class SquareResult(NamedTuple):
    """What :func:`run_square` returns, each with K's batch shape (...)."""

    sigma: np.ndarray  # (..., 8) in the order of SIGMA_KEYS
    manipulability: np.ndarray  # (...)
    kappa: np.ndarray  # (...), NaN unless asked for
    status: np.ndarray  # (...) int8, CODE_* of sensitivity.result
    kappa2: np.ndarray  # (...), the second kappa (colscale2), NaN unless asked for


def run_square(K, rot, trans, colscale, do_sigma=True, do_kappa=True, colscale2=None) -> SquareResult:
    """Every closed-form index of validated ``K`` of shape ``(..., n, n)``, through the compiled kernels.

    A pose whose entries are far from 1 (beyond 2^+-SAFE_EXPONENT) is scaled by
    a power of two inside the kernel, which is exact: the results are the
    unscaled ones, without the overflow and underflow that would otherwise make
    them wrong (the closed forms hold from 1e-100 to 1e100 times a robot's K).
    With ``colscale2`` a second kappa (other column factors) comes from the same pass.
    A 4x4 K with one rotational column goes through :mod:`sensitivity._kernel_block`
    instead (the same results, several times faster).
    """
    batch = K.shape[:-2]
    n = K.shape[-1]
    Kf = np.ascontiguousarray(K.reshape((-1, n, n)), dtype=np.float64)
    N = Kf.shape[0]
    sig = np.empty((N, 8)) if do_sigma else np.full((N, 8), np.nan)
    manip = np.empty(N)
    kappa = np.full(N, np.nan)
    kappa2 = np.full(N, np.nan)
    status = np.empty(N, dtype=np.int8)
    rot = np.ascontiguousarray(rot, dtype=np.int64)
    trans = np.ascontiguousarray(trans, dtype=np.int64)
    colscale = np.ascontiguousarray(colscale, dtype=np.float64)
    asked2 = colscale2 is not None
    colscale2 = np.ascontiguousarray(colscale2, dtype=np.float64) if asked2 else colscale
    # a second kappa of the same column factors (a K with no rotation column) is the first: copied, below
    same = asked2 and np.array_equal(colscale2, colscale)
    do_kappa2 = asked2 and not same
    outs = (sig, manip, kappa, kappa2, status)
    if n == 4 and len(rot) == 1 and len(trans) == 3 and do_sigma:
        # the 3T1R case: block by block, for the core's throughput
        perm = np.concatenate([trans, rot])
        _kernel_block.block_kernel(Kf, perm, colscale, colscale2, do_kappa, do_kappa2, *outs)
    elif n == 3 and len(trans) == 3 and do_sigma and not do_kappa2 and np.all(colscale == 1.0):
        # the 3T case (no rotation column, so no column factors): straight-line code per pose
        _kernel_tri.tri_kernel(Kf, do_kappa, sig, manip, kappa, status)
    else:
        square_kernel(Kf, rot, trans, colscale, colscale2, do_sigma, do_kappa, do_kappa2, *outs)
    if same and do_kappa:
        kappa2 = kappa.copy()
    return SquareResult(
        sig.reshape(batch + (8,)),
        manip.reshape(batch),
        kappa.reshape(batch),
        status.reshape(batch),
        kappa2.reshape(batch),
    )
