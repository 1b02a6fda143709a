"""What a synthesis measures of a design: the objectives, the constraint violations, and the record of one evaluation.

An :class:`Evaluation` is a small JSON document that a search saves as soon as
it is done; :mod:`workspace.design.candidate` and :mod:`workspace.design.grown` make them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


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
    "cylinder_tool_speed_m_s": Objective(
        "max",
        "m/s",
        "the least tool speed the drives reach in every direction over the grown usable cylinder's "
        "points and rotations (docs/model.md 18)",
    ),
    "cylinder_tool_force_N": Objective(
        "max",
        "N",
        "the least tool force the drives hold in every direction over the grown usable cylinder's "
        "points and rotations (docs/model.md 18)",
    ),
    "cycle_time_s": Objective(
        "min",
        "s",
        "the standard 25/305/25 mm cycle's time at the task's payload_kg (0.1 kg unless given), on the "
        "robot's axis over the belt, time-optimal under the drives' bounds (docs/model.md 19)",
    ),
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
#: What the drives guarantee inside the grown cylinder (measured only when the task asks for one), by the keys of
#: its ``worst_capability``.
CAPABILITY_OBJECTIVES = {"cylinder_tool_speed_m_s": "tool_speed_m_s", "cylinder_tool_force_N": "tool_force_N"}
#: The values of the standard cycle (measured only when the task asks for one: a cycle is about 50 ms).
CYCLE_OBJECTIVES = ("cycle_time_s",)
#: The objectives of the platform's rotation (a platform that does not turn has none).
ROTATION_OBJECTIVES = ("task_orientation_error_deg",)

#: Constraint violations of infeasible designs, worst last (a search prefers the smaller).
VIOLATION_SHORT = 1.0  # plus up to 1: the cylinder is smaller than the task's minimum
VIOLATION_FIT_ACCURACY = 1.0  # plus the share of its poses failing: the task cylinder fails by accuracy alone
VIOLATION_FIT = 2.0  # plus the share of its poses failing: it fails by reach, singularity, limits or collision
VIOLATION_INACCURATE = 2.0  # plus up to 1: collision-free points exist but none is accurate enough
VIOLATION_NO_CYCLE = 3.0  # the task is met, but the standard cycle leaves the workspace or the drives cannot run it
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


def infeasible(design, step, reason, violation, sizes, cylinder=None, fit=None) -> Evaluation:
    """An infeasible evaluation: ``sizes`` holds every value the task reports (NaN where undefined)."""
    values = dict(sizes)
    return Evaluation(design, step, False, reason, float(violation), values, cylinder, fit)
