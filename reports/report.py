"""``deltasens report``: the whole study of one robot, as HTML, Markdown, figures and data."""

from __future__ import annotations

import csv
import io
import json
import shutil
import sys
from pathlib import Path

import numpy as np

from sensitivity import APPROXIMATES, SIGMA_KEYS, svd_approximations
from workspace.checkpoint import ChunkStore, run_key
from workspace.dataset import UNITS, cfw_table_from_store, to_dataset, write_csv, write_netcdf_from_store
from workspace.executor import connect
from workspace.indices import ROTATION, TRANSLATION
from workspace.sweep import lazy_arrays, plan, sweep_to_store

from .document import Document
from .maps import plot_index_maps
from .slices import compute_slice
from .style import INDEX_INFO, MAP_INDICES, setup
from .tables import approximation_rows, certificate, free_poses, global_rows, paper_test_rows
from .views import draw_robot, plot_section, plot_workspace_3d

SUMMARY = "summary.json"


class ReportFolderError(ValueError):
    """The output folder holds something the report must not overwrite."""


def check_out_dir(out: Path, robot) -> None:
    """Refuse (before any work) to overwrite another robot's report or a folder that is not a report."""
    if not out.exists():
        return
    if not out.is_dir():
        raise ReportFolderError(f"--out: {str(out)!r} exists and is not a folder")
    summary = out / SUMMARY
    if summary.exists():
        try:
            old = json.loads(summary.read_text())["robot"]
        except (ValueError, KeyError, OSError):
            raise ReportFolderError(f"--out: {str(summary)!r} is not a deltasens summary; not overwriting") from None
        if old != robot.to_dict():
            raise ReportFolderError(
                f"--out: {str(out)!r} holds the report of a different robot ({old.get('name')!r}); "
                "choose another folder or delete it"
            )
    elif any(out.iterdir()):
        raise ReportFolderError(f"--out: {str(out)!r} is not empty and holds no deltasens report; not overwriting")


def _say(quiet, text):
    if not quiet:
        print(f"deltasens report: {text}", file=sys.stderr, flush=True)


def _save(fig, root: Path, stem: str):
    """PNG and SVG of a figure under figures/ (no timestamps, so runs are identical)."""
    plt = setup()
    # constrained layout already fits its figure; "tight" would lay it out twice
    tight = None if fig.get_layout_engine() is not None else "tight"
    for ext in ("png", "svg"):
        meta = {"Software": None} if ext == "png" else {"Date": None, "Creator": None}
        fig.savefig(root / "figures" / f"{stem}.{ext}", bbox_inches=tight, metadata=meta)
    plt.close(fig)


def _fmt(v, digits=4):
    if isinstance(v, (int, np.integer)):
        return f"{int(v):,d}"
    if v is None or not np.isfinite(v):
        return "-"
    return f"{v:.{digits}g}"


def _write_csv(rows, path):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (json.dumps(v) if isinstance(v, list) else v) for k, v in r.items()})
    Path(path).write_text(buf.getvalue())


def _pick(values, count=3):
    """Up to ``count`` indices spread over a list: first, middle, last."""
    n = len(values)
    return sorted(set(np.linspace(0, n - 1, min(count, n)).round().astype(int).tolist()))


def build_report(
    robot,
    out,
    step=20.0,
    alpha=None,
    zs=(450.0, 850.0),
    slice_step=None,
    scheduler=None,
    workers=None,
    quiet=False,
    certificate_poses=3000,
    collision_method="exact",
) -> dict:
    """Run the study and write the report folder; returns the summary (what summary.json holds).

    Parameters
    ----------
    robot : Robot
    out : path of the report folder (refused if it holds another robot's report)
    step : 3-D grid step [mm]
    alpha : rotations [rad] (default 0, 15, ..., 90 deg)
    zs : heights of the slice maps [mm]
    slice_step : x-y step of the slices [mm] (default step / 4)
    certificate_poses : collision-free poses recomputed by both methods
    """
    out = Path(out)
    alpha = np.radians(np.arange(0, 91, 15.0)) if alpha is None else np.asarray(alpha, dtype=float)
    zs = [float(z) for z in zs]
    for z in zs:
        if not (np.isfinite(z) and z > 0):
            raise ValueError(f"--z: every slice height must be a positive number of mm (z down); got {z:g}")
    slice_step = step / 4 if slice_step is None else slice_step
    if not (np.isfinite(slice_step) and slice_step > 0):
        raise ValueError(f"--slice-step: expected a positive number of mm, got {slice_step!r}")
    check_out_dir(out, robot)
    grid = plan(robot, step, alpha)
    client = connect(scheduler) if scheduler else None
    tmp = out.with_name(f".{out.name}.partial")
    if tmp.exists():
        shutil.rmtree(tmp)
    (tmp / "figures").mkdir(parents=True)
    # the sweep's finished chunks live beside the report until it is complete, so
    # an interrupted report started again with the same arguments resumes from them
    store = ChunkStore(out.with_name(f".{out.name}.chunks-{run_key(robot, grid, collision_method)}"))
    try:
        summary = _build(
            robot, tmp, grid, alpha, zs, slice_step, client, workers, quiet, certificate_poses, collision_method, store
        )
        if out.exists():
            old = out.with_name(f".{out.name}.old")
            if old.exists():
                shutil.rmtree(old)
            out.rename(old)
            tmp.rename(out)
            shutil.rmtree(old)
        else:
            tmp.rename(out)
        store.remove()
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return summary


def _build(robot, root, grid, alpha, zs, slice_step, client, workers, quiet, n_cert, method, store):
    plt = setup()
    alpha_deg = np.round(np.degrees(alpha), 9)  # 15, not 14.999999999999998
    _say(quiet, f"sweeping {grid.size:,d} poses ({grid.step:g} mm grid, {len(alpha)} alpha)")
    # the results live in the chunk files only; the dataset reads them alpha by
    # alpha, so memory is bounded by one alpha's slice, not by the grid
    sweep_to_store(robot, grid, store, method, workers=workers, client=client, quiet=quiet)
    ds = to_dataset(robot, grid, lazy_arrays(grid, store), method)
    cfw = cfw_table_from_store(grid, store)
    glob = global_rows(ds)
    _say(quiet, "the paper's collision test, the SVD shortcuts and the certificate")
    paper = paper_test_rows(robot, ds, grid)
    P_all = free_poses(ds, limit=100_000)
    approx, _ = approximation_rows(robot, P_all)
    cert = certificate(robot, free_poses(ds, limit=n_cert))
    _say(quiet, f"slices at z = {', '.join(f'{z:g}' for z in zs)} mm ({slice_step:g} mm x-y grid)")
    # the slices span the 3-D grid's x-y extent (already the robot's default bounds)
    bounds_xy = ((float(grid.x[0]), float(grid.x[-1])), (float(grid.y[0]), float(grid.y[-1])))
    # the slice the approximation maps are drawn on: the last z asked for, at the first alpha
    slices = [compute_slice(robot, zs[-1], alpha[0], slice_step, bounds_xy)]

    _say(quiet, "figures")
    doc = Document(f"deltasens report: robot {robot.name!r}")
    _section_robot(doc, robot, root, plt)
    _section_workspace(doc, ds, root, alpha_deg, plt)
    _section_cfw(doc, cfw, root, plt)
    _section_maps(doc, robot, zs, alpha, slice_step, bounds_xy, root, workers)
    _section_approximations(doc, robot, approx, slices, root, plt)
    _section_certificate(doc, cert, paper)
    _section_global(doc, glob, root, plt)

    _say(quiet, "data")
    write_netcdf_from_store(robot, grid, store, method, root / "workspace.nc")
    write_csv(cfw, root / "cfw.csv")
    _write_csv(glob, root / "global.csv")
    _write_csv(approx, root / "approximations.csv")
    summary = {
        "robot": robot.to_dict(),
        "grid": {
            "step_mm": grid.step,
            "alpha_deg": alpha_deg.tolist(),
            "bounds_mm": {c: [float(getattr(grid, c)[0]), float(getattr(grid, c)[-1])] for c in ("x", "y", "z")},
            "poses": grid.size,
            "collision_method": method,
        },
        "slices": {"z_mm": zs, "step_mm": slice_step},
        "cfw": cfw,
        "global": glob,
        "approximations": approx,
        "certificate": cert,
        "paper_collision_test": paper,
    }
    (root / SUMMARY).write_text(json.dumps(summary, indent=1, allow_nan=True))
    (root / "report.md").write_text(doc.markdown())
    (root / "report.html").write_text(doc.html(root))
    return summary


def _section_robot(doc, robot, root, plt):
    doc.h2("1. The robot")
    g = robot.to_dict()
    doc.p(
        "A 4-DOF (3T1R) delta robot: four RUU chains drive a platform that translates and turns about the "
        "vertical axis z, which points down, towards the conveyor. Lengths are in mm and angles in degrees "
        "here; every number of this report follows the project's model (MODEL.md). The joint limits and "
        "bodies are those of the robot file; the paper gives no numbers for them."
    )
    rows = [
        [f"`{sec}.{k}`", v if not isinstance(v, list) else ", ".join(f"{x:g}" for x in v)]
        for sec in ("geometry", "indices", "limits", "bodies", "conveyor")
        for k, v in g[sec].items()
    ]
    doc.table(["field", "value"], rows)
    ax = draw_robot(robot, [0.0, 0.0, 850.0, 0.0])
    _save(ax.figure, root, "robot")
    doc.figure(
        "robot",
        "The robot at the central pose z = 850 mm, alpha = 0: upper arms (red), forearms (blue), "
        "platform disc, tool and the top of the conveyor.",
    )


def _section_workspace(doc, ds, root, alpha_deg, plt):
    doc.h2("2. Workspace (the paper's Figs. 4-6)")
    doc.p(
        "Each pose of the grid passes four filters in turn. It must be reachable and not singular (the "
        "theoretical workspace). It must be inside every joint limit: actuated angle, elbow fold and "
        "U-joint tilt. No two links of different chains may touch; the test is the exact segment-segment "
        "distance between capsules. And no link, neither the platform nor the tool, may enter the conveyor. "
        "The 3-D views show the surface of what remains, with the poses that each filter removed in red. "
        "The sections cut the workspace at y = 0 and colour each point by the filter that removed it."
    )
    picks = _pick(alpha_deg)
    views = (
        ("limits", "joint limits", lambda s: (s["within_limits"], s["theoretical"] & ~s["within_limits"])),
        (
            "links",
            "link collisions",
            lambda s: (s["within_limits"] & ~s["link_collision"], s["within_limits"] & s["link_collision"]),
        ),
        (
            "conveyor",
            "the conveyor",
            lambda s: (
                s["collision_free"],
                s["within_limits"] & ~s["link_collision"] & s["conveyor_collision"],
            ),
        ),
    )
    for stem, words, masks in views:
        fig = plt.figure(figsize=(5.0 * len(picks), 4.8))
        for k, ia in enumerate(picks):
            sub = {
                n: ds[n].isel(alpha=ia).values.astype(bool)
                for n in (
                    "theoretical",
                    "within_limits",
                    "link_collision",
                    "conveyor_collision",
                    "collision_free",
                )
            }
            kept, removed = masks(sub)
            ax = fig.add_subplot(1, len(picks), k + 1, projection="3d")
            plot_workspace_3d(ds, ia, kept, removed, f"alpha = {alpha_deg[ia]:g}°", ax=ax)
        fig.suptitle(f"Removed by {words} (red) from the workspace that was left before (blue surface)")
        _save(fig, root, f"workspace_{stem}")
        doc.figure(f"workspace_{stem}", f"Poses removed by {words}, for several alpha.")
    fig, axes = plt.subplots(1, len(picks), figsize=(5.2 * len(picks), 4.4), squeeze=False)
    for k, ia in enumerate(picks):
        plot_section(ds, ia, ax=axes[0, k])
    fig.tight_layout()
    _save(fig, root, "sections")
    doc.figure("sections", "Sections at y = 0: collision-free (blue), and where each filter removed poses.")


def _section_cfw(doc, cfw, root, plt):
    doc.h2("3. The CFW table (the paper's Table 1)")
    doc.p(
        "The CFW index of the paper (eq. 14) is eta = N(collision-free) / N(joint-limited), per alpha. It is "
        "given for link collisions only (`eta_links`) and for links plus the conveyor (`eta_all`). Volumes are "
        "the counts times the cell volume (step cubed), in litres. GCI is the global conditioning index, the "
        "mean of 1/kappa over the collision-free workspace."
    )
    doc.table(
        [
            "alpha [deg]",
            "theoretical",
            "joint-limited",
            "link-free",
            "collision-free",
            "V limited [L]",
            "V free [L]",
            "eta_links",
            "eta_all",
            "GCI",
        ],
        [
            [
                _fmt(r["alpha_deg"]),
                _fmt(r["theoretical"]),
                _fmt(r["joint_limited"]),
                _fmt(r["link_free"]),
                _fmt(r["collision_free"]),
                _fmt(r["joint_limited_l"]),
                _fmt(r["collision_free_l"]),
                _fmt(r["eta_links"]),
                _fmt(r["eta_links_conveyor"]),
                _fmt(r["gci"], 3),
            ]
            for r in cfw
        ],
    )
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
    _save(fig, root, "eta")
    doc.figure("eta", "The CFW index against the platform rotation alpha.")


def draw_maps(robot, zs, alpha, slice_step, bounds_xy, names, root):
    """Compute the slices and save the maps of ``names`` (a worker's share of the figures)."""
    slices = [compute_slice(robot, z, a, slice_step, bounds_xy) for z in zs for a in alpha]
    for name in names:
        _save(plot_index_maps(slices, name, zs, alpha), Path(root), f"map_{name}")


def _section_maps(doc, robot, zs, alpha, slice_step, bounds_xy, root, workers):
    doc.h2("4. z-slice maps (the paper's Figs. 7-9, and all eight sensitivities)")
    doc.p(
        "Each slice is computed at exactly the z asked for, on its own x-y grid, which is finer than the 3-D "
        "grid. The values cover the theoretical workspace; the black line bounds the collision-free part, "
        "and unreachable points are blank. Each index has one colour scale for all its slices, spanning "
        "its 1st to 99th percentile, so the slices compare at a glance. The scale is logarithmic where the "
        "index spans decades. Near the parallel singularities (the bright curves) the sensitivities and the "
        "manipulability grow without bound. sigma_p is in mm of platform error per rad of actuator error, "
        "and sigma_r in rad/rad."
    )
    # the maps are the slow part of the report (matplotlib): draw them on the local
    # cores, each process recomputing the (cheap, deterministic) slices
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    n = max(1, min(workers or os.cpu_count() or 1, len(MAP_INDICES)))
    shares = [MAP_INDICES[k::n] for k in range(n)]
    if n == 1:
        draw_maps(robot, zs, alpha, slice_step, bounds_xy, shares[0], root)
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            jobs = [pool.submit(draw_maps, robot, zs, alpha, slice_step, bounds_xy, s, str(root)) for s in shares]
            for job in jobs:
                job.result()
    for name in MAP_INDICES:
        doc.figure(f"map_{name}", f"`{name}` [{UNITS[name]}] at z = {', '.join(f'{z:g}' for z in zs)} mm.")


def _section_approximations(doc, robot, approx, slices, root, plt):
    doc.h2("5. Exact sensitivities against the SVD shortcuts")
    doc.p(
        "Most papers use the singular values of J in place of the sensitivities. This table shows how far "
        "each shortcut is from the exact value it stands in for, as the ratio approx/exact over the "
        "collision-free workspace (up to 100,000 poses). A guaranteed bound never falls below 1. The others "
        "can under-estimate the worst error, and the share of poses where they do is given. `svd_Jp` is "
        "exactly sigma_p_2_2, so against the box-bounded (inf) sensitivities it always under-estimates."
    )
    doc.table(
        [
            "approximation",
            "exact",
            "bound?",
            "median",
            "95th pct",
            "max",
            "min",
            "share below 1",
            "worst at (x, y, z, alpha)",
        ],
        [
            [
                f"`{r['approximation']}`",
                f"`{r['exact']}`",
                "yes" if r["guaranteed_bound"] else "no",
                _fmt(r["median"]),
                _fmt(r["p95"]),
                _fmt(r["max"]),
                _fmt(r["min"]),
                _fmt(r["under_estimates"], 3),
                "(" + ", ".join(f"{v:g}" for v in r["worst_pose"]) + ")",
            ]
            for r in approx
        ],
    )
    sl = slices[0]
    theo = sl["theoretical"]
    iy, ix = np.nonzero(theo)
    P = np.column_stack([sl["x"][ix], sl["y"][iy], np.full(len(ix), sl["z"]), np.full(len(ix), sl["alpha"])])
    K = robot.inverse_jacobian(P)
    a = svd_approximations(K, ROTATION, TRANSLATION)
    pairs = [(n, t[0]) for n, (t, _) in APPROXIMATES.items()]
    fig, axes = plt.subplots(1, len(pairs), figsize=(3.3 * len(pairs) + 1, 3.6), squeeze=False, layout="constrained")
    from matplotlib.colors import LogNorm

    norm = LogNorm(0.25, 4.0)
    x, y = sl["x"], sl["y"]
    step = x[1] - x[0]
    for k, (name, target) in enumerate(pairs):
        img = np.full(theo.shape, np.nan)
        img[iy, ix] = a[name] / sl[target][iy, ix]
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
    fig.colorbar(im, ax=axes, label="approx / exact (log scale; red over-, blue under-estimates)", shrink=0.9)
    fig.suptitle(f"SVD shortcuts over their exact values at z = {sl['z']:g} mm, alpha = {np.degrees(sl['alpha']):g}°")
    _save(fig, root, "approximations")
    doc.figure("approximations", "Where each shortcut errs: the ratio approx/exact on one slice.")


def _section_certificate(doc, cert, paper):
    doc.h2("6. Certificate")
    doc.p(
        f"The closed forms and the convex programs (LP, SOCP and SDP, solved with Clarabel, each block checked "
        f"on its own for feasibility and duality gap) were run again on {cert['poses']:,d} collision-free poses. "
        f"{cert['certified']:,d} of them were certified optimal. The largest relative disagreement over all "
        f"eight sensitivities is {_fmt(cert['overall_max_relative_difference'], 3)}, and the project's "
        "tolerance is 1e-7. Convex solver statuses: "
        + ", ".join(f"{k}: {v:,d}" for k, v in cert["convex_statuses"].items())
        + "."
    )
    doc.table(
        ["sensitivity", "max relative difference"],
        [[f"`{k}`", _fmt(v, 3)] for k, v in cert["max_relative_difference"].items()],
    )
    doc.p(
        "The paper's projection test against the exact segment distance, counting link collisions in the "
        "joint-limited workspace. The paper's test never finds a collision that the exact test does not, "
        "but it misses those whose closest points are at a segment's end."
    )
    doc.table(
        ["alpha [deg]", "exact", "paper's test", "missed by the paper's test", "false alarms"],
        [
            [
                _fmt(r["alpha_deg"]),
                _fmt(r["exact_link_collisions"]),
                _fmt(r["paper_link_collisions"]),
                _fmt(r["missed_by_paper"]),
                _fmt(r["false_by_paper"]),
            ]
            for r in paper
        ],
    )


def _section_global(doc, glob, root, plt):
    doc.h2("7. Global figures")
    doc.p(
        "Over the collision-free workspace of each alpha: the global conditioning index (the mean of 1/kappa), "
        "and for each sensitivity its median, 95th percentile and worst (largest) value. The collision-free "
        "workspace can come close to parallel singularities, where the sensitivities grow without bound. "
        "Their worst values and means are then dominated by a few poses, and the median and 95th percentile "
        "describe the bulk of the workspace."
    )
    doc.table(
        ["alpha [deg]", "poses", "GCI", "min 1/kappa"] + [f"`{k}` median / 95% / max" for k in SIGMA_KEYS],
        [
            [_fmt(r["alpha_deg"]), _fmt(r["poses"]), _fmt(r["gci"], 3), _fmt(r["dexterity_min"], 3)]
            + [f"{_fmt(r[k + '_median'])} / {_fmt(r[k + '_p95'])} / {_fmt(r[k + '_max'])}" for k in SIGMA_KEYS]
            for r in glob
        ],
    )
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
    _save(fig, root, "global")
    doc.figure(
        "global",
        "Global conditioning index, and the median and 95th percentile of three translation "
        "sensitivities, against alpha (collision-free workspace).",
    )
