"""The robot's moving masses (its ``[masses]``), for the inverse dynamics and the cycle time (docs/model.md 19).

The delta robots' standard model (Codourey's): each upper arm a rigid body about its actuated axis, each forearm's
mass split in two halves, one at the elbow and one at the platform, the platform and the payload a rigid body.
A value left out takes the shape its docstring names: a uniform arm (its centre of mass half-way, its inertia
``m a^2 / 3`` about the joint) and a uniform disc of the platform radius (``m r^2 / 2`` about the vertical).

The paper gives none: the paper robot's values are this project's assumptions (docs/model.md 19).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import RobotFileError
from ..units import MM_PER_M

#: What a robot may state: a link of up to 1,000 kg, an arm's inertia up to 1,000 kg m^2 (beyond, no delta robot).
MASS_RANGE_KG = (0.0, 1e3)
INERTIA_RANGE_KGM2 = (0.0, 1e3)


def _value(name: str, value, least: float, most: float, unit: str):
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise RobotFileError(f"robot: `masses.{name}`: expected a number of {unit}, got {value!r}")
    if not least <= float(value) <= most:
        raise RobotFileError(f"robot: `masses.{name}`: expected {unit} in [{least:g}, {most:g}], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Masses:
    """The moving masses of each chain and of the platform (every chain alike).

    Attributes
    ----------
    upper_arm : float [kg], each upper arm
    upper_arm_com : float or None [mm], its centre of mass from the actuated axis, along the arm (None: a/2)
    upper_arm_inertia : float or None [kg m^2], about the actuated axis (None: upper_arm * a^2 / 3, a uniform rod);
        at least ``upper_arm * upper_arm_com^2`` (the parallel-axis theorem)
    forearm : float [kg], each chain's forearm (a rod, or both rods of a parallelogram, with their joints)
    platform : float [kg], the platform with its tool (the payload apart), its centre of mass at P
    platform_inertia : float or None [kg m^2], about the vertical through P (None: platform * r^2 / 2, a disc);
        a platform that does not turn (a delta3) has none
    """

    upper_arm: float = 1.5
    upper_arm_com: float | None = None
    upper_arm_inertia: float | None = None
    forearm: float = 0.4
    platform: float = 1.5
    platform_inertia: float | None = None

    def __post_init__(self):
        kg, kgm2 = MASS_RANGE_KG, INERTIA_RANGE_KGM2
        for name, rng, unit in (
            ("upper_arm", kg, "kg"), ("forearm", kg, "kg"), ("platform", kg, "kg"),
            ("upper_arm_inertia", kgm2, "kg m^2"), ("platform_inertia", kgm2, "kg m^2"),
        ):  # fmt: skip
            object.__setattr__(self, name, _value(name, getattr(self, name), *rng, unit))
        for name in ("upper_arm", "forearm", "platform"):
            if getattr(self, name) is None:
                raise RobotFileError(f"robot: `masses.{name}`: expected a number of kg, got None")
        # a counterweighted arm has its centre of mass behind the axis: any finite length within 10 m
        object.__setattr__(self, "upper_arm_com", _value("upper_arm_com", self.upper_arm_com, -1e4, 1e4, "mm"))

    def arm(self, a_mm: float) -> tuple:
        """The arm's (centre of mass [m], inertia about its axis [kg m^2]) for an arm of ``a_mm``, the defaults
        resolved; RobotFileError when the inertia is below what the mass at its centre alone gives."""
        a = a_mm / MM_PER_M
        com = a / 2.0 if self.upper_arm_com is None else self.upper_arm_com / MM_PER_M
        inertia = self.upper_arm * a * a / 3.0 if self.upper_arm_inertia is None else self.upper_arm_inertia
        least = self.upper_arm * com * com
        if inertia < least * (1.0 - 1e-12):
            raise RobotFileError(
                f"robot: `masses.upper_arm_inertia_kgm2`: expected at least upper_arm_kg x upper_arm_com^2 = "
                f"{least:.6g} kg m^2 (the parallel-axis theorem), got {inertia:g}"
            )
        return com, inertia

    def platform_about_z(self, r_mm: float) -> float:
        """The platform's inertia about the vertical through P [kg m^2], the default (a disc of radius r) resolved."""
        r = r_mm / MM_PER_M
        return self.platform * r * r / 2.0 if self.platform_inertia is None else self.platform_inertia
