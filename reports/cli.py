"""The ``deltasens`` command line.

Bad input gets one line on stderr naming what was wrong, and exit status 2.
"""

from __future__ import annotations

import argparse
import math
import sys

from workspace import Robot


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
    pose.add_argument("--robot", metavar="FILE", help="robot TOML file (default: the paper's robot)")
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
    ws.add_argument("--robot", metavar="FILE", help="robot TOML file (default: the paper's robot)")
    ws.add_argument(
        "--step", type=_number("--step"), default=20.0, metavar="MM", help="grid step [mm] (default 20)"
    )
    ws.add_argument(
        "--alpha",
        default="0,15,...,90",
        metavar="LIST",
        help="platform angles [deg]: 0,30,60 or 0,15,...,90 (default)",
    )
    for axis in ("x", "y", "z"):
        ws.add_argument(
            f"--{axis}", metavar="MIN,MAX", help=f"{axis} bounds [mm] (default: from the geometry)"
        )
    ws.add_argument(
        "--collision",
        choices=("exact", "paper"),
        default="exact",
        help="segment test: exact distance (default) or the paper's projection test",
    )
    ws.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler (tcp://host:port) to run on")
    ws.add_argument("--workers", type=int, metavar="N", help="local processes (default: all cores)")
    ws.add_argument("--out", default="workspace-out", metavar="DIR", help="output folder")
    ws.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def _bounds(text, axis):
    if text is None:
        return None
    parts = text.split(",")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"--{axis}: expected MIN,MAX in mm, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"--{axis}: expected finite MIN <= MAX, got {text!r}")
    return (lo, hi)


def _workspace(args, robot) -> None:
    from pathlib import Path

    from workspace.dataset import cfw_table, format_cfw, to_dataset, write_csv, write_netcdf
    from workspace.executor import connect
    from workspace.grid import default_bounds, parse_alphas
    from workspace.sweep import plan, sweep

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: expected a whole number >= 1, got {args.workers}")
    alpha = parse_alphas(args.alpha)
    given = [_bounds(getattr(args, a), a) for a in ("x", "y", "z")]
    bounds = None
    if any(b is not None for b in given):
        auto = default_bounds(robot, alpha)
        bounds = tuple(g if g is not None else a for g, a in zip(given, auto))
    grid = plan(robot, args.step, alpha, bounds)
    client = connect(args.scheduler) if args.scheduler else None
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--out: cannot create {str(out)!r}: {exc.strerror}") from None
    arrays = sweep(robot, grid, args.collision, workers=args.workers, client=client, quiet=args.quiet)
    ds = to_dataset(robot, grid, arrays, args.collision)
    rows = cfw_table(ds)
    write_netcdf(ds, out / "workspace.nc")
    write_csv(rows, out / "cfw.csv")
    print(f"robot {robot.name!r}, step {grid.step:g} mm, {grid.size:,d} poses, collisions: {args.collision}")
    print(format_cfw(rows))
    print(f"wrote {out / 'workspace.nc'} and {out / 'cfw.csv'}")


def _robot(path):
    return Robot.paper() if path is None else Robot.from_toml(path)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        robot = _robot(args.robot)
        if args.command == "pose":
            from .pose import format_json, format_text, pose_report

            res = pose_report(robot, args.X, args.Y, args.Z, args.ALPHA_DEG, args.method)
            print(format_json(res) if args.json else format_text(res))
        elif args.command == "workspace":
            _workspace(args, robot)
    except ValueError as exc:  # every domain error is a ValueError with a one-line message
        print(f"deltasens: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("deltasens: interrupted; no output file was left half-written", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
