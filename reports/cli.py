"""The ``deltasens`` command line: the only module that speaks of flags.

Exit status: 0 done; 2 bad input (one line on stderr naming the flag and what
was expected); 1 a fault of the environment (one line naming the path and the
cause: a read-only folder, a full disk); 130 interrupted.  Anything else is a
bug: its traceback is shown, with a line asking to report it.
"""

from __future__ import annotations

import argparse
import errno
import math
import os
import sys
import traceback
from pathlib import Path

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
COMMAND_FLAGS = {"report": {"z": "--z-bounds"}}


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


def _add_executor(parser) -> None:
    """Where the grids run: --scheduler and --workers."""
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler (tcp://host:port) to run on")
    parser.add_argument("--workers", type=int, metavar="N", help="local processes (default: all cores)")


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
    pose.add_argument(
        "--method",
        choices=("closed", "convex"),
        default="closed",
        help="closed forms (default) or the LP/SOCP/SDP solved with Clarabel",
    )
    ws = sub.add_parser(
        "workspace",
        help="the collision-free workspace on a grid: CFW table, NetCDF dataset, CSV",
        description="Sweep a grid over the workspace: reach, joint limits, link collisions, the "
        "conveyor, and every index on the collision-free poses.",
    )
    ws.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    ws.add_argument("--step", type=_number("--step"), default=20.0, metavar="MM", help="grid step [mm] (default 20)")
    ws.add_argument(
        "--alpha",
        default="0,15,...,90",
        metavar="LIST",
        help="platform angles [deg]: 0,30,60 or 0,15,...,90 (default)",
    )
    for axis in ("x", "y", "z"):
        ws.add_argument(f"--{axis}", metavar="MIN,MAX", help=f"{axis} bounds [mm] (default: from the geometry)")
    ws.add_argument(
        "--collision",
        choices=("exact", "paper"),
        default="exact",
        help="segment test: exact distance (default) or the paper's projection test",
    )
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
    _add_executor(rep)
    rep.add_argument("--quiet", action="store_true", help="no progress output")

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


def _report(args, robot) -> None:
    from .report import build_report

    alpha = parse_alphas(args.alpha)
    summary = build_report(
        robot,
        args.out,
        step=args.step,
        alpha=alpha,
        zs=_floats(args.z, "--z"),
        slice_step=args.slice_step,
        scheduler=args.scheduler,
        workers=args.workers,
        quiet=args.quiet,
        certificate_poses=args.certificate_poses,
        bounds=_grid_bounds(robot, alpha, [getattr(args, f"{a}_bounds") for a in "xyz"], ("--x", "--y", "--z-bounds")),
    )
    print(
        f"wrote the report of robot {robot.name!r} to {Path(args.out) / 'report.html'} (and report.md, figures/, data)"
    )
    best = max(summary["cfw"], key=lambda r: r["collision_free"])
    if best["collision_free"] == 0:
        print("this robot has no collision-free pose on this grid; the report says which filters removed them")
        return
    agree = summary["certificate"]["overall_max_relative_difference"]
    print(
        f"largest collision-free workspace: {best['collision_free_l']:.1f} L at alpha = {best['alpha_deg']:g} deg; "
        + (f"closed vs convex agree to {agree:.1e}" if agree is not None else "no pose was certified")
    )


def _slice(args, robot) -> None:
    from workspace.evaluate import INDEX_NAMES
    from workspace.grid import default_bounds

    from .maps import save_slice
    from .slices import compute_slices

    if args.index not in INDEX_NAMES:
        raise UsageError(f"--index: expected one of {', '.join(INDEX_NAMES)}; got {args.index!r}")
    if not -180 <= args.alpha <= 180:
        raise UsageError(f"--alpha: expected an angle in [-180, 180] degrees, got {args.alpha:g}")
    if args.z <= 0:
        raise UsageError(f"--z: expected a positive height in mm (z down), got {args.z:g}")
    if args.step <= 0:
        raise UsageError(f"--step: expected a positive number of mm, got {args.step:g}")
    out = Path(args.out)
    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise UsageError(f"--out: expected a .png, .svg or .pdf file name, got {args.out!r}")
    if out.is_dir():
        raise UsageError(f"--out: {args.out!r} is a folder; give a file name such as {str(out / 'slice.png')!r}")
    _check_writable(out.parent if str(out.parent) else Path("."))
    alpha = float(from_degrees(args.alpha))
    bounds = default_bounds(robot, [alpha])
    (sl,) = compute_slices(robot, [args.z], [alpha], args.step, bounds[:2], workers=1)
    save_slice(sl, args.index, out)
    if not sl["theoretical"].any():
        print(
            f"deltasens: note: no pose is reachable at z = {args.z:g} mm, alpha = {args.alpha:g} deg: the map is blank",
            file=sys.stderr,
        )
    _print(f"wrote {out}")


def _check_writable(folder: Path) -> None:
    """A file can be created in ``folder`` (checked before any work)."""
    if not folder.is_dir():
        raise UsageError(f"--out: the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OSError(errno.EACCES, f"cannot write to the folder {str(folder)!r}: permission denied")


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


def _workspace(args, robot) -> None:
    from workspace.dataset import format_cfw
    from workspace.study import write_workspace

    alpha = parse_alphas(args.alpha)
    bounds = _grid_bounds(robot, alpha, [args.x, args.y, args.z], ("--x", "--y", "--z"))
    run = write_workspace(
        robot, args.out, args.step, alpha, bounds, args.collision, args.workers, args.scheduler, args.quiet
    )
    out = Path(args.out)
    print(f"robot {robot.name!r}, step {run.grid.step:g} mm, {run.grid.size:,d} poses, collisions: {args.collision}")
    print(format_cfw(run.cfw))
    print(f"wrote {out / 'workspace.nc'} and {out / 'cfw.csv'}")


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


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        robot = _robot(args.robot)
        if args.command == "pose":
            from .pose import format_json, format_text, pose_report

            res = pose_report(robot, args.X, args.Y, args.Z, args.ALPHA_DEG, args.method)
            _print(format_json(res) if args.json else format_text(res))
        elif args.command == "workspace":
            _workspace(args, robot)
        elif args.command == "report":
            _report(args, robot)
        elif args.command == "slice":
            _slice(args, robot)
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


def _print(text: str) -> None:
    """Print to stdout, replacing what its encoding cannot show (the result is there; a glyph is not an error)."""
    enc = sys.stdout.encoding or "utf-8"
    print(text.encode(enc, errors="replace").decode(enc, errors="replace"))


def _fail(message: str, code: int) -> int:
    enc = sys.stderr.encoding or "utf-8"
    text = f"deltasens: error: {message}"
    print(text.encode(enc, errors="replace").decode(enc, errors="replace"), file=sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
