"""The errors of a usable cylinder checked by forward kinematics, point by point (docs/model.md 14).

A search without error bounds never needs forward kinematics to decide which
points are usable; the errors the datasheet prints for its cylinder are then
checked here, at the cylinder's own points and every rotation verified.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..robots.forward import nonlinear_errors
from ..runs.executor import run
from ..runs.grid import Grid, pose_pieces
from ..units import from_degrees


def cylinder_cells(cyl, grid) -> np.ndarray:
    """The grid points inside a cylinder.

    Parameters
    ----------
    cyl : UsableCylinder (found)
    grid : Grid through the cylinder's points (its step)

    Returns
    -------
    ndarray, shape (n, 3): the points (x, y, z) [mm]
    """
    s = grid.step
    r2 = round((cyl.diameter_mm / 2 / s) ** 2)
    Z, Y, X = np.meshgrid(grid.z, grid.y, grid.x, indexing="ij")
    cx, cy = cyl.center_mm
    inside = (
        (np.rint((X - cx) / s) ** 2 + np.rint((Y - cy) / s) ** 2 <= r2) & (Z >= cyl.z_top_mm) & (Z <= cyl.z_bottom_mm)
    )
    return np.column_stack([X[inside], Y[inside], Z[inside]])


def checked_errors(cyl, robot, angles_deg, workers=1, client=None, pool=None, quiet=False):
    """The cylinder with its worst and mean position errors by forward kinematics at every rotation given.

    The larger of the first-order and the exact error at each point and rotation;
    inf (beyond the linear model) where some corner of a point's error box has no pose.

    Parameters
    ----------
    cyl : UsableCylinder (found), its errors from a search without error bounds
    robot : Robot (4 chains: forward kinematics is that of the 3T1R platform)
    angles_deg : every rotation the range was verified at [deg]
    workers, client, pool : where the poses are evaluated (:func:`workspace.runs.executor.run`)
    quiet : no progress bar

    Returns
    -------
    UsableCylinder with ``worst_position_error_mm`` and ``mean_position_error_mm`` [mm] checked
    """
    pts = cylinder_cells(cyl, _grid_of(cyl))
    pieces = pose_pieces(pts, from_degrees(angles_deg))
    worst, total = [0.0], [0.0]

    def sink(k, nl):
        err = np.where(nl.solved, np.maximum(nl.linear_position_error_mm, nl.position_error_mm), np.inf)
        worst[0] = max(worst[0], float(err.max()))
        total[0] += float(err.sum())
        if worst[0] == np.inf:
            raise _Beyond  # the worst and the mean are beyond the linear model: no need to look further

    try:
        run(
            functools.partial(nonlinear_errors, robot),
            pieces,
            sink,
            workers=workers,
            client=client,
            pool=pool,
            quiet=quiet,
        )
    except _Beyond:
        return dataclasses.replace(cyl, worst_position_error_mm=np.inf, mean_position_error_mm=np.inf)
    return dataclasses.replace(
        cyl, worst_position_error_mm=worst[0], mean_position_error_mm=total[0] / sum(len(p) for p in pieces)
    )


class _Beyond(Exception):
    """Raised by a sink to stop a run: some point's error box folds, and the answer is known."""


def _grid_of(cyl):
    """A grid of the cylinder's step through its own points (the multiples of the step around it)."""
    s = cyl.step_mm
    r = cyl.diameter_mm / 2 + s
    cx, cy = cyl.center_mm
    return Grid.from_bounds(s, (cx - r, cx + r), (cy - r, cy + r), (cyl.z_top_mm, cyl.z_bottom_mm), [0.0])
