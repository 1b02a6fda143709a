"""Input checks shared by every back end: shapes, index sets, rank.

The checks run before any work, and their messages name the argument and the
broken condition (as scipy.optimize does).
"""

from __future__ import annotations

import numpy as np

from .errors import SensitivityError

#: A ``K`` whose column-equilibrated reciprocal condition number is below this
#: is treated as rank deficient (a parallel singularity).  Columns are scaled
#: to unit 2-norm first, so the test does not depend on the units (mm or m,
#: rad or deg) of any coordinate.  The condition number is the 1-norm one for
#: square ``K`` (from its inverse) and the 2-norm one otherwise (from the SVD).
#: At 1e-10 a computed inverse still has about six correct digits.
RCOND_MIN = 1e-10

#: Equilibration would blow a column of pure rounding noise up to unit norm, so a
#: column shorter than this times the longest one counts as zero (the K is then
#: singular).  Coordinates whose units differ by more than 1e13 are not supported.
ZERO_COLUMN = 1e-13

#: The eight sensitivities: kind (p translation, r rotation), constraint norm c
#: and objective norm f, named ``sigma_{kind}_{c}_{f}``.
SIGMA_KEYS = tuple(f"sigma_{kind}_{c}_{f}" for kind in ("p", "r") for c in ("2", "inf") for f in ("2", "inf"))


def as_jacobians(K, name: str = "K") -> np.ndarray:
    """Return ``K`` as a float64 array of shape ``(..., m, n)`` with ``m >= n``.

    NaN entries are allowed (they mark poses the caller could not evaluate and
    propagate to NaN results); infinite entries are rejected.
    """
    try:
        arr = np.asarray(K, dtype=np.float64)
    except (TypeError, ValueError):
        raise SensitivityError(f"`{name}` must be an array of numbers") from None
    if arr.ndim < 2:
        raise SensitivityError(f"`{name}` must have shape (..., m, n); got an array of {arr.ndim} dimension(s)")
    m, n = arr.shape[-2:]
    if n < 1 or m < n:
        raise SensitivityError(
            f"`{name}` must have at least as many rows (actuators) as columns (platform "
            f"coordinates); got shape {arr.shape[-2:]}"
        )
    if np.isinf(arr).any():
        raise SensitivityError(f"`{name}` has infinite entries; use NaN to mark missing poses")
    return arr


def index_sets(n: int, rotation, translation) -> tuple[np.ndarray, np.ndarray]:
    """Validate the rotational and translational coordinate index lists.

    They must be disjoint, cover ``0 .. n-1`` together and hold integers in
    range; either may be empty (a translational robot has no rotation), not
    both.

    Returns
    -------
    rotation, translation : ndarray of intp
    """
    out = []
    for label, idx in (("rotation", rotation), ("translation", translation)):
        try:
            arr = np.asarray(list(idx) if idx is not None else [], dtype=np.float64)
        except (TypeError, ValueError):
            raise SensitivityError(f"`{label}` must be a list of column indices") from None
        if arr.ndim != 1 or not np.all(arr == np.round(arr)):
            raise SensitivityError(f"`{label}` must be a list of integer column indices")
        arr = arr.astype(np.intp)
        if ((arr < 0) | (arr >= n)).any():
            raise SensitivityError(f"`{label}` indices must be in 0..{n - 1}; got {arr.tolist()}")
        if len(set(arr.tolist())) != len(arr):
            raise SensitivityError(f"`{label}` has repeated indices: {arr.tolist()}")
        out.append(arr)
    rot, trans = out
    if set(rot.tolist()) & set(trans.tolist()):
        raise SensitivityError("`rotation` and `translation` must not share an index")
    if len(rot) + len(trans) != n:
        raise SensitivityError(f"`rotation` and `translation` together must list every one of the {n} columns of K")
    return rot, trans


def block_scaling(K: np.ndarray, groups) -> np.ndarray:
    """One positive factor per block of columns, making the block's largest column unit.

    docs/model.md: scaling each block of columns by one factor leaves every
    sensitivity's maximiser unchanged and multiplies its value by the factor,
    and it is what makes the LP / SDP well conditioned.

    Parameters
    ----------
    K : ndarray, shape (..., m, n)
    groups : sequence of index arrays partitioning ``0 .. n-1``

    Returns
    -------
    d : ndarray, shape (..., n)
        ``x = d * y``: the platform coordinates in units of the scaled problem.
    """
    norms = np.sqrt(np.einsum("...ij,...ij->...j", K, K))
    d = np.ones(K.shape[:-2] + K.shape[-1:])
    for g in groups:
        if len(g):
            big = norms[..., g].max(axis=-1, keepdims=True)
            with np.errstate(divide="ignore", invalid="ignore"):
                d[..., g] = np.where(big > 0, 1.0 / big, 1.0)
    return d
