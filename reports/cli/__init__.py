"""The ``deltasens`` command line: the only module that speaks of flags.

Exit status: 0 done; 2 bad input (one line on stderr naming the flag and what
was expected); 1 a fault of the environment (one line naming the path and the
cause: a read-only folder, a full disk); 130 interrupted.  Anything else is a
bug: its traceback is shown, with a line asking to report it.
"""

import os
import sys
import traceback

from sensitivity.errors import InputError
from workspace import Robot
from workspace.errors import ParameterError
from workspace.runs import interrupts
from workspace.runs.executor import WorkerLost

from .parser import UsageError, build_parser
from .values import (
    COMMAND_FLAGS,
    FLAGS,
    center,
    fit_size,
    floats,
    grid_bounds,
    parse_alphas,
    to_degrees_list,
    usable_command,
)

__all__ = ["FLAGS", "UsageError", "build_parser", "main", "parse_alphas", "usable_command"]


def _robot(path):
    return Robot.paper() if path is None else Robot.from_toml(path)


#: The rotations of a sweep when --alpha is left out (a platform that turns).
DEFAULT_ALPHA = "0,15,...,90"


def _alphas(text, robot):
    """--alpha as radians: the robot's rotations (a delta3 has the one rotation 0)."""
    if robot.turns:
        return parse_alphas(DEFAULT_ALPHA if text is None else text)
    if text is not None and parse_alphas(text).tolist() != [0.0]:
        raise UsageError(f"--alpha: a {robot.architecture} platform does not turn: leave --alpha out (or give 0)")
    return parse_alphas("0")


def _fields(path):
    """The fields the user's robot file sets (None: the paper's robot, no file)."""
    from workspace.design.assumptions import given_fields
    from workspace.errors import RobotFileError
    from workspace.toml_file import read_toml

    return None if path is None else given_fields(read_toml(path, "robot file", RobotFileError))


def _optimize(args) -> None:
    from workspace.design.task_file import load_task

    from .. import commands

    task = load_task(args.TASK)
    commands.optimize(task, args.out, args.seed, args.workers, args.scheduler, args.quiet, usable_command)


def _run(args, robot) -> None:
    """The command, with its flag texts parsed into parameters."""
    from .. import commands

    if args.command == "pose":
        x, y, z = (v + 0.0 for v in (args.X, args.Y, args.Z))  # -0 is 0
        alpha = None if args.ALPHA_DEG is None else args.ALPHA_DEG + 0.0
        if robot.turns and alpha is None:
            raise UsageError("ALPHA_DEG: expected the platform's rotation [deg] (a 4ruu-3t1r platform turns)")
        if not robot.turns:
            if alpha not in (None, 0.0):
                raise UsageError(f"ALPHA_DEG: a {robot.architecture} platform does not turn: give 0 or leave it out")
            alpha = None
        commands.pose(robot, x, y, z, alpha, args.method, args.json, args.worst_case)
        return
    if args.command == "slice":
        commands.slice_map(robot, args.z, args.alpha + 0.0, args.index, args.step, args.out, args.method)
        return
    if args.command == "cycle":
        from workspace.motion.pick_place import DEFAULT_PAYLOAD_KG

        payload = DEFAULT_PAYLOAD_KG if args.payload is None else args.payload
        commands.cycle(
            robot, center(args.at, "--at"), args.height, payload, args.dwell, args.turn, args.blend, args.json,
            args.plot,
        )  # fmt: skip
        return
    alpha = _alphas(args.alpha, robot)
    executor = dict(workers=args.workers, scheduler=getattr(args, "scheduler", None), quiet=args.quiet)
    if args.command == "workspace":
        bounds = grid_bounds(robot, alpha, [args.x, args.y, args.z], ("--x", "--y", "--z"))
        commands.workspace(robot, args.out, args.step, alpha, bounds, args.collision, method=args.method, **executor)
    elif args.command == "report":
        bounds = grid_bounds(robot, alpha, [args.x_bounds, args.y_bounds, args.z_bounds], ("--x", "--y", "--z-bounds"))
        commands.report(
            robot,
            args.out,
            step=args.step,
            alpha=alpha,
            zs=None if args.z is None else floats(args.z, "--z"),
            slice_step=args.slice_step,
            certificate_poses=args.certificate_poses,
            bounds=bounds,
            method=args.method,
            robot_fields=_fields(args.robot),
            **executor,
        )
    elif args.command == "usable" and args.fit is not None:
        _fit(args, robot, alpha, executor)
    elif args.command == "usable":
        for flag, given in (("--center", args.center), ("--z-top", args.z_top)):
            if given is not None:
                raise UsageError(f"{flag}: places a cylinder of --fit; give --fit DxH, or leave {flag} out")
        bounds = grid_bounds(robot, alpha, [args.x, args.y, args.z], ("--x", "--y", "--z"))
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
            anchor=args.anchor or "none",
            min_speed_m_s=args.min_speed,
            min_force_N=args.min_force,
            **executor,
        )


def _fit(args, robot, alpha, executor) -> None:
    """``usable --fit DxH``: the check of one cylinder (no grid bounds, no minimum sizes: it is given)."""
    from workspace.design.task_cylinder import TaskCylinder

    from .. import commands

    for flag, given in (
        ("--min-diameter", args.min_diameter),
        ("--min-height", args.min_height),
        ("--x", args.x),
        ("--y", args.y),
        ("--z", args.z),
    ):
        if given is not None:
            raise UsageError(f"{flag}: has no meaning with --fit (the cylinder is given); leave it out")
    diameter, height = fit_size(args.fit)
    anchor = args.anchor or ("none" if args.z_top is not None else "belt")
    if anchor == "belt" and args.z_top is not None:
        raise UsageError("--z-top: a cylinder on the belt (--anchor belt) stands on the pick height; give one of them")
    if anchor == "none" and args.z_top is None:
        raise UsageError("--anchor: none needs --z-top Z (the z of the cylinder's top), or use --anchor belt")
    cylinder = TaskCylinder(diameter, height, center(args.center), args.z_top, anchor)
    commands.fit(
        robot,
        args.out,
        args.json,
        cylinder=cylinder,
        alpha_deg=to_degrees_list(alpha),
        step=args.step,
        max_position_error_mm=args.max_error,
        max_orientation_error_deg=args.max_rotation_error,
        method=args.method,
        min_speed_m_s=args.min_speed,
        min_force_N=args.min_force,
        **executor,
    )


#: What an interrupted command keeps for its rerun (the one line of exit status 130).
KEPT = {
    "optimize": "the finished evaluations are kept for a rerun",
    "workspace": "finished chunks are kept for a rerun",
    "report": "finished chunks are kept for a rerun",
    "usable": "finished chunks are kept for a rerun",
}
#: Exit status when standard output is closed under us (``deltasens pose ... | head -1``): the
#: shell's own for a command that a closed pipe stopped (128 + SIGPIPE), and not a word said.
CLOSED_PIPE = 141


def main(argv=None) -> int:
    interrupts.install()  # an interrupt that a library swallows is raised again between chunks
    command = None
    try:
        args = build_parser().parse_args(argv)
        command = args.command
        if args.command == "optimize":
            _optimize(args)
        else:
            _run(args, _robot(args.robot))
        _flush_stdout()  # a closed pipe or a full disk under stdout shows here, inside the handlers below
    except BrokenPipeError:
        return _pipe_closed()
    except ParameterError as exc:  # the library names its parameter; name the flag the user typed
        flag = COMMAND_FLAGS.get(command, {}).get(exc.parameter) or FLAGS.get(exc.parameter)
        return _fail(f"{flag}: {exc.detail}" if flag else str(exc), 2)
    except InputError as exc:  # every other input error has a one-line message of its own
        return _fail(str(exc), 2)
    except OSError as exc:  # the environment: a read-only folder, a full disk, a vanished file
        if exc.filename == "standard output":
            _pipe_closed()  # nothing more can go there; the interpreter's last flush must not try
        where = f"{exc.filename}: " if exc.filename else ""
        kept = f" ({KEPT[command]})" if isinstance(exc, WorkerLost) and command in KEPT else ""
        code = _fail(f"{where}{exc.strerror or exc}{kept}", 1)
        if getattr(exc, "library_state_lost", False):
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)  # HDF5 cannot be shut down cleanly after a failed write
        return code
    except KeyboardInterrupt as exc:
        return _interrupted(command, isinstance(exc, interrupts.Terminated))
    except Exception:  # a bug: show it whole (unless an interrupt broke a library on its way)
        if interrupts.received():
            return _interrupted(command, interrupts.terminated())
        traceback.print_exc()
        return _fail("this is a bug in deltasens; please report it with the command and the traceback above", 1)
    if interrupts.received():  # it came while the outputs were put in place, and waited for them
        from ..commands import note

        what = "terminated (SIGTERM)" if interrupts.terminated() else "interrupted"
        note(f"{what} as the run was finishing; it finished first, and every output is complete")
    return 0


def _interrupted(command, terminated: bool = False) -> int:
    """The one line of an interrupted run: 130 for Ctrl-C (SIGINT), 143 for SIGTERM (128 + the signal)."""
    kept = KEPT.get(command)
    what = "terminated (SIGTERM)" if terminated else "interrupted"
    return _fail(
        f"{what}; no output file was left half-written" + (f" ({kept})" if kept else ""), 143 if terminated else 130
    )


def _flush_stdout() -> None:
    """Flush standard output; a fault there (``> /dev/full``) names it, and stdout is then dropped."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        _pipe_closed()  # the interpreter's own last flush would fail again, with a traceback
        raise OSError(exc.errno, exc.strerror or str(exc), "standard output") from None


def _pipe_closed() -> int:
    """Standard output was closed (a pager or ``head`` stopped reading): stop quietly."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the interpreter's last flush finds nowhere to fail
    except (OSError, ValueError):
        pass
    return CLOSED_PIPE


def _fail(message: str, code: int) -> int:
    from ..commands import say

    try:
        say(f"deltasens: error: {message}", sys.stderr)
    except (BrokenPipeError, ValueError):  # nobody reads standard error any more (or it is closed)
        pass
    return code
