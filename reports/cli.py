"""The ``deltasens`` command line: the only module that speaks of flags.

Exit status: 0 done; 2 bad input (one line on stderr naming the flag and what
was expected); 1 a fault of the environment (one line naming the path and the
cause: a read-only folder, a full disk); 130 interrupted.  Anything else is a
bug: its traceback is shown, with a line asking to report it.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import traceback

import numpy as np

from sensitivity.errors import InputError
from workspace import Robot
from workspace.errors import ParameterError
from workspace.units import from_degrees

#: The flag of each library parameter, to name in an error message.
FLAGS = {
    "alpha": "--alpha",
    "certificate_poses": "--certificate-poses",
    "collision_method": "--collision",
    "method": "--method",
    "index": "--index",
    "alpha_deg": "--alpha",
    "max_position_error_mm": "--max-error",
    "max_orientation_error_deg": "--max-rotation-error",
    "min_diameter_mm": "--min-diameter",
    "min_height_mm": "--min-height",
    "seed": "--seed",
    "out": "--out",
    "scheduler": "--scheduler",
    "slice_step": "--slice-step",
    "step": "--step",
    "workers": "--workers",
    "x": "--x",
    "y": "--y",
    "z": "--z",
    "zs": "--z",
}
#: Where a command names a parameter's flag otherwise.
COMMAND_FLAGS = {"report": {"z": "--z-bounds"}, "slice": {"z": "--z"}}


class UsageError(InputError):
    """A flag's value is malformed (the message starts with the flag)."""


class _Parser(argparse.ArgumentParser):
    """argparse, but an error is one line (no usage dump) and exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _number(name):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return value

    parse.__name__ = name
    return parse


ROBOT_HELP = "robot TOML file (default: the paper's robot)"


METHOD_HELP = "sensitivities from the closed forms (default) or the LP/SOCP/SDP solved with Clarabel"


def _add_method(parser) -> None:
    parser.add_argument("--method", choices=("closed", "convex"), default="closed", help=METHOD_HELP)


def _add_executor(parser) -> None:
    """Where the grids run: --scheduler and --workers."""
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler (tcp://host:port) to run on")
    parser.add_argument("--workers", type=int, metavar="N", help="local processes (default: all cores)")


def _add_grid(parser, alpha_help: str) -> None:
    """The robot and the 3-D grid of a sweep: --robot, --step, --alpha, --x/--y/--z."""
    parser.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    parser.add_argument(
        "--step", type=_number("--step"), default=20.0, metavar="MM", help="grid step [mm] (default 20)"
    )
    parser.add_argument("--alpha", default="0,15,...,90", metavar="LIST", help=alpha_help)
    for axis in ("x", "y", "z"):
        parser.add_argument(f"--{axis}", metavar="MIN,MAX", help=f"{axis} bounds [mm] (default: from the geometry)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="deltasens", description="Exact kinetostatic analysis of the 4-DOF delta robot.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    pose = sub.add_parser(
        "pose",
        help="theta, K, J, the eight sensitivities, manipulability and dexterity at one pose",
        description="Everything about one pose. Coordinates in mm (z points down, towards the "
        "conveyor), alpha in degrees.",
    )
    for name in ("X", "Y", "Z"):
        pose.add_argument(name, type=_number(name), help=f"{name.lower()} [mm]")
    pose.add_argument("ALPHA_DEG", type=_number("ALPHA_DEG"), help="platform rotation about z [deg]")
    pose.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    pose.add_argument("--json", action="store_true", help="print one JSON object")
    _add_method(pose)
    pose.add_argument("--worst-case", action="store_true", help="also the joint error pattern behind each sensitivity")
    us = sub.add_parser(
        "usable",
        help="the usable workspace as a datasheet cylinder: Ø x H, at an accuracy, through a rotation range",
        description="Where the robot works collision-free, away from singularities and within the tool "
        "errors asked for, at every rotation of --alpha: the largest vertical cylinder and its front.",
    )
    _add_grid(us, "the rotations needed at every point [deg]: 0,30,60 or 0,15,...,90 (default)")
    us.add_argument("--max-error", type=_number("--max-error"), metavar="MM", help="largest tool position error [mm]")
    us.add_argument(
        "--max-rotation-error", type=_number("--max-rotation-error"), metavar="DEG", help="largest rotation error [deg]"
    )
    us.add_argument(
        "--min-diameter", type=_number("--min-diameter"), metavar="MM", help="the cylinder must be at least this wide"
    )
    us.add_argument(
        "--min-height", type=_number("--min-height"), metavar="MM", help="the cylinder must be at least this tall"
    )
    _add_method(us)
    _add_executor(us)
    us.add_argument("--out", default="usable-out", metavar="DIR", help="output folder (usable.json, front.csv)")
    us.add_argument("--json", action="store_true", help="print one JSON object")
    us.add_argument("--quiet", action="store_true", help="no progress bar")
    ws = sub.add_parser(
        "workspace",
        help="the collision-free workspace on a grid: CFW table, NetCDF dataset, CSV",
        description="Sweep a grid over the workspace: reach, joint limits, link collisions, the "
        "conveyor, and every index on the collision-free poses.",
    )
    _add_grid(ws, "platform angles [deg]: 0,30,60 or 0,15,...,90 (default)")
    ws.add_argument(
        "--collision",
        choices=("exact", "paper"),
        default="exact",
        help="segment test: exact distance (default) or the paper's projection test",
    )
    _add_method(ws)
    _add_executor(ws)
    ws.add_argument("--out", default="workspace-out", metavar="DIR", help="output folder")
    ws.add_argument("--quiet", action="store_true", help="no progress bar")
    rep = sub.add_parser(
        "report",
        help="the whole study: workspace, CFW table, z-slice maps, SVD shortcuts, certificate (HTML + MD)",
        description="Turn a robot file into a report: the paper's Table 1 and Figs. 4-9 and more.",
    )
    rep.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    rep.add_argument("--out", default="reports-out", metavar="DIR", help="report folder (default reports-out/)")
    rep.add_argument("--step", type=_number("--step"), default=20.0, metavar="MM", help="3-D grid step [mm]")
    rep.add_argument("--alpha", default="0,15,...,90", metavar="LIST", help="platform angles [deg]")
    rep.add_argument("--z", default="450,850", metavar="LIST", help="heights of the slice maps [mm]")
    rep.add_argument(
        "--slice-step",
        type=_number("--slice-step"),
        metavar="MM",
        help="x-y step of the slices [mm] (default: step / 4)",
    )
    rep.add_argument(
        "--certificate-poses",
        type=int,
        default=3000,
        metavar="N",
        help="collision-free poses recomputed by both methods (default 3000)",
    )
    for axis, flag in (("x", "--x"), ("y", "--y"), ("z", "--z-bounds")):
        rep.add_argument(flag, dest=f"{axis}_bounds", metavar="MIN,MAX", help=f"{axis} bounds of the 3-D grid [mm]")
    _add_method(rep)
    _add_executor(rep)
    rep.add_argument("--quiet", action="store_true", help="no progress output")

    opt = sub.add_parser(
        "optimize",
        help="dimensional synthesis: the geometries that serve a task best (NSGA-II), as robot files",
        description="Search the design variables of TASK.toml for the designs that trade the usable cylinder, "
        "accuracy and size best; re-check the front on a grid twice as fine; write robot files and a report.",
    )
    opt.add_argument("TASK", help="task file (TOML; see examples/task.toml and the README)")
    opt.add_argument("--out", default="optimize-out", metavar="DIR", help="output folder (default optimize-out/)")
    opt.add_argument("--seed", type=int, default=1, metavar="S", help="the search's seed (default 1)")
    _add_executor(opt)
    opt.add_argument("--quiet", action="store_true", help="no progress on stderr")

    sl = sub.add_parser(
        "slice",
        help="one z-slice map of one index, as PNG, SVG or PDF",
        description="Draw one index on one z-slice, for a figure of your own.",
    )
    sl.add_argument("--z", type=_number("--z"), required=True, metavar="MM", help="height [mm] (z down)")
    sl.add_argument("--alpha", type=_number("--alpha"), default=0.0, metavar="DEG", help="rotation [deg]")
    sl.add_argument(
        "--index",
        required=True,
        metavar="NAME",
        help="dexterity, manipulability, kappa, kappa_unscaled or sigma_{p|r}_{2|inf}_{2|inf}",
    )
    sl.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    sl.add_argument("--step", type=_number("--step"), default=5.0, metavar="MM", help="x-y step [mm]")
    sl.add_argument("--out", default="slice.png", metavar="FILE", help="output file: .png, .svg or .pdf")
    _add_method(sl)
    return parser


def parse_alphas(text: str) -> np.ndarray:
    """Alpha values in degrees from ``"0,15,30"`` or ``"0,15,...,90"``; returns radians.

    Raises UsageError naming the flag for non-numbers or values outside [-180, 180].
    """
    parts = [p.strip() for p in text.split(",") if p.strip()]
    if not parts:
        raise UsageError("--alpha: expected a comma-separated list of angles in degrees")
    if "..." in parts:
        if len(parts) != 4 or parts[2] != "...":
            raise UsageError("--alpha: the range form is FIRST,SECOND,...,LAST (e.g. 0,15,...,90)")
        try:
            a, b, c = float(parts[0]), float(parts[1]), float(parts[3])
        except ValueError:
            raise UsageError(f"--alpha: expected numbers, got {text!r}") from None
        if not b != a or (c - a) / (b - a) < 0:
            raise UsageError(f"--alpha: {text!r} does not step from {a:g} towards {c:g}")
        count = int(math.floor((c - a) / (b - a) + 1e-9)) + 1
        values = a + (b - a) * np.arange(count)
    else:
        try:
            values = np.array([float(p) for p in parts])
        except ValueError:
            raise UsageError(f"--alpha: expected numbers in degrees, got {text!r}") from None
    if not np.isfinite(values).all() or (np.abs(values) > 180).any():
        raise UsageError(f"--alpha: every angle must be in [-180, 180] degrees; got {text!r}")
    return from_degrees(values)


def _floats(text, flag):
    try:
        values = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise UsageError(f"{flag}: expected comma-separated numbers, got {text!r}") from None
    if not values:
        raise UsageError(f"{flag}: expected at least one number")
    return values


def _bounds(text, flag):
    if text is None:
        return None
    parts = text.split(",")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise UsageError(f"{flag}: expected MIN,MAX in mm, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise UsageError(f"{flag}: expected finite MIN <= MAX, got {text!r}")
    return (lo, hi)


def _grid_bounds(robot, alpha, texts, flags):
    """The grid bounds the flags give, the rest from the geometry (scanned only when one is missing)."""
    from workspace.grid import default_bounds

    given = [_bounds(t, f) for t, f in zip(texts, flags)]
    if all(g is None for g in given):
        return None
    if any(g is None for g in given):
        auto = default_bounds(robot, alpha)
        given = [g if g is not None else a for g, a in zip(given, auto)]
    return tuple(given)


def _robot(path):
    return Robot.paper() if path is None else Robot.from_toml(path)


def _optimize(args) -> None:
    from workspace.task_file import load_task

    from . import commands

    task = load_task(args.TASK)
    commands.optimize(task, args.out, args.seed, args.workers, args.scheduler, args.quiet, usable_command)


def usable_command(task, robot_file: str, step: float) -> str:
    """The ``deltasens usable`` command that re-measures a design file of a synthesis at ``step``."""
    parts = ["deltasens usable --robot", robot_file, FLAGS["step"], f"{step:g}"]
    parts += [FLAGS["alpha_deg"], ",".join(f"{a:g}" for a in task.alpha_deg)]
    for name in ("max_position_error_mm", "max_orientation_error_deg", "min_diameter_mm", "min_height_mm"):
        if getattr(task, name) is not None:
            parts += [FLAGS[name], f"{getattr(task, name):g}"]
    return " ".join(parts)


def _run(args, robot) -> None:
    """The command, with its flag texts parsed into parameters."""
    from . import commands

    if args.command == "pose":
        commands.pose(robot, args.X, args.Y, args.Z, args.ALPHA_DEG, args.method, args.json, args.worst_case)
        return
    if args.command == "slice":
        commands.slice_map(robot, args.z, args.alpha, args.index, args.step, args.out, args.method)
        return
    alpha = parse_alphas(args.alpha)
    executor = dict(workers=args.workers, scheduler=getattr(args, "scheduler", None), quiet=args.quiet)
    if args.command == "workspace":
        bounds = _grid_bounds(robot, alpha, [args.x, args.y, args.z], ("--x", "--y", "--z"))
        commands.workspace(robot, args.out, args.step, alpha, bounds, args.collision, method=args.method, **executor)
    elif args.command == "report":
        bounds = _grid_bounds(robot, alpha, [args.x_bounds, args.y_bounds, args.z_bounds], ("--x", "--y", "--z-bounds"))
        commands.report(
            robot,
            args.out,
            step=args.step,
            alpha=alpha,
            zs=_floats(args.z, "--z"),
            slice_step=args.slice_step,
            certificate_poses=args.certificate_poses,
            bounds=bounds,
            method=args.method,
            **executor,
        )
    elif args.command == "usable":
        bounds = _grid_bounds(robot, alpha, [args.x, args.y, args.z], ("--x", "--y", "--z"))
        commands.usable(
            robot,
            args.out,
            args.json,
            alpha_deg=to_degrees_list(alpha),
            step=args.step,
            max_position_error_mm=args.max_error,
            max_orientation_error_deg=args.max_rotation_error,
            min_diameter_mm=args.min_diameter,
            min_height_mm=args.min_height,
            bounds=bounds,
            method=args.method,
            **executor,
        )


def to_degrees_list(alpha) -> list:
    from workspace.units import display_degrees

    return [float(a) for a in display_degrees(alpha)]


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "optimize":
            _optimize(args)
        else:
            _run(args, _robot(args.robot))
    except ParameterError as exc:  # the library names its parameter; name the flag the user typed
        flag = COMMAND_FLAGS.get(args.command, {}).get(exc.parameter) or FLAGS.get(exc.parameter)
        return _fail(f"{flag}: {exc.detail}" if flag else str(exc), 2)
    except InputError as exc:  # every other input error has a one-line message of its own
        return _fail(str(exc), 2)
    except OSError as exc:  # the environment: a read-only folder, a full disk, a vanished file
        where = f"{exc.filename}: " if exc.filename else ""
        code = _fail(f"{where}{exc.strerror or exc}", 1)
        if getattr(exc, "library_state_lost", False):
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)  # HDF5 cannot be shut down cleanly after a failed write
        return code
    except KeyboardInterrupt:
        return _fail("interrupted; no output file was left half-written (finished chunks are kept for a rerun)", 130)
    except Exception:  # a bug: show it whole
        traceback.print_exc()
        return _fail("this is a bug in deltasens; please report it with the command and the traceback above", 1)
    return 0


def _fail(message: str, code: int) -> int:
    from .commands import say

    say(f"deltasens: error: {message}", sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
