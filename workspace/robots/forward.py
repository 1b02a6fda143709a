"""Forward kinematics of the 4-RUU robot, and the tool's error checked by it (docs/model.md, section 12).

:func:`forward_kinematics` finds the platform pose of given actuated angles by
Newton's method from a nearby pose, in the robot's working mode (its IK branch)
and assembly mode: ``X <- X - J(X) (theta(X) - theta*)`` with the analytic
``J = K^-1`` (a step that would leave the reach halved, up to FK_HALVINGS times),
until the step is below ``FK_TOL``.  It fails, clearly, when an
iterate leaves the reach, when J is singular there, when it does not converge
in ``FK_STEPS`` steps, or when the solution lies across a parallel singularity
from the start (det K changed sign: another assembly mode).

:func:`nonlinear_errors` puts every joint at a corner of its error box
(``theta0 + e_i s_i``, s in {-1, 1}^m) and takes the largest platform error
over the 2^m corners by forward kinematics, beside the first-order one
(``sigma_p_inf_2`` and ``sigma_r_inf_inf`` with the robot's errors).  The
linear model is valid where the two differ by at most LINEAR_TOL and every
corner's forward kinematics succeeded.

This module is the readable reference, vectorised with numpy; the compiled
kernel of the sweeps is :mod:`workspace.robots._kernel_fk`, and the tests hold the
two against each other.
"""

from __future__ import annotations

import itertools
from typing import NamedTuple

import numpy as np

from ..errors import ParameterError
from ..units import to_degrees
from . import _kernel_fk
from .architecture import ARCHITECTURES, full_poses
from .geometry import SERIAL_TOL, as_poses
from .kinematics import inverse_jacobian_numpy, inverse_kinematics

#: Newton stops when the step is below this (relative to the size of the robot's reach, in mm and rad).
FK_TOL = 1e-11
#: Newton steps before forward kinematics is said to fail.
FK_STEPS = 30
#: A Newton step that leaves the reach is halved up to this many times.
FK_HALVINGS = 10
#: The linear model is valid where the forward-kinematics error is within this of the first-order one.
LINEAR_TOL = 0.10


class ForwardResult(NamedTuple):
    """What :func:`forward_kinematics` returns, each with the batch shape (...)."""

    pose: np.ndarray  # (..., 4) [mm, rad]; NaN where it failed
    converged: np.ndarray  # (...) bool
    steps: np.ndarray  # (...) int, Newton steps taken


def _wrap(d):
    """An angle difference brought into (-pi, pi]."""
    return (d + np.pi) % (2 * np.pi) - np.pi


def forward_kinematics(robot, theta, guess) -> ForwardResult:
    """The platform pose whose actuated angles are ``theta``, by Newton from ``guess``.

    Parameters
    ----------
    robot : Robot with 4 chains (a redundant robot's angles are over-determined)
    theta : array_like, shape (..., 4) [rad]
    guess : array_like, shape (..., 4): x, y, z [mm], alpha [rad], a pose near the answer (the
        nominal pose of an error study); the answer is the pose of the same assembly mode

    Returns
    -------
    ForwardResult
    """
    from .robot import Robot

    Robot.check(robot)
    if robot.m != 4:
        raise ParameterError("robot", f"forward kinematics needs 4 chains (one per coordinate), got {robot.m}")
    X = np.array(as_poses(guess), dtype=float)
    X0 = X.reshape(-1, 4).copy()
    T = np.asarray(theta, dtype=float)
    if T.shape != X.shape:
        raise ParameterError("theta", f"expected the shape of `guess` {X.shape}, got {T.shape}")
    batch = X.shape[:-1]
    X, T = X.reshape(-1, 4).copy(), T.reshape(-1, 4)
    scale = robot.upper_arm + robot.forearm
    with np.errstate(invalid="ignore"):  # an unreachable start has a NaN K: it fails, below
        det0 = np.linalg.det(_K(robot, X))
    active = np.isfinite(det0) & np.isfinite(T).all(-1)
    converged = np.zeros(len(X), dtype=bool)
    steps = np.zeros(len(X), dtype=int)
    for _ in range(FK_STEPS):
        if not active.any():
            break
        Xa = X[active]
        K = _K(robot, Xa)
        th = inverse_kinematics(robot, Xa)
        ok = np.isfinite(th).all(-1) & np.isfinite(K).all((-2, -1))
        res = _wrap(th - T[active])
        with np.errstate(all="ignore"):
            dX = np.linalg.solve(np.where(ok[:, None, None], K, np.eye(4)), np.where(ok[:, None], res, 0.0)[..., None])[
                ..., 0
            ]
        idx = np.flatnonzero(active)
        good = ok & np.isfinite(dX).all(-1)
        # a step that leaves the reach is halved (near the reach boundary a full Newton step may overshoot)
        for _ in range(FK_HALVINGS):
            out = good & ~np.isfinite(inverse_kinematics(robot, Xa - dX)).all(-1)
            if not out.any():
                break
            dX[out] *= 0.5
        X[idx[good]] -= dX[good]
        steps[idx] += 1
        size = np.abs(dX[:, :3]).max(-1) / scale + np.abs(dX[:, 3])
        done = good & (size < FK_TOL)
        converged[idx[done]] = True
        active[idx[done | ~good]] = False
    # the same assembly mode: no parallel singularity crossed on the way (det K keeps its sign)
    with np.errstate(invalid="ignore"):
        det1 = np.linalg.det(
            np.where(converged[:, None, None], _K(robot, np.where(converged[:, None], X, X0)), np.eye(4))
        )
    converged &= np.sign(det1) == np.sign(det0)
    X[~converged] = np.nan
    return ForwardResult(X.reshape(batch + (4,)), converged.reshape(batch), steps.reshape(batch))


def _K(robot, X):
    return inverse_jacobian_numpy(robot, X)


class NonlinearErrors(NamedTuple):
    """The tool's worst errors over the corners of the actuator-error box, by forward kinematics (shape (...))."""

    position_error_mm: np.ndarray  # largest ||p(corner) - p0|| [mm]
    orientation_error_deg: np.ndarray  # largest |alpha(corner) - alpha0| [deg]
    linear_position_error_mm: np.ndarray  # the first-order ones beside them (the corners' images by J)
    linear_orientation_error_deg: np.ndarray
    linear_model_valid: np.ndarray  # bool: within LINEAR_TOL of the first-order, every corner solved
    solved: np.ndarray  # bool: forward kinematics succeeded at every corner


def corners(m: int) -> np.ndarray:
    """The 2^m sign patterns s of the actuator-error box's corners, shape (2^m, m)."""
    return np.array(list(itertools.product((-1.0, 1.0), repeat=m)))


def nonlinear_errors(robot, poses) -> NonlinearErrors:
    """The tool's worst errors with every joint at a corner of its error box, exactly and to first order.

    The compiled kernel (:mod:`workspace.robots._kernel_fk`) when numba is there, else
    :func:`nonlinear_errors_numpy`; the same numbers (the tests).

    Parameters
    ----------
    robot : Robot with 4 chains (its ``actuator_error`` [rad])
    poses : array_like, shape (..., 4): x, y, z [mm] (z down), alpha [rad]

    Returns
    -------
    NonlinearErrors
        NaN (and not valid) where the pose is unreachable or singular.
    """
    from .robot import Robot

    Robot.check(robot, supported=ARCHITECTURES)
    if robot.architecture == "delta3":
        return _delta3_errors(robot, full_poses(robot, poses))
    if robot.m != 4:
        raise ParameterError("robot", f"the corners' forward kinematics needs 4 chains, got {robot.m}")
    X = as_poses(poses)
    if not _kernel_fk.HAVE_NUMBA:
        return nonlinear_errors_numpy(robot, X)
    c = _kernel_fk.run_fk_corners(robot, X, FK_TOL, FK_STEPS, LINEAR_TOL, SERIAL_TOL)
    return NonlinearErrors(
        c.position, to_degrees(c.orientation), c.linear_position, to_degrees(c.linear_orientation), c.valid, c.solved
    )


def _delta3_errors(robot, X) -> NonlinearErrors:
    """A delta3's corners by its closed-form forward kinematics (compiled, :mod:`workspace.robots._kernel_fk3`;
    without numba :func:`workspace.robots.delta3.corner_errors`, the reference); its platform does not turn, so
    the orientation errors are NaN (the callers leave them out)."""
    from . import _kernel_fk3, delta3

    if _kernel_fk3.HAVE_NUMBA:
        c = _kernel_fk3.run_corners(robot, np.asarray(X[..., :3], dtype=float), robot.actuator_error, SERIAL_TOL)
    else:
        g = delta3.Delta3Geometry(
            robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm, robot.base_angles,
            elbow=robot.elbow,
        )  # fmt: skip
        c = delta3.corner_errors(g, X[..., :3], robot.actuator_error)
    with np.errstate(invalid="ignore"):
        valid = c.solved & (
            np.abs(c.position_error_mm - c.linear_position_error_mm) <= LINEAR_TOL * c.linear_position_error_mm
        )
    nan = np.full(c.solved.shape, np.nan)
    return NonlinearErrors(c.position_error_mm, nan, c.linear_position_error_mm, nan, valid, c.solved)


def nonlinear_errors_numpy(robot, poses) -> NonlinearErrors:
    """:func:`nonlinear_errors` in numpy, Newton on the reference IK (the readable reference); the same
    parameters (robot, poses (..., 4) [mm, rad]) and the same NonlinearErrors."""
    X0 = as_poses(poses)
    batch = X0.shape[:-1]
    X0 = X0.reshape(-1, 4)
    e = np.asarray(robot.actuator_error)
    theta0 = inverse_kinematics(robot, X0)
    K0 = _K(robot, X0)
    S = corners(robot.m)
    pos = np.full(len(X0), -np.inf)
    ori = np.full(len(X0), -np.inf)
    lin_pos = np.full(len(X0), -np.inf)
    lin_ori = np.full(len(X0), -np.inf)
    solved = np.isfinite(theta0).all(-1) & np.isfinite(K0).all((-2, -1))
    with np.errstate(all="ignore"):
        J0 = np.linalg.inv(np.where(solved[:, None, None], K0, np.eye(4)))
    for s in S:
        d_theta = e * s
        first = np.einsum("kij,j->ki", J0, d_theta)  # the corner's image to first order: the start of Newton
        fk = forward_kinematics(robot, theta0 + d_theta, np.where(solved[:, None], X0 + first, X0))
        solved &= fk.converged
        dx = fk.pose - X0
        pos = np.fmax(pos, np.linalg.norm(dx[:, :3], axis=-1))
        ori = np.fmax(ori, np.abs(_wrap(dx[:, 3])))
        lin_pos = np.fmax(lin_pos, np.linalg.norm(first[:, :3], axis=-1))
        lin_ori = np.fmax(lin_ori, np.abs(first[:, 3]))
    reach = np.isfinite(theta0).all(-1) & np.isfinite(K0).all((-2, -1))
    pos, ori, lin_pos, lin_ori = (np.where(reach, v, np.nan) for v in (pos, ori, lin_pos, lin_ori))
    pos, ori = np.where(solved, pos, np.nan), np.where(solved, ori, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        valid = (
            solved & (np.abs(pos - lin_pos) <= LINEAR_TOL * lin_pos) & (np.abs(ori - lin_ori) <= LINEAR_TOL * lin_ori)
        )
    out = (pos, to_degrees(ori), lin_pos, to_degrees(lin_ori), valid, solved)
    return NonlinearErrors(*(v.reshape(batch) for v in out))
