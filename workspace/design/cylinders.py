"""Cylinders on a boolean grid: every layer range's largest inscribed disc (by distance transforms).

The geometry of :mod:`workspace.design.usable`: a grid point set in, candidate
cylinders (layer range, squared radius in steps^2, axis) out.  See
docs/model.md, section 13.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..errors import ParameterError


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


def largest_cylinders(usable: np.ndarray, bottom: int | None = None, least_height: int = 0, distances=None):
    """Every layer range's largest inscribed cylinder on a boolean grid (nz, ny, nx).

    For the layers top..bottom (contiguous), the points usable in all of them form
    one 2-D set; its largest inscribed disc centred at a grid point has a squared
    radius (in steps^2) that is the largest sum of two squares below the squared
    distance to the nearest point outside the set (the grid's edge counts as
    outside).  That distance is the least over the range's layers of each layer's
    own (the outside of an intersection is the union of the outsides), so one
    Euclidean distance transform of every layer gives every range's.

    Parameters
    ----------
    usable : bool (nz, ny, nx)
    bottom : the only deepest layer to consider (a cylinder standing on it), or None for every one
    least_height : only the ranges of at least this many steps (bottom - top) are given (a search that needs
        no shorter cylinder skips their discs)
    distances : int64 (nz, y1 - y0, x1 - x0) or None
        :func:`layer_distances` of the set's :func:`bounding_box`, ``usable[:, y0:y1, x0:x1]``, if the caller
        has found them already (a search that keeps them); None: found here

    Returns
    -------
    list of Candidate, one per (top, bottom) with a non-empty set, by top then bottom
    """
    nz = usable.shape[0]
    if bottom is not None and (
        isinstance(bottom, bool) or not (isinstance(bottom, (int, np.integer)) and 0 <= bottom < nz)
    ):
        raise ParameterError("bottom", f"expected a layer index in [0, {nz}), got {bottom!r}")
    # the box of the usable points: outside it every point is out, so the distances inside are the same
    # (the box's edge, like the grid's, counts as outside) and so is the raster order of the centres
    y0, y1, x0, x1 = bounding_box(usable)
    if y0 is None:
        return []
    box = usable[:, y0:y1, x0:x1]
    if distances is None:
        d2 = layer_distances(box)
    elif not (isinstance(distances, np.ndarray) and distances.shape == box.shape and distances.dtype == np.int64):
        raise ParameterError(
            "distances", f"expected the int64 distances of the set's box {box.shape}, got {distances!r}"
        )
    else:
        d2 = distances

    if bottom is not None:
        # up from the bottom layer, as long as any point is left
        return _discs(box, d2, [(top, top, bottom) for top in range(bottom, -1, -1)], least_height, y0, x0)[::-1]
    out = []
    for top in range(nz):
        out += _discs(box, d2, [(bot, top, bot) for bot in range(top, nz)], least_height, y0, x0)
    return out


def _discs(box, d2, ranges, least_height, y0, x0) -> list:
    """The discs of ``ranges`` ((the layer it adds, top, bottom) each) of ``box`` (its layers' squared distances
    ``d2``): each range is the one before it and one layer more (its set the one before's, less what that layer
    lacks; its distances the least of both), up to the first with no point left."""
    out = []
    layer = np.ones(box.shape[1:], dtype=bool)
    near = None
    last, last_count = None, -1
    for added, top, bot in ranges:
        layer &= box[added]
        count = np.count_nonzero(layer)
        if not count:
            break
        near = d2[added] if near is None else np.minimum(near, d2[added])
        if bot - top >= least_height:
            # the set only shrinks from one range to the next: as many points as at the last disc is the same
            # set, so the same disc (the middle layers often lose nothing)
            if count != last_count:
                last, last_count = disc_of(near, top, bot, y0, x0), count
            out.append(Candidate(top, bot, last.radius2, last.iy, last.ix))
    return out


def bounding_box(mask: np.ndarray) -> tuple:
    """(y0, y1, x0, x1): the x-y box (slices' ends) of a (nz, ny, nx) mask's points; Nones when it has none."""
    rows, cols = mask.any(axis=(0, 2)), mask.any(axis=(0, 1))
    if not rows.any():
        return None, None, None, None
    ys, xs = np.flatnonzero(rows), np.flatnonzero(cols)
    return int(ys[0]), int(ys[-1]) + 1, int(xs[0]), int(xs[-1]) + 1


def _below_table(n: int) -> np.ndarray:
    """table[d2] = the largest sum of two squares below d2, for d2 in 1..n (table[0] = -1: no disc)."""
    k = np.arange(math.isqrt(n) + 1)
    sums = np.unique((k[:, None] ** 2 + k[None, :] ** 2).ravel())
    table = np.empty(n + 1, dtype=np.int64)
    table[0] = -1
    table[1:] = sums[np.searchsorted(sums, np.arange(1, n + 1), side="left") - 1]
    return table


def _table_for(n: int) -> np.ndarray:
    """:func:`_below_table` up to at least n, kept: a larger table's entries up to n are the same (a search
    asks for thousands of discs)."""
    return _table_of_bits(max(n, 1).bit_length())


@functools.cache
def _table_of_bits(bits: int) -> np.ndarray:
    table = _below_table((1 << bits) - 1)
    table.flags.writeable = False  # shared by every caller
    return table


def layer_distances(sets: np.ndarray) -> np.ndarray:
    """Each layer's squared distance [steps^2] from every grid point to the nearest point outside the layer's set
    (int64, the shape (nz, ny, nx) of the boolean ``sets``; the edge of the layer counts as outside; 0 outside).

    One distance transform (:func:`scipy.ndimage.distance_transform_edt`) of the layers laid side by side, a
    column outside between each two: that column is nearer to a point than anything beyond it, so each layer's
    distances are its own.
    """
    nz, ny, nx = sets.shape
    tiled = np.zeros((ny + 2, 1 + nz * (nx + 1)), dtype=bool)
    tiled[1:-1, 1:].reshape(ny, nz, nx + 1)[:, :, :nx] = sets.transpose(1, 0, 2)
    d = ndimage.distance_transform_edt(tiled)[1:-1, 1:].reshape(ny, nz, nx + 1)[:, :, :nx]
    return np.rint(d * d).astype(np.int64).transpose(1, 0, 2)  # each a sum of two squares: the nearest outside


def disc_of(d2: np.ndarray, top: int, bottom: int, y0: int, x0: int) -> Candidate | None:
    """The largest disc of grid points inside a 2-D set given by its squared distances ``d2`` (ny, nx; steps^2,
    :func:`layer_distances`), centred at the first grid point (in raster order) that holds a disc that large;
    ``d2`` is the box of a grid from (y0, x0) on (the axis is the grid's).  None for an empty set.

    The first centre of the largest disc, not the centre farthest from the set's edge: a subset that keeps
    this disc keeps this choice (the answer of a set known in part is that of the whole, docs/model.md 13).
    """
    most = int(d2.max())
    if most == 0:
        return None
    r2 = _table_for(most)[d2]
    k = int(np.argmax(r2))  # the first of the largest
    iy, ix = np.unravel_index(k, d2.shape)
    return Candidate(top, bottom, int(r2.flat[k]), int(iy) + y0, int(ix) + x0)


def volume_key(c: Candidate) -> tuple:
    """How cylinders are ordered: the volume, then the larger diameter, then the taller (columns of diameter 0);
    among equal keys the first found (by top, then bottom) is the answer."""
    return (c.radius2 * (c.bottom - c.top), c.radius2, c.bottom - c.top)


def best_candidate(cands, step: float, min_diameter_mm=None, min_height_mm=None) -> Candidate | None:
    """The largest-volume candidate at least as wide and tall as asked (None: none), ties to the first found."""
    best = None
    for c in cands:
        if fits(c, step, min_diameter_mm, min_height_mm) and (best is None or volume_key(c) > volume_key(best)):
            best = c
    return best


def fits(c: Candidate, step: float, min_diameter_mm, min_height_mm) -> bool:
    """Whether a candidate cylinder is at least as wide and as tall as asked (within rounding)."""
    wide = min_diameter_mm is None or 2 * np.sqrt(c.radius2) * step >= min_diameter_mm * (1 - 1e-12)
    tall = min_height_mm is None or (c.bottom - c.top) * step >= min_height_mm * (1 - 1e-12)
    return wide and tall


def candidate_mask(shape, c: Candidate | None) -> np.ndarray:
    """The grid points (bool, ``shape`` = (nz, ny, nx)) inside a candidate cylinder (none for None)."""
    mask = np.zeros(shape, dtype=bool)
    if c is None:
        return mask
    iy, ix = np.ogrid[: shape[1], : shape[2]]
    disc = (iy - c.iy) ** 2 + (ix - c.ix) ** 2 <= c.radius2
    mask[c.top : c.bottom + 1] = disc
    return mask


def candidate_points(shape, c: Candidate) -> tuple:
    """The grid points inside a candidate cylinder as (iz, iy, ix) index arrays in the grid's order: those of
    ``np.nonzero(candidate_mask(shape, c))``, from the disc's square alone (not a scan of the whole grid)."""
    r = math.isqrt(c.radius2)
    ys = np.arange(max(c.iy - r, 0), min(c.iy + r + 1, shape[1]))
    xs = np.arange(max(c.ix - r, 0), min(c.ix + r + 1, shape[2]))
    iy, ix = np.nonzero((ys[:, None] - c.iy) ** 2 + (xs[None, :] - c.ix) ** 2 <= c.radius2)
    layers = np.arange(c.top, min(c.bottom + 1, shape[0]))
    n = len(iy)
    return np.repeat(layers, n), np.tile(ys[iy], len(layers)), np.tile(xs[ix], len(layers))


def answer_mask(usable: np.ndarray, step: float, min_diameter_mm=None, min_height_mm=None, bottom=None):
    """The grid points of a usable set's cylinder (the answer :func:`~workspace.design.usable.cylinder_of` gives),
    as a mask of ``usable``'s shape: what a rotation range's verification must keep (docs/model.md 13)."""
    best = best_candidate(largest_cylinders(usable, bottom=bottom), step, min_diameter_mm, min_height_mm)
    return candidate_mask(usable.shape, best)
