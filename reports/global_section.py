"""Section 7 of the report: the global conditioning index and the spread of the sensitivities, per rotation."""

from __future__ import annotations

from sensitivity import SIGMA_KEYS
from workspace.filters.evaluate import own_names

from .background import Pending, in_background
from .figures import render_job, write_figure
from .sections import fmt
from .style import INDEX_INFO, setup


def section_global(doc, study, glob):
    """Section 7: GCI and the spread of the sensitivities per alpha (the figure drawn on the study's
    executor: returns its Pending; a platform that does not turn has one row and no figure)."""
    doc.h2("7. Global figures")
    turns = study.robot.turns
    doc.p(
        ("Over the collision-free workspace of each alpha: " if turns else "Over the collision-free workspace: ")
        + "the global conditioning index (the mean of 1/kappa), "
        "and for each sensitivity its median, 95th percentile and worst (largest) value. The collision-free "
        "workspace can come close to parallel singularities, where the sensitivities grow without bound. "
        "Their worst values and means are then dominated by a few poses, and the median and 95th percentile "
        "describe the bulk of the workspace."
        + (
            ""
            if turns
            else f" A {study.robot.architecture} platform does not turn: one row, and no figure against a rotation."
        )
    )
    keys = own_names(study.robot, SIGMA_KEYS)
    first = ["alpha [deg]"] if turns else []
    doc.table(
        first + ["poses", "GCI", "min 1/kappa"] + [f"`{k}` median / 95% / max" for k in keys],
        [
            ([fmt(r["alpha_deg"])] if turns else [])
            + [fmt(r["poses"]), fmt(r["gci"], 3), fmt(r["dexterity_min"], 3)]
            + [f"{fmt(r[k + '_median'])} / {fmt(r[k + '_p95'])} / {fmt(r[k + '_max'])}" for k in keys]
            for r in glob
        ],
    )
    if not turns:
        return Pending(lambda: None, background=False)
    doc.figure(
        "global",
        "Global conditioning index, and the median and 95th percentile of three translation "
        "sensitivities, against alpha (collision-free workspace).",
    )
    root = study.root
    return in_background(study, render_job, [(_global_figure, glob)], lambda i, im: write_figure(im, root, "global"))


def _global_figure(glob):
    """GCI and three translation sensitivities' median and 95th percentile against alpha."""
    plt = setup()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    al = [r["alpha_deg"] for r in glob]
    a1.plot(al, [r["gci"] for r in glob], "o-")
    a1.set_xlabel(r"$\alpha$ [deg]")
    a1.set_ylabel(r"GCI (mean $1/\kappa$)")
    a1.grid(alpha=0.3)
    for k, colour in (("sigma_p_inf_2", "C0"), ("sigma_p_2_2", "C1"), ("sigma_p_inf_inf", "C2")):
        a2.semilogy(al, [r[k + "_median"] for r in glob], "o-", color=colour, label=f"{INDEX_INFO[k][0]} median")
        a2.semilogy(al, [r[k + "_p95"] for r in glob], "s:", color=colour, label="95th percentile")
    a2.set_xlabel(r"$\alpha$ [deg]")
    a2.set_ylabel("translation sensitivity [mm/rad]")
    a2.grid(alpha=0.3, which="both")
    a2.legend(fontsize=7, ncol=3, loc="upper left")
    fig.tight_layout()
    return fig
