"""The robot file format (TOML, mm and degrees): one schema read by the loader, the writer and the README.

:data:`FIELDS` lists every key once, with its parser, whether it is required,
the :class:`~workspace.robots.robot.Robot` attribute it fills and the unit
conversion both ways.  :func:`parse_document` checks a parsed TOML document
against it (messages name the field, with "did you mean" for a typo) and
:func:`to_document` writes a robot back in the same layout.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import RobotFileError
from ..toml_file import unknown_key
from .architecture import DEFAULT
from .architecture import architecture as _architecture
from .file_values import (
    _angle_in,
    _angle_out,
    _angles,
    _angles_in,
    _angles_out,
    _arch,
    _arcsec_in,
    _arcsec_out,
    _com,
    _elbow,
    _errors,
    _flag,
    _kg,
    _kgm2,
    _name,
    _nonneg,
    _number,
    _one_or_each,
    _per_s_in,
    _per_s_out,
    _positive,
    _rates,
    _rotor,
    _same,
    _torques,
    fail,
)

#: The most chains a robot may have: its sensitivities enumerate C(m, 4) x 16 candidate vertices per
#: pose (sensitivity.vertices.MAX_CANDIDATES is 200,000: C(24, 4) x 16 = 170,016).
MAX_CHAINS = 24

#: The characteristic length L of the dexterity, as a multiple of the platform radius: a length of
#: the robot's own size (beyond this range the homogenised K leaves the range of doubles).
LENGTH_RATIO = (1e-6, 1e6)


@dataclass(frozen=True)
class Field:
    """One key of the robot file.

    Attributes
    ----------
    section, key : where it stands (section None: the top level)
    parse : (where, value) -> value, raising RobotFileError
    required : bool
    target : the Robot attribute it fills, ``"limits.theta_min"`` for a sub-record
    to_model, to_file : unit conversions (degrees <-> radians, width <-> half width)
    only : the architecture the key belongs to (None: every robot has it)
    """

    section: str | None
    key: str
    parse: Callable[[str, Any], Any]
    required: bool
    target: str
    to_model: Callable[[Any], Any] = _same
    to_file: Callable[[Any], Any] = _same
    only: str | None = None

    @property
    def where(self) -> str:
        return f"{self.section}.{self.key}" if self.section else self.key


def _body(key: str, parse=_positive) -> Field:
    return Field("bodies", f"{key}_mm", parse, False, f"bodies.{key}")


#: Every key of the file, in the order the writer emits them.
FIELDS = (
    Field(None, "name", _name, False, "name"),
    Field(None, "architecture", _arch, False, "architecture"),
    Field("geometry", "base_radius_mm", _positive, True, "base_radius"),
    Field("geometry", "platform_radius_mm", _positive, True, "platform_radius"),
    Field("geometry", "upper_arm_mm", _positive, True, "upper_arm"),
    Field("geometry", "forearm_mm", _positive, True, "forearm"),
    Field("geometry", "base_angles_deg", _angles, True, "base_angles", _angles_in, _angles_out),
    Field("geometry", "platform_offsets_deg", _angles, True, "platform_offsets", _angles_in, _angles_out, DEFAULT),
    Field("geometry", "forearm_width_mm", _nonneg, True, "forearm_width", only="delta3"),
    Field("geometry", "elbow", _elbow, False, "elbow"),
    Field("indices", "characteristic_length_mm", _positive, False, "characteristic_length"),
    Field("limits", "theta_min_deg", _number, False, "limits.theta_min", _angle_in, _angle_out),
    Field("limits", "theta_max_deg", _number, False, "limits.theta_max", _angle_in, _angle_out),
    Field("limits", "elbow_min_deg", _number, False, "limits.elbow_min", _angle_in, _angle_out),
    Field("limits", "forearm_tilt_max_deg", _number, False, "limits.tilt_max", _angle_in, _angle_out),
    _body("arm_radius"),
    _body("forearm_radius"),
    _body("clearance", _nonneg),
    _body("platform_disc_radius"),
    _body("platform_thickness"),
    _body("tool_radius"),
    _body("tool_length"),
    _body("base_plate_radius", _nonneg),
    _body("base_plate_thickness"),
    Field("conveyor", "enabled", _flag, False, "conveyor.enabled"),
    Field("conveyor", "y_center_mm", _number, False, "conveyor.y_center"),
    Field("conveyor", "width_mm", _positive, False, "conveyor.half_width", lambda v: v / 2.0, lambda v: 2.0 * v),
    Field("conveyor", "top_z_mm", _positive, False, "conveyor.top_z"),
    Field("actuators", "error_arcsec", _errors, False, "actuator_error", _arcsec_in, _arcsec_out),
    Field("actuators", "max_speed_deg_s", _rates, False, "drives.max_speed", _per_s_in, _per_s_out),
    Field("actuators", "max_torque_Nm", _torques, False, "drives.max_torque", _same, _one_or_each),
    Field("actuators", "rotor_inertia_kgm2", _rotor, False, "drives.rotor_inertia", _same, _one_or_each),
    Field("masses", "upper_arm_kg", _kg, False, "masses.upper_arm"),
    Field("masses", "upper_arm_com_mm", _com, False, "masses.upper_arm_com"),
    Field("masses", "upper_arm_inertia_kgm2", _kgm2, False, "masses.upper_arm_inertia"),
    Field("masses", "forearm_kg", _kg, False, "masses.forearm"),
    Field("masses", "platform_kg", _kg, False, "masses.platform"),
    Field("masses", "platform_inertia_kgm2", _kgm2, False, "masses.platform_inertia", only=DEFAULT),
)

SECTIONS = tuple(dict.fromkeys(f.section for f in FIELDS if f.section))


def _unknown(where: str, key: str, known) -> None:
    unknown_key("robot file", RobotFileError, where, key, known)


def parse_document(doc: dict) -> dict:
    """Check a parsed TOML document against :data:`FIELDS`.

    Returns
    -------
    dict
        Robot keyword arguments in model units (mm, rad); the sub-records
        (``limits``, ``bodies``, ``conveyor``) as dicts of their own fields.
        Absent optional keys are left out (the Robot's defaults apply).
    """
    by_place = {(f.section, f.key): f for f in FIELDS}
    top = [f.key for f in FIELDS if f.section is None]
    found = []
    for key, value in doc.items():
        if key in SECTIONS:
            if not isinstance(value, dict):
                fail(key, "a [table]", value)
            for sub, v in value.items():
                if (key, sub) not in by_place:
                    _unknown(f"{key}.", sub, [f.key for f in FIELDS if f.section == key])
                found.append((by_place[(key, sub)], v))
        elif key in top:
            found.append((by_place[(None, key)], value))
        else:
            _unknown("", key, top + list(SECTIONS))
    # each value is checked where it stands, then what is missing, then the chains as a whole
    parsed = [(f, f.parse(f.where, value)) for f, value in found]
    given = {f for f, _ in parsed}
    arch = next((v for f, v in parsed if f.key == "architecture"), DEFAULT)
    for f, _ in parsed:
        if f.only is not None and f.only != arch:
            raise RobotFileError(
                f"robot file: `{f.where}`: a {arch} robot has no such key ({_architecture(arch).title}); "
                f'it belongs to architecture = "{f.only}"'
            )
    for f in FIELDS:
        if f.required and f.only in (None, arch) and f not in given:  # a key of its own architecture's
            raise RobotFileError(f"robot file: missing key `{f.where}`")
    _check_chains(
        {f.key: v for f, v in parsed if f.section == "geometry"},
        {f.where: v for f, v in parsed if f.section == "actuators"},
        arch,
    )
    length = next((v for f, v in parsed if f.key == "characteristic_length_mm"), None)
    r = next(v for f, v in parsed if f.key == "platform_radius_mm")
    if length is not None and not LENGTH_RATIO[0] <= length / r <= LENGTH_RATIO[1]:
        lo, hi = LENGTH_RATIO
        fail(
            "indices.characteristic_length_mm", f"a length between {lo:g} and {hi:g} times the platform radius", length
        )
    out: dict = {}
    for f, value in parsed:
        model = f.to_model(value)
        if "." in f.target:
            record, attr = f.target.split(".")
            out.setdefault(record, {})[attr] = model
        else:
            out[f.target] = model
    return out


def _check_chains(geometry: dict, actuators: dict | None = None, arch: str = DEFAULT) -> None:
    """The architecture's number of chains, one platform offset per chain and each actuator bound (error, speed,
    torque) one number or one per chain."""
    phi, delta = geometry["base_angles_deg"], geometry.get("platform_offsets_deg")
    kind = _architecture(arch)
    for where, values in (actuators or {}).items():
        if len(values) not in (1, len(phi)):
            raise RobotFileError(
                f"robot file: `{where}`: expected one number or one per chain ({len(phi)}), got {len(values)}"
            )
    least, most = kind.chains[0], min(kind.chains[1], MAX_CHAINS)
    if len(phi) < least or (least == most and len(phi) != least):
        need = "exactly 3 chains (a 3-DOF delta)" if least == most else f"at least {least} chains (3T1R needs 4)"
        raise RobotFileError(f"robot file: `geometry.base_angles_deg`: expected {need}, got {len(phi)}")
    if len(phi) > MAX_CHAINS:
        raise RobotFileError(
            f"robot file: `geometry.base_angles_deg`: expected at most {MAX_CHAINS} chains (the exact sensitivities "
            f"of a redundant robot try C(m, 4) x 16 vertices per pose), got {len(phi)}"
        )
    if delta is not None and len(delta) != len(phi):
        raise RobotFileError(
            f"robot file: `geometry.platform_offsets_deg`: expected one per chain ({len(phi)}), got {len(delta)}"
        )


def to_document(robot) -> dict:
    """The robot as a TOML-layout document (mm, degrees), every key of :data:`FIELDS` in order."""
    doc: dict = {}
    arch = robot.architecture
    for f in FIELDS:
        if (f.only is not None and f.only != arch) or (f.key == "architecture" and arch == DEFAULT):
            continue  # keys of another architecture; the default architecture unsaid (files as they were)
        value = robot
        for attr in f.target.split("."):
            value = getattr(value, attr)
        if value is None:  # a default derived from other values (the base plate's radius): not written
            continue
        value = f.to_file(value)
        if f.section is None:
            doc[f.key] = value
        else:
            doc.setdefault(f.section, {})[f.key] = value
    return doc


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, (int, float)):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"a robot file holds finite numbers only, got {value!r}")
        return repr(v)  # the shortest text that reads back as the same float
    raise TypeError(f"cannot write {value!r} to a robot file")


def to_toml(doc: dict, header: str = "") -> str:
    """A robot document (:func:`to_document`) as robot-file text that reads back to the same numbers, bit for bit.

    ``header`` becomes comment lines at the top.
    """
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines += [f"{k} = {_toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for section, table in doc.items():
        if isinstance(table, dict):
            lines += ["", f"[{section}]"] + [f"{k} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"
