"""Exact c = inf sensitivities by enumerating the vertices of the feasible polytope.

``{x : ||K x||_inf <= 1}`` is a centrally symmetric polytope; a convex
function (any norm of a sub-vector of x) attains its maximum over it at a
vertex.  For square ``K`` the vertices are ``J s`` for the sign vectors
``s in {-1, 1}^n``.  For ``m > n`` a vertex is where ``n`` linearly
independent constraints ``k_i . x = +-1`` are active and all others hold; we
try every choice of ``n`` rows and signs and keep the feasible points.  This
gives (inf, 2), which is not a convex program, and (inf, inf) exactly.
"""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np

from ._validate import as_jacobians, nan_and_rank
from .errors import RankDeficientError, SensitivityError

#: Largest number of candidate vertices per pose we are willing to enumerate.
MAX_CANDIDATES = 200_000

#: Relative slack when testing a candidate vertex against the other constraints.
FEASIBILITY_TOL = 1e-9


def _signs(n: int) -> np.ndarray:
    """The ``2**(n-1)`` sign vectors with first entry +1, shape (2**(n-1), n)."""
    codes = np.arange(1 << (n - 1))[:, None]
    bits = (codes >> np.arange(n - 1)[None, :]) & 1
    return np.concatenate([np.ones((len(codes), 1)), 1.0 - 2.0 * bits], axis=1)


def polytope_vertices(K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of ``{x : ||K x||_inf <= 1}``, one of each +-pair.

    Parameters
    ----------
    K : array_like, shape (..., m, n), full column rank (a singular K has an
        unbounded polytope: refused with RankDeficientError); NaN poses give
        no valid vertex

    Returns
    -------
    X : ndarray, shape (..., V, n)
        Candidate points; every vertex is among them (up to sign).
    valid : ndarray of bool, shape (..., V)
        Which candidates are feasible vertices.
    """
    K = as_jacobians(K)
    _, singular, _ = nan_and_rank(K)
    if singular.any():
        raise RankDeficientError("`K` is not of full column rank: its polytope {x : ||K x||_inf <= 1} is unbounded")
    return _vertices(K)


#: Entries of the candidate vertices' ``K x`` held at once by :func:`vertex_sigmas` (80 MB of float64; its
#: largest array, m entries per candidate).
BLOCK_ENTRIES = 10_000_000


def _vertices(K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`polytope_vertices` on a validated, full-rank K."""
    m, n = K.shape[-2:]
    signs = _signs(n)
    if m == n:
        with np.errstate(all="ignore"):
            J = np.linalg.inv(K)
        X = np.einsum("...ij,vj->...vi", J, signs)
        return X, np.isfinite(X).all(axis=-1)
    count = math.comb(m, n) * len(signs)  # counted before any list of them is made
    if count > MAX_CANDIDATES:
        raise SensitivityError(
            f"vertex enumeration for m={m}, n={n} needs {count:,d} candidates per pose, more than {MAX_CANDIDATES:,d}"
        )
    subsets = list(combinations(range(m), n))
    rows = np.array(subsets)  # (C, n)
    KS = K[..., rows, :]  # (..., C, n, n)
    det = np.linalg.det(KS)
    scale = np.prod(np.linalg.norm(KS, axis=-1), axis=-1)
    regular = np.abs(det) > 1e-12 * scale
    safe = np.where(regular[..., None, None], KS, np.eye(n))
    Jinv = np.linalg.inv(safe)  # (..., C, n, n)
    X = np.einsum("...cij,vj->...cvi", Jinv, signs)  # (..., C, V, n)
    KX = np.einsum("...ij,...cvj->...cvi", K, X)
    feasible = (np.abs(KX) <= 1.0 + FEASIBILITY_TOL).all(axis=-1) & regular[..., None]
    shape = K.shape[:-2] + (len(subsets) * len(signs),)
    return X.reshape(shape + (n,)), feasible.reshape(shape)


def vertex_sigmas(Ks: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact (inf, 2) and (inf, inf) sensitivities of the coordinates ``idx``.

    Parameters
    ----------
    Ks : ndarray, shape (..., m, n), already block scaled
    idx : index array of the coordinates measured

    Returns
    -------
    sigma_inf_2, sigma_inf_inf : ndarray, shape (...), in the units of ``Ks``'s columns
    """
    m, n = Ks.shape[-2:]
    flat = Ks.reshape((-1, m, n))
    two = np.empty(len(flat))
    inf = np.empty(len(flat))
    # poses a block at a time: each holds K x for every candidate vertex (C(m, n) 2^(n-1) of them, m entries
    # each), so a grid chunk of a redundant robot at once would need gigabytes
    block = max(1, BLOCK_ENTRIES // ((math.comb(m, n) if m > n else 1) * 2 ** (n - 1) * m))
    for start in range(0, len(flat), block):
        X, valid = _vertices(flat[start : start + block])
        sub = X[..., idx]
        two[start : start + block] = np.where(valid, np.sqrt(np.einsum("...vi,...vi->...v", sub, sub)), -np.inf).max(-1)
        inf[start : start + block] = np.where(valid, np.abs(sub).max(axis=-1), -np.inf).max(-1)
    return two.reshape(Ks.shape[:-2]), inf.reshape(Ks.shape[:-2])
