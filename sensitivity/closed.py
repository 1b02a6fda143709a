"""Closed forms of the kinematic sensitivities (docs/model.md, "Closed forms").

For ``H = (K^T K)^-1`` (``= J J^T`` when ``K`` is square, ``J = K^-1``):

* (2, inf): ``sqrt(max_j H_jj)`` over the coordinates of the kind,
* (2, 2): ``sqrt(lambda_max(H_kk))``, the block of H of the kind,
* (inf, inf) and (inf, 2): the maximum over the polytope's vertices; for
  square K these are ``J s``, giving ``max_j ||row_j(J)||_1`` and
  ``max_s ||J_k s||_2``; for ``m > n`` the vertices are enumerated.

Two implementations: :func:`closed_numpy` (batched ``np.linalg``, any m >= n)
and the compiled kernel of :mod:`sensitivity._kernel_square` (square K), used by
default when it applies.  Both work on the block-scaled K.
"""

from __future__ import annotations

import numpy as np

from . import _kernel_square
from ._validate import SIGMA_KEYS, block_scaling, nan_and_rank, power_scaled
from .result import CODE_NAN_INPUT, CODE_SINGULAR
from .vertices import vertex_sigmas


def closed_numpy(K: np.ndarray, rot: np.ndarray, trans: np.ndarray):
    """The eight closed-form sensitivities with batched numpy linear algebra.

    Parameters
    ----------
    K : ndarray, shape (..., m, n), m >= n
    rot, trans : index arrays (validated)

    Returns
    -------
    values : dict name -> ndarray (...)
    nan, singular : bool arrays (...)
    """
    m, n = K.shape[-2:]
    K, p = power_scaled(K)  # K = 2^p K': every sigma of K is 2^-p that of K' (exact, and no overflow)
    nan, singular, Kc = nan_and_rank(K)
    d = block_scaling(Kc, [trans, rot])
    Ks = Kc * d[..., None, :]
    if m == n:
        Js = np.linalg.inv(Ks)
        H = Js @ np.swapaxes(Js, -1, -2)
    else:
        _, s, vt = np.linalg.svd(Ks, full_matrices=False)
        G = np.swapaxes(vt, -1, -2) / s[..., None, :]
        H = G @ np.swapaxes(G, -1, -2)
    values = {}
    for kind, idx in (("p", trans), ("r", rot)):
        if len(idx) == 0:
            continue
        dk = d[..., idx[0]]
        Hkk = H[..., idx[:, None], idx[None, :]]
        inf2, infinf = vertex_sigmas(Ks, idx)
        values[f"sigma_{kind}_2_2"] = dk * np.sqrt(np.linalg.eigvalsh(Hkk)[..., -1])
        values[f"sigma_{kind}_2_inf"] = dk * np.sqrt(np.diagonal(Hkk, axis1=-2, axis2=-1).max(-1))
        values[f"sigma_{kind}_inf_2"] = dk * inf2
        values[f"sigma_{kind}_inf_inf"] = dk * infinf
    for key in values:
        values[key] = np.where(nan, np.nan, np.where(singular, np.inf, np.ldexp(values[key], -p)))
    return values, nan, singular


def kernel_values(sig: np.ndarray, rot, trans) -> dict:
    """The kernel's (..., 8) sigma columns by name, leaving out a kind whose index list is empty."""
    return {key: sig[..., col] for col, key in enumerate(SIGMA_KEYS) if len(rot if key.split("_")[1] == "r" else trans)}


def closed_kernel(K: np.ndarray, rot: np.ndarray, trans: np.ndarray):
    """The same as :func:`closed_numpy` for square K, through the compiled kernel."""
    n = K.shape[-1]
    res = _kernel_square.run_square(K, rot, trans, np.ones(n), True, False)
    return kernel_values(res.sigma, rot, trans), res.status == CODE_NAN_INPUT, res.status == CODE_SINGULAR


def use_kernel(K: np.ndarray) -> bool:
    """Whether the compiled kernel applies to this K (square, numba present)."""
    return _kernel_square.HAVE_NUMBA and K.shape[-1] == K.shape[-2]
