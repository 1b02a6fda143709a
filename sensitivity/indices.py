"""Manipulability and dexterity (Yoshikawa; Gosselin and Angeles)."""

from __future__ import annotations

import numpy as np

from . import _kernel_regular, _kernel_square
from ._validate import as_jacobians, column_list, nan_and_rank, positive_number
from .closed import use_kernel


def _colscale(n: int, rotation, length) -> np.ndarray:
    """Column factors of the homogenised K: 1/length on the rotation columns, 1 elsewhere."""
    rot = column_list(rotation, "rotation", n)
    length = positive_number(length, "length")
    scale = np.ones(n)
    scale[rot] = 1.0 / length
    return scale


def manipulability_numpy(K: np.ndarray) -> np.ndarray:
    """``sqrt(det((K^T K)^-1))`` from the singular values of K (batched numpy)."""
    nan, singular, Kc = nan_and_rank(K)
    s = np.linalg.svd(Kc, compute_uv=False)
    return np.where(nan, np.nan, np.where(singular, np.inf, 1.0 / np.prod(s, axis=-1)))


def kappa_numpy(K: np.ndarray, colscale: np.ndarray) -> np.ndarray:
    """2-norm condition number of ``K diag(colscale)`` (batched numpy SVD)."""
    nan, singular, Kc = nan_and_rank(K)
    s = np.linalg.svd(Kc * colscale, compute_uv=False)
    return np.where(nan, np.nan, np.where(singular, np.inf, s[..., 0] / s[..., -1]))


def manipulability(K) -> np.ndarray:
    """Yoshikawa's manipulability of ``J``: ``1/|det K|`` (square) or ``sqrt(det((K^T K)^-1))``.

    Parameters
    ----------
    K : array_like, shape (..., m, n)

    Returns
    -------
    ndarray, shape (...)
        In the product of J's units (mm^3/rad^3 for the 3T1R robot); NaN where
        K has NaN, inf where K is singular.
    """
    K = as_jacobians(K)
    if use_kernel(K):
        n = K.shape[-1]
        return _kernel_square.run_square(K, [], list(range(n)), np.ones(n), False, False).manipulability
    return manipulability_numpy(K)


def condition_number(K, rotation, length: float) -> np.ndarray:
    """kappa of the homogenised ``K_L``: rotation columns divided by ``length``.

    Rotation is then measured as the arc length ``L alpha`` [mm], so both
    kinds of column are in rad/mm and kappa is unit-free.  ``length=1``
    gives the unscaled (unit-mixing) kappa.

    Parameters
    ----------
    K : array_like, shape (..., m, n)
    rotation : list of the rotational column indices
    length : float, the characteristic length L [mm]

    Returns
    -------
    ndarray, shape (...), >= 1; inf where K is singular, NaN where it has NaN
    """
    K = as_jacobians(K)
    n = K.shape[-1]
    scale = _colscale(n, rotation, length)
    if use_kernel(K):
        return _kernel_square.run_square(K, [], list(range(n)), scale, False, True).kappa
    return kappa_numpy(K, scale)


def dexterity(K, rotation, length: float) -> np.ndarray:
    """Local conditioning index ``1/kappa`` of the homogenised K, in [0, 1].

    See :func:`condition_number`; 0 at a singularity, NaN where K has NaN.
    """
    return 1.0 / condition_number(K, rotation, length)


#: The certificate's margins: the engine's rank test is RCOND_MIN = 1e-10 and the pipeline's parallel
#: singularity 1/kappa < 1e-8 (workspace.robots.indices.PARALLEL_TOL); a K certified by these is four and one
#: decades inside both, far beyond what rounding in K^-1 could move (about kappa^2 eps relative: 1e-2 at most).
REGULAR_RCOND = 1e-6
REGULAR_KAPPA = 1e7


def surely_regular(K, rotation, length: float) -> np.ndarray:
    """Where the square ``K`` is certainly regular: of full rank by the engine's test, with kappa of the homogenised
    ``K_L`` (rotation columns divided by ``length``) at most REGULAR_KAPPA, known without its eigenvalues.

    A cheap test for the poses whose other indices are not wanted (about 0.05 us a 4x4 K): what it certifies, the
    closed forms would find regular, and ``condition_number(K, rotation, length)`` at most REGULAR_KAPPA.  False
    means "not known" (near a singularity, NaN, entries beyond 2^+-60, a K that is not square, no numba): ask the
    closed forms.

    Parameters
    ----------
    K : array_like, shape (..., m, n)
    rotation : list of the rotational column indices
    length : float, the characteristic length L [mm]

    Returns
    -------
    bool ndarray, shape (...)
    """
    K = as_jacobians(K)
    n = K.shape[-1]
    scale = _colscale(n, rotation, length)
    out = np.zeros(K.shape[:-2], dtype=bool)
    if not (_kernel_regular.HAVE_NUMBA and K.shape[-1] == K.shape[-2]) or out.size == 0:
        return out
    Kf = np.ascontiguousarray(K.reshape((-1, n, n)))
    flat = out.reshape(-1)
    _kernel_regular.regular_kernel(Kf, scale, REGULAR_RCOND, REGULAR_KAPPA, flat)
    return flat.reshape(out.shape)
