"""What a report does differently for a robot of another kind than the paper's: where its slice maps go by
default, and its summary without the rotation a platform that does not turn has not."""

from __future__ import annotations

import numpy as np

from workspace.robots.architecture import DEFAULT as DEFAULT_ARCHITECTURE

#: The paper's slice heights (its Figs. 7-9) [mm].
PAPER_HEIGHTS = (450.0, 850.0)


def slice_heights(robot, grid) -> list:
    """The default heights of the slice maps [mm]: the paper's for its kind of robot, else half-way and three
    quarters down ``grid``'s z range (to 10 mm): a delta's collision-free workspace is in its lower half."""
    if robot.architecture == DEFAULT_ARCHITECTURE:
        return list(PAPER_HEIGHTS)
    z0, z1 = float(grid.z[0]), float(grid.z[-1])
    heights = [float(np.round((z0 + k * (z1 - z0)) / 10) * 10) for k in (0.5, 0.75)]
    return sorted(set(heights))  # one height for a grid of one layer, or of two within 10 mm


def without_rotation(doc):
    """``doc`` (dicts and lists) without its keys of the platform's rotation (``alpha_*``), at every depth."""
    if isinstance(doc, dict):
        return {k: without_rotation(v) for k, v in doc.items() if not k.startswith("alpha")}
    if isinstance(doc, list):
        return [without_rotation(v) for v in doc]
    return doc
