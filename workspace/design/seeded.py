"""The grown usable cylinder of a design, measured only where its answer needs (docs/model.md, section 14).

A synthesis asks each design for one cylinder: the largest that is usable at
every rotation of the range and at least as large as the task's minimum.  The
full answer sweeps the whole box at the first rotation and refines the
rotations over every usable point; this one gives the same cylinder, bit for
bit, from far fewer poses:

1. **Seeds.** A cylinder as large as the task asks holds a whole block of
   ``Lxy x Lxy`` grid points on ``Lz`` layers, hence a point of the lattice of
   those spacings (:func:`lattice`).  The lattice is evaluated at the samples.
2. **Flood.** From the lattice points usable at every sample, the set grows by
   the neighbours (sharing a face) of its usable points until no neighbour is
   left: the connected parts of the set that hold a seed, the cylinder among
   them.  This set uses the first-order errors, which are at most the true ones:
   it holds every truly usable point of those parts.  (It is screened at the
   range's two ends only: fewer rotations give a larger set, never a smaller
   one, and the ends cut it nearly as much as every sample.)
3. **Candidates.** The best cylinder of what is not known to fail is checked,
   point by point, with the true errors (forward kinematics) at the samples and
   the rotations of each halving in turn; a point that fails is removed and the
   next candidate checked.  A candidate all of whose points pass is the best
   cylinder of the whole set: the best of a superset that lies in the set is the
   set's best, since the choice among equals is kept by subsets
   (:func:`~workspace.design.cylinders.best_candidate`).
4. **The range.** As for ``usable``: the halvings go on until the spacing is at
   most 2 deg and the cylinder before the last halving survived it.

Every pose goes through :func:`~workspace.filters.evaluate.evaluate_poses` on
:func:`~workspace.runs.executor.run`; the true results fold into a
:class:`~workspace.design.usable_set.UsableSet` in the order the full sweep folds them
(the first sample, the others, then each halving), so the errors of the
cylinder are those of the full answer to the last bit.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from ..filters.evaluate import evaluate_poses
from ..robots.symmetry import has_half_turn, symmetric_axis
from ..runs.executor import run
from ..runs.grid import pose_pieces
from ..units import from_degrees
from .cylinders import (
    best_candidate,
    bounding_box,
    candidate_points,
    disc_of,
    fits,
    largest_cylinders,
    layer_distances,
)
from .rotation_range import MAX_HALVINGS, ROTATION_STEP_MAX
from .usable_set import UsableSet, needed


def lattice(step: float, min_diameter_mm, min_height_mm) -> tuple[int, int] | None:
    """The lattice spacings (in x-y, in z; grid steps) that every cylinder as large as asked holds a point of.

    A disc of grid points of squared radius r2 (steps^2) holds the square block |i|, |j| <= m with
    2 m^2 <= r2, hence a point of any lattice of spacing 2m + 1; a cylinder of h steps holds h + 1 layers.
    None when the task asks for no minimum size (no lattice is sure to be hit: the full sweep decides).
    """
    if not min_diameter_mm or not min_height_mm:
        return None
    r = min_diameter_mm / 2 / step * (1 - 1e-12)
    r2 = math.ceil(r * r - 1e-9)
    while not _square_sum(r2):  # the least squared radius (steps^2) a wide enough disc of grid points has
        r2 += 1
    m = math.isqrt(r2 // 2)
    h = math.ceil(min_height_mm / step * (1 - 1e-12) - 1e-9)
    return 2 * m + 1, h + 1


def _seeds(values: np.ndarray, spacing: int) -> np.ndarray:
    """The lattice's indices on a grid axis of ``values``: every ``spacing``-th, from the first, or on an axis
    symmetric about 0 (a design's box) symmetric about its middle.  Any offset is hit by every cylinder as large
    as asked; the symmetric one holds the half turn of each of its points, so that a symmetric robot's search
    meets both of each pair at once."""
    n = len(values)
    return np.arange(((n - 1) // 2) % spacing if symmetric_axis(values) else 0, n, spacing)


def _square_sum(n: int) -> bool:
    """Whether n = i^2 + j^2 for whole i, j."""
    return any(math.isqrt(n - i * i) ** 2 == n - i * i for i in range(math.isqrt(n) + 1))


class Measured(NamedTuple):
    """What the seeded search found.

    Attributes
    ----------
    acc : UsableSet whose ``usable`` is the set known not to fail (a superset of the answer's region) and whose
        accumulators hold the true errors of every point checked, folded in the full sweep's order
    best : the cylinder (a Candidate) or None: none as large as asked
    verified : the spacing the range was verified at [deg] (None: one angle, or not verified)
    angles : every rotation the cylinder's points were folded at [deg]
    any_free : some evaluated pose was collision-free and regular (else the design reaches nothing it needs)
    least_error : the smallest first-order position error of those [mm]
    candidates : with no cylinder, every layer range's largest disc of the set not known to fail (the shortfall's
        measure; else empty)
    """

    acc: UsableSet
    best: object
    verified: float | None
    angles: np.ndarray
    any_free: bool
    least_error: float
    candidates: list


class _Search:
    """The state of one seeded search: the grid, the superset, the true set, the levels checked per point."""

    def __init__(self, robot, grid, alpha_deg, max_pos, max_ori):
        self.robot, self.grid = robot, grid
        self.alpha_deg = np.asarray(alpha_deg, dtype=float)
        # the superset is screened at the ends of the range only (last, then first): any samples give a superset,
        # and the ends, where the set differs most from the middle's, cut it nearly as much as all of them
        # (about 30% less work on the example task); the candidates are checked at every sample
        self.screened = np.unique([self.alpha_deg.max(), self.alpha_deg.min()])[::-1]
        shape = (len(grid.z), len(grid.y), len(grid.x))
        self.first = UsableSet(grid, max_pos, max_ori, errors=False)  # first-order errors only: the superset
        self.true = UsableSet(grid, max_pos, max_ori)  # the true errors, where checked
        self.seen = np.zeros(shape, dtype=bool)  # evaluated in the first-order pass
        self.level = np.full(shape, -1, dtype=np.int64)  # highest level each point passed with true errors
        self.bounds = (max_pos, max_ori)
        self.any_free = False
        self.least_error = np.inf

    def _evaluate(self, where, angles_rad, nonlinear) -> list:
        """evaluate_poses of the points ``where`` (iz, iy, ix) at each angle: [result per angle]."""
        g = self.grid
        where, back = self._one_of_each_pair(where)
        pts = np.column_stack([g.x[where[2]], g.y[where[1]], g.z[where[0]]])
        pieces = pose_pieces(pts, angles_rad)
        out = []
        names = needed(self.robot)  # only what the usable sets read
        run(
            functools.partial(evaluate_poses, self.robot, nonlinear=nonlinear, capability=False, names=names),
            pieces,
            lambda k, r: out.append(r),
            workers=1,  # inside one design's evaluation, in the synthesis's worker: no processes of its own
            quiet=True,  # and no bar: the synthesis's bar counts the designs
        )
        # the pairs' results are copied out to both points of each
        res = {name: np.concatenate([r[name] for r in out]) if len(out) > 1 else out[0][name] for name in names}
        n = len(pts)
        pick = slice(None) if back is None else back
        return [{name: v[k * n : (k + 1) * n][pick] for name, v in res.items()} for k in range(len(angles_rad))]

    @functools.cached_property
    def symmetric(self) -> bool:
        """Whether the robot has the half-turn symmetry and the grid with it (its x and y are multiples of the
        step, symmetric about 0: a point's half turn is a grid point)."""
        g = self.grid
        return has_half_turn(self.robot) and symmetric_axis(g.x) and symmetric_axis(g.y)

    def _one_of_each_pair(self, where):
        """The points ``where`` with one of each half-turn pair among them (robots/symmetry.py: both have the
        same numbers, to the last bit), and the index into those of each point of ``where`` (None: no pair)."""
        if not self.symmetric or not len(where[0]):
            return where, None
        shape = self.seen.shape
        flat = np.ravel_multi_index(where, shape)
        turned = np.ravel_multi_index((where[0], shape[1] - 1 - where[1], shape[2] - 1 - where[2]), shape)
        one, back = np.unique(np.minimum(flat, turned), return_inverse=True)
        if len(one) == len(flat):
            return where, None
        return np.unravel_index(one, shape), back

    def screen(self, where, in_turn: bool) -> None:
        """The first-order pass at the range's ends, at the points ``where`` (each folded into the superset).

        ``in_turn``: each sample only at the points still usable (few pass the first: the lattice); else
        every sample at once (the flood's neighbours, most of which pass).
        """
        self.seen[where] = True
        alphas = from_degrees(self.screened)
        if not in_turn:
            results = self._evaluate(where, alphas, "none")
            for res in results:
                self._note(res)
            self.first.add_points_each(where, results)
            return
        for a in alphas:
            if not len(where[0]):
                return
            (res,) = self._evaluate(where, [a], "none")
            self._note(res)
            self.first.add_points(where, res)
            keep = self.first.usable[where]
            where = tuple(w[keep] for w in where)

    def _note(self, res) -> None:
        free = res["collision_free"] & ~res["singular"]
        if free.any():
            self.any_free = True
            self.least_error = min(self.least_error, float(np.nanmin(res["position_error_mm"][free])))

    def flood(self, start) -> None:
        """Grow the superset from the usable points of ``start`` (the screened seeds: (iz, iy, ix) arrays) by
        their neighbours until none is left to look at."""
        nz, ny, nx = self.seen.shape
        # the marks of what was seen on a grid one point larger on every side, its rim seen: each neighbour is a
        # flat offset away and none falls off the grid (the work follows the front of the flood, not the grid)
        padded = np.ones((nz + 2, ny + 2, nx + 2), dtype=bool)
        padded[1:-1, 1:-1, 1:-1] = self.seen
        seen = padded.ravel()
        sy, sz = nx + 2, (nx + 2) * (ny + 2)
        # the 6 neighbours that share a face with a point (a cylinder of grid points is connected through them:
        # its discs through their rows, its layers one above the other)
        offsets = np.array([-sz, sz, -sy, sy, -1, 1])
        keep = self.first.usable[tuple(start)]
        fresh = (start[0][keep] + 1) * sz + (start[1][keep] + 1) * sy + start[2][keep] + 1
        while len(fresh):
            around = (fresh[:, None] + offsets).ravel()
            flat = np.unique(around[~seen[around]])  # the neighbours not seen yet, each once, in the grid's order
            if not len(flat):
                return
            seen[flat] = True
            iz, rest = np.divmod(flat, sz)
            iy, ix = np.divmod(rest, sy)
            todo = (iz - 1, iy - 1, ix - 1)
            self.screen(todo, in_turn=False)
            fresh = flat[self.first.usable[todo]]

    def check(self, where, level: int, levels) -> tuple:
        """Raise the points ``where`` (all at ``level`` - 1) to ``level`` with the true errors; returns those that
        failed ((iz, iy, ix) arrays), now out of the superset for good.

        Level 0 is the samples (the first, then the others: the full sweep's order), level j > 0 the rotations
        of the j-th halving, ascending.
        """
        angles = self.alpha_deg if level == 0 else levels[level]
        self.true.add_points_each(where, self._evaluate(where, from_degrees(angles), tuple(self.bounds)))
        fails = ~self.true.usable[where]
        self.level[where] = np.where(fails, self.level[where], level)
        gone = tuple(w[fails] for w in where)
        self.first.usable[gone] = False
        return gone


def _levels(alpha_deg) -> list:
    """levels[0]: the samples (sorted); levels[j]: the rotations the j-th halving adds (ascending), j <= MAX."""
    angles = np.unique(np.asarray(alpha_deg, dtype=float))
    out = [angles]
    for _ in range(MAX_HALVINGS):
        new = (angles[:-1] + angles[1:]) / 2
        out.append(new)
        angles = np.sort(np.concatenate([angles, new]))
    return out


class _Candidates:
    """Every layer range's largest disc of the set not known to fail, kept as points are removed.

    A range's disc is found again only when a removed point lies inside it: otherwise it still fits, no larger
    one can, and no centre before it in raster order can hold one as large (the sets only shrink).  Each
    layer's squared distances (:func:`~workspace.design.cylinders.layer_distances`) are kept, and found again
    for the layers that lose points: a range's are the least of its layers'.
    """

    def __init__(self, search, question, bottom=None):
        self.search = search
        self.bottom = bottom
        step = search.grid.step
        known = self._known()
        self.box = y0, y1, x0, x1 = bounding_box(known)  # the set only shrinks: its box holds it from now on
        # the box's layers' squared distances, kept (and found again for the layers that lose points)
        self._d2 = None if y0 is None else layer_distances(known[:, y0:y1, x0:x1])
        # only the ranges tall enough, with discs wide enough: the others never will be
        least = math.ceil(question[1] / step * (1 - 1e-12) - 1e-9)
        found = largest_cylinders(known, bottom=bottom, least_height=least, distances=self._d2)
        self.by_range = {(c.top, c.bottom): c for c in found if fits(c, step, *question)}
        self.question = question

    def _known(self):
        return self.search.first.usable & self.search.seen

    def remove(self, gone) -> bool:
        """Update for the removed points ``gone`` ((iz, iy, ix) arrays); whether any was removed."""
        if not len(gone[0]):
            return False
        y0, y1, x0, x1 = self.box
        if y0 is None:
            return True
        layers = np.unique(gone[0])
        self._d2[layers] = layer_distances(self._known()[layers, y0:y1, x0:x1])
        for key, c in list(self.by_range.items()):
            hit = (gone[0] >= c.top) & (gone[0] <= c.bottom)
            hit &= (gone[1] - c.iy) ** 2 + (gone[2] - c.ix) ** 2 <= c.radius2
            if hit.any():
                d = disc_of(self._d2[c.top : c.bottom + 1].min(axis=0), c.top, c.bottom, y0, x0)
                if d is not None and fits(d, self.search.grid.step, *self.question):
                    self.by_range[key] = d
                else:
                    del self.by_range[key]
        return True

    def best(self):
        """The best cylinder as large as asked of the set not known to fail (None: none)."""
        step = self.search.grid.step
        return best_candidate([self.by_range[k] for k in sorted(self.by_range)], step, *self.question)

    def shortfall(self) -> list:
        """Every layer range's largest disc of what is left (for how far from the task's minimum it falls)."""
        return largest_cylinders(self._known(), bottom=self.bottom)


def _best_verified(search, cands, levels, level):
    """The best cylinder of the set at ``level`` (every point of it checked up to it), found lazily."""
    shape = search.seen.shape
    while True:
        best = cands.best()
        if best is None:
            return None
        points = candidate_points(shape, best)  # its points, in the grid's order
        failed = False
        for j in range(int(search.level[points].min()) + 1, level + 1):
            at = search.level[points] == j - 1  # (on its points only, not the whole grid at every level)
            where = tuple(p[at] for p in points)
            if len(where[0]) and cands.remove(search.check(where, j, levels)):
                failed = True
                break
        if not failed:
            return best


def seeded_cylinder(
    robot, grid, alpha_deg, max_pos, max_ori, min_diameter_mm, min_height_mm, bottom=None
) -> Measured | None:
    """The task's grown cylinder by the seeded search (None: the task is not one it is sure for; the caller
    then sweeps the whole grid).

    Parameters
    ----------
    robot : Robot (4 chains: its errors are checked by forward kinematics)
    grid : the design's grid (the box any chain could reach), its first rotation the task's first sample
    alpha_deg : the task's rotations [deg]
    max_pos, max_ori : the error bounds (at least one)
    min_diameter_mm, min_height_mm : the task's minimum cylinder (both, for a lattice)
    bottom : the layer index the cylinder must stand on (at the belt), or None: anywhere
    """
    spacing = lattice(grid.step, min_diameter_mm, min_height_mm)
    if spacing is None or robot.redundant or (max_pos is None and max_ori is None):
        return None
    lxy, lz = spacing
    search = _Search(robot, grid, alpha_deg, max_pos, max_ori)
    shape = search.seen.shape
    iz, iy, ix = np.meshgrid(np.arange(0, shape[0], lz), _seeds(grid.y, lxy), _seeds(grid.x, lxy), indexing="ij")
    seeds = (iz.ravel(), iy.ravel(), ix.ravel())
    search.screen(seeds, in_turn=True)
    search.flood(seeds)
    levels = _levels(alpha_deg)
    question = (min_diameter_mm, min_height_mm)
    cands = _Candidates(search, question, bottom)
    if len(levels[0]) < 2:
        return _measured(search, cands, _best_verified(search, cands, levels, 0), None, levels[0])
    # the first halving fine enough to end on, and the cylinder of the level before it
    angles, k0 = levels[0], None
    for k in range(1, MAX_HALVINGS + 1):
        angles = np.sort(np.concatenate([angles, levels[k]]))
        if float(np.diff(angles).max()) <= ROTATION_STEP_MAX:
            k0 = k
            break
    best = _best_verified(search, cands, levels, k0 - 1)
    verified = None
    for k in range(k0, MAX_HALVINGS + 1):
        if k > k0:
            angles = np.sort(np.concatenate([angles, levels[k]]))
        if best is None:  # none as large as asked: none at any finer level either
            verified = float(np.diff(angles).max())
            break
        # the cylinder of the level before: does it survive this halving?  (some of its points may have
        # been raised to it already, as parts of other candidates)
        inside = candidate_points(search.seen.shape, best)
        where = tuple(p[search.level[inside] == k - 1] for p in inside)
        failed = len(where[0]) and cands.remove(search.check(where, k, levels))
        if not failed:
            verified = float(np.diff(angles).max())
            break
        best = _best_verified(search, cands, levels, k)
    return _measured(search, cands, best, verified, angles)


def _measured(search, cands, best, verified, angles) -> Measured:
    shortfall = cands.shortfall() if best is None else []
    return Measured(search.true, best, verified, angles, search.any_free, search.least_error, shortfall)
