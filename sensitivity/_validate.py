"""Input checks shared by every back end: shapes, index sets, rank.

The checks run before any work, and their messages name the argument and the
broken condition (as scipy.optimize does).
"""

from __future__ import annotations

import numpy as np

from .errors import SensitivityError

#: A ``K`` whose equilibrated reciprocal condition number is below this is
#: treated as rank deficient (a parallel singularity).  Rows, then columns, are
#: scaled to unit 2-norm first, so the test depends neither on the units (mm or
#: m, rad or deg) of any coordinate nor on one actuator's row being huge (a
#: chain near a serial singularity): only on a loss of rank.  The condition
#: number is the 1-norm one for square ``K`` (from its inverse) and the 2-norm
#: one otherwise (from the SVD).  At 1e-10 an inverse still has six correct digits.
RCOND_MIN = 1e-10

#: Equilibration would blow a column (or row) of pure rounding noise up to unit
#: norm, so one no longer than this times the longest counts as zero (the K is then
#: singular).  Coordinates whose units differ by more than 1e13 are not supported.
ZERO_COLUMN = 1e-13

#: The eight sensitivities: kind (p translation, r rotation), constraint norm c
#: and objective norm f, named ``sigma_{kind}_{c}_{f}``.
SIGMA_KEYS = tuple(f"sigma_{kind}_{c}_{f}" for kind in ("p", "r") for c in ("2", "inf") for f in ("2", "inf"))


def real_array(value, name: str, error=SensitivityError) -> np.ndarray:
    """``value`` as a float64 array; complex, boolean and non-numeric input is refused, not cast."""
    raw = np.asarray(value) if not isinstance(value, np.ndarray) else value
    if raw.dtype.kind == "c":
        raise error(f"`{name}` must be real numbers; got complex values (their imaginary part would be lost)")
    if raw.dtype.kind == "b":
        raise error(f"`{name}` must be numbers; got booleans")
    if raw.dtype.kind not in "iuf":
        try:
            raw = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise error(f"`{name}` must be an array of numbers") from None
    return np.asarray(raw, dtype=np.float64)


def positive_number(value, name: str) -> float:
    """A finite real number > 0 (not a bool, not a string), as float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise SensitivityError(f"`{name}` must be a positive number; got {value!r}")
    if not (np.isfinite(value) and value > 0):
        raise SensitivityError(f"`{name}` must be a positive number; got {value!r}")
    return float(value)


def choice(value, name: str, options) -> str:
    """``value`` must be one of ``options`` (strings)."""
    if not isinstance(value, str) or value not in options:
        raise SensitivityError(f"`{name}` must be one of {tuple(options)}; got {value!r}")
    return value


def actuator_weights(actuator_error, m: int) -> np.ndarray | None:
    """The actuator error bounds e (m,) [rad], from a scalar or an (m,) list; None stays None.

    Each must be a finite number > 0: the bound on one actuator's error.
    """
    if actuator_error is None:
        return None
    e = real_array(actuator_error, "actuator_error")
    if e.ndim == 0:
        e = np.full(m, float(e))
    if e.shape != (m,):
        raise SensitivityError(f"`actuator_error` must be a number or one per actuator ({m}); got shape {e.shape}")
    if not (np.isfinite(e) & (e > 0)).all():
        raise SensitivityError(f"`actuator_error` must be finite numbers > 0 [rad]; got {e.tolist()}")
    return e


def weighted(K: np.ndarray, e: np.ndarray | None) -> np.ndarray:
    """``diag(1/e) K``: actuator i's error counted in units of its own bound (K unchanged for e None).

    With it the unit ball of the actuator errors is {|dtheta_i| <= e_i} (c = inf)
    or {||dtheta / e||_2 <= 1} (c = 2), and every sigma is the platform error itself.
    """
    return K if e is None else K / e[:, None]


def as_jacobians(K, name: str = "K") -> np.ndarray:
    """Return ``K`` as a float64 array of shape ``(..., m, n)`` with ``m >= n``.

    NaN entries are allowed (they mark poses the caller could not evaluate and
    propagate to NaN results); infinite entries, complex and boolean arrays are
    rejected.
    """
    arr = real_array(K, name)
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
    rot, trans = (column_list(idx, label, n) for label, idx in (("rotation", rotation), ("translation", translation)))
    if set(rot.tolist()) & set(trans.tolist()):
        raise SensitivityError("`rotation` and `translation` must not share an index")
    if len(rot) + len(trans) != n:
        raise SensitivityError(f"`rotation` and `translation` together must list every one of the {n} columns of K")
    return rot, trans


def column_list(idx, label: str, n: int) -> np.ndarray:
    """A list of distinct column indices in ``0 .. n-1``: ints only (not bools, strings or floats).

    Returns
    -------
    ndarray of intp
    """
    if idx is None:
        idx = []
    if isinstance(idx, (str, bytes)) or not isinstance(idx, (list, tuple, range, np.ndarray)):
        raise SensitivityError(f"`{label}` must be a list of integer column indices; got {idx!r}")
    items = list(np.asarray(idx).ravel()) if isinstance(idx, np.ndarray) else list(idx)
    if isinstance(idx, np.ndarray) and idx.ndim > 1:
        raise SensitivityError(f"`{label}` must be a flat list of column indices; got shape {idx.shape}")
    for v in items:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise SensitivityError(f"`{label}` must be a list of integer column indices; got {v!r} in it")
    arr = np.array(items, dtype=np.intp)
    if ((arr < 0) | (arr >= n)).any():
        raise SensitivityError(f"`{label}` indices must be in 0..{n - 1}; got {arr.tolist()}")
    if len(set(arr.tolist())) != len(arr):
        raise SensitivityError(f"`{label}` has repeated indices: {arr.tolist()}")
    return arr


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


#: Entries within 2^+-SAFE_EXPONENT need no scaling (the same bound as the compiled kernels').
_SAFE = 2.0**60


def power_scaled(K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """K divided, pose by pose, by the power of two 2^p that brings its largest entry near 1, and p (...).

    Exact (only exponents change), so every sensitivity of K is 2^-p times that
    of the scaled K, and a worst platform error 2^-p times its.  A K whose
    largest entry is within 2^+-60 is returned as it is (p = 0): only the far
    scales (1e-200, 1e200) are touched, where norms and products would overflow
    or underflow.
    """
    big = np.abs(np.nan_to_num(K, nan=0.0)).max(axis=(-2, -1))
    _, p = np.frexp(np.where(big > 0, big, 1.0))
    p = np.where((big < _SAFE) & ((big >= 1.0 / _SAFE) | (big == 0)), 0, p)
    if not p.any():
        return K, p
    return np.ldexp(K, -p[..., None, None]), p


def nan_and_rank(K: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split a stack of K into missing, singular and usable poses.

    The rank test equilibrates rows, then columns, to unit 2-norm: blind to the
    coordinates' units and to a single huge row (a chain near a serial
    singularity), it sees only a loss of rank (``RCOND_MIN``, ``ZERO_COLUMN``).

    Returns
    -------
    nan : bool (...), any NaN entry
    singular : bool (...), finite but not of full column rank
    Kc : (..., m, n), K with the NaN and singular poses replaced by the identity
        block, so batched linear algebra never fails on them
    """
    m, n = K.shape[-2:]
    nan = np.isnan(K).any(axis=(-2, -1))
    eye = np.eye(m, n)
    Kc = np.where(nan[..., None, None], eye, K)
    with np.errstate(all="ignore"):
        Kt = power_scaled(Kc)[0]  # the test is scale-free, and its norms must not overflow nor underflow
        rows = np.linalg.norm(Kt, axis=-1)
        zero_row = ~(rows > ZERO_COLUMN * rows.max(axis=-1, keepdims=True)).all(axis=-1)
        Kr = Kt / np.where(rows > 0, rows, 1.0)[..., :, None]
        cols = np.linalg.norm(Kr, axis=-2)
        zero = ~(cols > ZERO_COLUMN * cols.max(axis=-1, keepdims=True)).all(axis=-1)
        Ke = Kr / np.where(cols > 0, cols, 1.0)[..., None, :]
        if m == n:
            det = np.linalg.det(Ke)
            inv = np.linalg.inv(np.where((det == 0)[..., None, None], eye, Ke))
            cond = np.abs(Ke).sum(-2).max(-1) * np.abs(inv).sum(-2).max(-1)
            rcond = np.where(det == 0, 0.0, 1.0 / cond)
        else:
            s = np.linalg.svd(Ke, compute_uv=False)
            rcond = s[..., -1] / s[..., 0]
    singular = ~nan & (zero | (zero_row & (m == n)) | ~(rcond >= RCOND_MIN))
    Kc = np.where(singular[..., None, None], eye, Kc)
    return nan, singular, Kc
