"""Where the first-order error model holds: the share of the workspace where forward kinematics says otherwise.

Every error of the indices is the first-order image of the actuator-error box;
the sweeps also compute the exact one at the box's corners by forward
kinematics (:mod:`workspace.robots.forward`).  :func:`linear_model_table` counts, per
rotation, the collision-free, regular poses where the two differ by more than
1% and by more than 10% (where the linear model is not valid), and those where
some corner has no pose in the robot's assembly mode (the error box reaches a
singularity: no error can be stated).
"""

from __future__ import annotations

import numpy as np

from ..filters.evaluate import LINEAR_CODES, LINEAR_MODEL
from ..units import to_degrees

#: The variables of a chunk's results :func:`linear_model_table` reads.
NEEDED = (
    "position_error_mm",
    "orientation_error_deg",
    "nonlinear_position_error_mm",
    "nonlinear_orientation_error_deg",
    LINEAR_MODEL,
)
#: The relative differences the table counts beyond (the second is the linear model's validity, LINEAR_TOL).
SHARES = (0.01, 0.10)


def relative_difference(res: dict) -> np.ndarray:
    """The larger of |exact - first-order| / first-order over the position and orientation errors (NaN: not checked).

    Parameters
    ----------
    res : results of :func:`~workspace.filters.evaluate.evaluate_poses` (any shape)

    Returns
    -------
    ndarray of float64, the shape of the results
    """
    out = np.zeros(np.shape(res[LINEAR_MODEL]))
    with np.errstate(invalid="ignore", divide="ignore"):
        for first, exact in (
            ("position_error_mm", "nonlinear_position_error_mm"),
            ("orientation_error_deg", "nonlinear_orientation_error_deg"),
        ):
            if first not in res:  # a platform that does not turn has no orientation error
                continue
            lin = np.asarray(res[first], dtype=np.float64)
            nl = np.asarray(res[exact], dtype=np.float64)
            out = np.fmax(out, np.abs(nl - lin) / lin)
    return np.where(res[LINEAR_MODEL] >= LINEAR_CODES["off by more than 10%"], out, np.nan)


def linear_model_table(grid, load, names=NEEDED) -> list[dict]:
    """Per rotation of ``grid``: how far the first-order errors are from forward kinematics' on its poses.

    Parameters
    ----------
    grid : Grid of a sweep run with forward kinematics everywhere (``nonlinear="all"``)
    load : callable(chunk index, name) -> the chunk's variable (e.g. ``ChunkStore.load_one``)
    names : the variables of NEEDED the sweep's robot has (``own_names(robot, NEEDED)``: a delta3 has no
        orientation errors)

    Returns
    -------
    list of dict, one per rotation: ``alpha_deg``; ``checked`` (collision-free, regular poses checked by
    forward kinematics); ``off_1pct`` and ``off_10pct`` (shares of them whose errors differ by more than 1%,
    10%: the second is where the linear model is not valid); ``no_pose`` (share where some corner of the
    error box has no pose); ``largest_difference`` (the largest relative difference where every corner has a
    pose, NaN if none was checked)
    """
    counts = np.zeros((len(grid.alpha), 4))
    largest = np.full(len(grid.alpha), np.nan)
    for i, (ia, _, _) in enumerate(grid.chunks()):
        res = {name: load(i, name) for name in names}
        code = res[LINEAR_MODEL]
        rel = relative_difference(res)
        checked = code >= LINEAR_CODES["no pose at a corner"]
        off = code == LINEAR_CODES["off by more than 10%"]
        valid = code == LINEAR_CODES["valid"]
        none = code == LINEAR_CODES["no pose at a corner"]
        counts[ia] += [checked.sum(), off.sum() + (rel[valid] > SHARES[0]).sum(), off.sum(), none.sum()]
        if np.isfinite(rel).any():
            largest[ia] = np.fmax(largest[ia], np.nanmax(rel))
    rows = []
    for a, (n, one, ten, none), big in zip(to_degrees(np.asarray(grid.alpha)), counts, largest):
        shares = [float(k / n) if n else float("nan") for k in (one, ten, none)]
        row = {"alpha_deg": float(np.round(a, 9)), "checked": int(n)}
        row.update(zip(("off_1pct", "off_10pct", "no_pose"), shares))
        rows.append({**row, "largest_difference": float(big)})
    return rows
