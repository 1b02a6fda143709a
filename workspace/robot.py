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


def _nonneg(where, value):
    v = _number(where, value)
    if v < 0:
        _fail(where, "a number >= 0 mm", value)
    return v


def _flag(where, value):
    if not isinstance(value, bool):
        _fail(where, "true or false", value)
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
    "limits": {
        "theta_min_deg": (_number, False),
        "theta_max_deg": (_number, False),
        "elbow_min_deg": (_number, False),
        "forearm_tilt_max_deg": (_number, False),
    },
    "bodies": {
        "arm_radius_mm": (lambda w, v: _number(w, v, positive=True), False),
        "forearm_radius_mm": (lambda w, v: _number(w, v, positive=True), False),
        "clearance_mm": (_nonneg, False),
        "platform_disc_radius_mm": (lambda w, v: _number(w, v, positive=True), False),
        "platform_thickness_mm": (lambda w, v: _number(w, v, positive=True), False),
        "tool_radius_mm": (lambda w, v: _number(w, v, positive=True), False),
        "tool_length_mm": (lambda w, v: _number(w, v, positive=True), False),
    },
    "conveyor": {
        "enabled": (_flag, False),
        "y_center_mm": (_number, False),
        "width_mm": (lambda w, v: _number(w, v, positive=True), False),
        "top_z_mm": (lambda w, v: _number(w, v, positive=True), False),
    },
}


@dataclass(frozen=True)
class Limits:
    """Joint limits (MODEL.md defaults; the paper gives no numbers). Angles in rad.

    Attributes
    ----------
    theta_min, theta_max : actuated angle range
    elbow_min : smallest angle at B_i between B_i->A_i and B_i->C_i (links folding)
    tilt_max : largest forearm tilt out of the chain plane, |asin(b_hat . w_i)| (U-joints)
    """

    theta_min: float = float(from_degrees(-50.0))
    theta_max: float = float(from_degrees(100.0))
    elbow_min: float = float(from_degrees(15.0))
    tilt_max: float = float(from_degrees(55.0))

    def __post_init__(self):
        if not self.theta_min < self.theta_max:
            raise RobotFileError(
                "robot file: `limits.theta_min_deg`: expected less than `limits.theta_max_deg`, got "
                f"{float(to_degrees(self.theta_min)):g} >= {float(to_degrees(self.theta_max)):g}"
            )
        if not 0.0 <= self.elbow_min < np.pi:
            raise RobotFileError(
                "robot file: `limits.elbow_min_deg`: expected a number in [0, 180), got "
                f"{float(to_degrees(self.elbow_min)):g}"
            )
        if not 0.0 < self.tilt_max <= np.pi / 2:
            raise RobotFileError(
                "robot file: `limits.forearm_tilt_max_deg`: expected a number in (0, 90], got "
                f"{float(to_degrees(self.tilt_max)):g}"
            )


@dataclass(frozen=True)
class Bodies:
    """Link and platform bodies for the collision tests [mm].

    Upper arms and forearms are capsules; the platform a horizontal disc centred
    at P; the tool a vertical capsule hanging from P whose lowest point (the
    tip) is ``tool_length`` below P.
    """

    arm_radius: float = 30.0
    forearm_radius: float = 15.0
    clearance: float = 0.0
    platform_disc_radius: float = 190.0
    platform_thickness: float = 30.0
    tool_radius: float = 20.0
    tool_length: float = 120.0

    def __post_init__(self):
        if self.tool_length < self.tool_radius:
            raise RobotFileError(
                "robot file: `bodies.tool_length_mm`: expected at least `bodies.tool_radius_mm` "
                f"({self.tool_radius:g}), got {self.tool_length:g}"
            )


@dataclass(frozen=True)
class Conveyor:
    """The conveyor: a box infinite along x, |y - y_center| <= half_width, z >= top_z [mm]."""

    enabled: bool = True
    y_center: float = 0.0
    half_width: float = 250.0
    top_z: float = 1050.0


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
    limits: Limits = field(default_factory=Limits)
    bodies: Bodies = field(default_factory=Bodies)
    conveyor: Conveyor = field(default_factory=Conveyor)

    def __post_init__(self):
        for label in ("base_radius", "platform_radius", "upper_arm", "forearm"):
            value = getattr(self, label)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RobotFileError(f"robot: `{label}`: expected a positive number of mm, got {value!r}")
        phi = tuple(float(v) for v in self.base_angles)
        delta = tuple(float(v) for v in self.platform_offsets)
        if len(phi) < 4:
            raise RobotFileError(f"robot: `base_angles`: expected at least 4 chains (3T1R needs 4), got {len(phi)}")
        if len(delta) != len(phi):
            raise RobotFileError(f"robot: `platform_offsets`: expected one per chain ({len(phi)}), got {len(delta)}")
        if not all(math.isfinite(v) for v in phi + delta):
            raise RobotFileError("robot: chain angles must be finite numbers")
        if self.elbow not in ELBOW_MODES:
            raise RobotFileError(f"robot: `elbow`: expected one of {ELBOW_MODES}, got {self.elbow!r}")
        object.__setattr__(self, "base_angles", phi)
        object.__setattr__(self, "platform_offsets", delta)
        L = self.platform_radius if self.characteristic_length is None else self.characteristic_length
        if not (math.isfinite(L) and L > 0):
            raise RobotFileError(f"robot: `characteristic_length`: expected a positive number of mm, got {L!r}")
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
        n_phi, n_delta = len(v[(g, "base_angles_deg")]), len(v[(g, "platform_offsets_deg")])
        if n_phi < 4:
            raise RobotFileError(
                f"robot file: `geometry.base_angles_deg`: expected at least 4 chains (3T1R needs 4), got {n_phi}"
            )
        if n_delta != n_phi:
            raise RobotFileError(
                f"robot file: `geometry.platform_offsets_deg`: expected one per chain ({n_phi}), got {n_delta}"
            )
        lim = {
            name: float(from_degrees(v[("limits", key)]))
            for name, key in (
                ("theta_min", "theta_min_deg"),
                ("theta_max", "theta_max_deg"),
                ("elbow_min", "elbow_min_deg"),
                ("tilt_max", "forearm_tilt_max_deg"),
            )
            if ("limits", key) in v
        }
        bod = {
            name: v[("bodies", name + "_mm")]
            for name in (
                "arm_radius",
                "forearm_radius",
                "clearance",
                "platform_disc_radius",
                "platform_thickness",
                "tool_radius",
                "tool_length",
            )
            if ("bodies", name + "_mm") in v
        }
        con = {}
        for name, key in (("enabled", "enabled"), ("y_center", "y_center_mm"), ("top_z", "top_z_mm")):
            if ("conveyor", key) in v:
                con[name] = v[("conveyor", key)]
        if ("conveyor", "width_mm") in v:
            con["half_width"] = v[("conveyor", "width_mm")] / 2.0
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
            limits=Limits(**lim),
            bodies=Bodies(**bod),
            conveyor=Conveyor(**con),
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
            # degrees rounded to 1e-10 so that 15 deg reads 15, not 14.999999999999998
            "limits": {
                "theta_min_deg": round(float(to_degrees(self.limits.theta_min)), 10),
                "theta_max_deg": round(float(to_degrees(self.limits.theta_max)), 10),
                "elbow_min_deg": round(float(to_degrees(self.limits.elbow_min)), 10),
                "forearm_tilt_max_deg": round(float(to_degrees(self.limits.tilt_max)), 10),
            },
            "bodies": {f"{k}_mm": getattr(self.bodies, k) for k in self.bodies.__dataclass_fields__},
            "conveyor": {
                "enabled": self.conveyor.enabled,
                "y_center_mm": self.conveyor.y_center,
                "width_mm": 2.0 * self.conveyor.half_width,
                "top_z_mm": self.conveyor.top_z,
            },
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

    def classify(self, poses, collision_method: str = "exact"):
        """Workspace masks at the poses; see :func:`workspace.classify.classify`."""
        from .classify import classify

        return classify(self, poses, collision_method=collision_method)
