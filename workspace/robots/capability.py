"""What the robot's drives guarantee at a pose: the tool's speeds and forces in every direction and along each
axis (docs/model.md, section 18), from K and the bounds of :mod:`workspace.robots.drives`."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sensitivity.capability import capability

from ..errors import ParameterError
from ..units import from_newton_metres, to_degrees, to_m_per_s, to_newton_metres
from .architecture import ARCHITECTURES, architecture, full_poses, own_columns
from .kinematics import inverse_jacobian

METHODS = ("closed", "convex")

#: The figures of :class:`ToolCapability`, in the order of its fields (a platform that does not turn has no
#: rotation ones: absent, not null).
KEYS = (
    "tool_speed_m_s",
    "speed_axes_m_s",
    "tool_force_N",
    "force_axes_N",
    "tool_rotation_speed_deg_s",
    "tool_torque_Nm",
)
ROTATION_KEYS = ("tool_rotation_speed_deg_s", "tool_torque_Nm")


class ToolCapability(NamedTuple):
    """At each pose (shape (...)), with the other coordinates held still and every joint within its bounds.

    NaN where the pose is unreachable or serially singular (no K); at a parallel singularity the force in every
    direction is 0 and those along and about each axis the statics' LPs (docs/model.md 18).
    """

    tool_speed_m_s: np.ndarray  # the largest tool speed reached in every direction
    speed_axes_m_s: np.ndarray  # (..., 3) along x, y, z
    tool_force_N: np.ndarray  # the largest force (no moment) held in every direction
    force_axes_N: np.ndarray  # (..., 3) along x, y, z
    tool_rotation_speed_deg_s: np.ndarray | None  # about z (None: a platform that does not turn)
    tool_torque_Nm: np.ndarray | None  # about z, no force (None likewise)
    certified: np.ndarray  # bool: the convex programs passed their certificates (the closed forms: but for the
    # statics' LPs of a singular pose)

    def to_dict(self) -> dict:
        """The figures that exist for the robot, by name (no rotation keys for a platform that does not turn)."""
        return {k: getattr(self, k) for k in KEYS if getattr(self, k) is not None}


#: The capability figures a sweep keeps per pose (every direction; the axes' are ``pose``'s), in KEYS' units.
POSE_KEYS = ("tool_speed_m_s", "tool_force_N", "tool_rotation_speed_deg_s", "tool_torque_Nm")


def capability_of_K(robot, K, method: str = "closed") -> dict:
    """:data:`POSE_KEYS` (those the robot has: no rotation ones for a delta3) at poses whose K (N, m, n) is known,
    and ``certified`` (bool: every convex block passed; NaN figures where not).

    The pipeline's form of :func:`robot_capability`, whose kernel already built K.
    """
    cap = _of_K(robot, K, method)
    out = {k: v for k, v in cap.to_dict().items() if k in POSE_KEYS}
    out["certified"] = cap.certified
    return out


def robot_capability(robot, poses, method: str = "closed") -> ToolCapability:
    """The tool's speed and force capability at the poses (docs/model.md, section 18).

    Parameters
    ----------
    robot : Robot (its ``drives``: each joint's largest speed [rad/s] and torque [N m])
    poses : array_like, shape (..., n): the robot's ``dofs`` (x, y, z [mm], alpha [rad]; a delta3 x, y, z)
    method : {"closed", "convex"}: the closed forms, or the LPs and SOCPs solved with Clarabel

    Returns
    -------
    ToolCapability
    """
    from .robot import Robot  # (the robot module does not import this one)

    Robot.check(robot, supported=tuple(ARCHITECTURES))
    _check_method(method)
    X = full_poses(robot, poses)
    return _of_K(robot, own_columns(robot, inverse_jacobian(robot, X)), method)


def _check_method(method) -> None:
    if method not in METHODS:
        raise ParameterError("method", f"expected one of {METHODS}, got {method!r}")


def _of_K(robot, K, method) -> ToolCapability:
    """The capability of K (..., m, n) with the robot's drives, in the user's units (the one conversion)."""
    _check_method(method)
    arch = architecture(robot.architecture)
    drives = robot.drives
    cap = capability(
        K, arch.rotation, arch.translation, drives.max_speed, from_newton_metres(drives.max_torque), method=method
    )
    turns = bool(arch.rotation)
    return ToolCapability(
        tool_speed_m_s=to_m_per_s(cap.speed),
        speed_axes_m_s=to_m_per_s(cap.speed_axes),
        tool_force_N=cap.force,
        force_axes_N=cap.force_axes,
        tool_rotation_speed_deg_s=to_degrees(cap.rotation_speed[..., 0]) if turns else None,
        tool_torque_Nm=to_newton_metres(cap.torque[..., 0]) if turns else None,
        certified=cap.certified,
    )
