"""A design measured by its grown usable cylinder: the largest usable at every rotation, as large as the task asks.

By the seeded search where it is sure to give the full sweep's cylinder
(:mod:`workspace.design.seeded`), else by the full sweep of the box any chain could
reach (as ``usable`` does it, with the early stops a search allows).  Every
pose goes through :func:`~workspace.filters.evaluate.evaluate_poses` on
:func:`~workspace.runs.executor.run`, like every other grid.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..filters.evaluate import evaluate_chunk
from ..runs.executor import run
from ..runs.grid import Grid
from ..units import from_degrees
from .belt import belt_layer
from .cylinder_errors import checked_errors
from .cylinders import answer_mask, fits, largest_cylinders
from .evaluation import (
    VIOLATION_INACCURATE,
    VIOLATION_SHORT,
    VIOLATION_UNREACHABLE,
    Evaluation,
    infeasible,
)
from .rotation_range import fold_rotations, verify_rotations
from .seeded import seeded_cylinder
from .usable import cylinder_of, nonlinear_for
from .usable_set import UsableSet


def box(robot, step, alpha) -> Grid:
    """Every grid point any chain could reach: |x|, |y| <= R + a + b + r, 0 < z <= a + b (no scan needed)."""
    big = robot.base_radius + robot.upper_arm + robot.forearm + robot.platform_radius
    return Grid.from_bounds(step, (-big, big), (-big, big), (step, max(robot.upper_arm + robot.forearm, step)), alpha)


def grown(task, robot, x, step, sizes) -> Evaluation:
    """The evaluation by the grown usable cylinder (``task``'s minimum sizes, accuracy and rotations).

    By the seeded search where it is sure to give the full sweep's cylinder (:mod:`workspace.design.seeded`) and
    the task needs no whole-set value (``usable_volume_l``), else by the full sweep.
    """
    alpha_deg = np.asarray(task.alpha_deg, dtype=float)
    grid = box(robot, step, from_degrees(alpha_deg))
    bottom = _bottom(task, robot, grid)
    question = (task.min_diameter_mm, task.min_height_mm)
    measured = None
    # (a box that stops short of the belt has nothing to stand on it: the sweep says so before any work)
    if not task.needs_whole_set() and not (task.anchor == "belt" and bottom is None):
        bounds = (task.max_position_error_mm, task.max_orientation_error_deg)
        measured = seeded_cylinder(robot, grid, alpha_deg, *bounds, *question, bottom=bottom)
    if measured is None:
        return swept(task, robot, x, step, sizes, grid)
    if not measured.any_free:
        return infeasible(x, step, "no collision-free, non-singular point", VIOLATION_UNREACHABLE, sizes)
    cyl = cylinder_of(
        measured.acc,
        robot,
        alpha_deg,
        *question,
        verified=measured.verified,
        cands=[] if measured.best is None else [measured.best],
        whole_set=False,
        anchor=task.anchor,
    )
    if not cyl.found:
        # how far from feasible, by what the seeded parts of the set hold (the search's guide, not a datasheet
        # number: the full sweep may grade it otherwise, never find it feasible)
        if not measured.candidates:
            grade = _grade(measured.least_error, task.max_position_error_mm)
            return infeasible(x, step, "no point is usable at every rotation", VIOLATION_INACCURATE + grade, sizes)
        shortfall = VIOLATION_SHORT + _short(measured.candidates, step, task)
        return infeasible(x, step, "no usable cylinder as large as the task asks", shortfall, sizes, cyl.to_dict())
    return _feasible(x, step, sizes, cyl)


def _bottom(task, robot, grid):
    """The layer index a belt-anchored cylinder stands on (None: not anchored, or no layer at the belt)."""
    if task.anchor != "belt":
        return None
    return belt_layer(robot, grid)


def _grade(least_error, bound) -> float:
    """How far the smallest error at the first rotation is from the bound, in [0, 1] (decades)."""
    if bound is None or not np.isfinite(least_error):
        return 0.0
    return float(np.clip(np.log10(least_error / bound), 0.0, 1.0))


def _feasible(x, step, sizes, cyl) -> Evaluation:
    values = sizes | {
        "cylinder_volume_l": cyl.volume_l,
        "diameter_mm": cyl.diameter_mm,
        "height_mm": cyl.height_mm,
        "worst_position_error_mm": cyl.worst_position_error_mm,
        "mean_position_error_mm": cyl.mean_position_error_mm,
    }
    if "usable_volume_l" in sizes:
        values["usable_volume_l"] = cyl.usable_volume_l
    return Evaluation(x, step, True, "", 0.0, values, cyl.to_dict())


def swept(task, robot, x, step, sizes, grid) -> Evaluation:
    """The evaluation by the full sweep of the box (as ``usable`` does it), with the early stops it allows."""
    alpha_deg = np.asarray(task.alpha_deg, dtype=float)
    acc = UsableSet(grid, task.max_position_error_mm, task.max_orientation_error_deg)
    least = {"errors": [], "free": False}

    bottom = _bottom(task, robot, grid)
    if task.anchor == "belt" and bottom is None:  # the box stops short of the belt: nothing stands on it
        cyl = cylinder_of(acc, robot, alpha_deg, task.min_diameter_mm, task.min_height_mm, anchor="belt")
        return infeasible(x, step, f"no usable cylinder: {cyl.reason}", VIOLATION_SHORT + 1.0, sizes, cyl.to_dict())

    chunks = grid.chunks()[: _chunks_per_alpha(grid)]
    nonlinear = nonlinear_for(acc)

    def first(k, res):  # the first rotation on the whole box
        acc.add(chunks[k], res)
        free = res["collision_free"] & ~res["singular"]
        least["free"] |= bool(free.any())
        least["errors"].append(np.nanmin(res["position_error_mm"][free], initial=np.inf))

    # inside one design's evaluation: no bar of its own (the synthesis's counts the designs)
    fn = functools.partial(evaluate_chunk, robot, grid, nonlinear=nonlinear, capability=False)
    run(fn, chunks, first, workers=1, quiet=True)
    if not least["free"]:
        return infeasible(x, step, "no collision-free, non-singular point", VIOLATION_UNREACHABLE, sizes)

    def open_question():  # the set only shrinks: one empty, or whose cylinders are too small, stays so
        cands = largest_cylinders(acc.usable, bottom=bottom)
        return acc.usable.any() and not (task.constraints() and _short(cands, step, task) > 0)

    def answer(s):  # the cylinder the task asks for: the points the verification must keep
        return answer_mask(s.usable, step, task.min_diameter_mm, task.min_height_mm, bottom)

    verified, angles = None, alpha_deg
    if open_question():
        fold_rotations([acc], robot, alpha_deg[1:], workers=1, nonlinear=nonlinear)
        if open_question():
            verified, angles = verify_rotations([acc], robot, alpha_deg, workers=1, nonlinear=nonlinear, answers=answer)
    if not acc.usable.any():
        grade = _grade(min(least["errors"]), task.max_position_error_mm)
        return infeasible(x, step, "no point is usable at every rotation", VIOLATION_INACCURATE + grade, sizes)
    cands = largest_cylinders(acc.usable, bottom=bottom)  # once, for the cylinder and for its shortfall
    cyl = cylinder_of(
        acc,
        robot,
        alpha_deg,
        task.min_diameter_mm,
        task.min_height_mm,
        cands=cands,
        verified=verified,
        anchor=task.anchor,
    )
    if nonlinear == "none" and cyl.found and not robot.redundant:
        cyl = checked_errors(cyl, robot, angles, workers=1, quiet=True)  # the errors no bound needed, checked
    if not cyl.found and task.constraints():
        shortfall = VIOLATION_SHORT + _short(cands, step, task)
        return infeasible(x, step, "no usable cylinder as large as the task asks", shortfall, sizes, cyl.to_dict())
    return _feasible(x, step, sizes, cyl)


def _chunks_per_alpha(grid: Grid) -> int:
    return len(grid.chunks()) // len(grid.alpha)


def _short(cands, step, task) -> float:
    """How far the set's cylinders fall short of the task's minimum size, in (0, 1]; 0 if one is large enough.

    ``cands``: :func:`~workspace.design.cylinders.largest_cylinders` of the set.  The mean
    of the relative shortfalls of the widest cylinder at least as tall as asked
    and the tallest at least as wide.
    """
    d_min, h_min = task.min_diameter_mm, task.min_height_mm
    if any(fits(c, step, d_min, h_min) for c in cands):
        return 0.0
    widest = max((2 * math.sqrt(c.radius2) * step for c in cands if fits(c, step, None, h_min)), default=0.0)
    tallest = max(((c.bottom - c.top) * step for c in cands if fits(c, step, d_min, None)), default=0.0)
    parts = [1 - widest / d_min if d_min else None, 1 - tallest / h_min if h_min else None]
    parts = [max(0.0, v) for v in parts if v is not None]
    return max(1e-9, sum(parts) / len(parts))
