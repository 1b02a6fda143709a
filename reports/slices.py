"""z-slices: every index on an x-y grid at exactly the z asked for (not the nearest 3-D plane)."""

from __future__ import annotations

import numpy as np

from workspace.evaluate import INDEX_NAMES
from workspace.grid import Grid


def compute_slice(robot, z: float, alpha: float, step: float, bounds_xy) -> dict:
    """Masks and indices at height ``z`` [mm] and rotation ``alpha`` [rad].

    Parameters
    ----------
    bounds_xy : ((x0, x1), (y0, y1)) [mm]
    step : x-y grid step [mm] (grid points are multiples of it)

    Returns
    -------
    dict
        ``x``, ``y`` (coordinates, mm), ``z``, ``alpha``; masks ``theoretical``
        and ``collision_free`` (ny, nx); every index of INDEX_NAMES on the
        theoretical points (ny, nx), NaN elsewhere.
    """
    # an x-y grid of multiples of the step (its one z plane is a placeholder) ...
    g = Grid.from_bounds(step, bounds_xy[0], bounds_xy[1], (step, step), [alpha])
    P = g.poses(g.chunks(10**12)[0])[0]
    # ... at exactly the z asked for
    P[..., 2] = z
    st = robot.classify(P)
    reach = st["reachable"]
    ind = robot.indices(P[reach])
    theo = np.zeros_like(reach)
    theo[reach] = ~ind["parallel_singular"]
    out = {
        "x": g.x,
        "y": g.y,
        "z": float(z),
        "alpha": float(alpha),
        "theoretical": theo,
        "collision_free": st["collision_free"] & theo,
    }
    for name in INDEX_NAMES:
        arr = np.full(reach.shape, np.nan)
        arr[reach] = np.where(ind["parallel_singular"], np.nan, ind[name])
        out[name] = arr
    return out
