"""Section 9 of the report: where the first-order errors hold, checked by forward kinematics."""

from __future__ import annotations

import numpy as np


def _share(v) -> str:
    """A share of the checked poses, in percent (two significant digits; '-' where none was checked)."""
    if not np.isfinite(v):
        return "-"
    return "0" if v == 0 else f"{100 * v:.2g}%" if v < 1 else f"{100 * v:,.0f}%"


def section_linear_model(doc, rows, words, turns=True) -> None:
    """The shares of the collision-free, regular poses where the first-order errors are off, per rotation.

    ``rows``: :func:`workspace.runs.linear_model.linear_model_table`; ``words``: the actuator errors in words;
    ``turns``: the platform turns (else one row, without its alpha).
    """
    doc.h2("9. Where the first-order errors hold")
    doc.p(
        "Every tool error of sections 4 and 8 starts from the first-order image of the actuator-error box "
        f"(every joint off by up to {words}). At every collision-free, non-singular pose of the grid the exact "
        "errors were also computed, by forward kinematics at each corner of the box (Newton from the pose, in "
        "its assembly mode). The table gives the share of those poses where the two differ by more than 1% and "
        "by more than 10% (there the linear model is not valid), and where some corner has no pose in the "
        "assembly mode (the box reaches a singularity: no error can be stated, and the point is within no "
        "bound). The usable workspace (section 8) counts the larger of the two errors at every pose; the maps "
        "of section 4 draw the first-order ones."
    )
    doc.table(
        (["alpha [deg]"] if turns else [])
        + ["poses checked", "off by > 1%", "off by > 10%", "no pose at a corner", "largest difference"],
        [
            ([f"{r['alpha_deg']:g}"] if turns else [])
            + [f"{r['checked']:,d}"]
            + [_share(r[k]) for k in ("off_1pct", "off_10pct", "no_pose", "largest_difference")]
            for r in rows
        ],
    )
