"""One chunk of a grid, through the whole pipeline: reach, limit, collide, K, indices.

The only place that knows the order of the filters.  A pure function of
(robot, grid, chunk, method), so any executor can run it anywhere.
"""

from __future__ import annotations

import numpy as np

from sensitivity import SIGMA_KEYS

from .classify import classify
from .indices import robot_indices

#: Every index stored per pose (float32 in the dataset); NaN off the collision-free workspace.
INDEX_NAMES = (*SIGMA_KEYS, "manipulability", "dexterity", "kappa", "kappa_unscaled")
#: The masks stored per pose.
MASK_NAMES = (
    "reachable",
    "singular",
    "theoretical",
    "within_limits",
    "link_collision",
    "conveyor_collision",
    "collision_free",
)


def evaluate_chunk(robot, grid, chunk, collision_method: str = "exact") -> dict:
    """Masks and indices of one chunk of the grid.

    Returns
    -------
    dict name -> ndarray, shape (nz, ny, nx)
        The masks of MASK_NAMES (bool): ``theoretical`` = reachable and not
        singular (serial or parallel), ``within_limits`` and the rest are
        restricted to the theoretical workspace, ``collision_free`` = within
        limits and no link or conveyor collision.  The indices of INDEX_NAMES
        (float32) on the collision-free poses, NaN elsewhere.
    """
    poses = grid.poses(chunk)
    st = classify(robot, poses, collision_method=collision_method)
    reach = st["reachable"]
    ind = robot_indices(robot, poses[reach])
    parallel = np.zeros_like(reach)
    parallel[reach] = ind["parallel_singular"]
    theoretical = reach & ~parallel
    out = {
        "reachable": reach,
        "singular": parallel,
        "theoretical": theoretical,
        "within_limits": st["within_limits"] & theoretical,
        "link_collision": st["link_collision"] & theoretical,
        "conveyor_collision": st["conveyor_collision"] & theoretical,
        "collision_free": st["collision_free"] & theoretical,
    }
    free_in_reach = out["collision_free"][reach]
    for name in INDEX_NAMES:
        arr = np.full(reach.shape, np.nan, dtype=np.float32)
        arr[reach] = np.where(free_in_reach, ind[name], np.nan)
        out[name] = arr
    return out
