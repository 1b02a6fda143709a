"""One candidate design of a synthesis: its robot, measured against the task on its grid.

:func:`evaluate_design` is a pure function of (task, design vector, step), so
any executor can run it anywhere, and its :class:`~workspace.design.evaluation.Evaluation`
is a small JSON document that a search saves as soon as it is done.  A task
cylinder is checked first (:mod:`workspace.design.fit`); the grown usable cylinder,
when the task asks for it, is :mod:`workspace.design.grown`'s.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from sensitivity.errors import InputError

from ..errors import ParameterError
from ..motion.cycle import CycleError
from ..motion.pick_place import standard_cycle
from .cylinder_capability import spaced_rotations, worst_capability
from .datasheet import UsableCylinder
from .evaluation import (
    CAPABILITY_OBJECTIVES,
    VIOLATION_FIT,
    VIOLATION_FIT_ACCURACY,
    VIOLATION_INVALID,
    VIOLATION_NO_CYCLE,
    Evaluation,
    infeasible,
)
from .evaluation import GROWN as GROWN  # the synthesis's vocabulary, where a task file and a search find it
from .evaluation import OBJECTIVES as OBJECTIVES
from .evaluation import ROTATION_OBJECTIVES as ROTATION_OBJECTIVES
from .evaluation import TASK_OBJECTIVES as TASK_OBJECTIVES
from .evaluation import VIOLATION_INACCURATE as VIOLATION_INACCURATE
from .evaluation import VIOLATION_SHORT as VIOLATION_SHORT
from .evaluation import VIOLATION_UNREACHABLE as VIOLATION_UNREACHABLE
from .fit import fit_cylinder
from .grown import grown


@dataclass(frozen=True)
class Variable:
    """A design variable: where it goes in the robot document, its unit, range and resolution."""

    unit: str
    least: float
    most: float
    digits: int  # the design is rounded to this many decimals: what a drawing can specify
    only: str | None = None  # the one architecture whose robots have it (None: every one)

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
    "platform_offset_deg": Variable("deg", -90.0, 90.0, 4, only="4ruu-3t1r"),
    "forearm_width_mm": Variable("mm", 0.0, 1e6, 3, only="delta3"),
}


def own_variables(architecture: str) -> list:
    """The names of :data:`VARIABLES` a robot of ``architecture`` has, in order."""
    return [n for n, v in VARIABLES.items() if v.only in (None, architecture)]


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


def evaluate_design(task, design, step_mm: float | None = None) -> Evaluation:
    """Build the design's robot and measure it against the task on a grid of step ``step_mm``.

    Parameters
    ----------
    task : workspace.design.task_file.Task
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
    from ..robots.robot import Robot

    # every value the task reports, NaN until measured (the robot's sizes at once)
    sizes = {name: float("nan") for name in task.reported()} | _sizes(doc["geometry"])
    try:
        robot = Robot.from_dict(doc)
    except InputError as exc:
        return infeasible(x, step, f"invalid robot: {exc}", VIOLATION_INVALID, sizes)
    if task.cylinder is None:
        return _timed(task, robot, _capable(task, robot, grown(task, robot, x, step, sizes)))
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
        return infeasible(x, step, reason, base + share, sizes, fit=fit.to_dict())
    task_values = {
        "task_position_error_mm": fit.worst_position_error_mm,
        "task_orientation_error_deg": fit.worst_orientation_error_deg,
        "task_margin_mm": fit.margin_mm,
    }
    task_values = {k: v for k, v in task_values.items() if k in task.reported()}
    if task.grows_cylinder():
        ev = grown(task, robot, x, step, sizes)
        ev = dataclasses.replace(ev, values={**ev.values, **task_values}, fit=fit.to_dict())
        return _timed(task, robot, _capable(task, robot, ev))
    values = sizes | task_values
    return _timed(task, robot, _capable(task, robot, Evaluation(x, step, True, "", 0.0, values, None, fit.to_dict())))


def _capable(task, robot, ev: Evaluation) -> Evaluation:
    """A feasible evaluation with what the drives guarantee in its cylinder, when the task asks: the least of
    each figure over the task cylinder's poses checked (a task with one), else over the grown cylinder's points and
    its rotations (every ROTATION_STEP_MAX or finer)."""
    asked = task.measured_capability()
    if not (asked and ev.feasible and (ev.cylinder or ev.fit)):
        return ev
    if task.cylinder is not None:  # the task's own cylinder: what its check (usable --fit) states
        cap = ev.fit.get("worst_capability") or {}
    else:
        cyl = UsableCylinder.from_dict(ev.cylinder)
        if not cyl.found:
            return ev
        cap = worst_capability(
            cyl, robot, spaced_rotations(cyl.alpha_deg, cyl.alpha_verified_step_deg), workers=1, quiet=True
        )
    values = {n: (float("nan") if cap.get(CAPABILITY_OBJECTIVES[n]) is None else cap[CAPABILITY_OBJECTIVES[n]])
              for n in asked}  # fmt: skip
    return dataclasses.replace(ev, values={**ev.values, **values})


def _timed(task, robot, ev: Evaluation) -> Evaluation:
    """A feasible evaluation with its standard cycle timed, when the task asks (docs/model.md 19): a design whose
    cycle leaves the workspace, or whose drives cannot run it, is infeasible."""
    if not (ev.feasible and task.measures_cycle()):
        return ev
    try:
        cycle = standard_cycle(robot, payload_kg=task.payload_kg)
    except CycleError as exc:
        return dataclasses.replace(
            ev, feasible=False, reason=f"no standard cycle: {exc.detail}", violation=VIOLATION_NO_CYCLE
        )
    return dataclasses.replace(ev, values={**ev.values, "cycle_time_s": cycle.cycle_time_s})
