"""The robot: its geometry, loaded from TOML, validated, with the paper's defaults."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

from ..errors import ParameterError, RobotFileError
from ..toml_file import read_toml
from ..units import from_arcsec, from_degrees, to_degrees
from . import indices as _indices
from . import kinematics as _kinematics
from .architecture import DEFAULT as DEFAULT_ARCHITECTURE
from .architecture import architecture as _architecture
from .architecture import full_poses, own_columns
from .drives import Drives
from .file_values import ELBOW_MODES, ERROR_ARCSEC_RANGE
from .masses import Masses
from .robot_file import LENGTH_RATIO, MAX_CHAINS, parse_document, to_document


def _real(record: str, name: str, value, least=None, above=None) -> float:
    """A finite real number (a numpy float or int too; not a bool, not a string), at least ``least`` or
    above ``above``, as float; else the one-line error naming ``record.name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise RobotFileError(f"robot: `{record}{name}`: expected a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (least is not None and v < least) or (above is not None and not v > above):
        bound = f" >= {least:g}" if least is not None else f" > {above:g}" if above is not None else ""
        raise RobotFileError(f"robot: `{record}{name}`: expected a finite number{bound}, got {value!r}")
    return v


def _reals(record: str, obj, least=None, above=None) -> None:
    """Check (and store as float) every field of the frozen record ``obj``."""
    for name in obj.__dataclass_fields__:
        value = getattr(obj, name)
        if not isinstance(value, bool):
            object.__setattr__(obj, name, _real(record, name, value, least, above))


def _angle_list(name: str, value, what: str = "angles in rad") -> tuple:
    """A sequence of finite angles [rad] (a list, a tuple or an array; never a string), as floats."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple, np.ndarray)):
        raise RobotFileError(f"robot: `{name}`: expected a list of {what}, got {value!r}")
    return tuple(_real("", name, v) for v in np.asarray(value, dtype=object).ravel())


#: The paper's robot's actuator error bound [arcsec] when a file gives none: a
#: joint-level accuracy of a precision servo drive (a high-resolution absolute
#: encoder on a zero-backlash strain-wave or direct drive; see the README).
DEFAULT_ACTUATOR_ERROR_ARCSEC = 7.0


@dataclass(frozen=True)
class Limits:
    """Joint limits (docs/model.md defaults; the paper gives no numbers). Angles in rad.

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
        _reals("limits.", self)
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

    Upper arms and forearms are capsules; the platform plate a horizontal disc
    (a solid cylinder) centred at P; the tool a vertical capsule hanging from P
    whose lowest point (the tip) is ``tool_length`` below P; the base plate a
    disc of radius ``base_plate_radius`` from z = 0 up (None: R minus the arm
    radius, :attr:`Robot.base_plate`; 0: no plate).  docs/model.md, filter 3,
    lists every pair of bodies tested and the few that cannot touch.
    """

    arm_radius: float = 30.0
    forearm_radius: float = 15.0
    clearance: float = 0.0
    # a hub inside the circle of the forearms' joints (150 mm): they cross over it when the platform turns
    platform_disc_radius: float = 100.0
    platform_thickness: float = 30.0
    tool_radius: float = 20.0
    tool_length: float = 120.0
    base_plate_radius: float | None = None
    base_plate_thickness: float = 30.0

    def __post_init__(self):
        for name in self.__dataclass_fields__:
            if name == "base_plate_radius" and getattr(self, name) is None:
                continue
            least, above = (0.0, None) if name in ("clearance", "base_plate_radius") else (None, 0.0)
            object.__setattr__(self, name, _real("bodies.", name, getattr(self, name), least, above))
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

    def __post_init__(self):
        if not isinstance(self.enabled, (bool, np.bool_)):
            raise RobotFileError(f"robot: `conveyor.enabled`: expected True or False, got {self.enabled!r}")
        object.__setattr__(self, "y_center", _real("conveyor.", "y_center", self.y_center))
        object.__setattr__(self, "half_width", _real("conveyor.", "half_width", self.half_width, above=0.0))
        object.__setattr__(self, "top_z", _real("conveyor.", "top_z", self.top_z, above=0.0))


#: The paper's platform offsets delta_i [rad]: the default of a 4-RUU robot.
PAPER_OFFSETS = tuple(from_degrees([15.0, -15.0, 15.0, -15.0]).tolist())


@dataclass(frozen=True)
class Robot:
    """A delta robot: the paper's 4-DOF (3T1R) with m >= 4 RUU chains, or a 3-DOF Clavel delta (docs/model.md).

    Lengths in mm, angles in rad.  World frame at the base centre, z down.

    Attributes
    ----------
    name : str
    base_radius, platform_radius, upper_arm, forearm : float [mm]
        R, r, a, b.
    base_angles, platform_offsets : tuple of float [rad], length m
        phi_i, delta_i (None: the paper's offsets for a 4-RUU robot, 0 for a delta3, whose
        platform does not turn and whose offsets must be 0).
    elbow : {"out", "in"}
        Working mode (branch of the inverse kinematics).
    characteristic_length : float [mm]
        L of the homogenised dexterity; defaults to the platform radius.
    actuator_error : tuple of float [rad], length m
        The bound on each actuated joint's error (encoder accuracy plus gearbox
        lost motion, referred to the joint); one number is taken for every joint.
        Defaults to DEFAULT_ACTUATOR_ERROR_ARCSEC.
    drives : Drives
        Each actuated joint's largest speed [rad/s] and torque [N m], and its rotor inertia [kg m^2]
        (:mod:`workspace.robots.drives`).
    masses : Masses
        The moving masses of the inverse dynamics (:mod:`workspace.robots.masses`).
    architecture : str
        ``"4ruu-3t1r"`` (the paper's, the default) or ``"delta3"`` (three parallelogram forearms, the
        platform translates only): see :mod:`workspace.robots.architecture`.
    forearm_width : float [mm]
        A delta3's parallelogram width (the distance of its two rods), for its bodies; 0 for a 4-RUU robot.
    """

    name: str = "paper"
    base_radius: float = 300.0
    platform_radius: float = 150.0
    upper_arm: float = 370.0
    forearm: float = 810.0
    base_angles: tuple = field(default=tuple(from_degrees([0.0, 90.0, 180.0, 270.0]).tolist()))
    platform_offsets: tuple | None = None
    elbow: str = "out"
    characteristic_length: float | None = None
    limits: Limits = field(default_factory=Limits)
    bodies: Bodies = field(default_factory=Bodies)
    conveyor: Conveyor = field(default_factory=Conveyor)
    actuator_error: tuple | float | None = None
    drives: Drives = field(default_factory=Drives)
    masses: Masses = field(default_factory=Masses)
    architecture: str = DEFAULT_ARCHITECTURE
    forearm_width: float = 0.0

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip() or not self.name.isprintable():
            raise RobotFileError(f"robot: `name`: expected a printable, non-empty string, got {self.name!r}")
        for label in ("base_radius", "platform_radius", "upper_arm", "forearm"):
            object.__setattr__(self, label, _real("", label, getattr(self, label), above=0.0))
        for label, kind in (("limits", Limits), ("bodies", Bodies), ("conveyor", Conveyor), ("drives", Drives),
                            ("masses", Masses)):  # fmt: skip
            if not isinstance(getattr(self, label), kind):
                raise RobotFileError(f"robot: `{label}`: expected a {kind.__name__}, got {getattr(self, label)!r}")
        arch = _architecture(self.architecture)
        phi = _angle_list("base_angles", self.base_angles)
        offsets = self.platform_offsets
        if offsets is None:
            offsets = PAPER_OFFSETS if arch.turns else (0.0,) * len(phi)
        delta = _angle_list("platform_offsets", offsets)
        least, most = arch.chains[0], min(arch.chains[1], MAX_CHAINS)
        if not least <= len(phi) <= most:
            count = f"{least}" if least == most else f"{least} to {most}"
            raise RobotFileError(f"robot: `base_angles`: expected {count} chains ({arch.title}), got {len(phi)}")
        if not arch.turns and any(d != 0.0 for d in delta):
            raise RobotFileError(
                f"robot: `platform_offsets`: expected none (or 0) for a {arch.name} robot (its platform does not "
                f"turn), got {offsets!r}"
            )
        width = _real("", "forearm_width", self.forearm_width, least=0.0)
        if arch.forearm == "rod" and width != 0.0:
            raise RobotFileError(
                f"robot: `forearm_width`: a {arch.name} robot's forearms are single rods, got {width!r}"
            )
        object.__setattr__(self, "forearm_width", width)
        if len(delta) != len(phi):
            raise RobotFileError(f"robot: `platform_offsets`: expected one per chain ({len(phi)}), got {len(delta)}")
        if not all(math.isfinite(v) for v in phi + delta):
            raise RobotFileError("robot: chain angles must be finite numbers")
        if self.elbow not in ELBOW_MODES:
            raise RobotFileError(f"robot: `elbow`: expected one of {ELBOW_MODES}, got {self.elbow!r}")
        object.__setattr__(self, "base_angles", phi)
        object.__setattr__(self, "platform_offsets", delta)
        L = self.characteristic_length
        L = self.platform_radius if L is None else _real("", "characteristic_length", L)
        lo, hi = (f * self.platform_radius for f in LENGTH_RATIO)
        if not (math.isfinite(L) and lo <= L <= hi):
            raise RobotFileError(
                f"robot: `characteristic_length`: expected a length in [{lo:g}, {hi:g}] mm "
                f"({LENGTH_RATIO[0]:g} to {LENGTH_RATIO[1]:g} times the platform radius), got {L!r}"
            )
        object.__setattr__(self, "characteristic_length", float(L))
        e = self.actuator_error
        e = (float(from_arcsec(DEFAULT_ACTUATOR_ERROR_ARCSEC)),) if e is None else e
        e = e if isinstance(e, str) else list(np.atleast_1d(np.asarray(e, dtype=object)))
        e = _angle_list("actuator_error", e, "error bounds in rad (or one number)")
        if len(e) == 1:
            e = e * len(phi)
        least, most = (float(from_arcsec(v)) for v in ERROR_ARCSEC_RANGE)
        if len(e) != len(phi) or not all(math.isfinite(v) and least <= v <= most for v in e):
            raise RobotFileError(
                f"robot: `actuator_error`: expected one number in [{least:.3g}, {most:.3g}] rad or one per chain "
                f"({len(phi)}), got {e!r}"
            )
        object.__setattr__(self, "actuator_error", e)
        object.__setattr__(self, "drives", self.drives.for_chains(len(phi)))
        self.masses.arm(self.upper_arm)  # an arm's inertia below its mass's at the centre is refused here
        if not arch.turns and self.masses.platform_inertia is not None:
            raise RobotFileError(
                f"robot: `masses.platform_inertia`: a {arch.name} platform does not turn: it has no inertia to give"
            )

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

    @property
    def base_plate(self) -> float:
        """The base plate's radius [mm]: the robot file's, else R minus the arm radius (0: no plate).

        The default leaves every arm's shoulder clear of the plate by its own
        radius, as an arm mounted under the plate's rim is.
        """
        given = self.bodies.base_plate_radius
        return float(given) if given is not None else max(self.base_radius - self.bodies.arm_radius, 0.0)

    # -- construction --------------------------------------------------------
    @classmethod
    def paper(cls) -> Robot:
        """The robot of the paper with the defaults of docs/model.md."""
        return cls.from_toml(resources.files("workspace") / "robots" / "paper.toml")

    @classmethod
    def delta3(cls) -> Robot:
        """A 3-DOF Clavel delta of the size of an ABB IRB 360-1/1600 (workspace/robots/delta3.toml)."""
        return cls.from_toml(resources.files("workspace") / "robots" / "delta3.toml")

    @classmethod
    def from_dict(cls, doc: dict) -> Robot:
        """Build from a parsed robot document (the TOML layout); validates every field."""
        if not isinstance(doc, dict):
            raise RobotFileError(f"robot: expected a robot document (a dict of the TOML layout), got {doc!r}")
        kw = parse_document(doc)
        kw.setdefault("name", "robot")
        records = (("limits", Limits), ("bodies", Bodies), ("conveyor", Conveyor), ("drives", Drives),
                   ("masses", Masses))  # fmt: skip
        for record, kind in records:
            kw[record] = kind(**kw.get(record, {}))
        return cls(**kw)

    @classmethod
    def from_toml(cls, path) -> Robot:
        """Load and validate a robot file (see README for its fields)."""
        return cls.from_dict(read_toml(path, "robot file", RobotFileError))

    @staticmethod
    def check(robot, name: str = "robot", supported: tuple = (DEFAULT_ARCHITECTURE,)) -> None:
        """Refuse anything but a Robot of an architecture in ``supported`` (a public function's first check)."""
        if not isinstance(robot, Robot):
            raise ParameterError(name, f"expected a workspace.Robot, got {type(robot).__name__} {robot!r:.60}")
        if robot.architecture not in supported:
            raise ParameterError(
                name, f"a {robot.architecture} robot is not analysed here yet (this handles {', '.join(supported)})"
            )

    def to_dict(self) -> dict:
        """The robot as a TOML-layout document (degrees, mm)."""
        return to_document(self)

    # -- kinematics and indices (workspace.robots.kinematics, .indices; the filters are workspace.filters') --
    @property
    def dofs(self) -> tuple:
        """The platform coordinates the robot controls, in the order of its poses and K's columns."""
        return _architecture(self.architecture).dofs

    @property
    def turns(self) -> bool:
        """Whether the platform turns (has an alpha): the 4-RUU robot's does, a delta3's does not."""
        return _architecture(self.architecture).turns

    @property
    def redundant(self) -> bool:
        """More chains than the platform has DOFs: forward kinematics is over-determined (first order only)."""
        return self.m > len(self.dofs)

    def ik(self, poses):
        """Actuated angles theta (..., m) [rad] of poses (..., n) (its ``dofs``); NaN where unreachable."""
        return _kinematics.inverse_kinematics(self, full_poses(self, poses))

    def inverse_jacobian(self, poses):
        """K = J_theta^-1 J_x, shape (..., m, n); NaN where unreachable or serially singular."""
        return own_columns(self, _kinematics.inverse_jacobian(self, full_poses(self, poses)))

    def jacobians(self, poses):
        """theta, J_x (..., m, n) and the diagonal of J_theta; see :func:`workspace.robots.kinematics.jacobians`."""
        jac = _kinematics.jacobians(self, full_poses(self, poses))
        return dict(jac, J_x=own_columns(self, jac["J_x"]))

    def indices(self, poses, method: str = "closed", unscaled: bool = True):
        """Every kinetostatic index at the poses; see :func:`workspace.robots.indices.robot_indices`."""
        return _indices.robot_indices(self, poses, method=method, unscaled=unscaled)

    def accuracy(self, poses):
        """Worst tool errors from the robot's actuator errors; see :func:`workspace.robots.indices.robot_accuracy`."""
        return _indices.robot_accuracy(self, poses)
