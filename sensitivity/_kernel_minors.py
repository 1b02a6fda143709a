"""The 3x3 and 4x4 inverses by minors of a K array, with the conditioning the closed-form kernels judge them by
(numba): shared by the certificate of a regular K and the capability kernel."""

from __future__ import annotations

from ._jit import jit
from ._kernel_block import _rcond4
from ._kernel_linalg import ADJUGATE_RCOND, MINORS_DET_MIN, inverse4
from ._kernel_tri import _inverse3, _rcond3


@jit(inline=True)
def minors3(Kt):
    """(A, det, J, rcond, |det| equilibrated) of the 3x3 array Kt, A and J = A^-1 row-major 9-tuples."""
    A = (Kt[0, 0], Kt[0, 1], Kt[0, 2], Kt[1, 0], Kt[1, 1], Kt[1, 2], Kt[2, 0], Kt[2, 1], Kt[2, 2])
    det, J = _inverse3(A)
    rc, deq = _rcond3(A, J, det) if det != 0.0 else (0.0, 0.0)
    return A, det, J, rc, deq


@jit(inline=True)
def minors4(Kt):
    """(A, det, J, rcond, |det| equilibrated) of the 4x4 array Kt, A and J = A^-1 row-major 16-tuples."""
    A = (
        Kt[0, 0], Kt[0, 1], Kt[0, 2], Kt[0, 3], Kt[1, 0], Kt[1, 1], Kt[1, 2], Kt[1, 3],
        Kt[2, 0], Kt[2, 1], Kt[2, 2], Kt[2, 3], Kt[3, 0], Kt[3, 1], Kt[3, 2], Kt[3, 3],
    )  # fmt: skip
    det, J = inverse4(A)
    rc, deq = _rcond4(A, J, det) if det != 0.0 else (0.0, 0.0)
    return A, det, J, rc, deq


@jit(inline=True)
def trusted(rc, deq):
    """Whether an inverse by minors is trusted, as the closed-form kernels trust it (else they eliminate): at rank
    n - 2 or less every minor is rounding noise, and so would be the rcond measured with it."""
    return rc >= ADJUGATE_RCOND and deq >= MINORS_DET_MIN


@jit
def to_array(J, Ji, n):
    """The row-major tuple J into the n x n array Ji."""
    for k in range(n * n):
        Ji[k // n, k % n] = J[k]
