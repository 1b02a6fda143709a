"""Cylinders on a boolean grid: every layer range's largest inscribed disc (by distance transforms).

The geometry of :mod:`workspace.usable`: a grid point set in, candidate
cylinders (layer range, squared radius in steps^2, axis) out.  See
docs/model.md, section 13.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .errors import ParameterError


def largest_square_sum_below(d2: int) -> int:
    """The largest i^2 + j^2 < d2 over whole i, j >= 0 (a squared distance between grid points, in steps^2):
    the squared radius of the largest disc of grid points that stays below the squared distance d2 (>= 1)."""
    best = 0
    for i in range(math.isqrt(d2 - 1) + 1):  # i^2 <= d2 - 1
        j = math.isqrt(d2 - 1 - i * i)  # the largest j with i^2 + j^2 <= d2 - 1
        best = max(best, i * i + j * j)
    return best


@dataclass(frozen=True)
class Candidate:
    top: int  # layer index of the top (smallest z)
    bottom: int
    radius2: int  # squared radius in steps^2: every grid point within it is usable
    iy: int
    ix: int


def largest_cylinders(usable: np.ndarray, bottom: int | None = None):
    """Every layer range's largest inscribed cylinder on a boolean grid (nz, ny, nx).

    For the layers top..bottom (contiguous), the points usable in all of them form
    one 2-D set; its largest inscribed disc centred at a grid point has a squared
    radius (in steps^2) that is the largest sum of two squares below the squared
    distance to the nearest point outside the set (the grid's edge counts as
    outside).  Euclidean distance transforms give that distance at once.

    Parameters
    ----------
    usable : bool (nz, ny, nx)
    bottom : the only deepest layer to consider (a cylinder standing on it), or None for every one

    Returns
    -------
    list of Candidate, one per (top, bottom) with a non-empty set, by top then bottom
    """
    nz = usable.shape[0]
    if bottom is not None:
        if not (isinstance(bottom, (int, np.integer)) and 0 <= bottom < nz):
            raise ParameterError("bottom", f"expected a layer index in [0, {nz}), got {bottom!r}")
        out = []
        layer = np.ones(usable.shape[1:], dtype=bool)
        for top in range(bottom, -1, -1):  # up from the bottom layer, as long as any point is left
            layer &= usable[top]
            if not layer.any():
                break
            out.append(_disc(layer, top, bottom))
        return out[::-1]
    out = []
    for top in range(nz):
        layer = np.ones(usable.shape[1:], dtype=bool)
        for bottom in range(top, nz):
            layer &= usable[bottom]
            if not layer.any():
                break
            out.append(_disc(layer, top, bottom))
    return out


def _disc(layer: np.ndarray, top: int, bottom: int) -> Candidate:
    """The largest disc of grid points inside the 2-D set ``layer`` (the first centre of the largest distance)."""
    d = ndimage.distance_transform_edt(np.pad(layer, 1))[1:-1, 1:-1]
    k = int(np.argmax(d))
    d2 = int(round(d.flat[k] ** 2))  # a sum of two squares itself: the nearest point outside
    return Candidate(top, bottom, largest_square_sum_below(d2), *np.unravel_index(k, d.shape))


def fits(c: Candidate, step: float, min_diameter_mm, min_height_mm) -> bool:
    """Whether a candidate cylinder is at least as wide and as tall as asked (within rounding)."""
    wide = min_diameter_mm is None or 2 * np.sqrt(c.radius2) * step >= min_diameter_mm * (1 - 1e-12)
    tall = min_height_mm is None or (c.bottom - c.top) * step >= min_height_mm * (1 - 1e-12)
    return wide and tall
