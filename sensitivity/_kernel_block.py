"""Compiled closed forms for blocks of 4x4 K with three translational columns and one rotational.

The 3T1R case of :mod:`sensitivity._kernel_square` (the same formulas and the
same tests), written for the core's throughput rather than its latency: per
pose, the common path is straight-line code on scalars (no loops over 4x4
arrays), and the one iterative part, the eigenvalues behind kappa, runs across
a block of poses at a time, which the compiler vectorises.  kappa is taken as
``sqrt(lambda_max(G) lambda_max(H))`` with ``G = D K^T K D`` and
``H = G^-1 = D^-1 J J^T D^-1`` (``D`` the column factors): two largest
eigenvalues, each by Newton from above on the tridiagonal recurrence.

The rare poses take the scalar kernel's remedies inside the same pass: entries
beyond 2^+-SAFE_EXPONENT are scaled by a power of two, a reciprocal condition
below ADJUGATE_RCOND (or an equilibrated determinant below MINORS_DET_MIN) has
its inverse redone by pivoted elimination, and a
Newton iteration still moving after NEWTON_STEPS (a nearly double eigenvalue)
is finished alone.  So this kernel alone serves the robot's poses, and each
kappa is the same whatever else the call computes.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from ._kernel_eigen import eig_max_3, tridiag4, tridiag_newton
from ._kernel_linalg import ADJUGATE_RCOND, MINORS_DET_MIN, SAFE_EXPONENT, inverse4, invert, ldexp_or_inf
from ._validate import RCOND_MIN, ZERO_COLUMN
from .result import CODE_NAN_INPUT, CODE_OK, CODE_SINGULAR

#: Poses per block: the Newton loop runs over a block at a time (measured: 64 and 256 alike).
BLOCK = 256
#: Newton steps across a block from the Gershgorin bound (the robot's poses need at most 10
#: for a simple largest eigenvalue; a nearly double one converges linearly, and is finished alone).
NEWTON_STEPS = 16
#: The largest entries that need no scaling (frexp exponents within +-SAFE_EXPONENT).
LARGEST = 2.0**SAFE_EXPONENT
SMALLEST = 2.0 ** -(SAFE_EXPONENT + 1)
#: A largest eigenvalue is accepted when the last Newton step is below this times it: from
#: above, with n = 4 roots, the error is at most 4 times the step.
NEWTON_TOL = 1e-14


@jit
def _newton_max(T, lam, step, nb):
    """NEWTON_STEPS of Newton from above on det(T - lam I), for the tridiagonals ``T`` (7, B): d0-d3, e0-e2.

    ``lam`` (B,) holds the starting upper bounds and gets the largest eigenvalues;
    ``step`` (B,) gets each pose's last step (0 once the iteration stopped moving).
    """
    for _it in range(NEWTON_STEPS):
        for t in range(nb):
            lt = lam[t]
            d0 = T[0, t] - lt
            d1 = T[1, t] - lt
            d2 = T[2, t] - lt
            d3 = T[3, t] - lt
            e0 = T[4, t] * T[4, t]
            e1 = T[5, t] * T[5, t]
            e2 = T[6, t] * T[6, t]
            p2 = d1 * d0 - e0
            q2 = -d1 - d0
            p3 = d2 * p2 - e1 * d0
            q3 = d2 * q2 - p2 + e1
            p4 = d3 * p3 - e2 * p2
            q4 = d3 * q3 - p3 - e2 * q2
            s = p4 / q4
            moving = s > 0.0  # false once rounding turns the step back (or q4 = 0: NaN)
            lam[t] = lt - s if moving else lt
            step[t] = s if moving else 0.0


@jit
def _scaled_tridiagonal(k, c0, c1, c2, c3):
    """The tridiagonal form of ``diag(c) M diag(c)`` and its Gershgorin bound.

    ``k`` is M's lower triangle (M symmetric 4x4) as :func:`_gram` returns it.

    Returns ``d0, d1, d2, d3, e0, e1, e2, bound`` (scalars: a helper that took
    arrays would pay for reference counting at every pose).
    """
    k00, k11, k22, k33, k10, k20, k30, k21, k31, k32 = k
    d0, d1, d2, d3, e0, e1, e2 = tridiag4(
        k00 * c0 * c0, k11 * c1 * c1, k22 * c2 * c2, k33 * c3 * c3,
        k10 * c1 * c0, k20 * c2 * c0, k30 * c3 * c0, k21 * c2 * c1, k31 * c3 * c1, k32 * c3 * c2,
    )  # fmt: skip
    a0 = abs(e0)
    a1 = abs(e1)
    a2 = abs(e2)
    bound = max(max(d0 + a0, d1 + a0 + a1), max(d2 + a1 + a2, d3 + a2))
    return d0, d1, d2, d3, e0, e1, e2, bound


@jit
def _by_elimination(A, W, X, Ji):
    """:func:`inverse4` by pivoted elimination (``invert``), for the ill-conditioned; W, X, Ji (4, 4) scratch."""
    for i in range(4):
        for j in range(4):
            X[i, j] = A[4 * i + j]
    det = invert(X, W, Ji)
    return det, (
        Ji[0, 0], Ji[0, 1], Ji[0, 2], Ji[0, 3], Ji[1, 0], Ji[1, 1], Ji[1, 2], Ji[1, 3],
        Ji[2, 0], Ji[2, 1], Ji[2, 2], Ji[2, 3], Ji[3, 0], Ji[3, 1], Ji[3, 2], Ji[3, 3],
    )  # fmt: skip


@jit(inline=True)
def _col1(A, j, w0, w1, w2, w3):
    """The weighted 1-norm of column j of the row-major 16-tuple A: sum_i w_i |A_ij|."""
    return abs(A[j]) * w0 + abs(A[4 + j]) * w1 + abs(A[8 + j]) * w2 + abs(A[12 + j]) * w3


@jit(inline=True)
def _rcond4(A, J, det):
    """The unit-free reciprocal condition of ``A`` with inverse ``J`` and determinant ``det``
    (as ``equilibrate``, ``rcond`` and ``equilibrated_det``).

    Returns (rcond, |det| of the equilibrated A); rcond is 0.0 for a column, or a
    row, of rounding noise next to the others (ZERO_COLUMN).
    """
    # 1 / row norms, then the column norms of diag(r) A
    r0 = 1.0 / math.sqrt(A[0] * A[0] + A[1] * A[1] + A[2] * A[2] + A[3] * A[3])
    r1 = 1.0 / math.sqrt(A[4] * A[4] + A[5] * A[5] + A[6] * A[6] + A[7] * A[7])
    r2 = 1.0 / math.sqrt(A[8] * A[8] + A[9] * A[9] + A[10] * A[10] + A[11] * A[11])
    r3 = 1.0 / math.sqrt(A[12] * A[12] + A[13] * A[13] + A[14] * A[14] + A[15] * A[15])
    n = (
        math.sqrt((A[0] * r0) ** 2 + (A[4] * r1) ** 2 + (A[8] * r2) ** 2 + (A[12] * r3) ** 2),
        math.sqrt((A[1] * r0) ** 2 + (A[5] * r1) ** 2 + (A[9] * r2) ** 2 + (A[13] * r3) ** 2),
        math.sqrt((A[2] * r0) ** 2 + (A[6] * r1) ** 2 + (A[10] * r2) ** 2 + (A[14] * r3) ** 2),
        math.sqrt((A[3] * r0) ** 2 + (A[7] * r1) ** 2 + (A[11] * r2) ** 2 + (A[15] * r3) ** 2),
    )
    # 1-norms of E = diag(r) A diag(1/n) and of E^-1 = diag(n) J diag(1/r), column by column
    nk = max(
        max(_col1(A, 0, r0, r1, r2, r3) / n[0], _col1(A, 1, r0, r1, r2, r3) / n[1]),
        max(_col1(A, 2, r0, r1, r2, r3) / n[2], _col1(A, 3, r0, r1, r2, r3) / n[3]),
    )
    nj = max(
        max(_col1(J, 0, n[0], n[1], n[2], n[3]) / r0, _col1(J, 1, n[0], n[1], n[2], n[3]) / r1),
        max(_col1(J, 2, n[0], n[1], n[2], n[3]) / r2, _col1(J, 3, n[0], n[1], n[2], n[3]) / r3),
    )
    nmax = max(max(n[0], n[1]), max(n[2], n[3]))
    rmin = min(min(r0, r1), min(r2, r3))
    rmax = max(max(r0, r1), max(r2, r3))
    deq = abs(det) * (r0 / n[0]) * (r1 / n[1]) * (r2 / n[2]) * (r3 / n[3])
    if not (min(min(n[0], n[1]), min(n[2], n[3])) > ZERO_COLUMN * nmax) or not (ZERO_COLUMN * rmax < rmin):
        return 0.0, deq
    return 1.0 / (nk * nj), deq


@jit(inline=True)
def _scale_of(A):
    """The power of two p to divide A by (0 unless its largest entry is beyond 2^+-SAFE_EXPONENT)."""
    big = 0.0
    for x in A:
        big = max(big, abs(x))
    if big < LARGEST and (big >= SMALLEST or big == 0.0):  # nearly always: no frexp call
        return 0
    m, p = math.frexp(big)
    return p


@jit(inline=True)
def _sigmas(J, w):
    """Seven of the closed-form sensitivities from J (16-tuple; rows 0-2 translation, row 3 rotation).

    ``w`` is J J^T as :func:`_gram` returns it (its diagonal: the rows' squared
    norms).  Returns columns 1-7 of SIGMA_KEYS' order; column 0 (sigma_p_2_2)
    is the caller's (Smith's form, outside the vectorised loop).
    """
    q0 = abs(J[0]) + abs(J[1]) + abs(J[2]) + abs(J[3])
    q1 = abs(J[4]) + abs(J[5]) + abs(J[6]) + abs(J[7])
    q2 = abs(J[8]) + abs(J[9]) + abs(J[10]) + abs(J[11])
    q3 = abs(J[12]) + abs(J[13]) + abs(J[14]) + abs(J[15])
    w0, w1, w2, w3 = w[0], w[1], w[2], w[3]
    # (inf, 2): the 8 vertices J s, s in {-1, 1}^4 with s_0 = +1 (the rest by symmetry)
    best = 0.0
    for m1 in (-1.0, 1.0):
        for m2 in (-1.0, 1.0):
            x0 = J[0] + m1 * J[1] + m2 * J[2]
            x1 = J[4] + m1 * J[5] + m2 * J[6]
            x2 = J[8] + m1 * J[9] + m2 * J[10]
            y = (x0 + J[3]) ** 2 + (x1 + J[7]) ** 2 + (x2 + J[11]) ** 2
            z = (x0 - J[3]) ** 2 + (x1 - J[7]) ** 2 + (x2 - J[11]) ** 2
            best = max(best, max(y, z))
    r2 = math.sqrt(w3)  # one rotation: both objective norms coincide
    return math.sqrt(max(max(w0, w1), w2)), math.sqrt(best), max(max(q0, q1), q2), r2, r2, q3, q3


@jit(inline=True)
def _gram(A):
    """The lower triangle of A^T A (A a row-major 16-tuple), in the order 00 11 22 33 10 20 30 21 31 32."""
    a = A
    return (
        a[0] * a[0] + a[4] * a[4] + a[8] * a[8] + a[12] * a[12],
        a[1] * a[1] + a[5] * a[5] + a[9] * a[9] + a[13] * a[13],
        a[2] * a[2] + a[6] * a[6] + a[10] * a[10] + a[14] * a[14],
        a[3] * a[3] + a[7] * a[7] + a[11] * a[11] + a[15] * a[15],
        a[1] * a[0] + a[5] * a[4] + a[9] * a[8] + a[13] * a[12],
        a[2] * a[0] + a[6] * a[4] + a[10] * a[8] + a[14] * a[12],
        a[3] * a[0] + a[7] * a[4] + a[11] * a[8] + a[15] * a[12],
        a[2] * a[1] + a[6] * a[5] + a[10] * a[9] + a[14] * a[13],
        a[3] * a[1] + a[7] * a[5] + a[11] * a[9] + a[15] * a[13],
        a[3] * a[2] + a[7] * a[6] + a[11] * a[10] + a[15] * a[14],
    )


@jit(inline=True)
def _store(T, lam, u, t, r):
    """Put one tridiagonal form and its bound (what :func:`_scaled_tridiagonal` returns) in slot u, pose t."""
    for j in range(7):
        T[u, j, t] = r[j]
    lam[u, t] = r[7]


@jit
def block_kernel(K, perm, colscale, colscale2, do_kappa, do_kappa2, sig, manip, kappa, kappa2, status):
    """Every closed-form index of a stack of 4x4 K with three translational columns and one rotational.

    Parameters
    ----------
    K : (N, 4, 4) float64, finite or NaN
    perm : (4,) int, the translational columns then the rotational one
    colscale, colscale2 : (4,) float64, column factors of kappa and of the second kappa (K's order)
    sig : (N, 8) out, in the order of SIGMA_KEYS; manip, kappa, kappa2 : (N,) out
    status : (N,) int8 out: CODE_OK, CODE_NAN_INPUT or CODE_SINGULAR (as :func:`square_kernel`)
    """
    N = K.shape[0]
    B = BLOCK
    nslot = 4 if do_kappa2 else 2
    T = np.empty((nslot, 7, B))  # the tridiagonal forms of G, H (and of the second kappa's)
    lam = np.empty((nslot, B))
    step = np.empty((nslot, B))
    S = np.empty((6, B))  # J_p J_p^T for sigma_p_2_2 (00 11 22 10 20 21)
    pe = np.empty(B, dtype=np.int64)  # the power of two each pose was scaled by
    dd = np.empty(4)
    ee = np.empty(3)
    W = np.empty((4, 4))
    X = np.empty((4, 4))
    Ji = np.empty((4, 4))
    # the column factors in the reordered columns, and their inverses for H
    cs = np.empty((nslot, 4))
    for j in range(4):
        cs[0, j] = colscale[perm[j]]
        cs[1, j] = 1.0 / colscale[perm[j]]
        if do_kappa2:
            cs[2, j] = colscale2[perm[j]]
            cs[3, j] = 1.0 / colscale2[perm[j]]
    j0, j1, j2, j3 = perm[0], perm[1], perm[2], perm[3]
    for s0 in range(0, N, B):
        nb = min(B, N - s0)
        for t in range(nb):
            i = s0 + t
            Kt = K[i]
            # columns reordered: x y z (translation) then the rotation, so that J's rows are too
            A = (
                Kt[0, j0], Kt[0, j1], Kt[0, j2], Kt[0, j3], Kt[1, j0], Kt[1, j1], Kt[1, j2], Kt[1, j3],
                Kt[2, j0], Kt[2, j1], Kt[2, j2], Kt[2, j3], Kt[3, j0], Kt[3, j1], Kt[3, j2], Kt[3, j3],
            )  # fmt: skip
            total = 0.0
            for x in A:
                total += x
            good = not math.isnan(total)  # K is finite or NaN (checked before the call)
            p = _scale_of(A) if good else 0
            if p != 0:
                # far from 1: work on 2^-p K, exactly, so that no product overflows or turns subnormal
                A = (
                    math.ldexp(A[0], -p), math.ldexp(A[1], -p), math.ldexp(A[2], -p), math.ldexp(A[3], -p),
                    math.ldexp(A[4], -p), math.ldexp(A[5], -p), math.ldexp(A[6], -p), math.ldexp(A[7], -p),
                    math.ldexp(A[8], -p), math.ldexp(A[9], -p), math.ldexp(A[10], -p), math.ldexp(A[11], -p),
                    math.ldexp(A[12], -p), math.ldexp(A[13], -p), math.ldexp(A[14], -p), math.ldexp(A[15], -p),
                )  # fmt: skip
            det, J = inverse4(A)
            rc, deq = _rcond4(A, J, det) if det != 0.0 and good else (0.0, 0.0)
            # the minors lose digits, or are all rounding noise (rank 2 or less): redo by elimination
            if good and (rc < ADJUGATE_RCOND or deq < MINORS_DET_MIN):
                det, J = _by_elimination(A, W, X, Ji)
                rc = _rcond4(A, J, det)[0] if det != 0.0 else 0.0
            if not good:
                status[i] = CODE_NAN_INPUT
            elif not (rc >= RCOND_MIN):
                status[i] = CODE_SINGULAR
            else:
                status[i] = CODE_OK
            pe[t] = p
            manip[i] = ldexp_or_inf(1.0 / abs(det), -4 * p)  # and 1/|det K| by 2^(-n p)
            # J J^T once: its diagonal for the row sensitivities, its 3x3 block for sigma_p_2_2, all of it for H
            w = _gram((J[0], J[4], J[8], J[12], J[1], J[5], J[9], J[13],
                       J[2], J[6], J[10], J[14], J[3], J[7], J[11], J[15]))  # fmt: skip
            sig[i, 1], sig[i, 2], sig[i, 3], sig[i, 4], sig[i, 5], sig[i, 6], sig[i, 7] = _sigmas(J, w)
            S[0, t], S[1, t], S[2, t], S[3, t], S[4, t], S[5, t] = w[0], w[1], w[2], w[4], w[5], w[7]
            if do_kappa:
                k = _gram(A)
                # G = D K^T K D and H = D^-1 J J^T D^-1, for each kappa asked for
                for u in range(0, nslot, 2):
                    _store(T, lam, u, t, _scaled_tridiagonal(k, cs[u, 0], cs[u, 1], cs[u, 2], cs[u, 3]))
                    h = _scaled_tridiagonal(w, cs[u + 1, 0], cs[u + 1, 1], cs[u + 1, 2], cs[u + 1, 3])
                    _store(T, lam, u + 1, t, h)
        for t in range(nb):  # Smith's closed form: its arccos and cos are not vectorised
            i = s0 + t
            sig[i, 0] = math.sqrt(max(eig_max_3(S[0, t], S[1, t], S[2, t], S[3, t], S[4, t], S[5, t]), 0.0))
        if do_kappa:
            for u in range(nslot):
                _newton_max(T[u], lam[u], step[u], nb)
        for t in range(nb):
            i = s0 + t
            if status[i] != CODE_OK:
                fill = np.nan if status[i] == CODE_NAN_INPUT else np.inf
                sig[i, :] = fill
                manip[i] = fill
                kappa[i] = fill
                kappa2[i] = fill
                continue
            if do_kappa:
                for u in range(nslot):
                    if not (step[u, t] <= NEWTON_TOL * lam[u, t]):
                        # still moving (a nearly double eigenvalue): the scalar iteration takes it from here
                        for j in range(4):
                            dd[j] = T[u, j, t]
                        for j in range(3):
                            ee[j] = T[u, 4 + j, t]
                        lam[u, t] = tridiag_newton(dd, ee, 4, lam[u, t], 1.0)
                kappa[i] = math.sqrt(lam[0, t] * lam[1, t])
                if do_kappa2:
                    kappa2[i] = math.sqrt(lam[2, t] * lam[3, t])
            if pe[t] != 0:  # K = 2^p K': J = 2^-p J', so every sigma scales by 2^-p
                for c in range(8):
                    sig[i, c] = math.ldexp(sig[i, c], -pe[t])
