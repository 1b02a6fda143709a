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
    return parser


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
    except ValueError as exc:  # every domain error is a ValueError with a one-line message
        print(f"deltasens: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
