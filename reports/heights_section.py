"""The maps at the heights where the robot works: the usable cylinder's and the pick height at the belt.

The paper draws its maps at z = 450 and 850 mm; a designer asks what the robot
does where it works.  After section 8 knows the usable cylinder, the report
draws dexterity and the tool's position sensitivity at the cylinder's
mid-height and at the pick height (the platform's z when the tool tip touches
the conveyor's top: ``top_z - tool_length``), at the rotations of the 3-D views.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from workspace.design.belt import pick_height

from .background import Pending, in_background
from .figures import write_figure
from .sections import MapJob, index_slice, render_map_job, uniform_actuator_error
from .slices import compute_slices

#: The indices drawn at the working heights: how well-conditioned, and how accurate.
HEIGHT_INDICES = ("dexterity", "sigma_p_inf_2")
#: Their x-y step, as a multiple of the report's slice step (a quarter of the poses to compute and draw).
HEIGHTS_COARSER = 2.0


class Height(NamedTuple):
    """A working height [mm] (z down) and what it is, in words."""

    z_mm: float
    words: str


def working_heights(robot, levels) -> list:
    """The heights to draw: the mid-height of a usable cylinder, and the pick height.

    ``levels`` are section 8's (UsableSet, UsableCylinder) pairs, loosest first; the cylinder is that of
    the loosest accuracy bound that has one (the datasheet's, 0.5 mm), else the one without a bound.
    """
    out = []
    found = [(acc, c) for acc, c in levels if c.found]
    bounded = [(acc, c) for acc, c in found if acc.max_pos is not None]
    if found:
        acc, c = (bounded or found)[0]
        bound = "no bound" if acc.max_pos is None else f"{acc.max_pos:g} mm"
        out.append(Height((c.z_top_mm + c.z_bottom_mm) / 2, f"the middle of the usable cylinder at {bound}"))
    pick = pick_height(robot)
    if pick is not None and pick > 0:
        out.append(Height(pick, "the pick height (tool tip on the conveyor)"))
    # two heights that coincide are one
    unique = {}
    for h in out:
        unique.setdefault(round(h.z_mm, 6), h)
    return list(unique.values())


def section_working_heights(doc, study, heights, alpha_idx, words) -> Pending:
    """The maps at ``heights`` (list of Height), at the rotations ``study.alpha[alpha_idx]``, into ``doc``.

    Returns the Pending drawing of the figures (wait for it before the folder is complete).
    """
    if not heights:
        doc.p("No working height to draw: no usable cylinder and no conveyor.")
        return Pending(lambda: None, background=False)  # nothing to draw
    alphas = np.asarray(study.alpha)[list(alpha_idx)]
    zs = [h.z_mm for h in heights]
    step = HEIGHTS_COARSER * study.slice_step
    slices = compute_slices(
        study.robot,
        zs,
        alphas,
        step,
        study.grid.extent[:2],
        study.workers,
        study.client,
        True,
        study.pool,
        study.method,
        "slice_step",
        "none",  # the maps draw the first-order indices; section 9 checks them by forward kinematics
    )
    said = "; ".join(f"z = {h.z_mm:g} mm: {h.words}" for h in heights)
    doc.p(
        f"The maps where the robot works ({said})"
        + (", at the rotations of the 3-D views" if study.robot.turns else "")
        + f", on a {step:g} mm x-y "
        "grid and on the colour scales of these maps alone."
    )
    for name in HEIGHT_INDICES:
        doc.figure(f"heights_{name}", f"`{name}` at the working heights: {said}.")
    # drawn by the workers, like section 4's maps, while the rest of the report is computed here
    uniform = uniform_actuator_error(study.robot)
    jobs = [
        MapJob(name, [index_slice(sl, name) for sl in slices], zs, alphas, uniform, words) for name in HEIGHT_INDICES
    ]
    return in_background(
        study, render_map_job, jobs, lambda i, images: write_figure(images, study.root, f"heights_{jobs[i].name}")
    )
