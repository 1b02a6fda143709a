"""Compiled closed forms for blocks of 4x4 K with three translational columns and one rotational.

The common case of :mod:`sensitivity._kernel_square`, written for the core's
throughput rather than its latency: per pose, every formula is straight-line
code on scalars (no loops over 4x4 arrays, no branch on the data), and the one
iterative part, the eigenvalues behind kappa, runs across a block of poses at
a time, which the compiler vectorises.  kappa is taken as
``sqrt(lambda_max(G) lambda_max(H))`` with ``G = D K^T K D`` and
``H = G^-1 = D^-1 J J^T D^-1`` (``D`` the column factors): two largest
eigenvalues, each by Newton from above on the tridiagonal recurrence.

A pose this path does not vouch for is flagged in ``redo`` and left to the
scalar kernel: entries beyond 2^+-SAFE_EXPONENT, NaN, a reciprocal condition
below ADJUGATE_RCOND (where the 2x2 minors lose digits; every singular K is
there).  A Newton iteration still moving after NEWTON_STEPS is finished by the
scalar one, so each kappa is the same whatever else the call computes.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from ._kernel_linalg import ADJUGATE_RCOND, SAFE_EXPONENT, eig_max_3, tridiag4, tridiag_newton
from ._validate import ZERO_COLUMN
from .result import CODE_OK

#: Poses per block: the Newton loop runs over a block at a time (measured: 128-512 alike).
BLOCK = 256
#: Newton steps across a block from the Gershgorin bound (the robot's poses need at most 10
#: for a simple largest eigenvalue; a nearly double one converges linearly, and is finished alone).
NEWTON_STEPS = 16
#: A largest eigenvalue is accepted when the last Newton step is below this times it: from
#: above, with n = 4 roots, the error is at most 4 times the step.
NEWTON_TOL = 1e-14
#: The range of the largest entry in which :mod:`sensitivity._kernel_square` works unscaled.
SMALLEST = 2.0 ** -(SAFE_EXPONENT + 1)
LARGEST = 2.0**SAFE_EXPONENT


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
def _scaled_tridiagonal(k00, k11, k22, k33, k10, k20, k30, k21, k31, k32, c0, c1, c2, c3):
    """The tridiagonal form of ``diag(c) M diag(c)`` (M symmetric 4x4, by its lower triangle), and its Gershgorin bound.

    Returns ``d0, d1, d2, d3, e0, e1, e2, bound`` (scalars: a helper that took
    arrays would pay for reference counting at every pose).
    """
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
def block_kernel(K, perm, colscale, colscale2, do_kappa, do_kappa2, sig, manip, kappa, kappa2, status, redo):
    """Every closed-form index of a stack of 4x4 K, for the poses it vouches for.

    Parameters
    ----------
    K : (N, 4, 4) float64
    perm : (4,) int, the translational columns then the rotational one
    colscale, colscale2 : (4,) float64, column factors of kappa and of the second kappa (K's order)
    sig : (N, 8) out, in the order of SIGMA_KEYS; manip, kappa, kappa2 : (N,) out
    status : (N,) int8 out, CODE_OK where ``redo`` is False
    redo : (N,) bool out, True where the scalar kernel must compute the pose instead
    """
    N = K.shape[0]
    B = BLOCK
    nslot = 4 if do_kappa2 else 2
    T = np.empty((nslot, 7, B))  # the tridiagonal forms of G, H (and of the second kappa's)
    lam = np.empty((nslot, B))
    step = np.empty((nslot, B))
    S = np.empty((6, B))  # J_p J_p^T for sigma_p_2_2
    dd = np.empty(4)
    ee = np.empty(3)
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
            Kt = K[s0 + t]
            # columns reordered: x y z (translation) then the rotation, so that J's rows are too
            a00, a01, a02, a03 = Kt[0, j0], Kt[0, j1], Kt[0, j2], Kt[0, j3]
            a10, a11, a12, a13 = Kt[1, j0], Kt[1, j1], Kt[1, j2], Kt[1, j3]
            a20, a21, a22, a23 = Kt[2, j0], Kt[2, j1], Kt[2, j2], Kt[2, j3]
            a30, a31, a32, a33 = Kt[3, j0], Kt[3, j1], Kt[3, j2], Kt[3, j3]
            big = max(
                max(max(abs(a00), abs(a01)), max(abs(a02), abs(a03))),
                max(max(abs(a10), abs(a11)), max(abs(a12), abs(a13))),
            )
            big = max(
                big,
                max(
                    max(max(abs(a20), abs(a21)), max(abs(a22), abs(a23))),
                    max(max(abs(a30), abs(a31)), max(abs(a32), abs(a33))),
                ),
            )
            # the inverse by 2x2 minors (as _kernel_linalg.invert4)
            s0_ = a00 * a11 - a10 * a01
            s1 = a00 * a12 - a10 * a02
            s2 = a00 * a13 - a10 * a03
            s3 = a01 * a12 - a11 * a02
            s4 = a01 * a13 - a11 * a03
            s5 = a02 * a13 - a12 * a03
            c5 = a22 * a33 - a32 * a23
            c4 = a21 * a33 - a31 * a23
            c3 = a21 * a32 - a31 * a22
            c2 = a20 * a33 - a30 * a23
            c1 = a20 * a32 - a30 * a22
            c0 = a20 * a31 - a30 * a21
            det = s0_ * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0
            inv = 1.0 / det
            b00 = (a11 * c5 - a12 * c4 + a13 * c3) * inv
            b01 = (-a01 * c5 + a02 * c4 - a03 * c3) * inv
            b02 = (a31 * s5 - a32 * s4 + a33 * s3) * inv
            b03 = (-a21 * s5 + a22 * s4 - a23 * s3) * inv
            b10 = (-a10 * c5 + a12 * c2 - a13 * c1) * inv
            b11 = (a00 * c5 - a02 * c2 + a03 * c1) * inv
            b12 = (-a30 * s5 + a32 * s2 - a33 * s1) * inv
            b13 = (a20 * s5 - a22 * s2 + a23 * s1) * inv
            b20 = (a10 * c4 - a11 * c2 + a13 * c0) * inv
            b21 = (-a00 * c4 + a01 * c2 - a03 * c0) * inv
            b22 = (a30 * s4 - a31 * s2 + a33 * s0_) * inv
            b23 = (-a20 * s4 + a21 * s2 - a23 * s0_) * inv
            b30 = (-a10 * c3 + a11 * c1 - a12 * c0) * inv
            b31 = (a00 * c3 - a01 * c1 + a02 * c0) * inv
            b32 = (-a30 * s3 + a31 * s1 - a32 * s0_) * inv
            b33 = (a20 * s3 - a21 * s1 + a22 * s0_) * inv
            # the unit-free reciprocal condition (as _kernel_linalg.equilibrate and rcond)
            r0 = 1.0 / np.sqrt(a00 * a00 + a01 * a01 + a02 * a02 + a03 * a03)
            r1 = 1.0 / np.sqrt(a10 * a10 + a11 * a11 + a12 * a12 + a13 * a13)
            r2 = 1.0 / np.sqrt(a20 * a20 + a21 * a21 + a22 * a22 + a23 * a23)
            r3 = 1.0 / np.sqrt(a30 * a30 + a31 * a31 + a32 * a32 + a33 * a33)
            n0 = np.sqrt((a00 * r0) ** 2 + (a10 * r1) ** 2 + (a20 * r2) ** 2 + (a30 * r3) ** 2)
            n1 = np.sqrt((a01 * r0) ** 2 + (a11 * r1) ** 2 + (a21 * r2) ** 2 + (a31 * r3) ** 2)
            n2 = np.sqrt((a02 * r0) ** 2 + (a12 * r1) ** 2 + (a22 * r2) ** 2 + (a32 * r3) ** 2)
            n3 = np.sqrt((a03 * r0) ** 2 + (a13 * r1) ** 2 + (a23 * r2) ** 2 + (a33 * r3) ** 2)
            nk = max(
                max((abs(a00) * r0 + abs(a10) * r1 + abs(a20) * r2 + abs(a30) * r3) / n0,
                    (abs(a01) * r0 + abs(a11) * r1 + abs(a21) * r2 + abs(a31) * r3) / n1),
                max((abs(a02) * r0 + abs(a12) * r1 + abs(a22) * r2 + abs(a32) * r3) / n2,
                    (abs(a03) * r0 + abs(a13) * r1 + abs(a23) * r2 + abs(a33) * r3) / n3),
            )  # fmt: skip
            nj = max(
                max((n0 * abs(b00) + n1 * abs(b10) + n2 * abs(b20) + n3 * abs(b30)) / r0,
                    (n0 * abs(b01) + n1 * abs(b11) + n2 * abs(b21) + n3 * abs(b31)) / r1),
                max((n0 * abs(b02) + n1 * abs(b12) + n2 * abs(b22) + n3 * abs(b32)) / r2,
                    (n0 * abs(b03) + n1 * abs(b13) + n2 * abs(b23) + n3 * abs(b33)) / r3),
            )  # fmt: skip
            rc = 1.0 / (nk * nj)
            nmax = max(max(n0, n1), max(n2, n3))
            rmin = min(min(r0, r1), min(r2, r3))
            # the scalar kernel's tests, every one: its range, no rounding-noise column or
            # row (rcond's ZERO_COLUMN), and minors it trusts; NaN fails them all
            good = (
                (big >= SMALLEST)
                & (big < LARGEST)
                & (min(min(n0, n1), min(n2, n3)) > ZERO_COLUMN * nmax)
                & (ZERO_COLUMN * max(max(r0, r1), max(r2, r3)) < rmin)
                & (rc >= ADJUGATE_RCOND)
            )
            i = s0 + t
            redo[i] = not good
            status[i] = CODE_OK
            manip[i] = 1.0 / abs(det)
            # sigma_p: rows 0-2 of J; sigma_r: row 3
            q0 = abs(b00) + abs(b01) + abs(b02) + abs(b03)
            q1 = abs(b10) + abs(b11) + abs(b12) + abs(b13)
            q2 = abs(b20) + abs(b21) + abs(b22) + abs(b23)
            q3 = abs(b30) + abs(b31) + abs(b32) + abs(b33)
            S00 = b00 * b00 + b01 * b01 + b02 * b02 + b03 * b03
            S11 = b10 * b10 + b11 * b11 + b12 * b12 + b13 * b13
            S22 = b20 * b20 + b21 * b21 + b22 * b22 + b23 * b23
            S33 = b30 * b30 + b31 * b31 + b32 * b32 + b33 * b33
            S10 = b00 * b10 + b01 * b11 + b02 * b12 + b03 * b13
            S20 = b00 * b20 + b01 * b21 + b02 * b22 + b03 * b23
            S30 = b00 * b30 + b01 * b31 + b02 * b32 + b03 * b33
            S21 = b10 * b20 + b11 * b21 + b12 * b22 + b13 * b23
            S31 = b10 * b30 + b11 * b31 + b12 * b32 + b13 * b33
            S32 = b20 * b30 + b21 * b31 + b22 * b32 + b23 * b33
            S[0, t] = S00
            S[1, t] = S11
            S[2, t] = S22
            S[3, t] = S10
            S[4, t] = S20
            S[5, t] = S21
            sig[i, 1] = np.sqrt(max(max(S00, S11), S22))
            sig[i, 3] = max(max(q0, q1), q2)
            # (inf, 2): the 8 vertices J s, s in {-1, 1}^4 with s_0 = +1 (the rest by symmetry)
            best = 0.0
            for m1 in (-1.0, 1.0):
                for m2 in (-1.0, 1.0):
                    x0 = b00 + m1 * b01 + m2 * b02
                    x1 = b10 + m1 * b11 + m2 * b12
                    x2 = b20 + m1 * b21 + m2 * b22
                    y0 = x0 + b03
                    y1 = x1 + b13
                    y2 = x2 + b23
                    z0 = x0 - b03
                    z1 = x1 - b13
                    z2 = x2 - b23
                    best = max(best, max(y0 * y0 + y1 * y1 + y2 * y2, z0 * z0 + z1 * z1 + z2 * z2))
            sig[i, 2] = np.sqrt(best)
            sig[i, 4] = np.sqrt(S33)
            sig[i, 5] = sig[i, 4]
            sig[i, 6] = q3
            sig[i, 7] = q3
            if do_kappa:
                k00 = a00 * a00 + a10 * a10 + a20 * a20 + a30 * a30
                k11 = a01 * a01 + a11 * a11 + a21 * a21 + a31 * a31
                k22 = a02 * a02 + a12 * a12 + a22 * a22 + a32 * a32
                k33 = a03 * a03 + a13 * a13 + a23 * a23 + a33 * a33
                k10 = a00 * a01 + a10 * a11 + a20 * a21 + a30 * a31
                k20 = a00 * a02 + a10 * a12 + a20 * a22 + a30 * a32
                k30 = a00 * a03 + a10 * a13 + a20 * a23 + a30 * a33
                k21 = a01 * a02 + a11 * a12 + a21 * a22 + a31 * a32
                k31 = a01 * a03 + a11 * a13 + a21 * a23 + a31 * a33
                k32 = a02 * a03 + a12 * a13 + a22 * a23 + a32 * a33
                for u in range(nslot):
                    c0, c1, c2, c3 = cs[u, 0], cs[u, 1], cs[u, 2], cs[u, 3]
                    if u % 2 == 0:  # G = D K^T K D
                        r = _scaled_tridiagonal(k00, k11, k22, k33, k10, k20, k30, k21, k31, k32, c0, c1, c2, c3)
                    else:  # H = D^-1 J J^T D^-1
                        r = _scaled_tridiagonal(S00, S11, S22, S33, S10, S20, S30, S21, S31, S32, c0, c1, c2, c3)
                    for j in range(7):
                        T[u, j, t] = r[j]
                    lam[u, t] = r[7]
        for t in range(nb):  # Smith's closed form: its arccos and cos are not vectorised
            sig[s0 + t, 0] = np.sqrt(max(eig_max_3(S[0, t], S[1, t], S[2, t], S[3, t], S[4, t], S[5, t]), 0.0))
        if not do_kappa:
            continue
        for u in range(nslot):
            _newton_max(T[u], lam[u], step[u], nb)
        for t in range(nb):
            for u in range(nslot):
                if not (step[u, t] <= NEWTON_TOL * lam[u, t]):
                    # still moving (a nearly double eigenvalue): the scalar iteration takes it from here
                    for j in range(4):
                        dd[j] = T[u, j, t]
                    for j in range(3):
                        ee[j] = T[u, 4 + j, t]
                    lam[u, t] = tridiag_newton(dd, ee, 4, lam[u, t], 1.0)
            kappa[s0 + t] = math.sqrt(lam[0, t] * lam[1, t])
            if do_kappa2:
                kappa2[s0 + t] = math.sqrt(lam[2, t] * lam[3, t])
