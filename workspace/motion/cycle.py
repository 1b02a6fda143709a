"""The time of the standard pick-and-place cycle, time-optimal under the joints' speed and torque bounds.

The path (:mod:`.path`) is fixed; how fast it is run is the time-optimal path parameterisation of toppra
(reachability analysis) under each joint's ``|thetadot_i| <= omega_max_i`` and ``|tau_i| <= tau_max_i``, the
torques from the inverse dynamics (:mod:`workspace.robots.dynamics`) in toppra's form
``tau = a(s) sddot + b(s) sdot^2 + c(s)``.  toppra holds the bounds at its grid points; here every bound is then
checked between them, at ``CHECKS_PER_STEP`` points of each step and on both sides of each corner, with the path
velocity toppra's (sdot^2 linear in s on each step), and the bounds are tightened and the profile computed again
until they hold there too (docs/model.md, section 19).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import ParameterError
from ..robots.dynamics import check_dynamics_robot, check_payload, path_torques
from ..units import MM_PER_M
from .path import GatePath

#: toppra's grid: this many steps per way (about 1.4 mm each on the standard path).
STEPS = 256
#: Points of each step where the bounds are checked after toppra (beside its grid points).
CHECKS_PER_STEP = 4
#: A bound counts as binding where the motion uses at least this share of it.
BINDING = 0.99
#: Rounds of tightening the bounds until they hold between the grid points.
ROUNDS = 6


class CycleError(ParameterError):
    """No cycle exists here: a pose of the path is out of reach, or the drives cannot hold it."""


class Leg(NamedTuple):
    """One way of the cycle, time-parameterised (N points of toppra's grid and of the checks between them).

    Arrays over the N checked points, in path order.
    """

    time_s: float
    t: np.ndarray  # (N,) [s]
    s_mm: np.ndarray  # (N,) arc length [mm]
    X: np.ndarray  # (N, n) the robot's poses (mm, rad)
    sdot: np.ndarray  # (N,) [mm/s]
    theta_dot: np.ndarray  # (N, m) [rad/s]
    tau: np.ndarray  # (N, m) [N m]
    speed_use: np.ndarray  # (N, m) |thetadot| / its bound
    torque_use: np.ndarray  # (N, m) |tau| / its bound
    speed_only_s: float  # the time the speed bounds alone allow: the integral of max_i |dtheta_i/ds| / omega_i


def _constraints(robot, path: GatePath, payload: float, speeds, torques, s_m):
    """toppra's two constraints on its grid ``s_m`` [m]: the joints' speeds (a bound on sdot^2) and their
    torques (both sides of each corner: 4 m rows)."""
    import toppra.constraint as tc

    class Speeds(tc.LinearConstraint):
        def compute_constraint_params(self, _path, gridpoints):
            sides = [_at(robot, path, gridpoints, side, payload).theta_s for side in ("left", "right")]
            th_s = np.concatenate(sides, axis=1)
            with np.errstate(divide="ignore"):
                x_max = np.min((np.tile(speeds, 2) / np.abs(th_s)) ** 2, axis=1)
            return None, None, None, None, None, None, np.stack([np.zeros_like(x_max), x_max], axis=1)

    class Torques(tc.LinearConstraint):
        def compute_constraint_params(self, _path, gridpoints):
            L, R = (_at(robot, path, gridpoints, side, payload) for side in ("left", "right"))
            a, b, c = (np.concatenate([getattr(L, k), getattr(R, k)], axis=1) for k in "abc")
            m2 = a.shape[1]
            F = np.vstack([np.eye(m2), -np.eye(m2)])
            g = np.concatenate([np.tile(torques, 2)] * 2)
            # each step's acceleration held at both its ends (collocation holds it at the start only)
            return tc.canlinear_colloc_to_interpolate(a, b, c, F, g, None, None, gridpoints, identical=True)

    limits = Torques()
    limits.identical = True
    return [Speeds(), limits]


def _at(robot, path: GatePath, s_m, side: str, payload: float):
    """The path's torques in toppra's form at arc lengths ``s_m`` [m] (per m and per m^2)."""
    X, X_s, X_ss = path.at(np.asarray(s_m) * MM_PER_M, side)
    cols = list(range(len(robot.dofs)))
    return path_torques(robot, X[:, cols], X_s[:, cols] * MM_PER_M, X_ss[:, cols] * MM_PER_M**2, payload)


class _Geometric:
    """The bare geometric path toppra asks for (its interval and size; the constraints compute their own)."""

    def __init__(self, length_m: float, dof: int):
        self.path_interval = np.array([0.0, length_m])
        self.dof = dof
        self.duration = length_m

    def __call__(self, s, order=0):  # pragma: no cover - toppra's own gridpoint proposal is never used here
        raise NotImplementedError


def _grid(path: GatePath) -> np.ndarray:
    """toppra's grid [m]: STEPS equal steps, and every corner (where the curvature jumps) a grid point."""
    S = path.length / MM_PER_M
    s = np.union1d(np.linspace(0.0, S, STEPS + 1), path.corners() / MM_PER_M)
    return s[np.concatenate([[True], np.diff(s) > 1e-12])]


def _solve(robot, path, payload, speeds, torques, grid):
    import toppra.algorithm as ta

    algo = ta.TOPPRA(_constraints(robot, path, payload, speeds, torques, grid), _Geometric(grid[-1], robot.m),
                     gridpoints=grid, solver_wrapper="seidel")  # fmt: skip
    sdd, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None or not np.isfinite(sd).all():
        return None
    return np.asarray(sd, dtype=float), np.asarray(sdd, dtype=float)


def time_leg(robot, path: GatePath, payload_kg: float = 0.0) -> Leg:
    """The time-optimal run of one way of the cycle under the robot's drives.

    Parameters
    ----------
    robot : Robot, not redundant (its ``drives``, ``masses``)
    path : GatePath
    payload_kg : float

    Returns
    -------
    Leg; CycleError when no motion along the path keeps within the bounds (a pose the drives cannot hold)
    """
    check_dynamics_robot(robot)
    payload = check_payload(payload_kg)
    if not isinstance(path, GatePath):
        raise ParameterError("path", f"expected a GatePath, got {path!r:.60}")
    speeds, torques = np.asarray(robot.drives.max_speed), np.asarray(robot.drives.max_torque)
    grid = _grid(path)
    rest = _at(robot, path, grid, "right", payload).c
    if not np.isfinite(rest).all():
        raise CycleError("path", "the path passes a pose where the torques are not unique (out of reach, or singular)")
    held = np.abs(rest) / torques
    if held.max() >= 1.0:
        k, i = np.unravel_index(np.argmax(held), held.shape)
        raise CycleError(
            "payload_kg",
            f"the drives cannot hold the platform at rest on the path: joint {i + 1} needs {abs(rest[k, i]):.4g} N m "
            f"against gravity, its bound is {torques[i]:g} N m",
        )
    scale = 1.0
    for _ in range(ROUNDS):
        solved = _solve(robot, path, payload, speeds * scale, torques * scale, grid)
        if solved is None:
            raise CycleError("path", "toppra found no motion along the path within the drives' bounds")
        leg = _checked(robot, path, payload, speeds, torques, grid, *solved)
        use = max(leg.speed_use.max(), leg.torque_use.max())
        if use <= 1.0 + 1e-9:
            return leg
        scale /= use * (1.0 + 1e-6)  # the bounds tightened by what they were passed between the grid points
    raise CycleError("path", f"the drives' bounds still passed by {use - 1:.2%} after {ROUNDS} rounds")


def _checked(robot, path, payload, speeds, torques, grid, sd, sdd) -> Leg:
    """The motion between toppra's grid points: sdot^2 linear in s on each step (sddot constant), checked at
    CHECKS_PER_STEP points of each step and at each step's ends with its own acceleration."""
    n = len(grid) - 1
    frac = np.linspace(0.0, 1.0, CHECKS_PER_STEP + 2)  # each step's ends and the points between them
    step = np.repeat(np.arange(n), len(frac))
    f = np.tile(frac, n)
    ds = np.diff(grid)[step]
    s = grid[step] + f * ds
    x = np.maximum(sd[step] ** 2 + 2.0 * sdd[step] * f * ds, 0.0)
    # each step's points on its own piece: its start point from the right, its end point from the left
    side_left = f == 1.0
    pt = _at(robot, path, s, "right", payload)
    if side_left.any():
        left = _at(robot, path, s[side_left], "left", payload)
        pt = type(pt)(*(np.where(side_left[:, None], 0, v) for v in pt))
        for name in pt._fields:
            getattr(pt, name)[side_left] = getattr(left, name)
    tau = pt.a * sdd[step][:, None] + pt.b * x[:, None] + pt.c
    sdot = np.sqrt(x)
    theta_dot = pt.theta_s * sdot[:, None]
    # time of each step at constant sddot: ds / mean(sdot)
    step_t = 2.0 * np.diff(grid) / (sd[:-1] + sd[1:])
    t = np.concatenate([[0.0], np.cumsum(step_t)])
    t_pts = t[step] + _time_in_step(sd[step], sdd[step], f * ds)
    X = path.at(s * MM_PER_M, "right")[0][:, : len(robot.dofs)]
    rate = np.max(np.abs(pt.theta_s) / speeds, axis=1)  # [s/m]
    speed_only = float(np.sum(0.5 * (rate[:-1] + rate[1:]) * np.diff(s)))
    return Leg(
        time_s=float(t[-1]), t=t_pts, s_mm=s * MM_PER_M, X=X, sdot=sdot * MM_PER_M, theta_dot=theta_dot, tau=tau,
        speed_use=np.abs(theta_dot) / speeds, torque_use=np.abs(tau) / torques, speed_only_s=speed_only,
    )  # fmt: skip


def _time_in_step(sd0, sdd, ds):
    """Time to go ds from path speed sd0 at constant acceleration sdd: ds / mean speed (exact for constant sdd)."""
    sd1 = np.sqrt(np.maximum(sd0**2 + 2.0 * sdd * ds, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ds > 0, 2.0 * ds / (sd0 + sd1), 0.0)
