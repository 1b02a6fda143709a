"""The workspace filters of MODEL.md, in order: reach, limits, link collisions, conveyor."""

from __future__ import annotations

import numpy as np

from . import _kernels
from .collision import conveyor_collision, link_collision
from .kinematics import as_poses, jacobians
from .limits import within_limits

#: The masks, in the order the kernel writes them.
MASKS = ("reachable", "within_limits", "link_collision", "conveyor_collision", "collision_free")
COLLISION_METHODS = ("exact", "paper")


def _check_method(collision_method):
    if collision_method not in COLLISION_METHODS:
        raise ValueError(f"`collision_method` must be one of {COLLISION_METHODS}; got {collision_method!r}")


def classify(robot, poses, collision_method: str = "exact") -> dict:
    """Which poses the platform can take, and why not.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (..., 4)
        x, y, z [mm] (z down), alpha [rad].
    collision_method : {"exact", "paper"}
        Exact segment-segment distance (default) or the paper's projection test.

    Returns
    -------
    dict of bool ndarray, shape (...)
        ``reachable``: every chain reaches and none is serially singular;
        ``within_limits``: reachable and inside every joint limit;
        ``link_collision``: reachable and two links of different chains touch;
        ``conveyor_collision``: reachable and a link, the platform or the tool
        enters the conveyor; ``collision_free``: within limits, no collision.
        (Parallel singularities need K; the grid sweep removes them.)
    """
    _check_method(collision_method)
    X = as_poses(poses)
    if not _kernels.HAVE_NUMBA:  # pragma: no cover
        return classify_numpy(robot, X, collision_method)
    out = _kernels.run_classify(robot, X, paper=collision_method == "paper")
    return {name: out[..., k] for k, name in enumerate(MASKS)}


def classify_numpy(robot, poses, collision_method: str = "exact") -> dict:
    """:func:`classify` in plain numpy, from the reference modules (for the tests)."""
    _check_method(collision_method)
    X = as_poses(poses)
    jac = jacobians(robot, X)
    reach = jac["reachable"] & ~jac["serial_singular"]
    B = np.where(reach[..., None, None], jac["B"], 0.0)
    C = np.where(reach[..., None, None], jac["C"], 0.0)
    theta = np.where(reach[..., None], jac["theta"], 0.0)
    limits = reach & within_limits(robot, theta, B, C)
    link = reach & link_collision(robot, B, C, method=collision_method)
    conv = reach & conveyor_collision(robot, X, B, C)
    return {
        "reachable": reach,
        "within_limits": limits,
        "link_collision": link,
        "conveyor_collision": conv,
        "collision_free": limits & ~link & ~conv,
    }
