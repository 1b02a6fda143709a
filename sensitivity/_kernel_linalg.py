"""Compiled small dense linear algebra for the closed forms (numba): inverses and the condition test.

Inverses (by 2x2 minors for 4x4, by Gauss-Jordan elimination with partial
pivoting otherwise) and the unit-free reciprocal condition number; the extreme
eigenvalues are in :mod:`sensitivity._kernel_eigen`.  Used by
:mod:`sensitivity._kernel_square` and :mod:`sensitivity._kernel_block`; the
tests hold their results against numpy.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from ._validate import ZERO_COLUMN

#: Inside this range of entry magnitudes the kernels' products (Gram matrices,
#: determinants, their recurrences) neither overflow nor reach subnormal numbers.
SAFE_EXPONENT = 60

#: Below this reciprocal condition the 4x4 inverse by minors is redone by
#: elimination with pivoting (minors lose about cond^2 eps; elimination cond eps).
ADJUGATE_RCOND = 1e-3

#: The inverse by minors is trusted only when |det| of the row- and column-equilibrated
#: matrix is at least this.  At rank n - 2 or less every minor and the determinant are
#: rounding noise (about 1e-15 relative): their quotient is then a moderate matrix that
#: is no inverse at all, and its condition estimate looks healthy.  Above this bound the
#: determinant is far from that noise, the condition number is at most about 16 / MINORS_DET_MIN,
#: and the minors' error (cond^2 eps) leaves the estimate meaningful; below it,
#: pivoted elimination, whose tiny pivots show any loss of rank, decides.
MINORS_DET_MIN = 1e-5


@jit
def invert(K, W, Ji):
    """Gauss-Jordan inverse of square ``K`` into ``Ji``; returns det(K) (0.0 if singular)."""
    n = K.shape[0]
    for i in range(n):
        for j in range(n):
            W[i, j] = K[i, j]
            Ji[i, j] = 1.0 if i == j else 0.0
    det = 1.0
    for c in range(n):
        p = c
        best = abs(W[c, c])
        for i in range(c + 1, n):
            if abs(W[i, c]) > best:
                best = abs(W[i, c])
                p = i
        if best == 0.0:
            return 0.0
        if p != c:
            for j in range(n):
                W[p, j], W[c, j] = W[c, j], W[p, j]
                Ji[p, j], Ji[c, j] = Ji[c, j], Ji[p, j]
            det = -det
        piv = W[c, c]
        det *= piv
        inv = 1.0 / piv
        for j in range(n):
            W[c, j] *= inv
            Ji[c, j] *= inv
        for i in range(n):
            if i != c:
                f = W[i, c]
                if f != 0.0:
                    for j in range(n):
                        W[i, j] -= f * W[c, j]
                        Ji[i, j] -= f * Ji[c, j]
    return det


@jit(inline=True)
def inverse4(A):
    """det and inverse of the 4x4 ``A`` (a row-major 16-tuple, the inverse likewise) by its 2x2 minors.

    Branch-free with independent products, so it runs several times faster
    than elimination on a latency-bound core; its accuracy matches
    elimination's to within a small factor at the conditions we accept
    (reciprocal condition >= ADJUGATE_RCOND), which the tests check against numpy.
    """
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23, a30, a31, a32, a33 = A
    s0 = a00 * a11 - a10 * a01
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
    det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0
    inv = 1.0 / det
    return det, (
        (a11 * c5 - a12 * c4 + a13 * c3) * inv,
        (-a01 * c5 + a02 * c4 - a03 * c3) * inv,
        (a31 * s5 - a32 * s4 + a33 * s3) * inv,
        (-a21 * s5 + a22 * s4 - a23 * s3) * inv,
        (-a10 * c5 + a12 * c2 - a13 * c1) * inv,
        (a00 * c5 - a02 * c2 + a03 * c1) * inv,
        (-a30 * s5 + a32 * s2 - a33 * s1) * inv,
        (a20 * s5 - a22 * s2 + a23 * s1) * inv,
        (a10 * c4 - a11 * c2 + a13 * c0) * inv,
        (-a00 * c4 + a01 * c2 - a03 * c0) * inv,
        (a30 * s4 - a31 * s2 + a33 * s0) * inv,
        (-a20 * s4 + a21 * s2 - a23 * s0) * inv,
        (-a10 * c3 + a11 * c1 - a12 * c0) * inv,
        (a00 * c3 - a01 * c1 + a02 * c0) * inv,
        (-a30 * s3 + a31 * s1 - a32 * s0) * inv,
        (a20 * s3 - a21 * s1 + a22 * s0) * inv,
    )


@jit
def invert4(K, Ji):
    """:func:`inverse4` of a 4x4 array ``K`` into ``Ji``; returns det(K) (Ji untouched when it is 0)."""
    det, B = inverse4(
        (K[0, 0], K[0, 1], K[0, 2], K[0, 3], K[1, 0], K[1, 1], K[1, 2], K[1, 3],
         K[2, 0], K[2, 1], K[2, 2], K[2, 3], K[3, 0], K[3, 1], K[3, 2], K[3, 3])
    )  # fmt: skip
    if det == 0.0:
        return 0.0
    for i in range(4):
        for j in range(4):
            Ji[i, j] = B[4 * i + j]
    return det


@jit
def invert3(K, Ji):
    """The inverse of a 3x3 array ``K`` into ``Ji`` by its adjugate; returns det(K) (Ji untouched when it is 0).

    Like :func:`invert4`, the callers redo it by elimination where the minors lose digits (ADJUGATE_RCOND).
    """
    c00 = K[1, 1] * K[2, 2] - K[1, 2] * K[2, 1]
    c01 = K[1, 2] * K[2, 0] - K[1, 0] * K[2, 2]
    c02 = K[1, 0] * K[2, 1] - K[1, 1] * K[2, 0]
    det = K[0, 0] * c00 + K[0, 1] * c01 + K[0, 2] * c02
    if det == 0.0 or not (abs(det) < np.inf):
        return 0.0
    inv = 1.0 / det
    Ji[0, 0], Ji[1, 0], Ji[2, 0] = c00 * inv, c01 * inv, c02 * inv
    Ji[0, 1] = (K[0, 2] * K[2, 1] - K[0, 1] * K[2, 2]) * inv
    Ji[1, 1] = (K[0, 0] * K[2, 2] - K[0, 2] * K[2, 0]) * inv
    Ji[2, 1] = (K[0, 1] * K[2, 0] - K[0, 0] * K[2, 1]) * inv
    Ji[0, 2] = (K[0, 1] * K[1, 2] - K[0, 2] * K[1, 1]) * inv
    Ji[1, 2] = (K[0, 2] * K[1, 0] - K[0, 0] * K[1, 2]) * inv
    Ji[2, 2] = (K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0]) * inv
    return det


@jit(inline=True)
def ldexp_or_inf(x, p):
    """x * 2^p, inf where that leaves the range of doubles (math.ldexp raises instead)."""
    if x == 0.0 or not (abs(x) < np.inf):
        return x
    m, q = math.frexp(x)
    if q + p > 1024:
        return np.inf
    if q + p < -1074:
        return 0.0
    return math.ldexp(x, p)


@jit(inline=True)
def equilibrated_det(det, ri, cn, n):
    """|det| of ``diag(ri) K diag(1/cn)`` from det(K): in [0, 1], 0 when K has lost rank."""
    out = abs(det)
    for j in range(n):
        out *= ri[j] / cn[j]
    return out


@jit
def equilibrate(K, ri, cn):
    """Inverse row norms ``ri`` of K (0 for a zero row), then column norms ``cn`` of ``diag(ri) K``.

    The scaling of :func:`rcond` (inverses, so that it multiplies instead of dividing).
    """
    n = K.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += K[i, j] * K[i, j]
        ri[i] = 1.0 / np.sqrt(acc) if acc > 0.0 else 0.0
    for j in range(n):
        acc = 0.0
        for i in range(n):
            x = K[i, j] * ri[i]
            acc += x * x
        cn[j] = np.sqrt(acc)


@jit
def rcond(K, Ji, ri, cn):
    """Reciprocal 1-norm condition number of ``E = diag(ri) K diag(1/cn)``, K equilibrated both ways.

    ``ri``, ``cn`` come from :func:`equilibrate`; ``Ji`` is K's inverse, so
    ``E^-1 = diag(cn) Ji diag(1/ri)``.  Scaling rows and columns makes the test
    blind to units (columns) and to a chain near a serial singularity, whose
    row of K is huge (rows), and leaves only a loss of rank.  0.0 for a
    (numerically) zero row or column.
    """
    n = K.shape[0]
    norm_k = 0.0
    norm_j = 0.0
    cmax = 0.0
    rmin = np.inf
    for j in range(n):
        cmax = max(cmax, cn[j])
        rmin = min(rmin, ri[j])
    for j in range(n):
        # a column, or a row, of pure rounding noise next to the others (ri is 1 / row norm)
        if not (cn[j] > ZERO_COLUMN * cmax) or not (ZERO_COLUMN * ri[j] < rmin) or ri[j] == 0.0:
            return 0.0
    for j in range(n):
        a1 = 0.0
        b1 = 0.0
        for i in range(n):
            a1 += abs(K[i, j]) * ri[i]
            b1 += cn[i] * abs(Ji[i, j])
        norm_k = max(norm_k, a1 / cn[j])
        norm_j = max(norm_j, b1 / ri[j])
    return 1.0 / (norm_k * norm_j)
