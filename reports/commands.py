"""What each ``deltasens`` command does once its flags are parsed: library calls and what they print.

The command line (:mod:`reports.cli`) turns flag texts into values and error
messages into flag names; here every argument is a parameter, and bad values
raise :class:`~workspace.errors.ParameterError` naming it.
"""

from __future__ import annotations

import sys
from pathlib import Path

from workspace.errors import ParameterError
from workspace.json_text import json_text
from workspace.units import from_degrees


def say(text: str, stream=None) -> None:
    """Print a line, replacing what the stream's encoding cannot show (a missing glyph is not an error)."""
    stream = stream or sys.stdout
    enc = stream.encoding or "utf-8"
    try:
        print(text.encode(enc, errors="replace").decode(enc, errors="replace"), file=stream)
    except BrokenPipeError:
        raise
    except OSError as exc:  # `> /dev/full`: say where (the fault has no file name of its own)
        where = "standard output" if stream is sys.stdout else "standard error"
        raise OSError(exc.errno, exc.strerror or str(exc), where) from None


def emit(text: str) -> None:
    """A result, on stdout."""
    say(text)


def note(text: str) -> None:
    """A remark on stderr (not an error)."""
    say(f"deltasens: note: {text}", sys.stderr)


def pose(robot, x, y, z, alpha_deg, method, as_json, worst):
    from .pose import format_json, format_text, pose_report

    res = pose_report(robot, x, y, z, alpha_deg, method, worst=worst)
    emit(format_json(res) if as_json else format_text(res))


def workspace(robot, out, step, alpha, bounds, collision, workers, scheduler, quiet, method="closed"):
    from workspace.runs.dataset import format_cfw
    from workspace.runs.study import write_workspace

    run = write_workspace(robot, out, step, alpha, bounds, collision, workers, scheduler, quiet, method)
    emit(
        f"robot {robot.name!r}, step {run.grid.step:g} mm, {run.grid.size:,d} poses, collisions: {collision}, "
        f"sensitivities: {method}"
    )
    emit(format_cfw(run.cfw))
    if method == "convex":
        missed = sum(r["not_certified"] for r in run.cfw)
        emit(
            f"{missed:,d} collision-free poses were not certified by the convex programs: their sensitivities and "
            "tool errors are NaN in workspace.nc (solver_status); the counts, volumes and GCI are closed forms"
            if missed
            else "every collision-free pose was certified by the convex programs"
        )
    emit(f"wrote {Path(out) / 'workspace.nc'} and {Path(out) / 'cfw.csv'}")


def report(robot, out, **options):
    from .report import build_report

    summary = build_report(robot, out, **options)
    emit(f"wrote the report of robot {robot.name!r} to {Path(out) / 'report.html'} (and report.md, figures/, data)")
    best = max(summary["cfw"], key=lambda r: r["collision_free"])
    if best["collision_free"] == 0:
        where = "within the grid bounds given" if options.get("bounds") else "on this grid"
        emit(f"this robot has no collision-free pose {where}; the report says which filters removed them")
        return
    agree = summary["certificate"]["overall_max_relative_difference"]
    emit(
        f"largest collision-free workspace: {best['collision_free_l']:.1f} L"
        + (f" at alpha = {best['alpha_deg']:g} deg; " if robot.turns else "; ")
        + (f"closed vs convex agree to {agree:.1e}" if agree is not None else "no pose was certified")
    )


def slice_map(robot, z, alpha_deg, index, step, out, method="closed"):
    from workspace.filters.evaluate import INDEX_NAMES, SOLVER_STATUS, check_method, variables
    from workspace.runs.grid import default_bounds
    from workspace.sizes import axis_count

    from .figure_file import check_out
    from .maps import SLICE_MARK, save_slice
    from .slices import compute_slices

    own = [n for n in INDEX_NAMES if n in variables(robot)]  # a delta3 has no rotation index
    if index not in own:
        raise ParameterError("index", f"expected one of {', '.join(own)}; got {index!r}")
    if robot.redundant and index in ("tool_force_N", "tool_torque_Nm"):  # the map would be empty
        raise ParameterError(
            "index", f"{index}: a redundant robot's forces are not computed (its torques share each force among "
            f"{robot.m} drives); its speeds are"
        )  # fmt: skip
    check_method(method)
    if not -180 <= alpha_deg <= 180:
        raise ParameterError("alpha", f"expected an angle in [-180, 180] degrees, got {alpha_deg:g}")
    if not robot.turns and alpha_deg != 0:
        raise ParameterError("alpha", f"a {robot.architecture} platform does not turn: its one rotation is 0")
    if z <= 0:
        raise ParameterError("z", f"expected a positive height in mm (z down), got {z:g}")
    if step <= 0:
        raise ParameterError("step", f"expected a positive number of mm, got {step:g}")
    out = check_out(out, SLICE_MARK)
    alpha = float(from_degrees(alpha_deg))
    bounds = default_bounds(robot, [alpha])
    across = min(axis_count(lo, hi, step) for lo, hi in bounds[:2])
    if not across >= 2:
        raise ParameterError("step", f"{step:g} mm leaves fewer than 2 points across the workspace; use a finer step")
    (sl,) = compute_slices(robot, [z], [alpha], step, bounds[:2], workers=1, method=method)
    save_slice(sl, index, out)
    where = f"z = {z:g} mm" + (f", alpha = {alpha_deg:g} deg" if robot.turns else "")
    if not sl["reachable"].any():
        note(f"no pose is reachable at {where}: the map is blank")
    elif not sl["theoretical"].any():
        note(f"every reachable pose at {where} is singular: the map is blank")
    if method == "convex":
        missed = int((sl[SOLVER_STATUS] > 0).sum())
        emit(
            f"{missed:,d} of the map's {int(sl['theoretical'].sum()):,d} poses were not certified by the convex "
            "programs: they are blank"
            if missed
            else "every pose of the map was certified by the convex programs"
        )
    emit(f"wrote {out}")


def cycle(robot, at, height, payload_kg, dwell_s, turn_deg, blend_mm, as_json, plot=None):
    from workspace.design.belt import pick_height
    from workspace.motion.pick_place import standard_cycle

    from .cycle import CYCLE_MARK, format_json, format_text, save_cycle_figure
    from .figure_file import check_out

    plot = None if plot is None else check_out(plot, CYCLE_MARK, "plot")
    res = standard_cycle(robot, at, height, payload_kg, dwell_s, turn_deg, blend_mm)
    if as_json:
        emit(format_json(robot, res))
    else:
        pick, (_, y, z) = pick_height(robot), res.pick_mm
        over = robot.conveyor.enabled and abs(y - robot.conveyor.y_center) <= robot.conveyor.half_width
        words = (
            "no belt" if pick is None
            else f"the belt's pick height is {pick:g} mm" if z != pick
            else "the tool tip on the belt" if over
            else "the tool tip at the belt's height, beside the belt"
        )  # fmt: skip
        emit(format_text(robot, res, words))
    if plot is not None:
        save_cycle_figure(robot, res, plot)
        if not as_json:
            emit(f"wrote {plot}")


def usable(robot, out, as_json, **options):
    from workspace.design.usable import write_usable

    cyl = write_usable(robot, out, **options)
    if as_json:
        emit(json_text(cyl.to_dict(), indent=2))
        return
    emit(cyl.datasheet())
    if cyl.method == "convex":
        emit(
            f"{cyl.not_certified_poses:,d} collision-free poses were not certified by the convex programs; they count "
            f"as not usable, which removed {cyl.points_removed_by_uncertified:,d} grid points that passed every other "
            "test"
            if cyl.not_certified_poses
            else "every collision-free pose was certified by the convex programs"
        )
    if cyl.front:
        emit("front (the largest diameter for each height):")
        emit(f"  {'height [mm]':>11} {'diameter [mm]':>13}")
        picks = cyl.front if len(cyl.front) <= 12 else cyl.front[:: max(1, len(cyl.front) // 12)]
        if picks[-1] != cyl.front[-1]:
            picks = [*picks, cyl.front[-1]]
        for h, d in picks:
            emit(f"  {h:>11.0f} {d:>13.0f}")
    if cyl.capability_words():
        emit(cyl.capability_words())
    if cyl.pick_words():
        emit(cyl.pick_words())
    emit(
        f"usable points: {cyl.usable_points:,d} ({cyl.usable_volume_l:.1f} L) on a {cyl.step_mm:g} mm grid; "
        f"wrote {Path(out) / 'usable.json'} and {Path(out) / 'front.csv'}"
    )


def fit(robot, out, as_json, **options):
    from workspace.design.fit import write_fit

    answer = write_fit(robot, out, **options)
    if as_json:
        emit(json_text(answer.to_dict(), indent=2))
        return
    emit(answer.words())
    emit(f"wrote {Path(out) / 'fit.json'}")


def optimize(task, out, seed, workers, scheduler, quiet, check):
    from .optimize import run_optimization

    summary = run_optimization(task, out, seed=seed, workers=workers, scheduler=scheduler, quiet=quiet, check=check)
    front = summary["front"]
    emit(
        f"{summary['evaluations']} evaluations ({summary['distinct_designs']} distinct designs, "
        f"{summary['feasible_designs']} feasible); {len(front)} designs on the front"
    )
    for name, rank in summary["best"].items():
        entry = front[rank - 1]
        value = entry["fine"]["values"][name]
        emit(f"  best {name}: design {rank} ({entry['file']}), {value:.4g} on the {summary['steps_mm'][1]:g} mm grid")
    by = summary["template"]["dominated_by"]
    emit(f"the template is dominated by {len(by)} of them" if by else "no design of the front dominates the template")
    if front:
        _front_table(task, summary)
    emit(f"wrote {Path(out) / 'report.html'}, front.csv, designs/, history.csv and summary.json")


def _front_table(task, summary) -> None:
    """The front at the fine step: rank, variables, objectives (at most 8 rows; front.csv has them all)."""
    front = summary["front"]
    names = [n for n, _ in task.objectives]
    emit(f"the front on the {summary['steps_mm'][1]:g} mm grid (front.csv has every row and both grids):")
    emit("  " + " ".join(f"{h:>12}" for h in ["rank", *task.names, *names]))
    for entry in front[:8]:
        fine = entry["fine"]
        values = [
            "-" if not fine["feasible"] or fine["values"][n] is None else f"{fine['values'][n]:.4g}" for n in names
        ]
        design = [f"{entry['design'][n]:g}" for n in task.names]
        ends = " (at a bound)" if entry["at_bounds"] else ""
        emit("  " + " ".join(f"{v:>12}" for v in [str(entry["rank"]), *design, *values]) + ends)
    if len(front) > 8:
        emit(f"  ... {len(front) - 8} more")
