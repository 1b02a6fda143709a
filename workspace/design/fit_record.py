"""The answer of a fixed task cylinder's check (:func:`~workspace.design.fit.fit_cylinder`): does it fit, its
worst errors and what fails first, in JSON and in words."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cylinder_capability import capability_words
from .datasheet import ROTATION_KEYS
from .usable_set import rotation_words


def _number(v):
    return float(v) if v is not None and np.isfinite(v) else None


@dataclass(frozen=True)
class CylinderFit:
    """The answer of a fit check.

    Attributes
    ----------
    fits : every pose passes (every point, every rotation checked)
    worst_position_error_mm, worst_orientation_error_deg : the largest tool errors over the cylinder and
        every rotation checked (NaN where some pose has none: out of reach, or singular; inf beyond the
        linear model: some corner of the actuator-error box has no pose in the robot's assembly mode)
    margin_mm : the position bound minus the worst position error (NaN without a bound or a worst error)
    limiting : what fails first and where (the first reason of REASONS that any pose has, at the failing
        pose nearest the cylinder's centre); when it fits, the pose nearest to an error bound; "" when it fits
        and no bound was given
    failures : {reason: number of poses}, for the reasons some pose fails by
    center_mm, z_top_mm, z_bottom_mm, diameter_mm, height_mm : the cylinder [mm] (z down)
    anchor, pick_height_mm : "belt" or "none"; the pick height [mm] (None: no conveyor)
    alpha_deg, alpha_verified_step_deg : the task's rotations; the spacing the range was verified at (None:
        one angle, or a check stopped at its first failure)
    step_mm, points, poses : the spacing of the points [mm]; how many points and poses were checked
    max_position_error_mm, max_orientation_error_deg, actuator_error_arcsec : the bounds and the errors
    turns : whether the platform turns; a delta3's does not, and its answer has no orientation keys
    """

    fits: bool
    worst_position_error_mm: float
    worst_orientation_error_deg: float
    margin_mm: float
    limiting: str
    failures: dict
    center_mm: tuple
    z_top_mm: float
    z_bottom_mm: float
    diameter_mm: float
    height_mm: float
    anchor: str
    pick_height_mm: float | None
    alpha_deg: tuple
    alpha_verified_step_deg: float | None
    step_mm: float
    points: int
    poses: int
    max_position_error_mm: float | None
    max_orientation_error_deg: float | None
    actuator_error_arcsec: tuple
    turns: bool = True
    min_speed_m_s: float | None = None  # each pose's tool speed in every direction at least this (None: no bound)
    min_force_N: float | None = None  # ... and its force
    worst_capability: dict | None = None  # the least tool speed, force (and about z) over every pose checked

    def to_dict(self) -> dict:
        """JSON-ready (NaN as None); a platform that does not turn has no orientation keys (absent, not null)."""
        doc = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "turns"}
        for k in ("worst_position_error_mm", "worst_orientation_error_deg", "margin_mm"):
            doc[k] = _number(doc[k])
        doc["center_mm"] = list(self.center_mm)
        doc["alpha_deg"] = list(self.alpha_deg)
        doc["actuator_error_arcsec"] = [round(v, 9) for v in self.actuator_error_arcsec]
        doc["failures"] = dict(self.failures)
        # a worst error beyond the linear model (some corner of the error box has no pose) is no number
        doc["beyond_linear_model"] = bool(np.isinf(self.worst_position_error_mm))
        if not self.turns:  # absent, not null: a platform that does not turn has no rotation to state
            for k in ("worst_orientation_error_deg", *ROTATION_KEYS):
                del doc[k]
        return doc

    def words(self) -> str:
        """The answer in a few lines, as the command line prints it."""
        cx, cy = self.center_mm
        where = f"z {self.z_top_mm:g}-{self.z_bottom_mm:g} mm" + (" (on the belt)" if self.anchor == "belt" else "")
        rot = ", " + rotation_words(self.alpha_deg, self.alpha_verified_step_deg) if self.turns else ""
        lines = [
            f"task cylinder Ø {self.diameter_mm:g} x {self.height_mm:g} mm, {where}, centre ({cx:g}, {cy:g}){rot}: "
            + ("fits" if self.fits else "does not fit"),
        ]
        if np.isfinite(self.worst_position_error_mm):
            err = f"worst position error {self.worst_position_error_mm:.3g} mm"
            if self.turns:
                err += f", rotation error {self.worst_orientation_error_deg:.3g} deg"
            if np.isfinite(self.margin_mm):
                err += f" (margin {self.margin_mm:+.3g} mm to {self.max_position_error_mm:g} mm)"
            lines.append(err)
        elif np.isinf(self.worst_position_error_mm):
            lines.append("worst errors: beyond the linear model (some corner of the actuator-error box has no pose)")
        else:
            lines.append("worst errors: none (some pose of the cylinder is out of reach or singular)")
        if self.limiting:
            lines.append(("limiting: " if self.fits else "fails first: ") + self.limiting)
        if self.failures:
            lines.append("failing poses: " + ", ".join(f"{n:,d} {r}" for r, n in self.failures.items()))
        drives = [f"{v:g} {u}" for v, u in ((self.min_speed_m_s, "m/s"), (self.min_force_N, "N")) if v is not None]
        if drives:
            lines.append(f"asked of every pose: the tool at least {' and '.join(drives)} in every direction")
        if self.worst_capability:
            lines.append(capability_words(self.worst_capability, "at every pose checked"))
        if self.pick_height_mm is not None:
            lines.append(f"pick height (tool tip on the belt): z {self.pick_height_mm:g} mm")
        lines.append(f"checked at {self.points:,d} points ({self.step_mm:g} mm apart), {self.poses:,d} poses")
        return "\n".join(lines)
