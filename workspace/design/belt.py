"""The conveyor as the place of the work: the pick height, and the grid layer a cylinder stands on there.

A pick-and-place robot works at its belt.  The **pick height** is the
platform's z when the tool tip touches the conveyor's top (``top_z -
tool_length``: 930 mm on the paper's robot); a cylinder **anchored at the belt**
has its deepest layer there (docs/model.md, section 13).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..robots.pick import pick_height

__all__ = ["ANCHORS", "anchor_layer", "belt_pick_height", "check_anchor", "pick_height"]

#: Where a usable cylinder may stand: anywhere ("none", the free search) or on the belt ("belt").
ANCHORS = ("none", "belt")


def check_anchor(anchor) -> str:
    """``anchor`` must be one of ANCHORS (before any work)."""
    if not isinstance(anchor, str) or anchor not in ANCHORS:
        raise ParameterError("anchor", f"expected one of {ANCHORS}, got {anchor!r}")
    return anchor


def belt_pick_height(robot) -> float:
    """The pick height of a robot that must have one (a cylinder anchored at the belt), else ParameterError."""
    pick = pick_height(robot)
    if pick is None:
        raise ParameterError("anchor", '"belt" needs a conveyor, and the robot has none (conveyor.enabled = false)')
    if pick <= 0:
        raise ParameterError(
            "anchor",
            f'"belt": the pick height (conveyor.top_z_mm - bodies.tool_length_mm) is {pick:g} mm, at or above the '
            "base: no pose reaches it",
        )
    return pick


def anchor_layer(z, pick: float, step: float) -> int | None:
    """The index of the grid layer a belt-anchored cylinder stands on: the deepest at or above the pick height.

    Parameters
    ----------
    z : ndarray (nz,), the grid's layers [mm], increasing (z down)
    pick : the pick height [mm]
    step : the grid step [mm]

    Returns
    -------
    int, or None when no layer lies within one step above the pick height (the grid stops short of the belt,
    or lies wholly below it)
    """
    z = np.asarray(z, dtype=float)
    at_or_above = np.flatnonzero(z <= pick + 1e-9 * max(1.0, abs(pick)))
    if not len(at_or_above):
        return None
    k = int(at_or_above[-1])
    return k if pick - z[k] < step * (1 - 1e-12) else None


def belt_layer(robot, grid) -> int | None:
    """:func:`anchor_layer` of a grid for a robot's belt (the robot must have one: :func:`belt_pick_height`)."""
    return anchor_layer(grid.z, belt_pick_height(robot), grid.step)
