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
from ..units import MM_PER_M, to_degrees
from .path import GatePath

#: toppra's grid: this many steps per way (about 1.4 mm each on the standard path).
STEPS = 256
#: Points of each step where the bounds are checked after toppra (beside its grid points).
CHECKS_PER_STEP = 4
#: A bound counts as binding where the motion uses at least this share of it.
BINDING = 0.99
#: Rounds of halving the steps where a bound is passed between the grid points, then of tightening the bounds.
REFINEMENTS = 6
ROUNDS = 12
#: A step is halved where a bound is passed by more than this share between its ends (a smaller pass is the
#: discretisation's everywhere: the bounds are tightened by it instead, at a cost of about as much time).
REFINE_ABOVE = 1e-3
#: Points of toppra's grid across each blending arc at least (a short arc's curvature must be seen).
ARC_POINTS = 16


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


def _constraints(both, speeds, torques):
    """toppra's two constraints from the path's coefficients ``both`` at its grid points (the two sides of each,
    stacked: 2 m columns): the joints' speeds (a bound on sdot^2) and their torques (4 m rows)."""
    import toppra.constraint as tc

    class Speeds(tc.LinearConstraint):
        def compute_constraint_params(self, _path, gridpoints):
            with np.errstate(divide="ignore"):
                x_max = np.min((np.tile(speeds, 2) / np.abs(both.theta_s)) ** 2, axis=1)
            return None, None, None, None, None, None, np.stack([np.zeros_like(x_max), x_max], axis=1)

    class Torques(tc.LinearConstraint):
        def compute_constraint_params(self, _path, gridpoints):
            m2 = both.a.shape[1]
            F = np.vstack([np.eye(m2), -np.eye(m2)])
            g = np.concatenate([np.tile(torques, 2)] * 2)
            # each step's acceleration held at both its ends (collocation holds it at the start only)
            return tc.canlinear_colloc_to_interpolate(
                both.a, both.b, both.c, F, g, None, None, gridpoints, identical=True
            )

    limits = Torques()
    limits.identical = True
    return [Speeds(), limits]


def _at(robot, path: GatePath, s_m, left, payload: float) -> tuple:
    """The robot's poses (N, n) at arc lengths ``s_m`` [m] and the path's torques there in toppra's form (per m
    and per m^2); ``left`` (N,) bool: that point from the left (the end of the piece before a corner)."""
    s_m = np.asarray(s_m, dtype=float)
    X, X_s, X_ss = path.at(s_m * MM_PER_M, "right")
    if left.any():
        for arr, before in zip((X, X_s, X_ss), path.at(s_m[left] * MM_PER_M, "left")):
            arr[left] = before
    n = len(robot.dofs)
    X = X[:, :n]
    return X, path_torques(robot, X, X_s[:, :n] * MM_PER_M, X_ss[:, :n] * MM_PER_M**2, payload)


class _Geometric:
    """The bare geometric path toppra asks for (its interval and size; the constraints compute their own)."""

    def __init__(self, length_m: float, dof: int):
        self.path_interval = np.array([0.0, length_m])
        self.dof = dof
        self.duration = length_m

    def __call__(self, s, order=0):  # pragma: no cover - toppra's own gridpoint proposal is never used here
        raise NotImplementedError


def _grid(path: GatePath) -> np.ndarray:
    """toppra's grid [m]: STEPS equal steps, every corner (where the curvature jumps) a grid point, and at least
    ARC_POINTS steps across each blending arc."""
    S = path.length / MM_PER_M
    ends = np.concatenate([[0.0], path.pieces]) / MM_PER_M
    arcs = [np.linspace(ends[k], ends[k + 1], ARC_POINTS + 1) for k in (1, 3)]
    s = np.union1d(np.linspace(0.0, S, STEPS + 1), np.concatenate([path.corners() / MM_PER_M, *arcs]))
    return s[np.concatenate([[True], np.diff(s) > 1e-12])]


def _solve(both, speeds, torques, grid, m):
    import toppra.algorithm as ta

    algo = ta.TOPPRA(_constraints(both, speeds, torques), _Geometric(grid[-1], m), gridpoints=grid,
                     solver_wrapper="seidel")  # fmt: skip
    sdd, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None or not np.isfinite(sd).all():
        return None
    return np.asarray(sd, dtype=float), np.asarray(sdd, dtype=float)


class _Checks(NamedTuple):
    """The points between toppra's grid points where the bounds are checked, and the path's coefficients there."""

    step: np.ndarray  # (K,) the step each point lies on
    f: np.ndarray  # (K,) where in it, 0 (its start) to 1 (its end)
    s_m: np.ndarray  # (K,) [m]
    X: np.ndarray  # (K, n) the robot's poses there
    at: object  # PathTorques at the points, each on its own step's piece (a step's end from the left)


def _check_points(robot, path, payload, grid) -> _Checks:
    n = len(grid) - 1
    frac = np.linspace(0.0, 1.0, CHECKS_PER_STEP + 2)  # each step's ends and the points between them
    step = np.repeat(np.arange(n), len(frac))
    f = np.tile(frac, n)
    s = grid[step] + f * np.diff(grid)[step]
    return _Checks(step, f, s, *_at(robot, path, s, f == 1.0, payload))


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
    both, checks = _coefficients(robot, path, payload, grid, torques)
    scale = 1.0
    for rounds in range(REFINEMENTS + ROUNDS):
        solved = _solve(both, speeds * scale, torques * scale, grid, robot.m)
        if solved is None:
            raise CycleError("path", "toppra found no motion along the way within the drives' bounds")
        leg = _checked(robot, path, checks, speeds, torques, grid, *solved)
        use = np.maximum(leg.speed_use.max(axis=1), leg.torque_use.max(axis=1))
        if use.max() <= 1.0 + 1e-9:
            return leg
        if rounds < REFINEMENTS and use.max() > 1.0 + REFINE_ABOVE:
            # the steps where a bound is passed between the grid points, halved with their neighbours: the
            # profile follows the path's torques more closely there (a bound is not tightened everywhere for a
            # short stretch of the way)
            over = np.unique(checks.step[use > 1.0 + REFINE_ABOVE])
            steps = np.unique(np.clip(np.concatenate([over - 1, over, over + 1]), 0, len(grid) - 2))
            grid = np.union1d(grid, 0.5 * (grid[steps] + grid[steps + 1]))
            both, checks = _coefficients(robot, path, payload, grid, torques)  # the refined grid's
            continue
        # then the bounds tightened by what they were passed (and a hair more: toppra's own tolerances would
        # otherwise leave a pass of 1e-7 round after round)
        scale /= use.max() * (1.0 + 1e-5)
    raise CycleError(
        "path", f"the drives' bounds still passed by {use.max() - 1:.2g} of them after {rounds + 1} rounds"
    )


def _coefficients(robot, path, payload, grid, torques):
    """The path's coefficients at the grid points (each from both sides: a corner's differ) and at the check
    points between them; CycleError where the path has no torques or the drives cannot hold it at rest."""
    corner = np.isin(grid, path.corners() / MM_PER_M)
    right = _at(robot, path, grid, np.zeros(len(grid), dtype=bool), payload)[1]
    left = _at(robot, path, grid, corner, payload)[1]
    both = type(right)(*(np.concatenate([lv, rv], axis=1) for lv, rv in zip(left, right)))
    rest = right.c
    if not np.isfinite(rest).all() or not np.isfinite(both.a).all():
        raise CycleError("path", "the way passes a pose where the torques are not unique (out of reach, or singular)")
    held = np.abs(rest) / torques
    if held.max() >= 1.0:
        k, i = np.unravel_index(np.argmax(held), held.shape)
        X = path.at(grid[k : k + 1] * MM_PER_M)[0][0]
        turned = f", {float(to_degrees(X[3])):.3g} deg" if robot.turns else ""
        raise CycleError(
            "path",
            f"the drives cannot hold the platform at rest at ({X[0]:.1f}, {X[1]:.1f}, {X[2]:.1f} mm{turned}) on the "
            f"way: joint {i + 1} needs {abs(rest[k, i]):.4g} N m against gravity, its bound is {torques[i]:g} N m (a "
            "lighter payload or platform, stronger drives, a smaller turn, or another place)",
        )
    return both, _check_points(robot, path, payload, grid)


def _checked(robot, path, checks: _Checks, speeds, torques, grid, sd, sdd) -> Leg:
    """The motion between toppra's grid points: sdot^2 linear in s on each step (sddot constant), checked at
    CHECKS_PER_STEP points of each step and at each step's ends with its own acceleration."""
    step, f, s, pt = checks.step, checks.f, checks.s_m, checks.at
    ds = np.diff(grid)[step]
    x = np.maximum(sd[step] ** 2 + 2.0 * sdd[step] * f * ds, 0.0)
    tau = pt.a * sdd[step][:, None] + pt.b * x[:, None] + pt.c
    sdot = np.sqrt(x)
    theta_dot = pt.theta_s * sdot[:, None]
    # time of each step at constant sddot: ds / mean(sdot)
    step_t = 2.0 * np.diff(grid) / (sd[:-1] + sd[1:])
    t = np.concatenate([[0.0], np.cumsum(step_t)])
    t_pts = t[step] + _time_in_step(sd[step], sdd[step], f * ds)
    rate = np.max(np.abs(pt.theta_s) / speeds, axis=1)  # [s/m]
    speed_only = float(np.sum(0.5 * (rate[:-1] + rate[1:]) * np.diff(s)))
    return Leg(
        time_s=float(t[-1]), t=t_pts, s_mm=s * MM_PER_M, X=checks.X, sdot=sdot * MM_PER_M, theta_dot=theta_dot, tau=tau,
        speed_use=np.abs(theta_dot) / speeds, torque_use=np.abs(tau) / torques, speed_only_s=speed_only,
    )  # fmt: skip


def _time_in_step(sd0, sdd, ds):
    """Time to go ds from path speed sd0 at constant acceleration sdd: ds / mean speed (exact for constant sdd)."""
    sd1 = np.sqrt(np.maximum(sd0**2 + 2.0 * sdd * ds, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(ds > 0, 2.0 * ds / (sd0 + sd1), 0.0)
