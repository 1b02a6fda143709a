"""Cylinders on a boolean grid: every layer range's largest inscribed disc (by distance transforms).

The geometry of :mod:`workspace.usable`: a grid point set in, candidate
cylinders (layer range, squared radius in steps^2, axis) out.  See
docs/model.md, section 13.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage


def _sums_of_two_squares(limit: int) -> np.ndarray:
    """Sorted distinct i^2 + j^2 <= limit (the squared distances between grid points, in steps^2)."""
    r = np.arange(int(np.sqrt(limit)) + 1)
    s = np.unique((r[:, None] ** 2 + r[None, :] ** 2).ravel())
    return s[s <= limit]


@dataclass(frozen=True)
class Candidate:
    top: int  # layer index of the top (smallest z)
    bottom: int
    radius2: int  # squared radius in steps^2: every grid point within it is usable
    iy: int
    ix: int


def largest_cylinders(usable: np.ndarray):
    """Every layer range's largest inscribed cylinder on a boolean grid (nz, ny, nx).

    For the layers top..bottom (contiguous), the points usable in all of them form
    one 2-D set; its largest inscribed disc centred at a grid point has a squared
    radius (in steps^2) that is the largest sum of two squares below the squared
    distance to the nearest point outside the set (the grid's edge counts as
    outside).  Euclidean distance transforms give that distance at once.

    Returns
    -------
    list of Candidate, one per (top, bottom) with a non-empty set
    """
    nz, ny, nx = usable.shape
    squares = _sums_of_two_squares((ny + 2) ** 2 + (nx + 2) ** 2)
    out = []
    for top in range(nz):
        layer = usable[top].copy()
        for bottom in range(top, nz):
            if bottom > top:
                layer &= usable[bottom]
            if not layer.any():
                break
            d = ndimage.distance_transform_edt(np.pad(layer, 1))[1:-1, 1:-1]
            k = int(np.argmax(d))
            d2 = int(round(d.flat[k] ** 2))
            r2 = int(squares[np.searchsorted(squares, d2, side="left") - 1])
            out.append(Candidate(top, bottom, r2, *np.unravel_index(k, d.shape)))
    return out


def fits(c: Candidate, step: float, min_diameter_mm, min_height_mm) -> bool:
    """Whether a candidate cylinder is at least as wide and as tall as asked (within rounding)."""
    wide = min_diameter_mm is None or 2 * np.sqrt(c.radius2) * step >= min_diameter_mm * (1 - 1e-12)
    tall = min_height_mm is None or (c.bottom - c.top) * step >= min_height_mm * (1 - 1e-12)
    return wide and tall
