"""Compiled extreme eigenvalues of small symmetric matrices (numba), for the closed forms.

Smith's closed form for 3x3; otherwise Householder tridiagonalisation, then
Newton on the determinant's three-term recurrence from both ends of the
spectrum (stable, unlike the coefficients of the characteristic polynomial).
Used by :mod:`sensitivity._kernel_square` and :mod:`sensitivity._kernel_block`;
the tests hold their results against numpy.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit


@jit
def eig_max_3(s00, s11, s22, s01, s02, s12):
    """Largest eigenvalue of the symmetric 3x3 with these entries (Smith's trigonometric closed form).

    Accurate for the largest root even when it is double: there the angle is
    near 0, where cos is flat.
    """
    q = (s00 + s11 + s22) / 3.0
    p1 = s01 * s01 + s02 * s02 + s12 * s12
    a0 = s00 - q
    a1 = s11 - q
    a2 = s22 - q
    p2 = a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * p1
    if p2 <= 1e-300:
        return q
    p = np.sqrt(p2 / 6.0)
    det = a0 * (a1 * a2 - s12 * s12) - s01 * (s01 * a2 - s12 * s02) + s02 * (s01 * s12 - a1 * s02)
    half = det / (2.0 * p * p * p)
    half = min(1.0, max(-1.0, half))
    return q + 2.0 * p * np.cos(np.arccos(half) / 3.0)


@jit
def sym_eig_max(S, k):
    """Largest eigenvalue of the symmetric ``S[:k, :k]`` (closed form for k <= 3, else Jacobi)."""
    if k == 1:
        return S[0, 0]
    if k == 2:
        mid = 0.5 * (S[0, 0] + S[1, 1])
        half = 0.5 * (S[0, 0] - S[1, 1])
        return mid + np.sqrt(half * half + S[0, 1] * S[0, 1])
    if k == 3:
        return eig_max_3(S[0, 0], S[1, 1], S[2, 2], S[0, 1], S[0, 2], S[1, 2])
    for _sweep in range(60):
        off = 0.0
        diag = 0.0
        for p in range(k):
            diag += S[p, p] * S[p, p]
            for q in range(p + 1, k):
                off += S[p, q] * S[p, q]
        if off <= 1e-34 * diag:
            break
        for p in range(k - 1):
            for q in range(p + 1, k):
                apq = S[p, q]
                if apq == 0.0:
                    continue
                app = S[p, p]
                aqq = S[q, q]
                tau = (aqq - app) / (2.0 * apq)
                if abs(tau) > 1e150:
                    t = 0.5 / tau
                else:
                    t = (1.0 if tau >= 0.0 else -1.0) / (abs(tau) + np.sqrt(1.0 + tau * tau))
                c = 1.0 / np.sqrt(1.0 + t * t)
                s = t * c
                for r in range(k):
                    if r != p and r != q:
                        arp = S[r, p]
                        arq = S[r, q]
                        S[r, p] = c * arp - s * arq
                        S[p, r] = S[r, p]
                        S[r, q] = s * arp + c * arq
                        S[q, r] = S[r, q]
                S[p, p] = app - t * apq
                S[q, q] = aqq + t * apq
                S[p, q] = 0.0
                S[q, p] = 0.0
    best = S[0, 0]
    for p in range(1, k):
        best = max(best, S[p, p])
    return best


@jit
def _tridiagonalize(S, k, d, e, v):
    """Householder reduction of the symmetric ``S[:k, :k]`` (destroyed) to tridiagonal.

    On return ``d[:k]`` is the diagonal and ``e[:k-1]`` the off-diagonal.
    """
    for j in range(k - 2):
        xn = 0.0
        for i in range(j + 1, k):
            xn += S[i, j] * S[i, j]
        xn = np.sqrt(xn)
        if xn == 0.0:
            e[j] = 0.0
            continue
        alpha = -xn if S[j + 1, j] >= 0.0 else xn
        for i in range(j + 1, k):
            v[i] = S[i, j]
        v[j + 1] -= alpha
        vn = 0.0
        for i in range(j + 1, k):
            vn += v[i] * v[i]
        e[j] = alpha
        beta = 2.0 / vn
        # A <- H A H with H = I - beta v v^T:  A -= v w^T + w v^T,
        # w = p - (beta/2)(v.p) v, p = beta A v (d holds p and w meanwhile)
        vp = 0.0
        for i in range(j + 1, k):
            acc = 0.0
            for c in range(j + 1, k):
                acc += S[i, c] * v[c]
            d[i] = beta * acc
            vp += v[i] * d[i]
        half = 0.5 * beta * vp
        for i in range(j + 1, k):
            d[i] -= half * v[i]
        for i in range(j + 1, k):
            for c in range(j + 1, k):
                S[i, c] -= v[i] * d[c] + d[i] * v[c]
    for i in range(k):
        d[i] = S[i, i]
    if k >= 2:
        e[k - 2] = S[k - 1, k - 2]


@jit
def tridiag4(g00, g11, g22, g33, g10, g20, g30, g21, g31, g32):
    """:func:`_tridiagonalize` for a 4x4 given by its lower triangle, in scalars (the same two reflections).

    Returns the diagonal ``d0..d3`` and the off-diagonal ``e0..e2``.
    """
    # first reflection: zero (g20, g30) against g10
    xn = np.sqrt(g10 * g10 + g20 * g20 + g30 * g30)
    e0 = 0.0
    if xn > 0.0:
        alpha = -xn if g10 >= 0.0 else xn
        v1 = g10 - alpha
        v2 = g20
        v3 = g30
        beta = 2.0 / (v1 * v1 + v2 * v2 + v3 * v3)
        p1 = beta * (g11 * v1 + g21 * v2 + g31 * v3)
        p2 = beta * (g21 * v1 + g22 * v2 + g32 * v3)
        p3 = beta * (g31 * v1 + g32 * v2 + g33 * v3)
        h = 0.5 * beta * (v1 * p1 + v2 * p2 + v3 * p3)
        w1 = p1 - h * v1
        w2 = p2 - h * v2
        w3 = p3 - h * v3
        g11 -= 2.0 * v1 * w1
        g22 -= 2.0 * v2 * w2
        g33 -= 2.0 * v3 * w3
        g21 -= v2 * w1 + w2 * v1
        g31 -= v3 * w1 + w3 * v1
        g32 -= v3 * w2 + w3 * v2
        e0 = alpha
    # second reflection: zero g31 against g21 in the trailing 3x3
    xn = np.sqrt(g21 * g21 + g31 * g31)
    e1 = g21
    if xn > 0.0:
        alpha = -xn if g21 >= 0.0 else xn
        v2 = g21 - alpha
        v3 = g31
        beta = 2.0 / (v2 * v2 + v3 * v3)
        p2 = beta * (g22 * v2 + g32 * v3)
        p3 = beta * (g32 * v2 + g33 * v3)
        h = 0.5 * beta * (v2 * p2 + v3 * p3)
        w2 = p2 - h * v2
        w3 = p3 - h * v3
        g22 -= 2.0 * v2 * w2
        g33 -= 2.0 * v3 * w3
        g32 -= v3 * w2 + w3 * v2
        e1 = alpha
    return g00, g11, g22, g33, e0, e1, g32


@jit
def _tridiagonalize4(S, d, e):
    """:func:`tridiag4` of the symmetric 4x4 ``S``, into ``d`` (4,) and ``e`` (3,)."""
    d[0], d[1], d[2], d[3], e[0], e[1], e[2] = tridiag4(
        S[0, 0], S[1, 1], S[2, 2], S[3, 3], S[1, 0], S[2, 0], S[3, 0], S[2, 1], S[3, 1], S[3, 2]
    )


@jit
def tridiag_newton(d, e, k, lam, sign):
    """Newton on det(T - lam I) from outside the spectrum (monotone for a real-rooted polynomial).

    ``sign=+1`` starts above the spectrum and converges down to the largest
    eigenvalue, ``sign=-1`` starts below and converges up to the smallest.
    The determinant comes from the three-term recurrence (stable, unlike the
    coefficients of the characteristic polynomial), so even nearly repeated
    eigenvalues are found to about eps ||T||.
    """
    for _it in range(300):
        p0 = 1.0
        p1 = d[0] - lam
        dp0 = 0.0
        dp1 = -1.0
        for i in range(1, k):
            e2 = e[i - 1] * e[i - 1]
            p2 = (d[i] - lam) * p1 - e2 * p0
            dp2 = (d[i] - lam) * dp1 - p1 - e2 * dp0
            p0 = p1
            p1 = p2
            dp0 = dp1
            dp1 = dp2
        if dp1 == 0.0:
            break
        step = sign * p1 / dp1
        new = lam - sign * step
        # monotone: stop when the step turns back (rounding) or no longer moves lam
        if not (step > 0.0) or new == lam:
            break
        lam = new
    return lam


@jit
def gram_extremes(S, k, d, e, v):
    """Largest and smallest eigenvalue of the symmetric positive semidefinite ``S[:k, :k]``."""
    if k == 4:
        _tridiagonalize4(S, d, e)
    else:
        _tridiagonalize(S, k, d, e, v)
    upper = -np.inf
    for i in range(k):
        g = d[i]
        if i > 0:
            g += abs(e[i - 1])
        if i < k - 1:
            g += abs(e[i])
        upper = max(upper, g)
    lmax = tridiag_newton(d, e, k, upper, 1.0)
    lmin = tridiag_newton(d, e, k, 0.0, -1.0)  # a Gram matrix has no negative eigenvalue
    return lmax, lmin
