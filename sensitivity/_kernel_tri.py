"""Compiled closed forms for a stack of 3x3 K of three translational columns (numba): a platform that only
translates (the 3-DOF delta).

The translation-only 3x3 case of :mod:`sensitivity._kernel_square` (the same formulas, remedies and tests),
written as straight-line code on scalars, as :mod:`sensitivity._kernel_block` is for the 3T1R 4x4.  With no
rotation column the homogenised K is K itself, so kappa = sqrt(lambda_max(K^T K) lambda_max(J J^T)) and the
second factor is sigma_p_2_2 squared: two eigenvalues by Smith's closed form, no iteration.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from ._kernel_block import LARGEST, SMALLEST
from ._kernel_eigen import eig_max_3
from ._kernel_linalg import ADJUGATE_RCOND, MINORS_DET_MIN, invert, ldexp_or_inf
from ._validate import RCOND_MIN, ZERO_COLUMN
from .result import CODE_NAN_INPUT, CODE_OK, CODE_SINGULAR


@jit(inline=True)
def _inverse3(A):
    """det and inverse (row-major 9-tuple) of the row-major 9-tuple A by its adjugate (det 0: J meaningless)."""
    c00 = A[4] * A[8] - A[5] * A[7]
    c01 = A[5] * A[6] - A[3] * A[8]
    c02 = A[3] * A[7] - A[4] * A[6]
    det = A[0] * c00 + A[1] * c01 + A[2] * c02
    inv = 1.0 / det if det != 0.0 and abs(det) < np.inf else 0.0
    return det if inv != 0.0 else 0.0, (
        c00 * inv, (A[2] * A[7] - A[1] * A[8]) * inv, (A[1] * A[5] - A[2] * A[4]) * inv,
        c01 * inv, (A[0] * A[8] - A[2] * A[6]) * inv, (A[2] * A[3] - A[0] * A[5]) * inv,
        c02 * inv, (A[1] * A[6] - A[0] * A[7]) * inv, (A[0] * A[4] - A[1] * A[3]) * inv,
    )  # fmt: skip


@jit(inline=True)
def _rcond3(A, J, det):
    """(rcond, |det| of the equilibrated A) as ``equilibrate``, ``rcond`` and ``equilibrated_det`` give them."""
    r0 = 1.0 / math.sqrt(A[0] * A[0] + A[1] * A[1] + A[2] * A[2])
    r1 = 1.0 / math.sqrt(A[3] * A[3] + A[4] * A[4] + A[5] * A[5])
    r2 = 1.0 / math.sqrt(A[6] * A[6] + A[7] * A[7] + A[8] * A[8])
    n0 = math.sqrt((A[0] * r0) ** 2 + (A[3] * r1) ** 2 + (A[6] * r2) ** 2)
    n1 = math.sqrt((A[1] * r0) ** 2 + (A[4] * r1) ** 2 + (A[7] * r2) ** 2)
    n2 = math.sqrt((A[2] * r0) ** 2 + (A[5] * r1) ** 2 + (A[8] * r2) ** 2)
    # 1-norms of E = diag(r) A diag(1/n) and of E^-1 = diag(n) J diag(1/r), column by column
    k0 = (abs(A[0]) * r0 + abs(A[3]) * r1 + abs(A[6]) * r2) / n0
    k1 = (abs(A[1]) * r0 + abs(A[4]) * r1 + abs(A[7]) * r2) / n1
    k2 = (abs(A[2]) * r0 + abs(A[5]) * r1 + abs(A[8]) * r2) / n2
    j0 = (abs(J[0]) * n0 + abs(J[3]) * n1 + abs(J[6]) * n2) / r0
    j1 = (abs(J[1]) * n0 + abs(J[4]) * n1 + abs(J[7]) * n2) / r1
    j2 = (abs(J[2]) * n0 + abs(J[5]) * n1 + abs(J[8]) * n2) / r2
    nk = max(max(k0, k1), k2)
    nj = max(max(j0, j1), j2)
    deq = abs(det) * (r0 / n0) * (r1 / n1) * (r2 / n2)
    nmax = max(max(n0, n1), n2)
    rmin = min(min(r0, r1), r2)
    rmax = max(max(r0, r1), r2)
    if not (min(min(n0, n1), n2) > ZERO_COLUMN * nmax) or not (ZERO_COLUMN * rmax < rmin):
        return 0.0, deq
    return 1.0 / (nk * nj), deq


@jit(inline=True)
def _row_gram(M):
    """The Gram matrix of the rows of the row-major 9-tuple M (M M^T): its entries 00, 11, 22, 01, 02, 12."""
    return (
        M[0] * M[0] + M[1] * M[1] + M[2] * M[2],
        M[3] * M[3] + M[4] * M[4] + M[5] * M[5],
        M[6] * M[6] + M[7] * M[7] + M[8] * M[8],
        M[0] * M[3] + M[1] * M[4] + M[2] * M[5],
        M[0] * M[6] + M[1] * M[7] + M[2] * M[8],
        M[3] * M[6] + M[4] * M[7] + M[5] * M[8],
    )


@jit
def _by_elimination(A, W, X, Ji):
    """:func:`_inverse3` by pivoted elimination (``invert``), for the ill-conditioned; W, X, Ji (3, 3) scratch."""
    for i in range(3):
        for j in range(3):
            X[i, j] = A[3 * i + j]
    det = invert(X, W, Ji)
    return det, (Ji[0, 0], Ji[0, 1], Ji[0, 2], Ji[1, 0], Ji[1, 1], Ji[1, 2], Ji[2, 0], Ji[2, 1], Ji[2, 2])


@jit
def tri_kernel(K, do_kappa, sig, manip, kappa, status):
    """Every closed-form index of a stack of 3x3 K whose three columns are translational.

    Parameters
    ----------
    K : (N, 3, 3) float64, finite or NaN
    do_kappa : bool
    sig : (N, 8) out, in the order of SIGMA_KEYS (the rotation's four NaN); manip, kappa : (N,) out
    status : (N,) int8 out: CODE_OK, CODE_NAN_INPUT or CODE_SINGULAR (as :func:`square_kernel`)
    """
    W = np.empty((3, 3))
    X = np.empty((3, 3))
    Ji = np.empty((3, 3))
    for i in range(K.shape[0]):
        Kt = K[i]
        A = (Kt[0, 0], Kt[0, 1], Kt[0, 2], Kt[1, 0], Kt[1, 1], Kt[1, 2], Kt[2, 0], Kt[2, 1], Kt[2, 2])
        total = 0.0
        big = 0.0
        for x in A:
            total += x
            big = max(big, abs(x))
        sig[i, 4] = sig[i, 5] = sig[i, 6] = sig[i, 7] = np.nan
        if math.isnan(total):  # K is finite or NaN (checked before the call)
            status[i] = CODE_NAN_INPUT
            sig[i, 0] = sig[i, 1] = sig[i, 2] = sig[i, 3] = np.nan
            manip[i] = kappa[i] = np.nan
            continue
        p = 0
        if not (big < LARGEST and (big >= SMALLEST or big == 0.0)):
            # far from 1: work on 2^-p K, exactly, so that no product overflows or turns subnormal
            p = math.frexp(big)[1]
            A = (
                math.ldexp(A[0], -p), math.ldexp(A[1], -p), math.ldexp(A[2], -p),
                math.ldexp(A[3], -p), math.ldexp(A[4], -p), math.ldexp(A[5], -p),
                math.ldexp(A[6], -p), math.ldexp(A[7], -p), math.ldexp(A[8], -p),
            )  # fmt: skip
        det, J = _inverse3(A)
        rc, deq = _rcond3(A, J, det) if det != 0.0 else (0.0, 0.0)
        # the minors lose digits, or are all rounding noise (rank 1 or less): redo by elimination
        if rc < ADJUGATE_RCOND or deq < MINORS_DET_MIN:
            det, J = _by_elimination(A, W, X, Ji)
            rc = _rcond3(A, J, det)[0] if det != 0.0 else 0.0
        if not (rc >= RCOND_MIN):
            status[i] = CODE_SINGULAR
            sig[i, :] = np.inf  # the rotation's too, as the general kernel's
            manip[i] = kappa[i] = np.inf
            continue
        status[i] = CODE_OK
        manip[i] = ldexp_or_inf(1.0 / abs(det), -3 * p)
        # J J^T: its diagonal for the rows' 2-norms, all of it for sigma_p_2_2 and kappa
        w00, w11, w22, w01, w02, w12 = _row_gram(J)
        lj = eig_max_3(w00, w11, w22, w01, w02, w12)
        s22 = math.sqrt(max(lj, 0.0))
        s2i = math.sqrt(max(max(w00, w11), w22))
        q = max(
            max(abs(J[0]) + abs(J[1]) + abs(J[2]), abs(J[3]) + abs(J[4]) + abs(J[5])), abs(J[6]) + abs(J[7]) + abs(J[8])
        )
        # (inf, 2): the 4 vertices J s, s in {-1, 1}^3 with s_0 = +1 (the rest by symmetry)
        best = 0.0
        for m1 in (-1.0, 1.0):
            for m2 in (-1.0, 1.0):
                x0 = J[0] + m1 * J[1] + m2 * J[2]
                x1 = J[3] + m1 * J[4] + m2 * J[5]
                x2 = J[6] + m1 * J[7] + m2 * J[8]
                best = max(best, x0 * x0 + x1 * x1 + x2 * x2)
        si2 = math.sqrt(best)
        if p != 0:  # K = 2^p K': J = 2^-p J', so every sigma scales by 2^-p
            s22, s2i, si2, q = math.ldexp(s22, -p), math.ldexp(s2i, -p), math.ldexp(si2, -p), math.ldexp(q, -p)
        sig[i, 0], sig[i, 1], sig[i, 2], sig[i, 3] = s22, s2i, si2, q
        if do_kappa:  # kappa is unit-free: from the scaled K and J alike
            # K^T K: the Gram matrix of K's columns, the rows of its transpose
            At = (A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8])
            lk = eig_max_3(*_row_gram(At))
            kappa[i] = math.sqrt(lk * lj) if lk > 0.0 else np.inf
