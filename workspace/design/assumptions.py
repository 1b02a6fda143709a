"""Where every value of a robot comes from, and how much the assumed ones decide.

The paper gives the geometry, the working mode, the conveyor's presence and the
rotation range; the joint limits, the bodies' sizes, the conveyor's sizes and
the actuator errors are this project's assumptions.  :func:`assumptions` lists
every robot-file value with its source; :data:`VARIANTS` are the stated moves
of the assumed values that :func:`what_if` measures (the collision-free volume
and the usable cylinder of each moved robot), so that a reader of the report
sees which assumption matters.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable
from typing import NamedTuple

from ..errors import ParameterError
from ..robots.robot_file import FIELDS, to_document
from ..runs.executor import local_pool
from ..runs.sweep import sweep_reduce
from ..units import from_degrees, to_degrees
from .cylinders import answer_mask
from .rotation_range import fold_rotations, verify_rotations
from .usable import _prepare, cylinder_of, first_rotation
from .usable_set import UsableSet

PAPER = "paper"
ASSUMED = "assumed"
USER = "user"

#: For each robot-file field of the paper's robot: (source, why).  A field not listed here is the paper's.
PAPER_SOURCES = {
    "name": (PAPER, "the robot of the paper"),
    "geometry.elbow": (PAPER, "the paper's working mode: elbows out"),
    "indices.characteristic_length_mm": (
        ASSUMED,
        "L = r, the platform radius: a length of the platform's own size homogenises K (the paper gives none)",
    ),
    "limits.theta_min_deg": (ASSUMED, "the paper gives no joint limits: an arm may rise 50 deg above horizontal"),
    "limits.theta_max_deg": (ASSUMED, "the paper gives no joint limits: an arm may fall 100 deg below horizontal"),
    "limits.elbow_min_deg": (ASSUMED, "an arm and its forearm may not fold closer than 15 deg (their bodies touch)"),
    "limits.forearm_tilt_max_deg": (ASSUMED, "a common range of the forearms' universal joints"),
    "bodies.arm_radius_mm": (ASSUMED, "the paper gives no link sizes: a 60 mm arm tube"),
    "bodies.forearm_radius_mm": (ASSUMED, "the paper gives no link sizes: a 30 mm forearm"),
    "bodies.clearance_mm": (ASSUMED, "links may touch: no safety gap"),
    "bodies.platform_disc_radius_mm": (ASSUMED, "a hub inside the forearms' joint circle (r = 150 mm)"),
    "bodies.platform_thickness_mm": (ASSUMED, "a 30 mm hub"),
    "bodies.tool_radius_mm": (ASSUMED, "a 40 mm gripper"),
    "bodies.tool_length_mm": (ASSUMED, "a 120 mm gripper below the platform"),
    "bodies.base_plate_radius_mm": (ASSUMED, "R - arm radius: the arms' axes stand at the base plate's rim"),
    "bodies.base_plate_thickness_mm": (ASSUMED, "a 30 mm base plate"),
    "conveyor.enabled": (PAPER, "the paper's robot picks over a conveyor"),
    "conveyor.y_center_mm": (ASSUMED, "the paper gives no conveyor sizes: centred under the robot"),
    "conveyor.width_mm": (ASSUMED, "the paper gives no conveyor sizes: a 500 mm belt"),
    "conveyor.top_z_mm": (ASSUMED, "the paper gives no conveyor sizes: 1050 mm below the base"),
    "actuators.error_arcsec": (ASSUMED, "a precision servo joint: an absolute encoder on a zero-backlash drive"),
    "actuators.max_speed_deg_s": (ASSUMED, "a 3,000 rpm servo on a 1:50 gearbox: 360 deg/s at the joint"),
    "actuators.max_torque_Nm": (ASSUMED, "that servo's 3.8 N m peak through the gearbox (171 N m), held to 150 N m"),
    "actuators.rotor_inertia_kgm2": (ASSUMED, "that servo's rotor and gearbox times 50^2: 0.09 kg m^2 at the joint"),
    "masses.upper_arm_kg": (ASSUMED, "the paper gives no masses: an aluminium arm of 370 mm with its joints"),
    "masses.forearm_kg": (ASSUMED, "a carbon rod of 810 mm with its two U-joints"),
    "masses.platform_kg": (ASSUMED, "a platform with its rotation drive and tool flange"),
}


class Assumption(NamedTuple):
    """One value of the robot and where it comes from.

    Attributes
    ----------
    field : the robot-file field, ``"limits.theta_min_deg"``
    value : its value in the file's units (mm, deg, arcsec)
    source : "paper", "assumed" or "user" (a robot file or the caller set it)
    reason : why it has that value ("" for a user's value)
    """

    field: str
    value: object
    source: str
    reason: str

    def to_dict(self) -> dict:
        return {"field": self.field, "value": self.value, "source": self.source, "reason": self.reason}


def _values(robot) -> dict:
    """{field: value in file units} of every field, the base plate's derived radius included."""
    doc = to_document(robot)
    out = {}
    for f in FIELDS:
        if f.section is None:
            out[f.where] = doc.get(f.key)
        else:
            out[f.where] = doc.get(f.section, {}).get(f.key)
    out["bodies.base_plate_radius_mm"] = float(robot.base_plate)
    return out


def assumptions(robot, given=None) -> list:
    """Every robot-file value of ``robot`` with its source.

    Parameters
    ----------
    robot : Robot
    given : set of field names (``"limits.theta_min_deg"``) a robot file set, or None when the robot was
        not read from a file: then a value equal to the paper robot's has the paper robot's source, and
        another value is the caller's ("user")

    Returns
    -------
    list of Assumption, in the robot file's order
    """
    if given is not None and not all(isinstance(g, str) for g in given):
        raise ParameterError("given", f"expected a set of robot-file field names, got {given!r}")
    from ..robots.robot import Robot

    mine, paper = _values(robot), _values(Robot.paper())
    foreign = robot.architecture != Robot.paper().architecture  # the paper gives no value of another kind
    rows = []
    for f in FIELDS:
        if f.key == "architecture" or (f.only is not None and f.only != robot.architecture):
            continue  # the robot's kind is no assumption, and another kind's keys are not its values
        if f.where == "indices.characteristic_length_mm" and not robot.turns:
            continue  # it scales K's rotation column: a platform that does not turn has none, it decides nothing
        where = f.where
        source, reason = PAPER_SOURCES.get(where, (PAPER, "the paper's geometry"))
        if given is not None:
            if where in given:
                source, reason = USER, ""
            elif foreign:
                source, reason = ASSUMED, "the program's default"
            elif source == PAPER or mine[where] != paper[where]:
                # a default of the program's that the paper's robot does not share, or a derived one
                source, reason = ASSUMED, reason if mine[where] == paper[where] else "the program's default"
        elif foreign or mine[where] != paper[where]:
            source, reason = USER, ""
        rows.append(Assumption(where, mine[where], source, reason))
    return rows


def given_fields(doc: dict) -> set:
    """The field names a parsed robot-file document sets (``"section.key"``; top-level keys by name)."""
    out = set()
    for key, value in doc.items():
        if isinstance(value, dict):
            out.update(f"{key}.{sub}" for sub in value)
        else:
            out.add(key)
    return out


class Variant(NamedTuple):
    """A stated move of one assumption.

    Attributes
    ----------
    name : what moves, ``"theta_min"``
    fields : the robot-file fields it moves
    change : (robot) -> text of the move on that robot, ``"-50 -> -70 deg"``
    apply : (robot) -> the moved robot
    """

    name: str
    fields: tuple
    change: Callable
    apply: Callable


def _deg(rad) -> float:
    return float(to_degrees(rad))


def _limits(robot, **kw):
    return dataclasses.replace(robot, limits=dataclasses.replace(robot.limits, **kw))


def _bodies(robot, **kw):
    return dataclasses.replace(robot, bodies=dataclasses.replace(robot.bodies, **kw))


def _radii(scale):
    def apply(robot):
        b = robot.bodies
        return _bodies(robot, arm_radius=b.arm_radius * scale, forearm_radius=b.forearm_radius * scale)

    def change(robot):
        b = robot.bodies
        return (
            f"arm {b.arm_radius:g} -> {b.arm_radius * scale:g} mm, "
            f"forearm {b.forearm_radius:g} -> {b.forearm_radius * scale:g} mm"
        )

    return change, apply


THETA_MIN_MOVE_DEG = 20.0  # the arms may rise 20 deg further
TILT_MOVE_DEG = 10.0  # universal joints of a 10 deg smaller range
RADII_MOVE = 0.2  # link radii +-20 %
PLATE_MOVE = 0.3  # the platform plate 30 % wider
ERROR_SCALE = 2.0  # actuator errors twice as large

#: The moves of the report's what-if table, each of an assumed value by a stated amount.
VARIANTS = (
    Variant(
        "theta_min",
        ("limits.theta_min_deg",),
        lambda r: f"{_deg(r.limits.theta_min):g} -> {_deg(r.limits.theta_min) - THETA_MIN_MOVE_DEG:g} deg",
        lambda r: _limits(r, theta_min=r.limits.theta_min - float(from_degrees(THETA_MIN_MOVE_DEG))),
    ),
    Variant(
        "forearm tilt",
        ("limits.forearm_tilt_max_deg",),
        lambda r: f"{_deg(r.limits.tilt_max):g} -> {_deg(r.limits.tilt_max) - TILT_MOVE_DEG:g} deg",
        lambda r: _limits(r, tilt_max=max(r.limits.tilt_max - float(from_degrees(TILT_MOVE_DEG)), 0.0)),
    ),
    Variant("link radii +20%", ("bodies.arm_radius_mm", "bodies.forearm_radius_mm"), *_radii(1 + RADII_MOVE)),
    Variant("link radii -20%", ("bodies.arm_radius_mm", "bodies.forearm_radius_mm"), *_radii(1 - RADII_MOVE)),
    Variant(
        "platform plate +30%",
        ("bodies.platform_disc_radius_mm",),
        lambda r: f"{r.bodies.platform_disc_radius:g} -> {r.bodies.platform_disc_radius * (1 + PLATE_MOVE):g} mm",
        lambda r: _bodies(r, platform_disc_radius=r.bodies.platform_disc_radius * (1 + PLATE_MOVE)),
    ),
    Variant(
        "conveyor",
        ("conveyor.enabled",),
        lambda r: "off" if r.conveyor.enabled else "on",
        lambda r: dataclasses.replace(r, conveyor=dataclasses.replace(r.conveyor, enabled=not r.conveyor.enabled)),
    ),
    Variant(
        "actuator error x2",
        ("actuators.error_arcsec",),
        lambda r: "every joint's bound doubled",
        lambda r: dataclasses.replace(r, actuator_error=tuple(ERROR_SCALE * e for e in r.actuator_error)),
    ),
)


class WhatIf(NamedTuple):
    """One row of the what-if table.

    Attributes
    ----------
    name, change : the variant and its move on this robot ("" for the robot as it is)
    free_volume_l : the volume collision-free, within the joint limits and regular at every rotation of
        the range [L], on the table's grid
    cylinder : UsableCylinder at the table's accuracy bound, over the range
    """

    name: str
    change: str
    free_volume_l: float
    cylinder: object


def what_if(
    robot,
    alpha_deg,
    step,
    max_position_error_mm,
    variants=VARIANTS,
    verify=True,
    workers=1,
    client=None,
    pool=None,
    bounds=None,
):
    """The robot as it is, then each variant: collision-free volume and usable cylinder over ``alpha_deg``.

    Parameters
    ----------
    robot : Robot
    alpha_deg : the rotation range's samples [deg]; verified between them as every range is
    step : the table's grid step [mm] (a coarser one than the report's keeps it cheap)
    max_position_error_mm : the accuracy bound of the cylinder [mm]
    variants : sequence of Variant
    verify : bool, verify the range between the samples as every range is (False: at the samples only,
        which the cylinders' ``alpha_verified_step_deg`` = None then says)
    workers, client, pool : where the poses are evaluated
    bounds : ((x0, x1), (y0, y1), (z0, z1)) [mm]: the caller's grid bounds, for every row (default: the
        robot's reach, scanned once, and again for a variant that moves a joint limit: it may reach further)

    Returns
    -------
    list of WhatIf, the robot as it is first
    """
    if not (isinstance(max_position_error_mm, (int, float)) and max_position_error_mm > 0):
        raise ParameterError(
            "max_position_error_mm", f"expected a positive number of mm, got {max_position_error_mm!r}"
        )
    rows = []
    cases = [("as assumed", "", None, robot)] + [(v.name, v.change(robot), v, v.apply(robot)) for v in variants]
    reach = bounds  # the caller's bounds hold for every row; else the robot's reach, scanned once
    with contextlib.nullcontext(pool) if pool is not None else local_pool(workers, client) as pool:
        for name, change, variant, moved in cases:
            # a variant that moves a joint limit may reach further than the robot: it scans its own reach
            # (the scan is as costly as the sweep of a coarse grid, so the others share the robot's)
            moves_limit = variant is not None and any(f.startswith("limits.") for f in variant.fields)
            own = reach is None or (bounds is None and moves_limit)
            alpha, bounded = _prepare(
                moved,
                alpha_deg,
                step,
                max_position_error_mm,
                None,
                None if own else reach,
                None,
                None,
                "closed",
                "none",
            )
            if reach is None:
                reach = bounded.grid.extent
            free = UsableSet(bounded.grid)
            sets = [free, bounded]

            def both(chunk, res, sets=sets):
                for s in sets:
                    s.add(chunk, res)

            where = dict(workers=workers, client=client, pool=pool, quiet=True, nonlinear=(max_position_error_mm, None))
            sweep_reduce(moved, first_rotation(bounded.grid), both, **where)
            fold_rotations(sets, moved, alpha[1:], **where)

            # what must survive the last halving: the free set's volume (its answer) and the bounded cylinder
            def answers(s, free=free):
                return s.usable.copy() if s is free else answer_mask(s.usable, s.grid.step)

            verified = verify_rotations(sets, moved, alpha, answers=answers, **where)[0] if verify else None
            cyl = cylinder_of(bounded, moved, alpha, verified=verified)
            volume = float(free.usable.sum()) * bounded.grid.step**3 / 1e6
            rows.append(WhatIf(name, change, volume, cyl))
    return rows
