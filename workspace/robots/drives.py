"""The actuators' speed and torque bounds of a robot (its ``[actuators]`` beside the error bound).

At the joint, after the gearbox.  The paper gives none: the defaults are this project's assumptions, a servo and
gearbox of the robots' size (docs/model.md, section 18): a 400 W servo of 3,000 rpm and 3.8 N m peak on a
1:50 planetary gearbox of 90% efficiency is 360 deg/s and 171 N m at the joint; 150 N m is kept for the
gearbox's own rating.  That servo's rotor (about 0.27e-4 kg m^2) and the gearbox's input (about 0.09e-4) are
0.09 kg m^2 at the joint (times 50^2): the rotor inertia.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import RobotFileError
from ..units import from_degrees

DEFAULT_MAX_SPEED_DEG_S = 360.0
DEFAULT_MAX_TORQUE_NM = 150.0
DEFAULT_ROTOR_INERTIA_KGM2 = 0.09
#: The bounds a robot may state, at the joint: from a thousandth of a degree per second to 100,000 deg/s, from a
#: micro-newton-metre to 10 MN m (beyond them no drive exists, and the figures would leave the float32 datasets).
SPEED_RANGE_DEG_S = (1e-3, 1e5)
TORQUE_RANGE_NM = (1e-6, 1e7)
#: A motor and gearbox's inertia referred to the joint [kg m^2]: none (a direct drive's is in the arm) to 1,000.
ROTOR_INERTIA_RANGE_KGM2 = (0.0, 1e3)


def _bounds(name: str, value, unit: str, least: float, most: float) -> tuple:
    """One bound in [least, most] or one per chain, as a tuple of floats."""
    values = value if isinstance(value, (list, tuple, np.ndarray)) else [value]
    out = []
    for v in values:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) or not (least <= float(v) <= most):
            raise RobotFileError(f"robot: `drives.{name}`: expected a number of {unit} in [{least:.3g}, {most:.3g}] "
                                 f"or one per chain, got {value!r}")  # fmt: skip
        out.append(float(v))
    if not out:
        raise RobotFileError(f"robot: `drives.{name}`: expected a positive number of {unit} or one per chain, got []")
    return tuple(out)


@dataclass(frozen=True)
class Drives:
    """Each actuated joint's largest speed and torque, at the joint (one number is every joint's).

    Attributes
    ----------
    max_speed : float or tuple of float [rad/s]
    max_torque : float or tuple of float [N m]
    rotor_inertia : float or tuple of float [kg m^2]
        The motor's rotor and the gearbox referred to the joint (times the ratio squared): the inverse dynamics'
        (docs/model.md 19).
    """

    max_speed: tuple | float = float(from_degrees(DEFAULT_MAX_SPEED_DEG_S))
    max_torque: tuple | float = DEFAULT_MAX_TORQUE_NM
    rotor_inertia: tuple | float = DEFAULT_ROTOR_INERTIA_KGM2

    def __post_init__(self):
        speeds = (float(from_degrees(v)) for v in SPEED_RANGE_DEG_S)
        object.__setattr__(self, "max_speed", _bounds("max_speed", self.max_speed, "rad/s", *speeds))
        object.__setattr__(self, "max_torque", _bounds("max_torque", self.max_torque, "N m", *TORQUE_RANGE_NM))
        inertia = _bounds("rotor_inertia", self.rotor_inertia, "kg m^2", *ROTOR_INERTIA_RANGE_KGM2)
        object.__setattr__(self, "rotor_inertia", inertia)

    def for_chains(self, m: int) -> Drives:
        """The bounds with one per chain of a robot of ``m`` chains (one number, or one bound for every chain,
        repeated: a robot copied with other chains keeps its uniform drives)."""
        out = {}
        for name in ("max_speed", "max_torque", "rotor_inertia"):
            v = getattr(self, name)
            if len(set(v)) == 1:
                v = v[:1]
            if len(v) not in (1, m):
                raise RobotFileError(f"robot: `drives.{name}`: expected one number or one per chain ({m}), got {v!r}")
            out[name] = v * m if len(v) == 1 else v
        return Drives(**out)
