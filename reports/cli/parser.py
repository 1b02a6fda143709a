"""The command line's parser: every subcommand and flag of ``deltasens`` (argparse).

A flag's value is only read here (its text, or a number); :mod:`.values` turns
the texts into parameters and the package's ``main`` runs the command.
"""

from __future__ import annotations

import argparse
import math
import re

from sensitivity.errors import InputError


class UsageError(InputError):
    """A flag's value is malformed (the message starts with the flag)."""


class _Parser(argparse.ArgumentParser):
    """argparse, but an error is one line (no usage dump) and exit status 2, and ``--x -300,300`` works.

    argparse takes a value that starts with a minus for an option unless it
    reads as a plain negative number (``-300``, not ``-300,300`` or ``-1e3``);
    no flag of ours starts with a minus and a digit, so any such word is a value.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\.?\d|inf|nan)", re.IGNORECASE)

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
QUIET_HELP = "no progress bar and no notes on stderr (the results still go to stdout)"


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
    parser.add_argument("--alpha", metavar="LIST", help=alpha_help)  # None: DEFAULT_ALPHA, or 0 for a delta3
    for axis in ("x", "y", "z"):
        parser.add_argument(f"--{axis}", metavar="MIN,MAX", help=f"{axis} bounds [mm] (default: from the geometry)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="deltasens",
        description="Exact kinetostatic analysis of delta robots: the paper's 4-DOF (3T1R) 4-RUU robot "
        "and the 3-DOF Clavel delta.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    pose = sub.add_parser(
        "pose",
        help="theta, K, J, the sensitivities (eight; a delta3's four), manipulability and dexterity at one pose",
        description="Everything about one pose. Coordinates in mm (z points down, towards the "
        "conveyor), alpha in degrees.",
    )
    for name in ("X", "Y", "Z"):
        pose.add_argument(name, type=_number(name), help=f"{name.lower()} [mm]")
    pose.add_argument(
        "ALPHA_DEG",
        type=_number("ALPHA_DEG"),
        nargs="?",
        help="platform rotation about z [deg] (left out, or 0, for a delta3, whose platform does not turn)",
    )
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
    us.add_argument(
        "--min-speed",
        type=_number("--min-speed"),
        metavar="M/S",
        help="a usable pose's tool reaches at least this speed in every direction with every joint within its "
        "max_speed_deg_s [m/s]",
    )
    us.add_argument(
        "--min-force",
        type=_number("--min-force"),
        metavar="N",
        help="... and holds at least this force in every direction with every joint within its max_torque_Nm [N]",
    )
    us.add_argument(
        "--anchor",
        choices=("none", "belt"),
        help="belt: the cylinder stands on the pick height (its deepest layer the grid's layer there); none: "
        "anywhere (the default of the search); with --fit, belt unless --z-top is given",
    )
    us.add_argument(
        "--fit",
        metavar="DxH",
        help="check this cylinder instead of searching for one: diameter x height [mm], e.g. 800x200",
    )
    us.add_argument(
        "--center", metavar="X,Y", help="with --fit: its axis [mm] (default: 0 over the belt's centre line)"
    )
    us.add_argument("--z-top", type=_number("--z-top"), metavar="Z", help="with --fit: the z of its top [mm] (z down)")
    _add_method(us)
    _add_executor(us)
    us.add_argument(
        "--out", default="usable-out", metavar="DIR", help="output folder (usable.json, front.csv; fit.json)"
    )
    us.add_argument("--json", action="store_true", help="print one JSON object")
    us.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    ws = sub.add_parser(
        "workspace",
        help="the collision-free workspace on a grid: CFW table, NetCDF dataset, CSV",
        description="Sweep a grid over the workspace: reach, joint limits, link collisions, the "
        "conveyor, and every index on the collision-free poses.",
    )
    _add_grid(ws, "platform angles [deg]: 0,30,60 or 0,15,...,90 (default)")
    ws.add_argument(
        "--collision",
        choices=("exact", "paper", "paper-ends"),
        default="exact",
        help="segment test: exact distance (default), the paper's projection test, or that test with each "
        "link longer by its radius at both ends",
    )
    _add_method(ws)
    _add_executor(ws)
    ws.add_argument("--out", default="workspace-out", metavar="DIR", help="output folder")
    ws.add_argument("--quiet", action="store_true", help=QUIET_HELP)
    rep = sub.add_parser(
        "report",
        help="the whole study: workspace, CFW table, z-slice maps, SVD shortcuts, certificate (HTML + MD)",
        description="Turn a robot file into a report: the paper's Table 1 and Figs. 4-9 and more.",
    )
    rep.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    rep.add_argument("--out", default="reports-out", metavar="DIR", help="report folder (default reports-out/)")
    rep.add_argument("--step", type=_number("--step"), default=20.0, metavar="MM", help="3-D grid step [mm]")
    rep.add_argument("--alpha", metavar="LIST", help="platform angles [deg] (default 0,15,...,90)")
    rep.add_argument(
        "--z",
        metavar="LIST",
        help="heights of the slice maps [mm] (default: the paper's 450,850 for a 4ruu-3t1r robot; for a delta3, "
        "half-way and three quarters down its grid's z range)",
    )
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
    rep.add_argument("--quiet", action="store_true", help=QUIET_HELP)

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
    opt.add_argument("--quiet", action="store_true", help=QUIET_HELP)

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
        help="dexterity, manipulability, kappa, kappa_unscaled, sigma_{p|r}_{2|inf}_{2|inf}, the tool errors "
        "(position_error_mm, ...) or the drives' capability (tool_speed_m_s, tool_force_N, "
        "tool_rotation_speed_deg_s, tool_torque_Nm)",
    )
    sl.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    sl.add_argument("--step", type=_number("--step"), default=5.0, metavar="MM", help="x-y step [mm]")
    sl.add_argument("--out", default="slice.png", metavar="FILE", help="output file: .png, .svg or .pdf")
    _add_method(sl)

    cy = sub.add_parser(
        "cycle",
        help="the time of the standard pick-and-place cycle (25/305/25 mm there and back), time-optimal under the "
        "joints' speed and torque bounds",
        description="From a pick point up 25 mm, 305 mm along x, down 25 mm to the place point and back, the "
        "corners blended by arcs, a 4-RUU tool turning 90 deg each way; run as fast as the drives allow "
        "(toppra, under each joint's max_speed_deg_s and max_torque_Nm, the torques from the inverse dynamics "
        "with the robot file's [masses]).",
    )
    cy.add_argument("--robot", metavar="FILE", help=ROBOT_HELP)
    cy.add_argument(
        "--payload", type=_number("--payload"), metavar="KG", help="at the tool tip [kg] (default 0.1, the datasheets')"
    )
    cy.add_argument(
        "--at", metavar="X,Y", help="the middle of the 305 mm way [mm] (default: the robot's axis over the belt)"
    )
    cy.add_argument(
        "--height",
        type=_number("--height"),
        metavar="Z",
        help="the platform's z at the pick and place points [mm] (default: the pick height, the tool tip on the belt)",
    )
    cy.add_argument(
        "--dwell", type=_number("--dwell"), default=0.0, metavar="S", help="the gripper's time at each end [s]"
    )
    cy.add_argument(
        "--turn",
        type=_number("--turn"),
        metavar="DEG",
        help="the tool's turn on each way [deg] (default 90; a delta3: 0)",
    )
    cy.add_argument(
        "--blend",
        type=_number("--blend"),
        default=12.5,
        metavar="MM",
        help="the corners' arc radius [mm] (default 12.5)",
    )
    cy.add_argument("--json", action="store_true", help="print one JSON object (with the time profile)")
    cy.add_argument(
        "--plot", metavar="FILE", help="also draw each joint's speed and torque along the cycle (.png, .svg, .pdf)"
    )
    return parser
