"""Section 2 of the report: 3-D views and y = 0 sections of what each filter removes.

The 3-D views are the slow figures of the section (tens of thousands of
points each): their points are picked here and the figures drawn on the
report's executor, in the background, like the maps.
"""

from __future__ import annotations

from typing import NamedTuple

from .background import Pending, in_background
from .figures import render, save, write_figure
from .style import setup
from .views import plot_section, plot_workspace_3d, surface_cloud

#: The masks a view needs, per alpha.
MASKS = ("theoretical", "within_limits", "link_collision", "conveyor_collision", "collision_free")

#: The three views: the file stem, the filter in words, and (kept, removed) from the masks of one alpha.
VIEWS = (
    ("limits", "joint limits", lambda s: (s["within_limits"], s["theoretical"] & ~s["within_limits"])),
    (
        "links",
        "link collisions",
        lambda s: (s["within_limits"] & ~s["link_collision"], s["within_limits"] & s["link_collision"]),
    ),
    (
        "conveyor",
        "the conveyor",
        lambda s: (s["collision_free"], s["within_limits"] & ~s["link_collision"] & s["conveyor_collision"]),
    ),
)


class ViewJob(NamedTuple):
    """One 3-D figure to draw: its filter in words and, per panel, a title and the kept and removed points."""

    words: str
    panels: list  # [(title, kept, removed)], the points as views.Cloud
    zlim: tuple  # (bottom, top) [mm]: z drawn down
    xlim: tuple = None  # [mm], shared by the panels (the grid's extent)
    ylim: tuple = None


def render_view_job(job: ViewJob) -> dict:
    """Draw one 3-D figure; returns its bytes (a pure function, run by any executor)."""
    plt = setup()
    fig = plt.figure(figsize=(5.0 * len(job.panels), 4.8))
    for k, (title, kept, removed) in enumerate(job.panels):
        ax = fig.add_subplot(1, len(job.panels), k + 1, projection="3d")
        plot_workspace_3d(kept, removed, job.zlim, title, ax=ax, xlim=job.xlim, ylim=job.ylim)
    fig.suptitle(f"Removed by {job.words} (red) from the workspace that was left before (blue surface)")
    return render(fig)


def start_views(study, ds, picks, alpha_deg) -> Pending:
    """Pick the points of the three 3-D views and draw them on the executor (in the background with processes)."""
    coords = tuple(ds[c].values for c in ("x", "y", "z"))
    zlim = (float(coords[2].max()), float(coords[2].min()))
    if zlim[0] == zlim[1]:  # a single layer (bounds given that narrow): a span of one step around it
        zlim = (zlim[0] + study.grid.step, zlim[1] - study.grid.step)
    panels = {stem: [] for stem, _, _ in VIEWS}
    for ia in picks:
        sub = {n: ds[n].isel(alpha=ia).values.astype(bool) for n in MASKS}
        for stem, _, masks in VIEWS:
            kept, removed = masks(sub)
            title = f"alpha = {alpha_deg[ia]:g}°" if study.robot.turns else ""
            panels[stem].append((title, surface_cloud(coords, kept), surface_cloud(coords, removed)))
    # every panel on the grid's own extent: the axes do not follow a workspace that shrinks as it turns
    xlim, ylim = ((float(c.min()), float(c.max())) for c in coords[:2])
    jobs = [ViewJob(words, panels[stem], zlim, xlim, ylim) for stem, words, _ in VIEWS]
    stems = [stem for stem, _, _ in VIEWS]
    return in_background(
        study, render_view_job, jobs, lambda i, images: write_figure(images, study.root, f"workspace_{stems[i]}")
    )


def shown_words(alpha_deg, picks, turns=True) -> str:
    """Which of the report's rotations a figure shows, in words ("" for a platform that does not turn)."""
    if not turns:
        return ""
    shown = ", ".join(f"{alpha_deg[i]:g}" for i in picks)
    if len(picks) == len(alpha_deg):
        return f"at alpha = {shown} deg (every rotation of the report)"
    return f"at alpha = {shown} deg ({len(picks)} of the report's {len(alpha_deg)} rotations: first, middle, last)"


def section_workspace(doc, ds, root, picks, alpha_deg, robot):
    """Section 2's text, its y = 0 sections, and the 3-D views (drawn by :func:`start_views`)."""
    plt = setup()
    turns = robot.turns
    doc.h2("2. Workspace (the paper's Figs. 4-6)")
    doc.p(
        "Each pose of the grid passes four filters in turn. It must be reachable and not singular (the "
        "theoretical workspace). It must be inside every joint limit: actuated angle, elbow fold and "
        + ("U-joint tilt" if turns else "the tilt of the parallelogram's ball joints in their cones")
        + ". No two links of different chains may touch"
        + ("" if turns else " (the upper arms and each parallelogram's two rods)")
        + "; the test is the exact segment-segment "
        "distance between capsules. And no link, neither the platform nor the tool, may enter the conveyor. "
        "The 3-D views show the surface of what remains, with the poses that each filter removed in red. "
        "The sections cut the workspace at y = 0 and colour each point by the filter that removed it."
    )
    for stem, words, _ in VIEWS:
        doc.figure(
            f"workspace_{stem}",
            f"Poses removed by {words}"
            + (f", {shown_words(alpha_deg, picks)}; the panels share their axes." if turns else "."),
        )
    fig, axes = plt.subplots(1, len(picks), figsize=(5.2 * len(picks), 4.4), squeeze=False)
    for k, ia in enumerate(picks):
        plot_section(ds, ia, ax=axes[0, k], turns=turns)
    fig.tight_layout()
    save(fig, root, "sections")
    doc.figure(
        "sections",
        "Sections at y = 0: collision-free (blue), and where each filter removed poses"
        + (f", {shown_words(alpha_deg, picks)}." if turns else "."),
    )
