"""What the drives guarantee inside a usable cylinder: the least tool speed and force in every direction over its
points and every rotation its range was verified at (docs/model.md, sections 13 and 18)."""

from __future__ import annotations

import functools

import numpy as np

from ..robots.capability import POSE_KEYS, robot_capability
from ..runs.executor import run
from ..runs.grid import pose_pieces
from ..units import from_degrees
from .cylinder_errors import _grid_of, cylinder_cells


def capability_words(cap: dict | None, where: str = "inside it") -> str:
    """A worst capability (:func:`worst_capability`) in words ("" when not measured)."""
    if not cap:
        return ""
    parts = [f"at least {cap['tool_speed_m_s']:.3g} m/s"]
    if cap.get("tool_force_N") is not None:
        parts.append(f"{cap['tool_force_N']:.4g} N")
    if cap.get("tool_rotation_speed_deg_s") is not None:
        parts.append(f"{cap['tool_rotation_speed_deg_s']:.4g} deg/s about z")
    if cap.get("tool_torque_Nm") is not None:
        parts.append(f"{cap['tool_torque_Nm']:.4g} N m about z")
    return f"the drives guarantee {where}, in every direction: " + ", ".join(parts)


def least_capability(robot, poses) -> dict:
    """The least of each capability figure over some poses (..., 4): as :func:`worst_capability`'s."""
    got = _piece(robot, np.asarray(poses, dtype=float).reshape(-1, 4))
    return {k: (None if not np.isfinite(v) else v) for k, v in got.items()}


def _piece(robot, poses) -> dict:
    cap = robot_capability(robot, poses).to_dict()
    return {k: float(np.min(v)) for k, v in cap.items() if k in POSE_KEYS}


def worst_capability(cyl, robot, angles_deg, workers=1, client=None, pool=None, quiet=False) -> dict:
    """The least of each capability figure over the cylinder's grid points and the rotations ``angles_deg``.

    Parameters
    ----------
    cyl : UsableCylinder (found)
    robot : Robot (its ``drives``)
    angles_deg : every rotation the range was verified at [deg]
    workers, client, pool : where the poses are evaluated (:func:`workspace.runs.executor.run`)
    quiet : no progress bar

    Returns
    -------
    dict: ``tool_speed_m_s`` [m/s], ``tool_force_N`` [N] (and a platform that turns ``tool_rotation_speed_deg_s``,
    ``tool_torque_Nm``), each the least in every direction; None for a redundant robot's forces (not computed)
    """
    pts = cylinder_cells(cyl, _grid_of(cyl))
    pieces = pose_pieces(pts, from_degrees(angles_deg))
    least: dict = {}

    def sink(k, got):
        for name, v in got.items():
            least[name] = min(least.get(name, np.inf), v)  # NaN (a redundant robot's forces) stays NaN

    run(functools.partial(_piece, robot), pieces, sink, workers=workers, client=client, pool=pool, quiet=quiet)
    return {k: (None if not np.isfinite(v) else v) for k, v in least.items()}


def spaced_rotations(alpha_deg, step_deg) -> np.ndarray:
    """The rotations [deg] from the samples ``alpha_deg`` with each gap between two divided evenly to at most
    ``step_deg`` (None: the samples alone): the rotations a range verified at that spacing was checked at."""
    a = np.unique(np.asarray(alpha_deg, dtype=float))
    if step_deg is None or len(a) < 2:
        return a
    parts = [np.linspace(lo, hi, int(np.ceil((hi - lo) / step_deg - 1e-9)) + 1) for lo, hi in zip(a[:-1], a[1:])]
    return np.unique(np.concatenate(parts))
