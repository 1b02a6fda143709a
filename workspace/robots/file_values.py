"""The robot file's values: each one's parser (a one-line error naming its field) and unit conversion.

:mod:`.robot_file` puts them in its schema; here they are checked one at a time, where they stand.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import RobotFileError
from ..units import angle_from_degrees, from_arcsec, from_degrees, to_arcsec, to_degrees
from .architecture import ARCHITECTURES
from .drives import ROTOR_INERTIA_RANGE_KGM2, SPEED_RANGE_DEG_S, TORQUE_RANGE_NM
from .masses import INERTIA_RANGE_KGM2, MASS_RANGE_KG

ELBOW_MODES = ("out", "in")

#: The actuator error bounds a robot file may state [arcsec]: from a billionth of an
#: arcsecond to one degree (a joint error of a degree is no error budget, and the
#: first-order tool errors built on it would mean nothing).
ERROR_ARCSEC_RANGE = (1e-9, 3600.0)


def fail(where: str, expected: str, got) -> None:
    """Raise the loader's one-line error for field ``where``."""
    raise RobotFileError(f"robot file: `{where}`: expected {expected}, got {got!r}")


def _number(where, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(where, "a number", value)
    try:
        finite = math.isfinite(value)
    except OverflowError:  # an integer of hundreds of digits is no float at all
        finite = False
    if not finite:
        fail(
            where,
            "a finite number",
            f"{value:.3g}" if isinstance(value, float) else f"an integer of {len(str(value))} digits",
        )
    return float(value)


def _positive(where, value):
    v = _number(where, value)
    if v <= 0:
        fail(where, "a positive number of mm", value)
    return v


def _nonneg(where, value):
    v = _number(where, value)
    if v < 0:
        fail(where, "a number >= 0 mm", value)
    return v


def _angles(where, value):
    if not isinstance(value, list) or not value:
        fail(where, "a list of angles in degrees", value)
    return tuple(_number(f"{where}[{i}]", v) for i, v in enumerate(value))


def _elbow(where, value):
    if value not in ELBOW_MODES:
        fail(where, 'one of "out", "in"', value)
    return value


def _arch(where, value):
    if value not in ARCHITECTURES:
        fail(where, "one of " + ", ".join(f'"{a}"' for a in ARCHITECTURES), value)
    return value


def _flag(where, value):
    if not isinstance(value, bool):
        fail(where, "true or false", value)
    return value


def _name(where, value):
    if not isinstance(value, str) or not value.strip():
        fail(where, "a non-empty string", value)
    if not value.isprintable() or len(value) > 200:  # a NUL or a line break would break the files it names
        fail(where, "a printable name of at most 200 characters (no control characters)", value)
    return value


def _per_joint(where, value, least, most, empty, outside):
    """One number in [least, most] for every actuated joint, or a list with one per chain (checked against the
    chains later); ``empty`` and ``outside`` say what was expected when the list is empty or a value beyond."""
    if isinstance(value, list):
        if not value:
            fail(where, empty, value)
        values = tuple(_number(f"{where}[{i}]", v) for i, v in enumerate(value))
    else:
        values = (_number(where, value),)
    if not all(least <= v <= most for v in values):
        fail(where, outside, value)
    return values


def _errors(where, value):
    least, most = ERROR_ARCSEC_RANGE
    return _per_joint(
        where, value, least, most, "a number of arcsec or a list of them, one per chain",
        f"numbers of arcsec in [{least:g}, {most:g}] (beyond 1 deg a first-order error means nothing)",
    )  # fmt: skip


def _drive(where, value, unit, least, most, kind="positive "):
    return _per_joint(
        where, value, least, most, f"a {kind}number of {unit} or a list of them, one per chain",
        f"{kind}numbers of {unit} in [{least:g}, {most:g}]",
    )  # fmt: skip


def _rates(where, value):
    return _drive(where, value, "deg/s", *SPEED_RANGE_DEG_S)


def _torques(where, value):
    return _drive(where, value, "N m", *TORQUE_RANGE_NM)


def _rotor(where, value):
    return _drive(where, value, "kg m^2", *ROTOR_INERTIA_RANGE_KGM2, kind="")


def _in_range(unit, least, most):
    def parse(where, value):
        v = _number(where, value)
        if not least <= v <= most:
            fail(where, f"a number of {unit} in [{least:g}, {most:g}]", value)
        return v

    return parse


_kg = _in_range("kg", *MASS_RANGE_KG)
_kgm2 = _in_range("kg m^2", *INERTIA_RANGE_KGM2)
_com = _in_range("mm from the arm's axis", -1e4, 1e4)


def _per_s_in(v):
    return tuple(from_degrees(np.array(v, dtype=float)).tolist())


def _per_s_out(v):
    return _one_or_each([round(float(x), 9) for x in to_degrees(np.array(v))])


def _one_or_each(v):
    out = [float(x) for x in v]
    return out[0] if len(set(out)) == 1 else out


def _arcsec_in(v):
    return tuple(from_arcsec(np.array(v, dtype=float)).tolist())


def _arcsec_out(v):
    return _one_or_each([round(float(x), 9) for x in to_arcsec(np.array(v))])


def _same(v):
    return v


def _angles_in(v):
    # chain directions: reduced exactly modulo 360 deg (1e300 deg names a direction, like any other)
    return tuple(angle_from_degrees(np.array(v, dtype=float)).tolist())


def _angles_out(v):
    return to_degrees(np.array(v)).round(12).tolist()


def _angle_in(v):
    return float(from_degrees(v))


def _angle_out(v):
    # rounded to 1e-10 deg so that 15 deg reads 15, not 14.999999999999998
    return round(float(to_degrees(v)), 10)
