"""The datasheet answer of the usable workspace: a cylinder "Ø D x H mm", where it stands, and what it holds for.

:class:`UsableCylinder` is what :func:`~workspace.design.usable.usable_cylinder` returns
and what a synthesis saves of each design; docs/model.md, section 13.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..units import arcsec_words, from_arcsec
from .cylinder_capability import capability_words
from .usable_set import rotation_words

#: The keys of a usable cylinder's document that only a platform that turns has.
ROTATION_KEYS = ("alpha_deg", "alpha_verified_step_deg", "max_orientation_error_deg")


@dataclass(frozen=True)
class UsableCylinder:
    """The datasheet answer: a cylinder "Ø D x H mm" and the rotation range it holds for.

    Lengths in mm (z down: ``z_top_mm`` < ``z_bottom_mm``), volume in litres.
    With no cylinder (no usable point, or none as large as asked) every size is
    NaN (null in JSON; a real single column has diameter 0) and ``reason`` says why.
    """

    diameter_mm: float
    height_mm: float
    center_mm: tuple  # (x, y) of the axis
    z_top_mm: float
    z_bottom_mm: float
    volume_l: float
    worst_position_error_mm: float  # the largest inside the cylinder, over every rotation
    mean_position_error_mm: float  # the mean inside the cylinder, over its grid points and every rotation
    front: list = field(default_factory=list)  # [(height_mm, diameter_mm)], heights increasing
    alpha_deg: tuple = ()
    max_position_error_mm: float | None = None
    max_orientation_error_deg: float | None = None
    min_diameter_mm: float | None = None  # the cylinder was chosen among those at least this wide
    min_height_mm: float | None = None  # ... and at least this tall
    actuator_error_arcsec: tuple = ()
    step_mm: float = float("nan")
    usable_points: int = 0  # grid points usable over every rotation
    usable_volume_l: float = 0.0  # their count times step^3
    method: str = "closed"  # where the tool errors came from: closed forms or convex programs
    reason: str = ""  # why there is no cylinder ("" when there is one)
    alpha_verified_step_deg: float | None = None  # the rotation range was verified at this spacing (None: one angle)
    not_certified_poses: int = 0  # method "convex": collision-free poses whose programs were not certified
    points_removed_by_uncertified: int = 0  # grid points that passed every other test, hence not usable
    anchor: str = "none"  # "belt": the cylinder's deepest layer is the grid layer at the pick height
    pick_height_mm: float | None = None  # the platform's z with the tool tip on the conveyor (None: no conveyor)
    whole_set: bool = True  # False: the set was measured only where the answer needed (a synthesis's design):
    # the cylinder and its errors are the whole set's, but no usable points, volume or front are given
    turns: bool = True  # the platform turns; a delta3's does not, and its answer has no rotation keys
    min_speed_m_s: float | None = None  # a usable pose reaches at least this tool speed in every direction
    min_force_N: float | None = None  # ... and holds at least this force in every direction
    # the least tool speed, force (and rotation's) in every direction over its points and the rotations verified
    # (None: not measured; absent from the document then)
    worst_capability: dict | None = None

    @property
    def found(self) -> bool:
        """Whether there is a cylinder (else every size is NaN and :attr:`reason` says why)."""
        return bool(np.isfinite(self.height_mm))

    def to_dict(self) -> dict:
        """The cylinder as a JSON-ready dict (NaN as None)."""

        def num(v):
            return float(v) if v is not None and np.isfinite(v) else None

        doc = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "turns"}
        for k, v in doc.items():
            if isinstance(v, float):
                doc[k] = num(v)
        doc["center_mm"] = [num(v) for v in self.center_mm]
        doc["front"] = [[num(h), num(d)] for h, d in self.front]
        doc["alpha_deg"] = list(self.alpha_deg)
        doc["actuator_error_arcsec"] = [round(v, 9) for v in self.actuator_error_arcsec]
        # a worst error beyond the linear model (some point's error box reaches no pose) is no number
        doc["beyond_linear_model"] = bool(self.found and np.isinf(self.worst_position_error_mm))
        if not self.turns:  # absent, not null: a platform that does not turn has no rotation to state
            for k in ROTATION_KEYS:
                del doc[k]
        return doc

    @classmethod
    def from_dict(cls, doc: dict) -> UsableCylinder:
        """The cylinder of :meth:`to_dict` (None read back as NaN where a number is due)."""

        def num(v):
            return float("nan") if v is None else float(v)

        kw = dict(doc)
        beyond = kw.pop("beyond_linear_model", False)
        for k in (
            "diameter_mm",
            "height_mm",
            "z_top_mm",
            "z_bottom_mm",
            "volume_l",
            "worst_position_error_mm",
            "mean_position_error_mm",
            "step_mm",
            "usable_volume_l",
        ):
            kw[k] = num(kw[k])
        kw["center_mm"] = tuple(num(v) for v in kw["center_mm"])
        kw["front"] = [(num(h), num(d)) for h, d in kw["front"]]
        if "alpha_deg" not in kw:  # a platform that does not turn: its one rotation, no bound on one
            kw.update(alpha_deg=(0.0,), alpha_verified_step_deg=None, max_orientation_error_deg=None, turns=False)
        kw["alpha_deg"] = tuple(kw["alpha_deg"])
        kw["actuator_error_arcsec"] = tuple(kw["actuator_error_arcsec"])
        if beyond:
            kw["worst_position_error_mm"] = kw["mean_position_error_mm"] = float("inf")
        return cls(**kw)

    def capability_words(self) -> str:
        """What the drives guarantee inside the cylinder, in words ("" when not measured)."""
        return capability_words(self.worst_capability)

    def pick_words(self) -> str:
        """Where the cylinder stands against the pick height, in words ("" for a robot without a conveyor)."""
        if self.pick_height_mm is None:
            return ""
        pick = f"pick height (tool tip on the belt): z {self.pick_height_mm:.0f} mm"
        if not self.found:
            return pick
        gap = self.pick_height_mm - self.z_bottom_mm
        if self.anchor == "belt":
            return f"{pick}; the cylinder stands on the grid layer {gap:.3g} mm above it"
        return (
            f"{pick}; the cylinder's deepest layer is {gap:.0f} mm above it"
            if gap >= 0
            else (f"{pick}; the cylinder reaches {-gap:.0f} mm below it (beside the belt)")
        )

    def datasheet(self) -> str:
        """One line, as a robot's datasheet prints it."""
        rot = rotation_words(self.alpha_deg, self.alpha_verified_step_deg)
        words = arcsec_words(from_arcsec(np.asarray(self.actuator_error_arcsec)))
        act = f"actuator error{'s' if 'joints' in words else ''} {words}"
        drives = [f"{v:g} {u}" for v, u in ((self.min_speed_m_s, "m/s"), (self.min_force_N, "N")) if v is not None]
        if not self.found:
            need = f" at least {' and '.join(drives)} in every direction" if drives else ""
            return f"usable cylinder: none ({self.reason}{need}; {rot + ', ' if self.turns else ''}{act})"
        cx, cy = self.center_mm
        shape = _DEGENERATE[(self.height_mm == 0, self.diameter_mm == 0)]
        belt = " (on the belt)" if self.anchor == "belt" else ""
        belt += f", every point at least {' and '.join(drives)} in every direction" if drives else ""
        return (
            f"usable cylinder: Ø {self.diameter_mm:.0f} x {self.height_mm:.0f} mm{shape}, "
            f"z {self.z_top_mm:.0f}-{self.z_bottom_mm:.0f} mm{belt}, centre ({cx:.0f}, {cy:.0f}), "
            + (f"{rot}, " if self.turns else "")
            + f"worst position error {_error_words(self.worst_position_error_mm)} ({act}"
            + (", convex programs)" if self.method == "convex" else ")")
        )


#: What a datasheet adds to a cylinder with no height or no width: (no height, no width) -> words.
_DEGENERATE = {
    (True, True): " (a single grid point)",
    (True, False): " (a single grid layer: no height)",
    (False, True): " (a single column of grid points)",
    (False, False): "",
}


def _error_words(mm) -> str:
    """A worst error for the datasheet: a number where the linear model holds, else what it is."""
    return f"{mm:.3g} mm" if np.isfinite(mm) else "beyond the linear model"
