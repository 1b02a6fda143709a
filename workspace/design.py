"""One candidate design of a synthesis: its robot, its usable cylinder on the task's grid, its objectives.

:func:`evaluate_design` is a pure function of (task, design vector, step), so
any executor can run it anywhere, and its :class:`Evaluation` is a small JSON
document that a search saves as soon as it is done.

Each evaluation is one sweep of the task's grid, made as cheap as the answer
allows: the first rotation is evaluated on the whole box any chain could
reach, every later rotation only at the points still usable, then the
rotations between them until the range is verified (as for ``usable``:
:mod:`workspace.rotation_range`), and the sweep stops as soon as the design is
clearly infeasible (no usable point left, or no cylinder as large as the task
asks for even before the later rotations shrink the set).  The errors are the
larger of the first-order and the forward-kinematics ones.  Every pose goes
through :func:`~workspace.evaluate.evaluate_poses` on :func:`~workspace.executor.run`,
like every other grid.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from sensitivity.errors import InputError

from .cylinder_errors import checked_errors
from .cylinders import answer_mask, fits, largest_cylinders
from .errors import ParameterError
from .evaluate import evaluate_chunk
from .executor import run
from .fit import fit_cylinder
from .grid import Grid
from .rotation_range import fold_rotations, verify_rotations
from .seeded import seeded_cylinder
from .units import from_degrees
from .usable import cylinder_of, nonlinear_for
from .usable_set import UsableSet


@dataclass(frozen=True)
class Variable:
    """A design variable: where it goes in the robot document, its unit, range and resolution."""

    unit: str
    least: float
    most: float
    digits: int  # the design is rounded to this many decimals: what a drawing can specify

    def place(self, doc: dict, name: str, value: float) -> None:
        geometry = doc["geometry"]
        if name == "platform_offset_deg":  # the +d, -d, +d, -d pattern, for any number of chains
            m = len(geometry["platform_offsets_deg"])
            geometry["platform_offsets_deg"] = [value if i % 2 == 0 else -value for i in range(m)]
        else:
            geometry[name] = value


#: The design variables a task may vary (robot-file keys of ``[geometry]``, mm and degrees).
VARIABLES = {
    "base_radius_mm": Variable("mm", 1e-3, 1e6, 3),
    "platform_radius_mm": Variable("mm", 1e-3, 1e6, 3),
    "upper_arm_mm": Variable("mm", 1e-3, 1e6, 3),
    "forearm_mm": Variable("mm", 1e-3, 1e6, 3),
    "platform_offset_deg": Variable("deg", -90.0, 90.0, 4),
}


@dataclass(frozen=True)
class Objective:
    sense: str  # "max" or "min"
    unit: str
    meaning: str


#: Every value an evaluation reports; a task optimises some of them.
OBJECTIVES = {
    "usable_volume_l": Objective("max", "L", "volume of the usable grid points (count x step^3)"),
    "cylinder_volume_l": Objective("max", "L", "volume of the usable cylinder"),
    "diameter_mm": Objective("max", "mm", "diameter of the usable cylinder"),
    "height_mm": Objective("max", "mm", "height of the usable cylinder"),
    "worst_position_error_mm": Objective(
        "min",
        "mm",
        "largest tool position error in the grown cylinder, every rotation (with an accuracy bound the cylinder "
        "grows until its edge meets the bound, so this tracks the bound: minimise task_position_error_mm of a "
        "fixed task cylinder instead)",
    ),
    "mean_position_error_mm": Objective("min", "mm", "mean tool position error in the cylinder, every rotation"),
    "footprint_mm": Objective("min", "mm", "diameter of the circle the upper arms sweep, 2 (R + a)"),
    "link_length_mm": Objective("min", "mm", "upper arm plus forearm, a + b"),
    "task_position_error_mm": Objective(
        "min", "mm", "largest tool position error in the task cylinder, every rotation"
    ),
    "task_orientation_error_deg": Objective(
        "min", "deg", "largest tool rotation error in the task cylinder, every rotation"
    ),
    "task_margin_mm": Objective("max", "mm", "the accuracy bound minus task_position_error_mm"),
}
#: The values of the grown usable cylinder (computed when the task asks for one of them, or has no task cylinder).
GROWN = (
    "usable_volume_l",
    "cylinder_volume_l",
    "diameter_mm",
    "height_mm",
    "worst_position_error_mm",
    "mean_position_error_mm",
)
#: The values of a fixed task cylinder (``[task] cylinder``).
TASK_OBJECTIVES = ("task_position_error_mm", "task_orientation_error_deg", "task_margin_mm")

#: Constraint violations of infeasible designs, worst last (a search prefers the smaller).
VIOLATION_SHORT = 1.0  # plus up to 1: the cylinder is smaller than the task's minimum
VIOLATION_FIT_ACCURACY = 1.0  # plus the share of its poses failing: the task cylinder fails by accuracy alone
VIOLATION_FIT = 2.0  # plus the share of its poses failing: it fails by reach, singularity, limits or collision
VIOLATION_INACCURATE = 2.0  # plus up to 1: collision-free points exist but none is accurate enough
VIOLATION_UNREACHABLE = 4.0  # no collision-free, non-singular point at the first rotation
VIOLATION_INVALID = 5.0  # the robot cannot be built (e.g. a platform that cannot be assembled)


@dataclass(frozen=True)
class Evaluation:
    """What one design achieves on one grid.

    Attributes
    ----------
    design : the design vector, rounded, in the task's variable order (mm, deg)
    step_mm : grid step [mm]
    feasible : the task is met (usable points, cylinder as large as asked)
    reason : why not, in words ("" when feasible)
    violation : 0 when feasible, else how far from it (see VIOLATION_*)
    values : every value of OBJECTIVES the task reports (:meth:`Task.reported`; NaN where undefined, e.g. no
        cylinder)
    cylinder : the UsableCylinder as a dict (None when the sweep stopped early or never ran, or the task
        needs no grown cylinder)
    fit : the CylinderFit of the task cylinder as a dict (None: the task has none, or the robot cannot be built)
    """

    design: tuple
    step_mm: float
    feasible: bool
    reason: str
    violation: float
    values: dict
    cylinder: dict | None
    fit: dict | None = None

    def to_dict(self) -> dict:
        """JSON-ready (NaN as None); :meth:`from_dict` gives back the same floats."""
        return {
            "design": list(self.design),
            "step_mm": self.step_mm,
            "feasible": self.feasible,
            "reason": self.reason,
            "violation": self.violation,
            # an error beyond the linear model is "inf" (float("inf") reads it back); undefined is None
            "values": {k: _json_value(v) for k, v in self.values.items()},
            "cylinder": self.cylinder,
            "fit": self.fit,
        }

    @classmethod
    def from_dict(cls, doc: dict) -> Evaluation:
        values = {k: (float("nan") if v is None else float(v)) for k, v in doc["values"].items()}
        return cls(
            tuple(doc["design"]),
            doc["step_mm"],
            doc["feasible"],
            doc["reason"],
            doc["violation"],
            values,
            doc["cylinder"],
            doc.get("fit"),
        )


def _json_value(v: float):
    return v if math.isfinite(v) else "inf" if v == math.inf else None


def rounded(task, design) -> tuple:
    """The design vector checked against the task's ranges and rounded to each variable's resolution."""
    x = np.asarray(design, dtype=float)
    if x.shape != (len(task.vary),) or not np.isfinite(x).all():
        raise ParameterError("design", f"expected {len(task.vary)} finite numbers ({task.names}), got {design!r}")
    out = []
    for (name, lo, hi), v in zip(task.vary, x.tolist()):
        if not lo - 1e-9 * max(1.0, abs(lo)) <= v <= hi + 1e-9 * max(1.0, abs(hi)):
            raise ParameterError("design", f"{name} = {v!r} is outside the task's range [{lo:g}, {hi:g}]")
        out.append(round(v, VARIABLES[name].digits))
    return tuple(out)


def robot_document(task, design) -> dict:
    """The robot file (TOML layout) of a design: the task's template with the design's values."""
    doc = copy.deepcopy(task.template)
    for (name, _, _), v in zip(task.vary, rounded(task, design)):
        VARIABLES[name].place(doc, name, v)
    return doc


def _sizes(geometry: dict) -> dict:
    # rounded to 1e-6 mm (the lengths are multiples of 1e-3 mm): 1413.66, not 1413.6599999999999
    return {
        "footprint_mm": round(2.0 * (geometry["base_radius_mm"] + geometry["upper_arm_mm"]), 6),
        "link_length_mm": round(geometry["upper_arm_mm"] + geometry["forearm_mm"], 6),
    }


def _infeasible(design, step, reason, violation, sizes, cylinder=None, fit=None) -> Evaluation:
    """An infeasible evaluation: ``sizes`` holds every value the task reports (NaN where undefined)."""
    values = dict(sizes)
    return Evaluation(design, step, False, reason, float(violation), values, cylinder, fit)


def _box(robot, step, alpha) -> Grid:
    """Every grid point any chain could reach: |x|, |y| <= R + a + b + r, 0 < z <= a + b (no scan needed)."""
    big = robot.base_radius + robot.upper_arm + robot.forearm + robot.platform_radius
    return Grid.from_bounds(step, (-big, big), (-big, big), (step, max(robot.upper_arm + robot.forearm, step)), alpha)


def evaluate_design(task, design, step_mm: float | None = None) -> Evaluation:
    """Build the design's robot and measure it against the task on a grid of step ``step_mm``.

    Parameters
    ----------
    task : workspace.task_file.Task
    design : sequence of float, one per design variable (mm, deg), within the task's ranges
    step_mm : grid step [mm] (default: the task's)

    Returns
    -------
    Evaluation (an infeasible one, never an exception, for a design that cannot
    be built, reaches nothing or misses the task)
    """

    x = rounded(task, design)
    return _evaluate(task, robot_document(task, x), x, _step(task, step_mm))


def template_design(task) -> tuple:
    """The template's own values of the task's variables (they may lie outside the task's ranges)."""
    geometry = task.template["geometry"]
    return tuple(
        float(geometry["platform_offsets_deg"][0] if name == "platform_offset_deg" else geometry[name])
        for name in task.names
    )


def evaluate_template(task, step_mm: float | None = None) -> Evaluation:
    """The task's template robot measured by the same function as the designs (for comparison)."""
    return _evaluate(task, task.template, template_design(task), _step(task, step_mm))


def _step(task, step_mm) -> float:
    step = task.step_mm if step_mm is None else step_mm
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not (math.isfinite(step) and step > 0):
        raise ParameterError("step_mm", f"expected a positive number of mm, got {step_mm!r}")
    return float(step)


def _evaluate(task, doc, x, step) -> Evaluation:
    """The evaluation of the robot document ``doc`` (whose variables are ``x``) on the grid of ``step``.

    With a task cylinder: its fit first (a design it does not fit is infeasible, and no more is measured),
    then the grown cylinder if the task asks for one of its values.
    """
    from .robot import Robot

    # every value the task reports, NaN until measured (the robot's sizes at once)
    sizes = {name: float("nan") for name in task.reported()} | _sizes(doc["geometry"])
    try:
        robot = Robot.from_dict(doc)
    except InputError as exc:
        return _infeasible(x, step, f"invalid robot: {exc}", VIOLATION_INVALID, sizes)
    if task.cylinder is None:
        return _grown(task, robot, x, step, sizes)
    fit = fit_cylinder(
        robot,
        task.cylinder,
        task.alpha_deg,
        step,
        task.max_position_error_mm,
        task.max_orientation_error_deg,
        workers=1,
        stop_at_failure=True,
    )
    if not fit.fits:
        share = sum(fit.failures.values()) / fit.poses
        base = VIOLATION_FIT_ACCURACY if set(fit.failures) == {"accuracy"} else VIOLATION_FIT
        reason = f"the task cylinder does not fit: {fit.limiting}"
        return _infeasible(x, step, reason, base + share, sizes, fit=fit.to_dict())
    task_values = {
        "task_position_error_mm": fit.worst_position_error_mm,
        "task_orientation_error_deg": fit.worst_orientation_error_deg,
        "task_margin_mm": fit.margin_mm,
    }
    if task.grows_cylinder():
        ev = _grown(task, robot, x, step, sizes)
        return dataclasses.replace(ev, values={**ev.values, **task_values}, fit=fit.to_dict())
    values = sizes | task_values
    return Evaluation(x, step, True, "", 0.0, values, None, fit.to_dict())


def _grown(task, robot, x, step, sizes) -> Evaluation:
    """The evaluation by the grown usable cylinder (``task``'s minimum sizes, accuracy and rotations).

    By the seeded search where it is sure to give the full sweep's cylinder (:mod:`workspace.seeded`) and
    the task needs no whole-set value (``usable_volume_l``), else by the full sweep.
    """
    alpha_deg = np.asarray(task.alpha_deg, dtype=float)
    grid = _box(robot, step, from_degrees(alpha_deg))
    measured = None
    if not task.needs_whole_set():
        bounds = (task.max_position_error_mm, task.max_orientation_error_deg)
        measured = seeded_cylinder(robot, grid, alpha_deg, *bounds, task.min_diameter_mm, task.min_height_mm)
    if measured is None:
        return _swept(task, robot, x, step, sizes, grid)
    if not measured.any_free:
        return _infeasible(x, step, "no collision-free, non-singular point", VIOLATION_UNREACHABLE, sizes)
    question = (task.min_diameter_mm, task.min_height_mm)
    cyl = cylinder_of(measured.acc, robot, alpha_deg, *question, verified=measured.verified, answer=(measured.best,))
    if not cyl.found:
        # how far from feasible, by what the seeded parts of the set hold (the search's guide, not a datasheet
        # number: the full sweep may grade it otherwise, never find it feasible)
        if not measured.candidates:
            grade = _grade(measured.least_error, task.max_position_error_mm)
            return _infeasible(x, step, "no point is usable at every rotation", VIOLATION_INACCURATE + grade, sizes)
        shortfall = VIOLATION_SHORT + _short(measured.candidates, step, task)
        return _infeasible(x, step, "no usable cylinder as large as the task asks", shortfall, sizes, cyl.to_dict())
    return _feasible(x, step, sizes, cyl)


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


def _swept(task, robot, x, step, sizes, grid) -> Evaluation:
    """The evaluation by the full sweep of the box (as ``usable`` does it), with the early stops it allows."""
    alpha_deg = np.asarray(task.alpha_deg, dtype=float)
    acc = UsableSet(grid, task.max_position_error_mm, task.max_orientation_error_deg)
    least = {"errors": [], "free": False}

    chunks = grid.chunks()[: _chunks_per_alpha(grid)]
    nonlinear = nonlinear_for(acc)

    def first(k, res):  # the first rotation on the whole box
        acc.add(chunks[k], res)
        free = res["collision_free"] & ~res["singular"]
        least["free"] |= bool(free.any())
        least["errors"].append(np.nanmin(res["position_error_mm"][free], initial=np.inf))

    run(functools.partial(evaluate_chunk, robot, grid, nonlinear=nonlinear), chunks, first, workers=1)
    if not least["free"]:
        return _infeasible(x, step, "no collision-free, non-singular point", VIOLATION_UNREACHABLE, sizes)

    def open_question():  # the set only shrinks: one empty, or whose cylinders are too small, stays so
        return acc.usable.any() and not (task.constraints() and _short(largest_cylinders(acc.usable), step, task) > 0)

    def answer(s):  # the cylinder the task asks for: the points the verification must keep
        return answer_mask(s.usable, step, task.min_diameter_mm, task.min_height_mm)

    verified, angles = None, alpha_deg
    if open_question():
        fold_rotations([acc], robot, alpha_deg[1:], workers=1, nonlinear=nonlinear)
        if open_question():
            verified, angles = verify_rotations([acc], robot, alpha_deg, workers=1, nonlinear=nonlinear, answers=answer)
    if not acc.usable.any():
        grade = _grade(min(least["errors"]), task.max_position_error_mm)
        return _infeasible(x, step, "no point is usable at every rotation", VIOLATION_INACCURATE + grade, sizes)
    cands = largest_cylinders(acc.usable)  # once, for the cylinder and for its shortfall
    cyl = cylinder_of(acc, robot, alpha_deg, task.min_diameter_mm, task.min_height_mm, cands=cands, verified=verified)
    if nonlinear == "none" and cyl.found and robot.m == 4:
        cyl = checked_errors(cyl, robot, angles, workers=1)  # the errors no bound needed, checked
    if not cyl.found and task.constraints():
        shortfall = VIOLATION_SHORT + _short(cands, step, task)
        return _infeasible(x, step, "no usable cylinder as large as the task asks", shortfall, sizes, cyl.to_dict())
    return _feasible(x, step, sizes, cyl)


def _chunks_per_alpha(grid: Grid) -> int:
    return len(grid.chunks()) // len(grid.alpha)


def _short(cands, step, task) -> float:
    """How far the set's cylinders fall short of the task's minimum size, in (0, 1]; 0 if one is large enough.

    ``cands``: :func:`~workspace.cylinders.largest_cylinders` of the set.  The mean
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
