"""The standard pick-and-place cycle of the datasheets: 25 / 305 / 25 mm there and back (docs/model.md 19).

From the pick point up 25 mm, 305 mm along x, down 25 mm to the place point, and back the same way; a 4-RUU
tool turns through ``turn`` on the way there and back (centred on alpha = 0), a delta3's does not turn (it has no
fourth axis here).  Each way is time-optimal along its path under the joints' speed and torque bounds
(:mod:`.cycle`); every pose of both ways must be within reach, away from singularities and the joint limits and
free of collisions (the pipeline's filters: the tool tip may touch the belt at the pick and place points).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..filters.evaluate import FILTER_REASONS, evaluate_poses, filter_failures
from ..robots.dynamics import check_dynamics_robot, check_payload
from ..robots.pick import pick_height
from ..units import from_degrees, to_degrees
from .cycle import BINDING, CycleError, Leg, time_leg
from .path import DEFAULT_BLEND_MM, LIFT_MM, WAY_MM, GatePath

#: The payload of the datasheets' standard cycle [kg] (ABB, Fanuc and Omron quote it at 0.1 kg).
DEFAULT_PAYLOAD_KG = 0.1
#: A 4-RUU tool's turn on each way [deg] (the datasheets' 90 deg).
DEFAULT_TURN_DEG = 90.0
#: The gripper's time at each end [s] that a caller may add.
DWELL_RANGE_S = (0.0, 60.0)


@dataclass(frozen=True)
class Binding:
    """One bound that the time-optimal motion runs at (at least BINDING of it) for part of the cycle."""

    joint: int  # 1-based
    limit: str  # "speed" or "torque"
    share_of_time: float  # of the motion's time (the dwell apart)
    stretches_mm: tuple  # ((way, s from [mm], s to [mm]), ...) where it binds; way "there" or "back"

    def words(self) -> str:
        where = ", ".join(f"{w} s {a:.0f}-{b:.0f} mm" for w, a, b in self.stretches_mm[:4])
        more = f" and {len(self.stretches_mm) - 4} more" if len(self.stretches_mm) > 4 else ""
        return f"joint {self.joint}'s {self.limit}, {self.share_of_time:.0%} of the time ({where}{more})"


@dataclass(frozen=True)
class Cycle:
    """The standard cycle at one place, time-optimal.

    Attributes
    ----------
    cycle_time_s : the whole cycle: both ways and the dwell at each end [s]
    ways : (there, back): each a :class:`~workspace.motion.cycle.Leg`
    pick_mm, place_mm : P's pick and place points (x, y, z) [mm]
    payload_kg, dwell_s, turn_deg, blend_mm : what was asked
    binding : tuple of Binding, the most time first (``binding[0]`` is the limiting bound)
    speed_only_s : the motion's least time under the speed bounds alone (integral of max_i |dtheta_i/ds| /
        omega_max_i over both ways, the dwell added): a lower bound of ``cycle_time_s``
    peak_speed_deg_s, peak_torque_Nm : (m,) each joint's largest |thetadot| and |tau| over the cycle
    max_speed_deg_s, max_torque_Nm : (m,) the bounds
    """

    cycle_time_s: float
    ways: tuple
    pick_mm: tuple
    place_mm: tuple
    payload_kg: float
    dwell_s: float
    turn_deg: float
    blend_mm: float
    binding: tuple
    speed_only_s: float
    peak_speed_deg_s: np.ndarray
    peak_torque_Nm: np.ndarray
    max_speed_deg_s: np.ndarray
    max_torque_Nm: np.ndarray

    @property
    def limiting(self) -> Binding | None:
        return self.binding[0] if self.binding else None


def _place(robot, at, height) -> tuple:
    """The cycle's centre (x, y) and pick height z [mm]: the robot's axis over the belt and the pick height."""
    if at is None:
        at = (0.0, robot.conveyor.y_center if robot.conveyor.enabled else 0.0)
    try:
        x, y = (float(v) for v in at)
    except (TypeError, ValueError):
        raise ParameterError("at", f"expected (x, y) in mm, got {at!r}") from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise ParameterError("at", f"expected finite (x, y) in mm, got {at!r}")
    if height is None:
        height = pick_height(robot)
        if height is None:
            raise ParameterError("height", "the robot has no conveyor (conveyor.enabled = false): give the pick's z")
    if isinstance(height, bool) or not isinstance(height, (int, float)) or not np.isfinite(height) or height <= 0:
        raise ParameterError("height", f"expected a z [mm] below the base (z down, > 0), got {height!r}")
    return x, y, float(height)


def _turn(robot, turn_deg) -> float:
    if turn_deg is None:
        return DEFAULT_TURN_DEG if robot.turns else 0.0
    if isinstance(turn_deg, (bool, np.bool_)) or not isinstance(turn_deg, numbers.Real) or not np.isfinite(turn_deg):
        raise ParameterError("turn_deg", f"expected a number of degrees, got {turn_deg!r}")
    if not robot.turns and turn_deg != 0:
        raise ParameterError("turn_deg", f"a {robot.architecture} platform does not turn: expected 0, got {turn_deg!r}")
    if not 0 <= turn_deg <= 180:
        raise ParameterError("turn_deg", f"expected a turn in [0, 180] deg, got {turn_deg!r}")
    return float(turn_deg) + 0.0  # -0 is 0


def _dwell(dwell_s) -> float:
    lo, hi = DWELL_RANGE_S
    if isinstance(dwell_s, bool) or not isinstance(dwell_s, (int, float)) or not lo <= dwell_s <= hi:
        raise ParameterError("dwell_s", f"expected seconds in [{lo:g}, {hi:g}], got {dwell_s!r}")
    return float(dwell_s)


def check_cycle(robot, at=None, height=None, payload_kg=DEFAULT_PAYLOAD_KG, dwell_s=0.0, turn_deg=None) -> tuple:
    """:func:`standard_cycle`'s arguments checked (ParameterError naming the first that is wrong), before any work:
    (payload [kg], the way's centre (x, y) and pick z [mm], turn [deg], dwell [s])."""
    check_dynamics_robot(robot)
    payload = check_payload(payload_kg)
    return payload, _place(robot, at, height), _turn(robot, turn_deg), _dwell(dwell_s)


def standard_cycle(
    robot, at=None, height=None, payload_kg: float = DEFAULT_PAYLOAD_KG, dwell_s: float = 0.0,
    turn_deg=None, blend_mm: float = DEFAULT_BLEND_MM,
) -> Cycle:  # fmt: skip
    """The time-optimal standard cycle (25 / 305 / 25 mm there and back) centred at ``at``.

    Parameters
    ----------
    robot : Robot, not redundant
    at : (x, y) [mm], the middle of the 305 mm way (None: the robot's axis over the belt's centre line)
    height : float [mm], P's z at the pick and place points (None: the pick height, the tool tip on the belt)
    payload_kg : float, a point mass at the tool tip
    dwell_s : float, the gripper's time at each end [s]
    turn_deg : float, the tool's turn on each way (None: 90 deg for a 4-RUU robot, 0 for a delta3)
    blend_mm : float, the radius of the arcs that round the path's two corners (1 mm <= blend <= 25 mm)

    Returns
    -------
    Cycle; CycleError (a ParameterError naming ``path``) when a pose of the way is not in the workspace or the
    drives cannot move the payload along it
    """
    payload, (x, y, z), turn, dwell = check_cycle(robot, at, height, payload_kg, dwell_s, turn_deg)
    half = float(from_degrees(turn / 2.0))
    start = (x - WAY_MM / 2.0, y, z)
    there = GatePath(start=start, blend=blend_mm, alpha=(-half, half))
    back = GatePath(start=start, blend=blend_mm, alpha=(-half, half), backwards=True)
    _check_poses(robot, there)
    first = time_leg(robot, there, payload)
    ways = (first, reversed_leg(first, back))
    motion = sum(w.time_s for w in ways)
    peak_speed = np.max([np.abs(w.theta_dot).max(axis=0) for w in ways], axis=0)
    peak_torque = np.max([np.abs(w.tau).max(axis=0) for w in ways], axis=0)
    return Cycle(
        cycle_time_s=motion + 2 * dwell, ways=ways, pick_mm=start, place_mm=(x + WAY_MM / 2.0, y, z),
        payload_kg=payload, dwell_s=dwell, turn_deg=turn, blend_mm=float(blend_mm),
        binding=_binding(ways, motion), speed_only_s=sum(w.speed_only_s for w in ways) + 2 * dwell,
        peak_speed_deg_s=to_degrees(peak_speed), peak_torque_Nm=peak_torque,
        max_speed_deg_s=to_degrees(np.asarray(robot.drives.max_speed)),
        max_torque_Nm=np.asarray(robot.drives.max_torque),
    )  # fmt: skip


def reversed_leg(leg: Leg, back: GatePath) -> Leg:
    """The way back as the way there run backwards in time: the same poses in reverse, every velocity negated.

    The torques are even in the velocity (docs/model.md 19: linear in the acceleration, quadratic in the
    velocity), so each pose's torques are the way there's and every bound holds as it did: the way back is a
    motion within the bounds, and none is faster (reversed, it would beat the way there's optimum).
    """
    return Leg(
        time_s=leg.time_s, t=leg.time_s - leg.t[::-1], s_mm=back.length - leg.s_mm[::-1], X=leg.X[::-1],
        sdot=leg.sdot[::-1], theta_dot=-leg.theta_dot[::-1], tau=leg.tau[::-1], speed_use=leg.speed_use[::-1],
        torque_use=leg.torque_use[::-1], speed_only_s=leg.speed_only_s,
    )  # fmt: skip


#: The points of a way checked by the pipeline's filters (each about 1.4 mm apart; the way back is the same poses).
CHECKED_POINTS = 257


def _check_poses(robot, path: GatePath) -> None:
    """Every checked pose of the way within the workspace (the first that is not, by its reason: CycleError)."""
    s = np.linspace(0.0, path.length, CHECKED_POINTS)
    X = path.at(s)[0]
    res = evaluate_poses(robot, X, capability=False, nonlinear="none", dtype=np.float64)
    for reason, bad in zip(FILTER_REASONS, filter_failures(res)):
        if bad.any():
            k = int(np.argmax(bad))
            xk, yk, zk, ak = X[k]
            turned = f", {float(to_degrees(ak)):.3g} deg)" if robot.turns else ")"
            where = f"({xk:.1f}, {yk:.1f}, {zk:.1f} mm{turned}"
            raise CycleError("path", f"the way leaves the workspace at {where}, {s[k]:.1f} mm along it: {reason}")


#: Stretches of one bound closer than this along the path [mm] are told as one.
MERGE_MM = 5.0


def _binding(ways, motion: float) -> tuple:
    """Each bound the motion runs at for part of the time, the most time first."""
    found = {}
    for name, leg in zip(("there", "back"), ways):
        dt = np.diff(leg.t)
        for limit, use in (("speed", leg.speed_use), ("torque", leg.torque_use)):
            mid = 0.5 * (use[:-1] + use[1:])  # each interval between two checked points
            for i in range(use.shape[1]):
                on = mid[:, i] >= BINDING
                if not on.any():
                    continue
                key = (i + 1, limit)
                share, stretches = found.get(key, (0.0, []))
                share += float(dt[on].sum()) / motion
                edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
                for a, b in zip(edges[::2], edges[1::2]):
                    lo, hi = float(leg.s_mm[a]), float(leg.s_mm[b])
                    if stretches and stretches[-1][0] == name and lo - stretches[-1][2] <= MERGE_MM:
                        stretches[-1] = (name, stretches[-1][1], hi)  # one stretch across a short gap
                    else:
                        stretches.append((name, lo, hi))
                found[key] = (share, stretches)
    out = [Binding(j, lim, share, tuple(st)) for (j, lim), (share, st) in found.items()]
    return tuple(sorted(out, key=lambda b: -b.share_of_time))


__all__ = ["Binding", "Cycle", "CycleError", "Leg", "standard_cycle", "DEFAULT_PAYLOAD_KG", "LIFT_MM"]
