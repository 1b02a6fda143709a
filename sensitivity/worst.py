"""The worst case itself: which actuator errors cause the worst platform error, and that error.

For a sensitivity ``sigma_{k,c,f} = max ||x_k||_f  s.t.  ||K x||_c <= 1`` the
maximiser x* is the platform error and ``K x*`` the actuator error that causes
it (with actuator error bounds e, ``K`` is ``diag(1/e) K`` inside and the
actuator error returned is in rad).  The maximiser is defined up to sign; the
one returned has its largest platform component (of the kind) positive.

* c = inf: a vertex of the polytope {x : ||K x||_inf <= 1}, so each actuator
  error is at its bound where it matters (for square K, ``x = J s`` with a sign
  vector s);
* c = 2: a point of the ellipsoid's boundary, ``x = H E v / sqrt(v^T H_kk v)``
  with ``H = (K^T K)^-1`` and v the top eigenvector of H_kk (for f = inf, v is
  the unit vector of the worst coordinate).

``method="convex"`` takes x* from Clarabel's primal solution of the LP / SOCP of
the worst coordinate, or from the dual matrix of the (2, 2) SDP (rank one at
the optimum, Z = w w^T with x = Y w), after the per-block certificate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import (
    SIGMA_KEYS,
    actuator_weights,
    as_jacobians,
    block_scaling,
    choice,
    index_sets,
    nan_and_rank,
    power_scaled,
)
from .errors import SensitivityError
from .result import NAN_INPUT, OK, SINGULAR
from .vertices import _vertices

METHODS = ("closed", "convex")


@dataclass(frozen=True)
class WorstCase:
    """The worst case of one sensitivity at each pose.

    Attributes
    ----------
    key : the sensitivity, ``sigma_{p|r}_{c}_{f}``
    value : ndarray (...), the sigma (mm or rad with actuator errors; per rad without)
    actuator : ndarray (..., m), the actuator error that causes it [rad, or per unit]
    platform : ndarray (..., n), the platform error it causes: ``K @ platform == actuator``
    status : ndarray of str (...), "ok", "nan_input", "singular", or a convex solver's flag
    """

    key: str
    value: np.ndarray
    actuator: np.ndarray
    platform: np.ndarray
    status: np.ndarray


def worst_case(K, rotation, translation, key, actuator_error=None, method="closed") -> WorstCase:
    """The actuator error that causes the worst platform error of sensitivity ``key``, and that error.

    Parameters
    ----------
    K : array_like, shape (..., m, n), m >= n
    rotation, translation : lists of column indices (see :func:`kinematic_sensitivity`)
    key : one of SIGMA_KEYS
    actuator_error : None, float or array_like (m,) [rad], as for :func:`kinematic_sensitivity`
    method : {"closed", "convex"}

    Returns
    -------
    WorstCase
        NaN where K has NaN or where a convex certificate failed; inf value and
        NaN vectors at a singular K (the worst error is unbounded).
    """
    K = as_jacobians(K)
    rot, trans = index_sets(K.shape[-1], rotation, translation)
    if not isinstance(key, str) or key not in SIGMA_KEYS:
        raise SensitivityError(f"`key` must be one of {SIGMA_KEYS}; got {key!r}")
    choice(method, "method", METHODS)
    _, kind, c, f = key.split("_")
    idx = trans if kind == "p" else rot
    if len(idx) == 0:
        raise SensitivityError(f"`{key}` needs {'translation' if kind == 'p' else 'rotation'} columns; there are none")
    batch, (m, n) = K.shape[:-2], K.shape[-2:]
    e = actuator_weights(actuator_error, m)
    Kf = K.reshape((-1, m, n))
    Kw, p = power_scaled(Kf if e is None else Kf / e[:, None])  # exact: x* of K is 2^-p that of the scaled K
    nan, singular, _ = nan_and_rank(Kw)
    good = np.flatnonzero(~nan & ~singular)
    X = np.full((len(Kf), n), np.nan)
    status = np.where(nan, NAN_INPUT, np.where(singular, SINGULAR, OK)).astype(object)
    if len(good):
        if c == "inf" and (method == "closed" or (f == "2" and len(idx) > 1)):
            X[good] = _vertex_worst(Kw[good], idx, f)  # (inf, 2) is not convex: vertices either way
        elif method == "closed":
            X[good] = _ellipsoid_worst(Kw[good], idx, f)
        else:
            X[good], status[good] = _convex_worst(Kw[good], idx, c, f)
    X = np.ldexp(X, -p[:, None])
    value = _objective(X[:, idx], f)
    value = np.where(singular, np.inf, value)
    # the sign: the largest platform component of the kind positive
    sub = X[:, idx]
    lead = np.take_along_axis(sub, np.nanargmax(np.abs(np.nan_to_num(sub)), axis=-1)[:, None], axis=-1)
    X = X * np.where(lead < 0, -1.0, 1.0)
    dtheta = np.einsum("kij,kj->ki", Kf, X)
    return WorstCase(
        key,
        value.reshape(batch),
        dtheta.reshape(batch + (m,)),
        X.reshape(batch + (n,)),
        status.astype(str).reshape(batch),
    )


def _objective(sub: np.ndarray, f: str) -> np.ndarray:
    """||sub||_f per row; the 2-norm scaled by the largest entry first, so that it neither overflows nor underflows."""
    big = np.abs(sub).max(axis=-1)
    if f != "2":
        return big
    with np.errstate(invalid="ignore", divide="ignore"):
        return big * np.linalg.norm(sub / np.where(big > 0, big, 1.0)[..., None], axis=-1)


def _vertex_worst(Kw, idx, f):
    """The vertex of {x : ||Kw x||_inf <= 1} with the largest ||x_idx||_f (both methods: (inf, 2) is not convex)."""
    d = block_scaling(Kw, [idx, np.setdiff1d(np.arange(Kw.shape[-1]), idx)])
    V, valid = _vertices(Kw * d[:, None, :])  # vertices of the scaled polytope, y = x / d
    V = V * d[:, None, :]
    score = np.where(valid, _objective(V[..., idx], f), -np.inf)
    best = np.argmax(score, axis=-1)
    return V[np.arange(len(V)), best]


def _ellipsoid_worst(Kw, idx, f):
    """The point of {x : ||Kw x||_2 <= 1} with the largest ||x_idx||_f, in closed form."""
    H = np.linalg.inv(np.swapaxes(Kw, -1, -2) @ Kw)
    Hkk = H[:, idx[:, None], idx[None, :]]
    if f == "inf" or len(idx) == 1:
        j = np.argmax(np.diagonal(Hkk, axis1=-2, axis2=-1), axis=-1)
        v = np.zeros((len(Kw), len(idx)))
        v[np.arange(len(Kw)), j] = 1.0
    else:
        v = np.linalg.eigh(Hkk)[1][..., -1]
    HEv = np.einsum("kij,kj->ki", H[:, :, idx], v)
    return HEv / np.sqrt(np.einsum("ki,kij,kj->k", v, Hkk, v))[:, None]


def _convex_worst(Kw, idx, c, f):
    """The maximiser from Clarabel's solutions, certified block by block; (X, status).

    c = inf: the LP of the worst coordinate; c = 2: its SOCP, or for f = 2 over
    several coordinates the SDP's dual matrix (``SDPSolution.x``).
    """
    from .convex import _sdp_one, solve_lp_socp

    N, m, n = Kw.shape
    others = np.setdiff1d(np.arange(n), idx)
    d = block_scaling(Kw, [idx, others] if len(others) else [idx])
    Ks = Kw * d[:, None, :]
    X = np.full((N, n), np.nan)
    status = np.full(N, OK, dtype=object)
    for sel, sol in solve_lp_socp(Ks, np.arange(N)):
        failed = sel[~sol.passed] if sol.status == "Solved" else sel
        status[failed] = "certificate" if sol.status == "Solved" else f"solver:{sol.status}"
        # the LP (SOCP) of the worst coordinate; its maximiser is a column of Y_lp (Y)
        values, Y = (sol.lp, sol.Y_lp) if c == "inf" else (sol.socp, sol.Y)
        j = idx[np.argmax(values[:, idx], axis=-1)]
        X[sel] = Y[np.arange(len(sel)), :, j]
        if c == "2" and f == "2" and len(idx) > 1:
            for i, k in enumerate(sel):
                if status[k] != OK:
                    continue
                sdp = _sdp_one(Ks[k], idx, sol.Y[i])
                if not sdp.passed:
                    status[k] = "certificate" if sdp.status == "Solved" else f"solver:{sdp.status}"
                    continue
                X[k] = sdp.x / np.linalg.norm(Ks[k] @ sdp.x)  # on the boundary of the ball
    X = X * d
    X[status != OK] = np.nan
    return X, status
