"""Section 8 of the report: the usable workspace, as datasheet cylinders at several accuracies."""

from __future__ import annotations

import dataclasses

import numpy as np

from workspace.design.cylinder_capability import worst_capability
from workspace.design.cylinder_errors import checked_errors
from workspace.design.cylinders import answer_mask
from workspace.design.rotation_range import verify_rotations
from workspace.design.usable import cylinder_of
from workspace.design.usable_set import UsableSet, needed, rotation_words
from workspace.units import to_degrees

from .background import Pending, in_background
from .figures import render_job, save, write_figure
from .style import setup

#: The accuracies the report's table compares: no bound, then position errors [mm].
LEVELS_MM = (None, 0.5, 0.2, 0.1, 0.05)


def usable_levels(robot, grid, store, alpha_deg, workers=1, client=None, pool=None) -> list:
    """(UsableSet, UsableCylinder) per accuracy of LEVELS_MM over the range of ``alpha_deg``.

    The samples from the sweep's chunk files (one pass), then the rotations
    between them for every level at once, until the range is verified
    (:func:`~workspace.design.rotation_range.verify_rotations`, on the report's workers).
    """
    accs = [UsableSet(grid, level) for level in LEVELS_MM]
    for i, chunk in enumerate(grid.chunks()):
        res = {name: store.load_one(i, name) for name in needed(robot)}
        for acc in accs:
            acc.add(chunk, res)
    # the new rotations need forward kinematics only where a bound can still hold; the no-bound
    # level's cylinder has its errors checked at its own points afterwards
    loosest = max(level for level in LEVELS_MM if level is not None)
    where = dict(workers=workers, client=client, pool=pool)
    verified, angles = verify_rotations(
        accs, robot, alpha_deg, nonlinear=(loosest, None), answers=lambda s: answer_mask(s.usable, s.grid.step), **where
    )
    levels = []
    for acc in accs:
        cyl = cylinder_of(acc, robot, alpha_deg, verified=verified)
        if acc.max_pos is None and cyl.found and not robot.redundant:
            cyl = checked_errors(cyl, robot, angles, **where)
        if cyl.found:  # what the drives guarantee inside it, at the same points and rotations
            cyl = dataclasses.replace(cyl, worst_capability=worst_capability(cyl, robot, angles, **where))
        levels.append((acc, cyl))
    return levels


def usable_levels_job(job) -> list:
    """:func:`usable_levels` of ``(robot, grid, store, alpha_deg)`` in one process (a worker's job)."""
    robot, grid, store, alpha_deg = job
    return usable_levels(robot, grid, store, alpha_deg, workers=1)


def _size(c) -> str:
    if c.diameter_mm == 0 and c.height_mm == 0:
        return "one grid point"
    return f"Ø {c.diameter_mm:.0f} x {c.height_mm:.0f}"


def _error(mm) -> str:
    return f"{mm:.3g}" if np.isfinite(mm) else "beyond the linear model"


def _fmt(v) -> str:
    return "not computed" if v is None else f"{v:.4g}"


def _level(m) -> str:
    return "no bound" if m is None else f"{m:g} mm"


def section_usable(doc, study, levels, words):
    """The datasheet table, the fronts, and each cylinder drawn in a section and a top view.

    The drawing of the cylinders goes to the study's executor: returns its Pending.
    """
    root = study.root
    doc.h2("8. The usable workspace")
    cyl0 = levels[0][1]
    rot = rotation_words(cyl0.alpha_deg, cyl0.alpha_verified_step_deg)
    turns = study.robot.turns
    if not turns:
        where = "Where the robot can work (its platform does not turn). A grid point is usable when its pose is "
    elif cyl0.alpha_verified_step_deg is not None:
        where = (
            f"Where the robot can work at every rotation of this report: {rot}. The rotations between the "
            "report's samples were added, halving their spacing, until one more halving removed no point. A grid "
            "point is usable when, at each of them, its pose is "
        )
    else:
        where = f"Where the robot can work at {rot}. A grid point is usable when, at each, its pose is "
    doc.p(
        where + "collision-free, not singular, and the tool's worst "
        f"position error, with every joint off by up to {words}, is within the bound (the larger of the "
        "first-order error and the exact one by forward kinematics; a point where the error box reaches "
        "beyond the robot's assembly mode is within no bound). The cylinder is the largest "
        "vertical one all of whose grid points are usable, as a datasheet prints it (diameter x height); it is "
        "exact on the grid, and one step wider or taller would hold a point that is not usable. The usable "
        "volume counts every usable point; without a bound it is the volume that is collision-free and "
        + (
            "non-singular at every rotation at once (section 3 gives each rotation's own)."
            if turns
            else "non-singular (section 3's)."
        )
    )
    rows = []
    free_everywhere = levels[0][1].usable_volume_l  # no bound: collision-free and regular at every rotation
    for acc, c in levels:
        has = c.found
        rows.append(
            [
                _level(acc.max_pos),
                _size(c) if has else "none",
                f"{c.z_top_mm:.0f}-{c.z_bottom_mm:.0f}" if has else "-",
                f"({c.center_mm[0]:.0f}, {c.center_mm[1]:.0f})" if has else "-",
                f"{c.volume_l:.1f}" if has else "-",
                _error(c.worst_position_error_mm) if has else "-",
                f"{c.usable_volume_l:.1f}",
                f"{free_everywhere:.1f}",
            ]
        )
    doc.table(
        [
            "position error bound",
            "cylinder [mm]",
            "z [mm]",
            "centre (x, y) [mm]",
            "volume [L]",
            "worst error inside [mm]",
            "usable volume [L]",
            "collision-free at every rotation [L]" if turns else "collision-free [L]",
        ],
        rows,
    )
    caps = [(acc, c) for acc, c in levels if c.found and c.worst_capability]
    if caps:
        cols = [k for k in ("tool_speed_m_s", "tool_force_N", "tool_rotation_speed_deg_s", "tool_torque_Nm")
                if k in caps[0][1].worst_capability]  # fmt: skip
        heads = {
            "tool_speed_m_s": "tool speed [m/s]", "tool_force_N": "tool force [N]",
            "tool_rotation_speed_deg_s": "speed about z [deg/s]", "tool_torque_Nm": "torque about z [N m]",
        }  # fmt: skip
        doc.p(
            "What the drives guarantee inside each cylinder (section 4's capability, docs/model.md 18): the least "
            "tool speed and force in every direction, and about z, over the cylinder's grid points and every "
            "rotation its range was verified at, with every joint within its speed and torque bounds "
            f"({float(to_degrees(study.robot.drives.max_speed[0])):g} deg/s, {study.robot.drives.max_torque[0]:g} N m "
            "for joint 1) and the rotation held still."
        )
        doc.table(
            ["position error bound", *(heads[k] for k in cols)],
            [[_level(acc.max_pos), *(_fmt(c.worst_capability[k]) for k in cols)] for acc, c in caps],
        )
    if cyl0.pick_height_mm is not None:
        gaps = [f"{c.pick_height_mm - c.z_bottom_mm:.0f} mm ({_level(acc.max_pos)})" for acc, c in levels if c.found]
        doc.p(
            f"The pick height (the platform's z with the tool tip on the conveyor's top) is z = "
            f"{cyl0.pick_height_mm:.0f} mm. The cylinders' deepest layers lie above it by "
            + (", ".join(gaps) if gaps else "- (there is none)")
            + ": a free search puts them where the robot is best, not where the picks happen "
            "(`deltasens usable` can stand one on the belt, or check a cylinder the task gives)."
        )
    plt = setup()
    fig, ax = plt.subplots(figsize=(6.2, 4.0))
    for acc, c in levels:
        if c.front:
            d, h = zip(*[(d, h) for h, d in c.front])
            ax.plot(d, h, "o-", ms=3, label=_level(acc.max_pos))
    ax.set_xlabel("diameter [mm]")
    ax.set_ylabel("height [mm]")
    ax.grid(alpha=0.3)
    if ax.lines:
        ax.legend(title="position error bound", fontsize=8)
    title = "The front: the largest usable diameter for each height"
    ax.set_title(title + (f"\n({rot})" if turns else ""), fontsize=10)
    fig.tight_layout()
    save(fig, root, "usable_front")
    doc.figure("usable_front", "Usable cylinders: for each height, the largest diameter, per accuracy.")
    drawn = [(acc, c) for acc, c in levels if c.found and c.diameter_mm > 0 and c.height_mm > 0]
    if drawn:
        pending = in_background(
            study,
            render_job,
            [(_views_figure, [_view_data(acc, c) for acc, c in drawn])],
            lambda i, im: write_figure(im, root, "usable_views"),
        )
        doc.figure(
            "usable_views",
            "Each cylinder (red) in the section through its axis (top) and seen from above over the usable "
            "points of its layers (bottom); grey: usable" + (" at every rotation." if turns else "."),
        )
        return pending
    return Pending(lambda: None, background=False)


def _view_data(acc, c) -> dict:
    """What the drawing of one cylinder needs: its section through the axis and its layers from above."""
    g, s = acc.grid, acc.grid.step
    iy = int(np.argmin(np.abs(g.y - c.center_mm[1])))
    top = np.searchsorted(g.z, c.z_top_mm)
    bottom = np.searchsorted(g.z, c.z_bottom_mm)
    return {
        "level": _level(acc.max_pos),
        "cylinder": c,
        "section": acc.usable[:, iy, :].copy(),
        "layers": acc.usable[top : bottom + 1].all(axis=0),
        "y_section": float(g.y[iy]),
        "x_extent": (g.x[0] - s / 2, g.x[-1] + s / 2),
        "z_extent": (g.z[-1] + s / 2, g.z[0] - s / 2),
        "y_extent": (g.y[0] - s / 2, g.y[-1] + s / 2),
    }


def _views_figure(drawn):
    """Each cylinder of ``drawn`` (list of :func:`_view_data`) in its section and from above."""
    plt = setup()
    fig, axes = plt.subplots(2, len(drawn), figsize=(3.6 * len(drawn) + 0.6, 7.0), squeeze=False)
    for k, d in enumerate(drawn):
        c, ext = d["cylinder"], d["x_extent"]
        ax = axes[0, k]
        ax.imshow(
            d["section"],
            origin="upper",
            cmap="Greys",
            vmin=0,
            vmax=1.6,
            extent=(*ext, *d["z_extent"]),
            interpolation="nearest",
        )
        r = c.diameter_mm / 2
        ax.add_patch(plt.Rectangle((c.center_mm[0] - r, c.z_top_mm), 2 * r, c.height_mm, fill=False, ec="r", lw=1.5))
        ax.set_title(f"{d['level']}: Ø {c.diameter_mm:.0f} x {c.height_mm:.0f} mm", fontsize=9)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel(f"z [mm] (down), section y = {d['y_section']:g}")
        ax = axes[1, k]
        ax.imshow(
            d["layers"],
            origin="lower",
            cmap="Greys",
            vmin=0,
            vmax=1.6,
            extent=(*ext, *d["y_extent"]),
            interpolation="nearest",
        )
        ax.add_patch(plt.Circle(c.center_mm, r, fill=False, ec="r", lw=1.5))
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title(f"top view, z {c.z_top_mm:.0f}-{c.z_bottom_mm:.0f} mm", fontsize=9)
    fig.tight_layout()
    return fig
