"""The robot: its geometry, loaded from TOML, validated, with the paper's defaults."""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import RobotFileError
from .units import from_degrees, to_degrees

ELBOW_MODES = ("out", "in")


def _fail(where: str, expected: str, got) -> None:
    raise RobotFileError(f"robot file: `{where}`: expected {expected}, got {got!r}")


def _number(where, value, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(where, "a number", value)
    if not math.isfinite(value):
        _fail(where, "a finite number", value)
    if positive and value <= 0:
        _fail(where, "a positive number of mm", value)
    return float(value)


def _angles(where, value):
    if not isinstance(value, list) or not value:
        _fail(where, "a list of angles in degrees", value)
    return tuple(_number(f"{where}[{i}]", v) for i, v in enumerate(value))


def _elbow(where, value):
    if value not in ELBOW_MODES:
        _fail(where, 'one of "out", "in"', value)
    return value


def _name(where, value):
    if not isinstance(value, str) or not value.strip():
        _fail(where, "a non-empty string", value)
    return value


# section -> key -> (parser, required).  The single description of the file
# format: the loader, its error messages and the README table follow it.
SCHEMA = {
    None: {"name": (_name, False)},
    "geometry": {
        "base_radius_mm": (lambda w, v: _number(w, v, positive=True), True),
        "platform_radius_mm": (lambda w, v: _number(w, v, positive=True), True),
        "upper_arm_mm": (lambda w, v: _number(w, v, positive=True), True),
        "forearm_mm": (lambda w, v: _number(w, v, positive=True), True),
        "base_angles_deg": (_angles, True),
        "platform_offsets_deg": (_angles, True),
        "elbow": (_elbow, False),
    },
    "indices": {"characteristic_length_mm": (lambda w, v: _number(w, v, positive=True), False)},
}


def _unknown(where: str, key: str, known) -> None:
    close = difflib.get_close_matches(key, list(known), n=1)
    hint = f" (did you mean `{close[0]}`?)" if close else ""
    raise RobotFileError(f"robot file: unknown key `{where}{key}`{hint}")


def _parse(doc: dict) -> dict:
    """Check a parsed TOML document against SCHEMA; returns {(section, key): value}."""
    sections = [s for s in SCHEMA if s is not None]
    out = {}
    for key, value in doc.items():
        if key in SCHEMA[None]:
            out[(None, key)] = SCHEMA[None][key][0](key, value)
        elif key in sections:
            if not isinstance(value, dict):
                _fail(key, "a [table]", value)
            for sub, v in value.items():
                if sub not in SCHEMA[key]:
                    _unknown(f"{key}.", sub, SCHEMA[key])
                out[(key, sub)] = SCHEMA[key][sub][0](f"{key}.{sub}", v)
        else:
            _unknown("", key, list(SCHEMA[None]) + sections)
    for section, keys in SCHEMA.items():
        for key, (_, required) in keys.items():
            if required and (section, key) not in out:
                where = f"{section}.{key}" if section else key
                raise RobotFileError(f"robot file: missing key `{where}`")
    return out


@dataclass(frozen=True)
class Robot:
    """A 4-DOF (3T1R) delta robot with m >= 4 RUU chains (MODEL.md).

    Lengths in mm, angles in rad.  World frame at the base centre, z down.

    Attributes
    ----------
    name : str
    base_radius, platform_radius, upper_arm, forearm : float [mm]
        R, r, a, b.
    base_angles, platform_offsets : tuple of float [rad], length m
        phi_i, delta_i.
    elbow : {"out", "in"}
        Working mode (branch of the inverse kinematics).
    characteristic_length : float [mm]
        L of the homogenised dexterity; defaults to the platform radius.
    """

    name: str = "paper"
    base_radius: float = 300.0
    platform_radius: float = 150.0
    upper_arm: float = 370.0
    forearm: float = 810.0
    base_angles: tuple = field(default=tuple(from_degrees([0.0, 90.0, 180.0, 270.0]).tolist()))
    platform_offsets: tuple = field(default=tuple(from_degrees([15.0, -15.0, 15.0, -15.0]).tolist()))
    elbow: str = "out"
    characteristic_length: float | None = None

    def __post_init__(self):
        for label in ("base_radius", "platform_radius", "upper_arm", "forearm"):
            value = getattr(self, label)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RobotFileError(f"robot: `{label}`: expected a positive number of mm, got {value!r}")
        phi = tuple(float(v) for v in self.base_angles)
        delta = tuple(float(v) for v in self.platform_offsets)
        if len(phi) < 4:
            raise RobotFileError(
                f"robot: `base_angles`: expected at least 4 chains (3T1R needs 4), got {len(phi)}"
            )
        if len(delta) != len(phi):
            raise RobotFileError(
                f"robot: `platform_offsets`: expected one per chain ({len(phi)}), got {len(delta)}"
            )
        if not all(math.isfinite(v) for v in phi + delta):
            raise RobotFileError("robot: chain angles must be finite numbers")
        if self.elbow not in ELBOW_MODES:
            raise RobotFileError(f"robot: `elbow`: expected one of {ELBOW_MODES}, got {self.elbow!r}")
        object.__setattr__(self, "base_angles", phi)
        object.__setattr__(self, "platform_offsets", delta)
        L = self.platform_radius if self.characteristic_length is None else self.characteristic_length
        if not (math.isfinite(L) and L > 0):
            raise RobotFileError(
                f"robot: `characteristic_length`: expected a positive number of mm, got {L!r}"
            )
        object.__setattr__(self, "characteristic_length", float(L))

    # -- the paper's symbols -------------------------------------------------
    @property
    def R(self) -> float:
        """Base radius [mm]."""
        return self.base_radius

    @property
    def r(self) -> float:
        """Platform radius [mm]."""
        return self.platform_radius

    @property
    def a(self) -> float:
        """Upper arm length [mm]."""
        return self.upper_arm

    @property
    def b(self) -> float:
        """Forearm length [mm]."""
        return self.forearm

    @property
    def m(self) -> int:
        """Number of chains (actuators)."""
        return len(self.base_angles)

    # -- construction --------------------------------------------------------
    @classmethod
    def paper(cls) -> Robot:
        """The robot of the paper with MODEL.md's defaults."""
        return cls.from_toml(resources.files("workspace") / "robots" / "paper.toml")

    @classmethod
    def from_dict(cls, doc: dict) -> Robot:
        """Build from a parsed robot document (the TOML layout); validates every field."""
        v = _parse(doc)
        g = "geometry"
        return cls(
            name=v.get((None, "name"), "robot"),
            base_radius=v[(g, "base_radius_mm")],
            platform_radius=v[(g, "platform_radius_mm")],
            upper_arm=v[(g, "upper_arm_mm")],
            forearm=v[(g, "forearm_mm")],
            base_angles=tuple(from_degrees(v[(g, "base_angles_deg")]).tolist()),
            platform_offsets=tuple(from_degrees(v[(g, "platform_offsets_deg")]).tolist()),
            elbow=v.get((g, "elbow"), "out"),
            characteristic_length=v.get(("indices", "characteristic_length_mm")),
        )

    @classmethod
    def from_toml(cls, path) -> Robot:
        """Load and validate a robot file (see README for its fields)."""
        try:
            text = (path if hasattr(path, "read_bytes") else Path(path)).read_bytes()
        except OSError as exc:
            raise RobotFileError(f"robot file: cannot read {str(path)!r}: {exc.strerror}") from None
        try:
            doc = tomllib.loads(text.decode("utf-8"))
        except UnicodeDecodeError:
            raise RobotFileError(f"robot file: {str(path)!r} is not UTF-8 text") from None
        except tomllib.TOMLDecodeError as exc:
            raise RobotFileError(f"robot file: {str(path)!r} is not valid TOML: {exc}") from None
        return cls.from_dict(doc)

    def to_dict(self) -> dict:
        """The robot as a TOML-layout document (degrees, mm)."""
        return {
            "name": self.name,
            "geometry": {
                "base_radius_mm": self.base_radius,
                "platform_radius_mm": self.platform_radius,
                "upper_arm_mm": self.upper_arm,
                "forearm_mm": self.forearm,
                "base_angles_deg": to_degrees(np.array(self.base_angles)).round(12).tolist(),
                "platform_offsets_deg": to_degrees(np.array(self.platform_offsets)).round(12).tolist(),
                "elbow": self.elbow,
            },
            "indices": {"characteristic_length_mm": self.characteristic_length},
        }

    # -- kinematics (see workspace.kinematics) ---------------------------------
    def ik(self, poses):
        """Actuated angles theta (..., m) [rad] of poses (..., 4); NaN where unreachable."""
        from .kinematics import inverse_kinematics

        return inverse_kinematics(self, poses)

    def inverse_jacobian(self, poses):
        """K = J_theta^-1 J_x, shape (..., m, 4); NaN where unreachable or serially singular."""
        from .kinematics import inverse_jacobian

        return inverse_jacobian(self, poses)

    def jacobians(self, poses):
        """theta, J_x and the diagonal of J_theta; see :func:`workspace.kinematics.jacobians`."""
        from .kinematics import jacobians

        return jacobians(self, poses)

    def indices(self, poses, method: str = "closed", unscaled: bool = True):
        """Every kinetostatic index at the poses; see :func:`workspace.indices.robot_indices`."""
        from .indices import robot_indices

        return robot_indices(self, poses, method=method, unscaled=unscaled)
