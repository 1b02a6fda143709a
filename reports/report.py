"""``deltasens report``: the whole study of one robot, as HTML, Markdown, figures and data.

:func:`build_report` checks everything first, then sweeps the grid (resumable
chunk files), computes the slices, the shortcuts and the certificate, and lets
:mod:`reports.sections` and its neighbours write the eleven sections.  The folder is built under
a temporary name and renamed at the end.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from workspace.csv_text import dict_rows_text
from workspace.errors import ParameterError
from workspace.filters.evaluate import SOLVER_CODES, SOLVER_STATUS, check_method, own_names
from workspace.json_text import json_text
from workspace.runs import warmup
from workspace.runs.checkpoint import ChunkStore
from workspace.runs.dataset import cfw_table_from_store, to_dataset, write_csv, write_netcdf_from_store
from workspace.runs.executor import check_workers, connected, local_pool
from workspace.runs.folder import OutputFolder, files_under, write_file
from workspace.runs.grid import Grid, check_distinct
from workspace.runs.linear_model import NEEDED as LINEAR_NEEDED
from workspace.runs.linear_model import linear_model_table
from workspace.runs.sweep import check_arrays_fit, lazy_arrays, plan, resumable_store, sweep_to_store
from workspace.units import display_degrees, from_degrees

from . import sections
from .assumptions_section import WHAT_IF_COARSER, assumptions_part, what_if_job
from .background import Later, in_background
from .certificate_section import section_certificate
from .cycle_section import CycleMapJob, section_cycle
from .document import Document
from .global_section import section_global
from .heights_section import section_working_heights, working_heights
from .linear_section import section_linear_model
from .one_rotation import slice_heights, without_rotation
from .slices import compute_slices
from .tables import approximation_rows, certificate, free_poses, global_rows, paper_test_rows
from .usable_section import section_usable, usable_levels_job
from .workspace_section import section_workspace, start_views

SUMMARY = "summary.json"

#: The report's rotations when none are given: 0, 15, ..., 90 deg.
DEFAULT_ALPHA_DEG = np.arange(0, 91, 15.0)


class ReportFolderError(ParameterError):
    """The output folder holds something the report must not overwrite."""

    def __init__(self, detail: str):
        super().__init__("out", detail)


#: The files of a report outside its figures/ folder.
TOP_FILES = ("report.html", "report.md", SUMMARY, "workspace.nc", "cfw.csv", "global.csv", "approximations.csv")


def _legacy_files(folder: Path) -> list[str]:
    """What a report written before manifests existed holds: its named files and figures."""
    names = list(TOP_FILES)
    figures = folder / "figures"
    return names + ([f"figures/{p.name}" for p in figures.iterdir()] if figures.is_dir() else [])


def _legacy_identity(folder: Path):
    try:
        return json.loads((folder / SUMMARY).read_text())["robot"]
    except (ValueError, KeyError, OSError, TypeError):
        raise ReportFolderError(f"{str(folder / SUMMARY)!r} is not a deltasens summary; not overwriting") from None


def open_report_folder(out, robot) -> OutputFolder:
    """The report's folder, locked and checked before any work.

    Refused if it holds another robot's report, another command's outputs, or
    files of the user's and no report.  The caller closes it.
    """
    folder = OutputFolder(
        out, "report", identity=robot.to_dict(), legacy={"report": (SUMMARY, _legacy_files, _legacy_identity)}
    )
    folder.open()
    try:
        # the figures' names follow the heights and rotations asked for: none of the user's may stand among them
        folder.refuse_overwriting(TOP_FILES, folders=("figures",))
    except BaseException:
        folder.close()
        raise
    return folder


@dataclass(frozen=True)
class Study:
    """Everything one report run works with, checked before the run starts.

    Attributes
    ----------
    robot : Robot
    root : the folder being written (the temporary one until the end)
    grid : the 3-D grid of the sweep
    alpha : rotations [rad]
    zs : heights of the slice maps [mm]
    slice_step : x-y step of the slices [mm]
    certificate_poses : collision-free poses recomputed by both methods
    collision_method : {"exact", "paper"}
    store : the sweep's ChunkStore (inside the report folder until the report is complete)
    client, workers, quiet : where and how the grids run (see workspace.runs.executor.run)
    pool : the report's local worker processes (None: one process, or a Dask client)
    """

    robot: object
    root: Path
    grid: object
    alpha: np.ndarray
    zs: list
    slice_step: float
    certificate_poses: int
    collision_method: str
    store: ChunkStore
    client: object = None
    workers: int | None = None
    quiet: bool = False
    pool: object = None  # local worker processes kept for the whole report (workspace.runs.executor.local_pool)
    method: str = "closed"  # where the sensitivities come from: "closed" or "convex"
    robot_fields: object = None  # the fields the user's robot file set (None: not read from a file)
    bounds: tuple | None = None  # the 3-D grid's bounds as the user gave them (None: the robot's reach)


def _say(quiet, text):
    if not quiet:
        print(f"deltasens report: {text}", file=sys.stderr, flush=True)


def _write_rows(rows, path):
    write_file(path, dict_rows_text(rows, cell=lambda v: json.dumps(v) if isinstance(v, list) else v))


def build_report(
    robot,
    out,
    step=20.0,
    alpha=None,
    zs=None,
    slice_step=None,
    scheduler=None,
    workers=None,
    quiet=False,
    certificate_poses=3000,
    collision_method="exact",
    bounds=None,
    method="closed",
    robot_fields=None,
) -> dict:
    """Run the study and write the report folder; returns the summary (what summary.json holds).

    Parameters
    ----------
    robot : Robot
    out : path of the report folder (refused if it holds another robot's report,
        another command's outputs or files of the user's and no report; a rerun
        replaces the files deltasens wrote there and nothing else)
    step : 3-D grid step [mm]
    alpha : rotations [rad], distinct (default 0, 15, ..., 90 deg)
    zs : heights of the slice maps [mm], distinct (default: the paper's 450 and 850 mm for its kind of robot;
        for another, half-way and three quarters down the grid's z range, to 10 mm: :func:`slice_heights`)
    slice_step : x-y step of the slices [mm] (default step / 4)
    scheduler : address of a Dask scheduler to run the grids on (default: local processes)
    workers : local processes (default: all cores)
    certificate_poses : collision-free poses recomputed by both methods
    collision_method : {"exact", "paper"}
    bounds : ((x0, x1), (y0, y1), (z0, z1)) [mm] of the 3-D grid (default: from the geometry)
    method : {"closed", "convex"}: where every sensitivity stored or drawn comes from
    robot_fields : set of the robot-file fields the user's robot file set (``"limits.theta_min_deg"``;
        :func:`workspace.design.assumptions.given_fields`), None when the robot was not read from a file: the
        sources of section 10 and of summary.json's ``assumptions``
    """
    alpha = from_degrees(DEFAULT_ALPHA_DEG) if alpha is None else np.asarray(alpha, dtype=float)
    check_distinct(alpha, "alpha")
    zs = None if zs is None else [float(z) for z in zs]
    for z in zs or ():
        if not (np.isfinite(z) and z > 0):
            raise ParameterError("zs", f"every slice height must be a positive number of mm (z down); got {z:g}")
    if zs is not None:
        check_distinct(zs, "zs")
    check_workers(workers)
    check_method(method)
    if robot_fields is not None and not (
        isinstance(robot_fields, (set, frozenset, list, tuple)) and all(isinstance(f, str) for f in robot_fields)
    ):
        raise ParameterError("robot_fields", f"expected a set of robot-file field names, got {robot_fields!r}")
    if not scheduler and workers != 1:
        warmup.start()  # the sensitivity kernels compile elsewhere while the bounds are scanned here
    grid = plan(robot, step, alpha, bounds)  # checks the step and the bounds first
    coarse = WHAT_IF_COARSER * grid.step
    try:  # section 10's grid, before any work: a small robot may have room for the report's grid only
        plan(robot, coarse, alpha, bounds)
    except ParameterError as exc:
        raise ParameterError(
            "step",
            f"section 10's what-if table is computed at {WHAT_IF_COARSER:g} x the step, and "
            f"{exc.detail.split(': ', 1)[-1]}",
        ) from None
    zs = slice_heights(robot, grid) if zs is None else zs
    slice_name = "step" if slice_step is None else "slice_step"  # a default follows the step: blame that
    slice_step = grid.step / 4 if slice_step is None else slice_step
    number = not isinstance(slice_step, bool) and isinstance(slice_step, (int, float))
    if not (number and np.isfinite(slice_step) and slice_step > 0):
        raise ParameterError("slice_step", f"expected a positive number of mm, got {slice_step!r}")
    if isinstance(certificate_poses, bool) or not isinstance(certificate_poses, int) or certificate_poses < 1:
        raise ParameterError("certificate_poses", f"expected a whole number >= 1, got {certificate_poses!r}")
    slices = Grid.at_heights(slice_step, (grid.x[0], grid.x[-1]), (grid.y[0], grid.y[-1]), zs, alpha, slice_name)
    check_arrays_fit(slices, np.float64, slice_name)  # the slices are held in memory (float64, for the maps)
    if min(len(slices.x), len(slices.y)) < 2:
        raise ParameterError(
            slice_name, f"{slice_step:g} mm leaves fewer than 2 points across the workspace; use a finer step"
        )
    checked = dict(
        robot=robot,
        grid=grid,
        alpha=alpha,
        zs=zs,
        slice_step=slice_step,
        certificate_poses=certificate_poses,
        collision_method=collision_method,
        method=method,
        workers=workers,
        quiet=quiet,
        robot_fields=robot_fields,
        bounds=bounds,
    )
    with connected(scheduler) as client:  # closed at the end: a library caller keeps no stale client
        return _run_report(out, client, checked)


def _run_report(out, client, checked: dict) -> dict:
    """The report's run into its folder; ``checked``: the :class:`Study` fields :func:`build_report` checked."""
    robot, grid, quiet = checked["robot"], checked["grid"], checked["quiet"]
    folder = open_report_folder(out, robot)
    try:
        folder.say_followed(quiet)
        # the finished chunks live in the folder until the report is complete, so an
        # interrupted report started again with the same arguments resumes from them
        store = resumable_store(folder.path, robot, grid, checked["collision_method"], checked["method"])
        stage = folder.staging()
        (stage / "figures").mkdir()
        # one set of processes for every grid and the maps
        with local_pool(checked["workers"], client) as pool:
            study = Study(root=stage, store=store, client=client, pool=pool, **checked)
            summary = _build(study)
        folder.install(stage, files_under(stage))
        folder.remove_saved_runs(store.folder, quiet)
    finally:
        folder.close()
    return summary


def solver_outcomes(ds) -> dict:
    """{outcome: number of poses} of the dataset's solver_status, alpha by alpha (bounded memory)."""
    counts = dict.fromkeys(SOLVER_CODES, 0)
    for ia in range(ds.sizes["alpha"]):
        codes = ds[SOLVER_STATUS].isel(alpha=ia).values
        for name, code in SOLVER_CODES.items():
            counts[name] += int((codes == code).sum())
    return counts


def _certificate(job) -> dict:
    robot, poses = job
    return certificate(robot, poses)


def _build(study: Study) -> dict:
    """The study itself, written into ``study.root``."""
    robot, grid, root, quiet = study.robot, study.grid, study.root, study.quiet
    alpha_deg = display_degrees(study.alpha)
    _say(quiet, f"sweeping {grid.size:,d} poses ({grid.step:g} mm grid, {len(study.alpha)} alpha)")
    # the results live in the chunk files only; the dataset reads them alpha by
    # alpha, so memory is bounded by one alpha's slice, not by the grid
    sweep_to_store(
        robot,
        grid,
        study.store,
        study.collision_method,
        workers=study.workers,
        client=study.client,
        quiet=quiet,
        pool=study.pool,
        method=study.method,
    )
    # the usable cylinders and the what-if table need only the chunk files and the robot: the workers
    # compute them while this process draws (each in one worker: they are many small grids)
    later_levels = Later(study, usable_levels_job, (robot, grid, study.store, alpha_deg))
    later_what_if = Later(study, what_if_job, (robot, grid, alpha_deg, study.bounds))
    cycles = CycleMapJob(study)  # section 11's map of whole cycles, on the workers too
    _say(quiet, f"slices at z = {', '.join(f'{z:g}' for z in study.zs)} mm ({study.slice_step:g} mm x-y grid)")
    # the slices span the 3-D grid's x-y extent (already the robot's default bounds)
    bounds_xy = grid.extent[:2]
    slices = compute_slices(
        robot,
        study.zs,
        study.alpha,
        study.slice_step,
        bounds_xy,
        study.workers,
        study.client,
        quiet,
        study.pool,
        study.method,
        "slice_step",
        "none",  # the maps draw the first-order indices; section 9 checks them by forward kinematics
    )
    maps = sections.start_maps(study, slices)  # drawn by the workers while the rest is computed here
    ds = to_dataset(robot, grid, lazy_arrays(grid, study.store), study.collision_method, study.method)
    picks = sections.pick(alpha_deg)
    views = start_views(study, ds, picks, alpha_deg)  # the 3-D views, drawn by the workers too
    solver_counts = solver_outcomes(ds) if study.method == "convex" else None
    cfw = cfw_table_from_store(grid, study.store, study.method)
    glob = global_rows(ds)
    _say(quiet, "the paper's collision test, the SVD shortcuts and the certificate")
    paper = paper_test_rows(robot, ds, grid)
    approx, _ = approximation_rows(robot, free_poses(ds, limit=100_000))
    cert = {}
    checking = in_background(
        study, _certificate, [(robot, free_poses(ds, limit=study.certificate_poses))], lambda i, c: cert.update(c)
    )
    _say(quiet, "figures")
    doc = Document(f"deltasens report: robot {robot.name!r}")
    drawn = [sections.section_robot(doc, study)]  # figures drawn by the workers, waited for at the end
    section_workspace(doc, ds, root, picks, alpha_deg, robot)
    sections.section_cfw(doc, cfw, root, robot.turns)
    sections.section_maps(doc, study, slices)
    # the approximation maps are drawn on the last z asked for, at the first alpha
    drawn.append(sections.section_approximations(doc, study, approx, slices[(len(study.zs) - 1) * len(study.alpha)]))
    checking.wait()
    section_certificate(doc, cert, paper, study.method, solver_counts, robot.turns)
    drawn.append(section_global(doc, study, glob))
    levels = later_levels.get()
    drawn.append(section_usable(doc, study, levels, sections.actuator_words(robot)))
    heights = working_heights(robot, levels)
    drawn.append(section_working_heights(doc, study, heights, picks, sections.actuator_words(robot)))
    linear = linear_model_table(grid, study.store.load_one, own_names(robot, LINEAR_NEEDED))
    section_linear_model(doc, linear, sections.actuator_words(robot), robot.turns)
    _say(quiet, "what the assumptions decide")
    assumed = assumptions_part(doc, study, alpha_deg, later_what_if.get())
    _say(quiet, "the standard cycle")
    cycle = section_cycle(doc, study, cycles)

    _say(quiet, "data")
    write_netcdf_from_store(robot, grid, study.store, study.collision_method, root / "workspace.nc", study.method)
    write_csv(cfw, root / "cfw.csv")
    _write_rows(glob, root / "global.csv")
    _write_rows(approx, root / "approximations.csv")
    summary = {
        "robot": robot.to_dict(),
        "grid": {
            "step_mm": grid.step,
            "alpha_deg": alpha_deg.tolist(),
            "bounds_mm": {c: [float(getattr(grid, c)[0]), float(getattr(grid, c)[-1])] for c in ("x", "y", "z")},
            "poses": grid.size,
            "collision_method": study.collision_method,
            "sensitivity_method": study.method,
        },
        "slices": {"z_mm": study.zs, "step_mm": study.slice_step},
        "cfw": cfw,
        "global": glob,
        "approximations": approx,
        "certificate": cert,
        "solver_outcomes": solver_counts,
        "paper_collision_test": paper,
        "usable": [cyl.to_dict() for _, cyl in levels],
        "linear_model": linear,
        **assumed,
        "working_heights_mm": {h.words: h.z_mm for h in heights},
        "cycle": cycle,
    }
    if not robot.turns:  # absent, not zero: the rotation of a platform that does not turn is no number of it
        summary = without_rotation(summary)
    write_file(root / SUMMARY, json_text(summary, indent=1))
    for pending in (maps, views, *drawn):
        pending.wait()
    write_file(root / "report.md", doc.markdown())
    write_file(root / "report.html", doc.html(root))
    return summary
