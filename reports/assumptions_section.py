"""Section 10 of the report: where each value of the robot comes from, and what the assumed ones decide."""

from __future__ import annotations

import numpy as np

from workspace.design.assumptions import ASSUMED, PAPER, USER, assumptions, what_if
from workspace.design.usable_set import rotation_words
from workspace.robots.architecture import DEFAULT as DEFAULT_ARCHITECTURE

#: The what-if table's grid, as a multiple of the report's step (twice as coarse keeps its eight robots
#: at a few seconds), and its accuracy bound [mm].
WHAT_IF_COARSER = 2.0
WHAT_IF_BOUND_MM = 0.5


def _value(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (list, tuple)):
        return ", ".join(f"{x:g}" for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def _noun(items, noun) -> str:
    return noun if len(items) == 1 else noun + "s"


def _count(items, noun) -> str:
    return f"{len(items)} {_noun(items, noun)}"


def _be(items) -> str:
    return "is" if len(items) == 1 else "are"


def _cylinder(c) -> str:
    if not c.found:
        return "none"
    if c.diameter_mm == 0 and c.height_mm == 0:
        return "one grid point"
    return f"Ø {c.diameter_mm:.0f} x {c.height_mm:.0f} mm"


def section_assumptions(doc, table, rows, step, bound_mm, alpha_words, paper_kind=True) -> None:
    """The sources of the robot's values and the what-if table.

    Parameters
    ----------
    doc : Document
    table : list of workspace.design.assumptions.Assumption
    rows : list of workspace.design.assumptions.WhatIf, the robot as it is first
    step : the what-if grid's step [mm]
    bound_mm : the accuracy of its cylinders [mm]
    alpha_words : the rotation range in words, as verified; None for a platform that does not turn
    paper_kind : the robot is of the paper's architecture (the paper gives some of its values)
    """
    doc.h2("10. Assumptions and what they decide")
    assumed = [a for a in table if a.source == ASSUMED]
    users = [a for a in table if a.source == USER]
    if paper_kind:
        sources = (
            "The paper gives the geometry, the working mode, the conveyor under the robot and the rotation range. "
            f"{_count(assumed, 'value')} of this robot {_be(assumed)} this project's {_noun(assumed, 'assumption')}, "
            f"{len(users)} {'was' if len(users) == 1 else 'were'} set by the user's robot file, "
            "the rest are the paper's"
        )
    else:
        sources = (
            "The paper describes another kind of robot, so it gives none of this one's values: "
            f"{len(users)} {'was' if len(users) == 1 else 'were'} set by the user's robot file, "
            f"{len(assumed)} {_be(assumed)} this project's {_noun(assumed, 'assumption')}"
        )
    doc.p(
        sources + " (summary.json, `assumptions`, lists each with its source "
        "and reason). The assumed values decide the results as much as the geometry does:"
    )
    doc.table(
        ["field", "value", "source", "why"],
        [[a.field, _value(a.value), a.source, a.reason] for a in table if a.source != PAPER],
    )
    base = rows[0]
    if alpha_words is None:
        where = (
            "volume that is collision-free, within the joint limits and regular, and the usable "
            f"cylinder at {bound_mm:g} mm. The table is computed on a coarser grid than the rest of the report "
            f"({step:g} mm), so its sizes are not those of section 8: compare the rows with each other."
        )
    else:
        where = (
            "volume that is collision-free, within the joint limits and regular at each rotation, and the usable "
            f"cylinder at {bound_mm:g} mm, over {alpha_words}. The table is computed on a coarser grid than the "
            f"rest of the report ({step:g} mm) and at the report's rotations only, not between them, so its sizes "
            "are not those of section 8 (which are verified over the range): compare the rows with each other."
        )
    moved = (
        "one assumed value"
        if paper_kind
        else "one of the values the paper leaves open for its own robot (joint limits, bodies, conveyor, actuator "
        "errors; here the robot file's)"
    )
    doc.p(f"What the assumptions decide: each row moves {moved} by the stated amount and recomputes the " + where)

    def delta(v, v0) -> str:
        if not (np.isfinite(v) and np.isfinite(v0)) or v0 == 0:
            return ""
        return f" ({100 * (v - v0) / v0:+.0f}%)"

    doc.table(
        [
            "assumption",
            "moved",
            "collision-free at every rotation [L]" if alpha_words is not None else "collision-free [L]",
            f"usable cylinder at {bound_mm:g} mm",
            "its worst position error [mm]",
        ],
        [
            [
                r.name,
                r.change or "-",
                f"{r.free_volume_l:,.1f}" + ("" if r is base else delta(r.free_volume_l, base.free_volume_l)),
                _cylinder(r.cylinder),
                f"{r.cylinder.worst_position_error_mm:.3g}"
                if r.cylinder.found and np.isfinite(r.cylinder.worst_position_error_mm)
                else "-",
            ]
            for r in rows
        ],
    )


def what_if_job(job) -> list:
    """The report's what-if table of ``(robot, grid, alpha_deg, bounds)`` in one process (a worker's job).

    On a grid WHAT_IF_COARSER times the report's step, at the report's rotations only, within the bounds
    the user gave the report (None: each robot's own reach, scanned once and again only for a variant
    that moves a joint limit).
    """
    robot, grid, alpha_deg, bounds = job
    step = WHAT_IF_COARSER * grid.step
    return what_if(robot, alpha_deg, step, WHAT_IF_BOUND_MM, verify=False, workers=1, bounds=bounds)


def assumptions_part(doc, study, alpha_deg, rows) -> dict:
    """Section 10 of ``study`` (a reports.report.Study) written into ``doc``; its entries of summary.json.

    ``rows``: :func:`what_if_job` of the study.
    """
    robot, grid = study.robot, study.grid
    table = assumptions(robot, study.robot_fields)
    step = WHAT_IF_COARSER * grid.step
    words = rotation_words(alpha_deg) if robot.turns else None
    paper_kind = robot.architecture == DEFAULT_ARCHITECTURE
    section_assumptions(doc, table, rows, step, WHAT_IF_BOUND_MM, words, paper_kind)
    return {
        "assumptions": [a.to_dict() for a in table],
        "what_if": {
            "step_mm": step,
            "max_position_error_mm": WHAT_IF_BOUND_MM,
            "alpha_deg": [float(a) for a in alpha_deg],
            "alpha_verified": False,
            "rows": [
                {
                    "assumption": r.name,
                    "moved": r.change,
                    "free_volume_l": r.free_volume_l,
                    "usable": r.cylinder.to_dict(),
                }
                for r in rows
            ],
        },
    }
