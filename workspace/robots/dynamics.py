"""The inverse dynamics of a delta robot: the joint torques of a platform motion (docs/model.md, section 19).

The delta robots' standard model: each upper arm a rigid body turning about its actuated axis (its inertia
and the rotor's referred to the joint), each forearm's mass split in two halves, at the elbow B_i and at the
platform's joint C_i, the platform (and its payload, a point mass at the tool tip) a rigid body that translates
and, on a 4-RUU robot, turns about the vertical.  Gravity along +z (z points down).  By virtual power,

    tau = I_eff thetaddot - (m_arm l_c + m_e a) g cos(theta) + K^-T f,

where ``f`` is the platform's generalised force (its inertia less gravity, the forearm halves at C_i with it)
and ``thetadot = K xdot``.  Computed in SI (m, kg, s) from the model's mm at the one place below.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sensitivity._validate import real_array

from ..errors import ParameterError, PoseError
from ..units import MM_PER_M
from .architecture import ARCHITECTURES, architecture, full_poses
from .geometry import chain_axes
from .indices import parallel_singular
from .kinematics import inverse_kinematics

#: Standard gravity [m/s^2], along +z (down).
GRAVITY = 9.80665
#: The payloads a caller may give [kg].
PAYLOAD_RANGE_KG = (0.0, 1e3)


class Torques(NamedTuple):
    """The motion of the joints and the torques that drive it, shape (..., m) each; NaN where no K exists."""

    tau: np.ndarray  # [N m] the torque each actuator applies to its arm
    theta: np.ndarray  # [rad]
    theta_dot: np.ndarray  # [rad/s]
    theta_ddot: np.ndarray  # [rad/s^2]


def check_payload(payload_kg) -> float:
    """A payload [kg] in PAYLOAD_RANGE_KG, as float (before any work)."""
    lo, hi = PAYLOAD_RANGE_KG
    if isinstance(payload_kg, bool) or not isinstance(payload_kg, (int, float, np.floating, np.integer)):
        raise ParameterError("payload_kg", f"expected a number of kg in [{lo:g}, {hi:g}], got {payload_kg!r}")
    v = float(payload_kg)
    if not lo <= v <= hi:
        raise ParameterError("payload_kg", f"expected a number of kg in [{lo:g}, {hi:g}], got {payload_kg!r}")
    return v


def check_dynamics_robot(robot) -> None:
    """A robot whose torques are unique: one actuator per platform coordinate (else ParameterError)."""
    from .robot import Robot  # (the robot module does not import this one)

    Robot.check(robot, supported=tuple(ARCHITECTURES))
    if robot.redundant:
        raise ParameterError(
            "robot",
            f"a redundant robot ({robot.m} actuators for {len(robot.dofs)} platform coordinates) has no unique "
            "torques: its actuators can load each other; the dynamics take one actuator per coordinate",
        )


def _motion(name, value, shape) -> np.ndarray:
    arr = real_array(value, name, error=PoseError)
    if arr.shape != shape:
        raise ParameterError(name, f"expected shape {shape} (the poses' shape), got {arr.shape}")
    return arr


def inverse_dynamics(robot, poses, velocities, accelerations, payload_kg: float = 0.0) -> Torques:
    """The joint torques that move the platform through the given poses at the given velocities and accelerations.

    Parameters
    ----------
    robot : Robot, not redundant (its ``masses`` and ``drives.rotor_inertia``)
    poses : array_like, shape (..., n): the robot's ``dofs``: x, y, z [mm], alpha [rad] (a delta3 x, y, z)
    velocities : array_like, shape (..., n) [mm/s, rad/s]
    accelerations : array_like, shape (..., n) [mm/s^2, rad/s^2]
    payload_kg : float [kg], a point mass at the tool tip

    Returns
    -------
    Torques
    """
    payload, X, (V, Acc) = _prepared(robot, poses, payload_kg, velocities=velocities, accelerations=accelerations)
    return _torques(robot, X, V, Acc, payload)


def _prepared(robot, poses, payload_kg, **motions) -> tuple:
    """Every argument checked: (payload [kg], the general poses (..., 4), each motion as general (..., 4))."""
    check_dynamics_robot(robot)
    payload = check_payload(payload_kg)
    X = full_poses(robot, poses)
    shape = np.asarray(poses, dtype=float).shape
    return payload, X, [_full(_motion(name, v, shape)) for name, v in motions.items()]


def _full(motion) -> np.ndarray:
    if motion.shape[-1] == 4:
        return motion
    return np.concatenate([motion, np.zeros(motion.shape[:-1] + (1,))], axis=-1)


def _dot(a, b):
    return np.einsum("...k,...k->...", a, b)


def _torques(robot, X, V, Acc, payload: float) -> Torques:
    """The model above on general poses X, velocities V and accelerations Acc (..., 4) in mm and rad."""
    m_arm, m_e, m_p = robot.masses.upper_arm, robot.masses.forearm / 2.0, robot.masses.platform
    l_c, I_arm = robot.masses.arm(robot.upper_arm)
    I_p = robot.masses.platform_about_z(robot.platform_radius) if robot.turns else 0.0
    theta = inverse_kinematics(robot, X)  # (..., m), NaN where unreachable
    # the one conversion: mm -> m (angles stay in rad)
    scale = np.array([1.0 / MM_PER_M] * 3 + [1.0])
    X, V, Acc = X * scale, V * scale, Acc * scale
    a, r = robot.upper_arm / MM_PER_M, robot.platform_radius / MM_PER_M
    u, _, A = chain_axes(robot)
    A = A / MM_PER_M
    ez = np.array([0.0, 0.0, 1.0])
    ang = np.asarray(robot.base_angles) + np.asarray(robot.platform_offsets) + X[..., 3:4]
    c = r * np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=-1)  # (..., m, 3)
    ez_c = np.stack([-c[..., 1], c[..., 0], np.zeros_like(c[..., 0])], axis=-1)
    ct, st = np.cos(theta)[..., None], np.sin(theta)[..., None]
    B = A + a * (ct * u + st * ez)
    B_t = a * (-st * u + ct * ez)
    B_tt = -a * (ct * u + st * ez)
    d = X[..., None, :3] + c - B  # the forearms, |d| = b
    alpha_d, alpha_dd = V[..., 3:4, None], Acc[..., 3:4, None]
    C_d = V[..., None, :3] + alpha_d * ez_c
    C_dd = Acc[..., None, :3] + alpha_dd * ez_c - alpha_d**2 * c
    den = _dot(d, B_t)  # J_theta: 0 at a serial singularity
    with np.errstate(invalid="ignore", divide="ignore"):
        th_d = _dot(d, C_d) / den
        d_d = C_d - B_t * th_d[..., None]
        th_dd = (_dot(d_d, d_d) + _dot(d, C_dd) - _dot(d, B_tt) * th_d**2) / den
        K = np.concatenate([d, _dot(d, ez_c)[..., None]], axis=-1) / den[..., None]  # (..., m, 4) in SI
    cols = list(architecture(robot.architecture).columns)
    K = K[..., cols]
    # the platform's generalised force: its own mass and the payload at P (both on the axis), the forearms'
    # halves at C_i, less gravity; about z its inertia and the halves' moments
    g = GRAVITY * ez
    f_p = (m_p + payload) * (Acc[..., :3] - g) + m_e * (C_dd - g).sum(axis=-2)
    f_a = I_p * Acc[..., 3] + m_e * _dot(ez_c, C_dd).sum(axis=-1)
    f = np.concatenate([f_p, f_a[..., None]], axis=-1)[..., cols]
    # K per mm where its columns are the platform's position (the unit of the indices' singular test)
    tau_p = _solve_transposed(robot, K, f, np.where(np.asarray(cols) < 3, 1.0 / MM_PER_M, 1.0))
    I_eff = I_arm + np.asarray(robot.drives.rotor_inertia) + m_e * a * a
    tau_arm = I_eff * th_dd - (m_arm * l_c + m_e * a) * GRAVITY * np.cos(theta)
    return Torques(tau=tau_arm + tau_p, theta=theta, theta_dot=th_d, theta_ddot=th_dd)


def _solve_transposed(robot, K, f, to_mm) -> np.ndarray:
    """tau with K^T tau = f at each pose (NaN where K is missing or singular); K in SI, ``to_mm`` its columns'
    factors to the indices' units.

    Singular as the indices say it (:func:`~workspace.robots.indices.parallel_singular`, their own test): a
    column that is zero but for rounding (no platform offsets: no hold on the rotation) is singular there too.
    """
    out = np.full(K.shape[:-1], np.nan)
    ok = np.isfinite(K).all(axis=(-2, -1)) & np.isfinite(f).all(axis=-1)
    if ok.any():
        good = ~parallel_singular(robot, K[ok] * to_mm)
        sol = np.full(K[ok].shape[:-1], np.nan)
        if good.any():
            Kt = np.swapaxes(K[ok][good], -1, -2)
            sol[good] = np.linalg.solve(Kt, f[ok][good][..., None])[..., 0]
        out[ok] = sol
    return out


class PathTorques(NamedTuple):
    """A path's dynamics as toppra takes them: ``tau = a sddot + b sdot^2 + c``, ``thetadot = theta_s sdot``.

    Each (N, m) at the path's N points; s is the path's own parameter (its unit: the caller's).
    """

    a: np.ndarray  # [N m / (unit/s^2)]
    b: np.ndarray  # [N m / (unit/s)^2]
    c: np.ndarray  # [N m]: the torques at rest (gravity)
    theta_s: np.ndarray  # [rad / unit]


def path_torques(robot, X, X_s, X_ss, payload_kg: float = 0.0) -> PathTorques:
    """The torques along a path X(s) in toppra's form (docs/model.md 19).

    Parameters
    ----------
    robot : Robot, not redundant
    X, X_s, X_ss : ndarray (N, n): the path's poses and their first and second derivatives in s
        (the robot's ``dofs``; mm and rad per unit of s)
    payload_kg : float

    Returns
    -------
    PathTorques

    Notes
    -----
    The torques are linear in the acceleration and quadratic in the velocity, so with
    ``xdot = X_s sdot`` and ``xddot = X_s sddot + X_ss sdot^2`` the three coefficients are three
    evaluations: ``c = tau(X, 0, 0)``, ``a = tau(X, 0, X_s) - c``, ``b = tau(X, X_s, X_ss) - c``.
    """
    payload, Xf, (Xs, Xss) = _prepared(robot, X, payload_kg, X_s=X_s, X_ss=X_ss)
    zero = np.zeros_like(Xf)
    # the three evaluations at once: (3, N, 4)
    run = _torques(robot, np.stack([Xf] * 3), np.stack([zero, zero, Xs]), np.stack([zero, Xs, Xss]), payload)
    c = run.tau[0]
    return PathTorques(a=run.tau[1] - c, b=run.tau[2] - c, c=c, theta_s=run.theta_dot[2])
