"""Section 6 of the report: the closed forms against the convex programs, the paper's collision test."""

from __future__ import annotations

from .sections import NUMBERS, fmt


def section_certificate(doc, cert, paper, method="closed", solver_counts=None, turns=True):
    """Section 6: one method's numbers checked by the other; the paper's collision test against the exact one.

    ``solver_counts``: with method "convex", {outcome: poses} over the whole grid; ``turns``: the platform
    turns (else the collision table has no alpha column: one row).
    """
    doc.h2("6. Certificate")
    if method == "convex":
        counts = solver_counts or {}
        failed = sum(v for k, v in counts.items() if k not in ("ok", "no indices kept"))
        doc.p(
            "The sensitivities of this report come from the convex programs (LP, SOCP and SDP solved with "
            "Clarabel, each block checked on its own for feasibility and duality gap; vertex enumeration for "
            f"(inf, 2)). Over the grid, {counts.get('ok', 0):,d} collision-free poses were certified and "
            f"{failed:,d} were not: their sensitivities are NaN, never filled in "
            f"({', '.join(f'{k}: {v:,d}' for k, v in counts.items() if k != 'no indices kept') or 'none'}). "
            f"The closed forms were computed again on {cert['poses']:,d} collision-free poses and compared."
        )
    else:
        doc.p(
            "The sensitivities of this report come from the closed forms. The convex programs (LP, SOCP and "
            "SDP, solved with Clarabel, each block checked on its own for feasibility and duality gap) were run "
            f"again on {cert['poses']:,d} collision-free poses."
        )
    count = len(cert["max_relative_difference"])
    doc.p(
        f"{cert['certified']:,d} of them were certified optimal. The largest relative disagreement over all "
        f"{NUMBERS.get(count, count)} sensitivities is {fmt(cert['overall_max_relative_difference'], 3)}, "
        "and the project's "
        "tolerance is 1e-7. Convex solver statuses: "
        + ", ".join(f"{k}: {v:,d}" for k, v in cert["convex_statuses"].items())
        + "."
    )
    doc.table(
        ["sensitivity", "max relative difference"],
        [[f"`{k}`", fmt(v, 3)] for k, v in cert["max_relative_difference"].items()],
    )
    doc.p(
        "The paper's projection test against the exact segment distance, counting self-collisions in the "
        "joint-limited workspace (the plates and the tool are tested exactly under every method, so the "
        "differences are the links'). Read strictly, as the paper states it, the test meets two segments "
        "only where the closest points of their lines lie on both: it never finds a collision the exact test "
        "does not, but it misses those whose closest points are at a segment's end. Counting the links' "
        "thickness at their ends (each segment longer by its radius: the method 'paper-ends') finds most of "
        "those, but not all (two links end to end whose lines meet far beyond them), and it adds false alarms "
        "(a segment's end is a capsule's round cap, not the corner of a longer cylinder)."
    )
    head = ["exact", "paper's test", "missed by it", "false alarms", "missed, ends counted"]
    keys = ["exact_link_collisions", "paper_link_collisions", "missed_by_paper", "false_by_paper"]
    keys += ["missed_by_paper_ends", "false_by_paper_ends"]
    doc.table(
        (["alpha [deg]"] if turns else []) + head + ["false alarms, ends counted"],
        [([fmt(r["alpha_deg"])] if turns else []) + [fmt(r[k]) for k in keys] for r in paper],
    )
