"""Compiled certificate of a regular K (numba): full rank and a bounded condition number, without eigenvalues.

What the pipeline needs of a pose whose indices it will not keep (one in a collision) is only whether K is
singular.  The closed-form kernels answer that with every index; this answers it for nearly every pose from
``K^-1`` alone: the engine's unit-free rank test with a wide margin (:func:`rcond` at least ``rcond_min``, an
inverse by minors only where it stands for the rank), and kappa of the homogenised ``K D`` bounded by its
Frobenius form ``|K D|_F |D^-1 K^-1|_F`` (at least kappa, at most n times it).  A pose it does not certify is
left to the full kernels.
"""

from __future__ import annotations

import numpy as np

from ._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test HAVE_NUMBA here)
from ._kernel_block import LARGEST, SMALLEST
from ._kernel_linalg import MINORS_DET_MIN, equilibrate, invert, rcond
from ._kernel_minors import minors3, minors4


@jit(inline=True)
def _frobenius_ok(A, J, colscale, n, kappa_max):
    """|A D|_F |D^-1 J|_F <= kappa_max for A and J = A^-1 row-major (n*n tuples or flat arrays; D = diag(colscale))."""
    fk = 0.0
    fj = 0.0
    for k in range(n * n):
        a = A[k] * colscale[k % n]
        b = J[k] / colscale[k // n]
        fk += a * a
        fj += b * b
    return fk * fj <= kappa_max * kappa_max


@jit(inline=True)
def _sure(rc, deq, rcond_min):
    """Whether an inverse by minors stands for the rank (its equilibrated |det| at least MINORS_DET_MIN: at rank
    n - 2 or less every minor is rounding noise, and so would be the rcond measured with it) and its rcond is at
    least ``rcond_min`` (below ADJUGATE_RCOND its digits are fewer, about cond^2 eps, still far more than a
    certificate of four decades' margin needs)."""
    return deq >= MINORS_DET_MIN and rc >= rcond_min


@jit
def _general(Kt, colscale, rcond_min, kappa_max, W, Ji, ri, cn):
    """The certificate of an n x n K (n other than 3 or 4) by elimination and the array forms."""
    n = Kt.shape[0]
    if invert(Kt, W, Ji) == 0.0:
        return False
    equilibrate(Kt, ri, cn)
    if not (rcond(Kt, Ji, ri, cn) >= rcond_min):
        return False
    return _frobenius_ok(Kt.ravel(), Ji.ravel(), colscale, n, kappa_max)  # both C-ordered: row-major as the tuples


@jit
def regular_kernel(K, colscale, rcond_min, kappa_max, out):
    """``out[t]`` True where K[t] (N, n, n) is certainly regular: finite, with entries that need no scaling
    (within 2^+-SAFE_EXPONENT, as the kernels take them), rcond of the equilibrated K at least ``rcond_min``, and
    ``|K D|_F |D^-1 K^-1|_F <= kappa_max`` (D = diag(colscale)).  False: not known."""
    N, n, _ = K.shape
    W = np.empty((n, n))
    Ji = np.empty((n, n))
    ri = np.empty(n)
    cn = np.empty(n)
    for t in range(N):
        Kt = K[t]
        out[t] = False
        big = 0.0
        for i in range(n):
            for j in range(n):
                big = max(big, abs(Kt[i, j]))
        if not (big < LARGEST and big >= SMALLEST):  # NaN, inf, zero or a K the kernels would scale
            continue
        if n == 3:  # straight-line code on scalars, as the closed-form kernels' own
            A, det, J, rc, deq = minors3(Kt)
            out[t] = _sure(rc, deq, rcond_min) and _frobenius_ok(A, J, colscale, 3, kappa_max)
        elif n == 4:
            A, det, J, rc, deq = minors4(Kt)
            out[t] = _sure(rc, deq, rcond_min) and _frobenius_ok(A, J, colscale, 4, kappa_max)
        else:
            out[t] = _general(Kt, colscale, rcond_min, kappa_max, W, Ji, ri, cn)
