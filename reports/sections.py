"""The sections of the report (1, 3, 4, 5): each adds its text, tables and figures to a Document."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sensitivity import APPROXIMATES, SIGMA_KEYS, svd_approximations
from workspace.filters.evaluate import own_names
from workspace.robots.architecture import DEFAULT as DEFAULT_ARCHITECTURE
from workspace.robots.indices import columns
from workspace.runs.dataset import UNITS
from workspace.units import arcsec_words, to_degrees

from .background import Pending, in_background
from .figures import render, render_job, save, write_figure
from .maps import plot_index_maps
from .style import MAP_INDICES, setup
from .views import draw_robot


def actuator_words(robot) -> str:
    """The robot's actuator error bounds in words: "7 arcsec" or "5, 7, 9, 7 arcsec (joints 1 to 4)"."""
    return arcsec_words(robot.actuator_error)


#: Counts in words, as the sections say them.
NUMBERS = {4: "four", 8: "eight"}


def fmt(v, digits=4):
    """A number as the tables print it: thousands separators for counts, '-' for NaN and inf."""
    if isinstance(v, (int, np.integer)):
        return f"{int(v):,d}"
    if v is None or not np.isfinite(v):
        return "-"
    return f"{v:.{digits}g}"


def pick(values, count=3):
    """Up to ``count`` indices spread over a list: first, middle, last."""
    n = len(values)
    return sorted(set(np.linspace(0, n - 1, min(count, n)).round().astype(int).tolist()))


class MapJob(NamedTuple):
    """One index's z-slice maps to draw: its name, its slices (only the keys it needs), the grid of panels."""

    name: str
    slices: list
    zs: list
    alphas: np.ndarray
    actuator_error: float | None  # one bound for every joint [rad], for the tool-error colour bar
    actuator_words: str


def index_slice(sl: dict, name: str) -> dict:
    """The part of a slice that the maps of index ``name`` draw."""
    keep = ("x", "y", "z", "alpha", "turns", "theoretical", "collision_free", name)
    return {k: sl[k] for k in keep if k in sl}


def render_map_job(job: MapJob) -> dict:
    """Draw one index's maps; returns the figure's bytes (a pure function, run by any executor)."""
    fig = plot_index_maps(job.slices, job.name, job.zs, job.alphas, job.actuator_error, job.actuator_words)
    return render(fig, fixed_layout=True)


def _robot_figure(job):
    robot, z = job
    return draw_robot(robot, [0.0, 0.0, z, 0.0]).figure


def drawn_height(study) -> float:
    """The z [mm] of the robot's drawing: the paper's central pose (850 mm) for its architecture, else the middle
    of the grid's z range (to 10 mm), where another robot's workspace is."""
    if study.robot.architecture == DEFAULT_ARCHITECTURE:
        return 850.0
    z = study.grid.z
    return float(np.round((z[0] + z[-1]) / 20) * 10)


def robot_words(robot) -> str:
    """What the robot is, in a sentence or two."""
    if robot.turns:
        return (
            f"A 4-DOF (3T1R) delta robot: {NUMBERS.get(robot.m, robot.m)} RUU chains drive a platform that "
            "translates and turns about the "
            "vertical axis z, which points down, towards the conveyor."
        )
    return (
        "A 3-DOF (3T) Clavel delta robot: three arms on the base drive three parallelogram forearms, which keep "
        "the platform level and unturned, so it only translates; z points down, towards the conveyor. With no "
        "rotation, this report has none of the rotation's sensitivities and errors (absent, not zero), and its "
        "sections have one rotation, alpha = 0, where the paper's robot has a sweep."
    )


def section_robot(doc, study):
    """Section 1: the robot's parameters and a drawing of it (drawn on the study's executor: a Pending)."""
    robot, root = study.robot, study.root
    doc.h2("1. The robot")
    g = robot.to_dict()
    doc.p(
        robot_words(robot) + " Lengths are in mm and angles in degrees "
        "here. Every number of this report follows the project's model, `docs/model.md` in the deltasens "
        "repository. The joint limits and bodies are those of the robot file"
        + ("; the paper gives no numbers for them." if robot.architecture == DEFAULT_ARCHITECTURE else ".")
    )
    rows = [
        [f"`{sec}.{k}`", v if not isinstance(v, list) else ", ".join(f"{x:g}" for x in v)]
        for sec in ("geometry", "indices", "limits", "bodies", "conveyor", "actuators")
        for k, v in g[sec].items()
    ]
    doc.table(["field", "value"], rows)
    z = drawn_height(study)
    where = "the central pose" if robot.architecture == DEFAULT_ARCHITECTURE else "the middle of its grid's z range,"
    doc.figure(
        "robot",
        f"The robot at {where} z = {z:g} mm"
        + (", alpha = 0" if robot.turns else "")
        + ": upper arms (red), "
        + ("forearms (blue)" if robot.turns else "the parallelograms' rods (blue)")
        + ", platform disc, tool and the top of the conveyor.",
    )
    job = (_robot_figure, (robot, z))
    return in_background(study, render_job, [job], lambda i, im: write_figure(im, root, "robot"))


def section_cfw(doc, cfw, root, turns=True):
    """Section 3: the CFW table and eta against alpha (a platform that does not turn: one row, no figure)."""
    plt = setup()
    if not any(r["collision_free"] for r in cfw):
        doc.p(
            "This robot has no collision-free pose on this grid, at any of the rotations asked for: every pose "
            "is unreachable, singular, outside a joint limit or in a collision. The table says which filter "
            "removed them; the later sections have no workspace to describe."
        )
    doc.h2("3. The CFW table (the paper's Table 1)")
    doc.p(
        "The CFW index of the paper (eq. 14) is eta = N(collision-free) / N(joint-limited)"
        + (", per alpha" if turns else " (one row: the platform does not turn)")
        + ". It is "
        "given for link collisions only (`eta_links`) and for links plus the conveyor (`eta_all`). Volumes are "
        "the counts times the cell volume (step cubed), in litres. GCI is the global conditioning index, the "
        "mean of 1/kappa over the collision-free workspace."
    )
    head = ["theoretical", "joint-limited", "link-free", "collision-free", "V limited [L]", "V free [L]"]
    keys = ["theoretical", "joint_limited", "link_free", "collision_free", "joint_limited_l", "collision_free_l"]
    keys += ["eta_links", "eta_links_conveyor"]
    doc.table(
        (["alpha [deg]"] if turns else []) + head + ["eta_links", "eta_all", "GCI"],
        [([fmt(r["alpha_deg"])] if turns else []) + [fmt(r[k]) for k in keys] + [fmt(r["gci"], 3)] for r in cfw],
    )
    if not turns:
        return
    fig, ax = plt.subplots(figsize=(5.6, 3.6))
    a = [r["alpha_deg"] for r in cfw]
    ax.plot(a, [r["eta_links"] for r in cfw], "o-", label="links only")
    ax.plot(a, [r["eta_links_conveyor"] for r in cfw], "s-", label="links + conveyor")
    ax.set_xlabel(r"$\alpha$ [deg]")
    ax.set_ylabel(r"CFW index $\eta$")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save(fig, root, "eta")
    doc.figure("eta", "The CFW index against the platform rotation alpha.")


def uniform_actuator_error(robot) -> float | None:
    """The one bound every joint shares [rad], which turns a sensitivity into a tool error on a colour bar's
    second scale; None when the joints' bounds differ (no single factor)."""
    e = np.asarray(robot.actuator_error)
    return float(e[0]) if np.all(e == e[0]) else None


def start_maps(study, slices) -> Pending:
    """Draw the z-slice maps of section 4 on the executor, in the background when it has processes of its own.

    matplotlib is the slow part of the report: one job per index, each sent only
    its own values; the report's other work goes on meanwhile.
    """
    uniform = uniform_actuator_error(study.robot)
    jobs = [
        MapJob(
            name, [index_slice(sl, name) for sl in slices], study.zs, study.alpha, uniform, actuator_words(study.robot)
        )
        for name in own_names(study.robot, MAP_INDICES)
    ]

    return in_background(
        study, render_map_job, jobs, lambda i, images: write_figure(images, study.root, f"map_{jobs[i].name}")
    )


def section_maps(doc, study, slices):
    """Section 4: the z-slice maps (their figures are drawn by :func:`start_maps`)."""
    robot = study.robot
    keys = own_names(robot, SIGMA_KEYS)
    doc.h2(f"4. z-slice maps (the paper's Figs. 7-9, and all {NUMBERS[len(keys)]} sensitivities)")
    doc.p(
        "Each slice is computed at exactly the z asked for, on its own x-y grid, which is finer than the 3-D "
        "grid. The values cover the theoretical workspace; the black line bounds the collision-free part, "
        "dimmed outside it, and unreachable points are blank. Each index has one colour scale for all its "
        "slices, so the slices compare at a glance: from its best value (never saturated) to its 99th "
        "percentile at the singular end, dexterity from 0 (singular) to its largest value, manipulability "
        "between its 1st and 99th percentiles (low near a serial singularity, high near a parallel one). "
        "The scale is logarithmic where the index spans decades. Near the parallel singularities (the "
        "bright curves) the sensitivities and the manipulability grow without bound. sigma_p is in mm of "
        "platform error per rad of actuator error"
        + (", and sigma_r in rad/rad. " if robot.turns else ". ")
        + (
            (
                "The maps of sigma_p_inf_2 and sigma_r_inf_inf have a second scale on their colour bar: the tool's "
                "worst position error in micrometres and its rotation error in arc-minutes"
                if robot.turns
                else "The map of sigma_p_inf_2 has a second scale on its colour bar: the tool's worst position "
                "error in micrometres"
            )
            + f", with every joint off by up to {actuator_words(robot)}."
            if len(set(np.asarray(robot.actuator_error).tolist())) == 1
            else (
                "The maps of sigma_p_inf_2 and sigma_r_inf_inf carry"
                if robot.turns
                else "The map of sigma_p_inf_2 carries"
            )
            + " no second scale here: the joints' error "
            f"bounds differ ({actuator_words(robot)}), so the tool's error is not one multiple of the "
            "per-radian sensitivity (it is in the dataset, as position_error_mm"
            + (" and orientation_error_deg)." if robot.turns else ").")
        )
    )
    doc.p(
        "The last two maps are what the drives guarantee (docs/model.md, section 18): the largest tool speed "
        "reached in every direction with no joint beyond its speed, and the largest force held in every "
        f"direction with no joint beyond its torque ({drive_words(robot)} per joint; higher is better, and the "
        "force falls to 0 at a parallel singularity)."
    )
    empty = sorted({sl["z"] for sl in slices} - {sl["z"] for sl in slices if sl["theoretical"].any()})
    if empty:
        doc.p(
            f"No pose is reachable at z = {', '.join(f'{z:g}' for z in empty)} mm, at any rotation asked for: "
            "those rows of the maps are blank."
        )
    for name in own_names(study.robot, MAP_INDICES):
        doc.figure(f"map_{name}", f"`{name}` [{UNITS[name]}] at z = {', '.join(f'{z:g}' for z in study.zs)} mm.")


def drive_words(robot) -> str:
    """The drives' bounds in words: "360 deg/s and 150 N m" (each joint's where they differ)."""
    speeds = sorted({round(float(v), 6) for v in to_degrees(robot.drives.max_speed)})
    torques = sorted({round(float(v), 6) for v in robot.drives.max_torque})
    return ("/".join(f"{v:g}" for v in speeds) + " deg/s") + " and " + ("/".join(f"{v:g}" for v in torques) + " N m")


def section_approximations(doc, study, approx, sl):
    """Section 5: the SVD shortcuts against the exact values, as a table and maps on one slice.

    The maps are drawn on the study's executor; returns the Pending drawing.
    """
    robot, root = study.robot, study.root
    doc.h2("5. Exact sensitivities against the SVD shortcuts")
    doc.p(
        "Most papers use the singular values of J in place of the sensitivities. This table shows how far "
        "each shortcut is from the exact value it stands in for, as the ratio approx/exact over the "
        "collision-free workspace (up to 100,000 poses). An upper bound never falls below 1, a lower bound "
        "never rises above it (both are proven: sensitivity/approximations.py says why, and the tests check "
        "them on random K); the share of poses below 1 is given for each. "
        + (
            "`svd_J` bounds sigma_p_2_2 from above, in mixed units. "
            if robot.turns
            else "`svd_J` is sigma_p_2_2 itself here (J has no rotation row: it is J_p; the share below 1 is "
            "rounding at poses near a singularity). "
        )
        + "`svd_Jp` is exactly sigma_p_2_2: it never exceeds sigma_p_inf_2 (the ball of "
        "joint errors lies in their box), but against sigma_p_inf_inf it falls on either side."
    )
    doc.table(
        [
            "approximation",
            "exact",
            "kind",
            "median",
            "95th pct",
            "max",
            "min",
            "share below 1",
            "worst at (x, y, z, alpha)" if robot.turns else "worst at (x, y, z)",
        ],
        [
            [
                f"`{r['approximation']}`",
                f"`{r['exact']}`",
                r["kind"],
                fmt(r["median"]),
                fmt(r["p95"]),
                fmt(r["max"]),
                fmt(r["min"]),
                fmt(r["under_estimates"], 3),
                "(" + ", ".join(f"{v:g}" for v in r["worst_pose"]) + ")" if r["worst_pose"] else "-",
            ]
            for r in approx
        ],
    )
    theo = sl["theoretical"]
    iy, ix = np.nonzero(theo)
    P = np.column_stack([sl["x"][ix], sl["y"][iy], np.full(len(ix), sl["z"]), np.full(len(ix), sl["alpha"])])
    K = robot.inverse_jacobian(P)
    a = svd_approximations(K, *columns(robot))
    own = own_names(robot, SIGMA_KEYS)
    pairs = [(n, next(iter(kinds))) for n, kinds in APPROXIMATES.items() if next(iter(kinds)) in own]
    images = []
    for name, target in pairs:
        img = np.full(theo.shape, np.nan)
        img[iy, ix] = a[name] / sl[target][iy, ix]
        images.append(img)
    keep = {k: sl[k] for k in ("x", "y", "z", "alpha", "turns", "collision_free") if k in sl}
    doc.figure("approximations", "Where each shortcut errs: the ratio approx/exact on one slice.")
    job = (_approximation_figure, (pairs, images, keep))
    return in_background(study, render_job, [job], lambda i, im: write_figure(im, root, "approximations"))


def _approximation_figure(data):
    """The maps of approx/exact of each shortcut on one slice: ``data`` = (pairs, ratio images, slice)."""
    pairs, images, sl = data
    plt = setup()
    fig, axes = plt.subplots(1, len(pairs), figsize=(3.3 * len(pairs) + 1, 3.6), squeeze=False, layout="constrained")
    from matplotlib.colors import LogNorm

    norm = LogNorm(0.25, 4.0)
    x, y = sl["x"], sl["y"]
    step = x[1] - x[0]
    for k, ((name, target), img) in enumerate(zip(pairs, images)):
        ax = axes[0, k]
        im = ax.imshow(
            np.ma.masked_invalid(img),
            origin="lower",
            cmap="RdBu_r",
            norm=norm,
            extent=(x[0] - step / 2, x[-1] + step / 2, y[0] - step / 2, y[-1] + step / 2),
        )
        free = sl["collision_free"].astype(float)
        if 0 < free.sum() < free.size:
            ax.contour(x, y, free, levels=[0.5], colors="k", linewidths=0.8)
        ax.set_aspect("equal")
        ax.set_title(f"{name} / {target}", fontsize=9)
        ax.set_xlabel("x [mm]")
        if k == 0:
            ax.set_ylabel("y [mm]")
    # in two lines: on one it is longer than the figure is tall, and both ends were cut off
    label = "approx / exact (log scale)\nred over-, blue under-estimates"
    fig.colorbar(im, ax=axes, label=label, shrink=0.9)
    turned = f", alpha = {to_degrees(sl['alpha']):g}°" if sl.get("turns", True) else ""
    fig.suptitle(f"SVD shortcuts over their exact values at z = {sl['z']:g} mm" + turned)
    return fig
