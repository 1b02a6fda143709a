"""Does a given cylinder fit?  The check of a fixed task volume over a rotation range.

Every point of :func:`~workspace.design.task_cylinder.cylinder_points` is evaluated at
every rotation of the task, then at the rotations between them, halving every
interval until the spacing is at most ROTATION_STEP_MAX and one more halving
makes no point fail that passed (as a usable set's range is verified:
:mod:`workspace.design.rotation_range`).  A pose passes when it is reachable, not
singular, within the joint limits, free of collisions and within the error
bounds; its errors are the larger of the first-order ones and those of
forward kinematics at the corners of the actuator-error box (docs/model.md,
sections 12 and 13).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from ..errors import ParameterError
from ..filters.evaluate import FILTER_REASONS, check_method, evaluate_poses, filter_failures
from ..robots.architecture import ARCHITECTURES
from ..runs.executor import check_workers, run
from ..runs.grid import pose_pieces
from ..sizes import MAX_POSES, check_count
from ..units import from_degrees, to_arcsec
from .belt import pick_height
from .cylinder_capability import least_capability
from .fit_record import CylinderFit
from .rotation_range import MAX_HALVINGS, ROTATION_STEP_MAX
from .task_cylinder import TaskCylinder, cylinder_points
from .usable_set import check_alphas, check_bound, check_turning, true_errors

#: Why a pose fails, in the order of the filters (the first that applies is its reason); code 0 passes.
REASONS = (*FILTER_REASONS, "accuracy", "the drives' speed or force")


def _codes(res: dict, max_pos, max_ori, min_speed=None, min_force=None) -> tuple:
    """(reason code per pose: 0 passes, k fails by REASONS[k - 1]; position error [mm]; rotation error [deg])."""
    pos, ori = true_errors(res)
    if ori is None:  # a platform that does not turn: no orientation error (and no bound on one)
        ori = np.full(pos.shape, np.nan)
    bad = np.zeros(pos.shape, dtype=bool)
    with np.errstate(invalid="ignore"):
        if max_pos is not None:
            bad |= ~(pos <= max_pos)  # NaN or inf: no error within a bound
        if max_ori is not None:
            bad |= ~(ori <= max_ori)
    weak = np.zeros(pos.shape, dtype=bool)
    for least, name in ((min_speed, "tool_speed_m_s"), (min_force, "tool_force_N")):
        if least is not None:
            weak |= ~(res[name] >= least)  # NaN: no figure, no condition met
    tests = (*filter_failures(res), bad, weak)
    code = np.zeros(pos.shape, dtype=np.int8)
    for k in range(len(tests) - 1, -1, -1):  # the first reason that applies wins
        code[tests[k]] = k + 1
    return code, pos, ori


class _Poses:
    """The results gathered so far: the poses checked, their reason codes and their errors."""

    def __init__(self, max_pos, max_ori, min_speed=None, min_force=None):
        self.bounds = (max_pos, max_ori, min_speed, min_force)
        self.poses, self.code, self.pos, self.ori = [], [], [], []

    def arrays(self):
        return (np.concatenate(v) for v in (self.poses, self.code, self.pos, self.ori))


class _Question(NamedTuple):
    """A fit check's arguments, checked: the rotations [deg], the bounds, the cylinder placed and its points."""

    alpha: np.ndarray
    max_pos: float | None
    max_ori: float | None
    placed: object
    points: np.ndarray
    step: float
    drives: tuple = (None, None)  # (min_speed_m_s, min_force_N): the capability each pose must have


def _question(
    robot, cylinder, alpha_deg, step, max_position_error_mm, max_orientation_error_deg, method, drives=(None, None)
):
    from ..robots.robot import Robot

    Robot.check(robot, supported=ARCHITECTURES)
    check_method(method)
    if not isinstance(cylinder, TaskCylinder):
        raise ParameterError("cylinder", f"expected a TaskCylinder, got {type(cylinder).__name__}")
    alpha = np.sort(check_alphas(alpha_deg))
    max_pos = check_bound(max_position_error_mm, "max_position_error_mm")
    max_ori = check_bound(max_orientation_error_deg, "max_orientation_error_deg")
    check_turning(robot, alpha, max_ori)
    placed = cylinder.placed(robot)
    pts = cylinder_points(placed, cylinder.diameter_mm, step)
    check_count("step", f"a {step:g} mm spacing gives {len(pts):,d} points", len(pts) * len(alpha), MAX_POSES)
    speed, force = check_bound(drives[0], "min_speed_m_s"), check_bound(drives[1], "min_force_N")
    if force is not None and robot.redundant:
        raise ParameterError("min_force_N", "a redundant robot's forces are not computed; its speeds are")
    return _Question(alpha, max_pos, max_ori, placed, pts, float(step), (speed, force))


def fit_cylinder(
    robot,
    cylinder: TaskCylinder,
    alpha_deg,
    step=20.0,
    max_position_error_mm=None,
    max_orientation_error_deg=None,
    workers=1,
    client=None,
    pool=None,
    quiet=True,
    stop_at_failure=False,
    method="closed",
    min_speed_m_s=None,
    min_force_N=None,
) -> CylinderFit:
    """Check a fixed cylinder: does the robot do the task at every point of it and every rotation?

    Parameters
    ----------
    robot : Robot
    cylinder : TaskCylinder (its size, and where it stands)
    alpha_deg : the rotations the task needs at every point [deg]; two or more ask for their range
    step : the spacing of the points checked [mm]
    max_position_error_mm, max_orientation_error_deg : error bounds (None: no bound)
    workers, client, pool, quiet : where the poses are evaluated (:func:`workspace.runs.executor.run`)
    stop_at_failure : stop after the first set of rotations at which some pose fails (a search needs no
        more of a design that does not fit; its errors are then over the rotations checked, and the range
        is not verified)
    method : {"closed", "convex"}: where the first-order errors come from (a pose whose programs are not
        certified has no error: it fails by accuracy)
    min_speed_m_s, min_force_N : further conditions of each pose: the tool speed and force the drives guarantee
        in every direction at least these (None: none; docs/model.md 18)

    Returns
    -------
    CylinderFit
    """
    q = _question(robot, cylinder, alpha_deg, step, max_position_error_mm, max_orientation_error_deg, method,
                  (min_speed_m_s, min_force_N))  # fmt: skip
    check_workers(workers)
    return _check(robot, cylinder, q, method, dict(workers=workers, client=client, pool=pool), quiet, stop_at_failure)


def _check(robot, cylinder, q, method, where, quiet, stop_at_failure) -> CylinderFit:
    pts = q.points
    got = _Poses(q.max_pos, q.max_ori, *q.drives)
    evaluate = functools.partial(_evaluate, robot, method, pts, got, where)
    evaluate(q.alpha, quiet)
    verified, angles = None, q.alpha
    if len(angles) > 1 and not (stop_at_failure and np.concatenate(got.code).any()):
        failing = _failing_points(got, len(pts))
        for _ in range(MAX_HALVINGS):
            new = (angles[:-1] + angles[1:]) / 2
            evaluate(new, True)
            angles = np.sort(np.concatenate([angles, new]))
            spacing = float(np.diff(angles).max())
            now = _failing_points(got, len(pts))
            if stop_at_failure and now.any():
                break
            if spacing <= ROTATION_STEP_MAX and (now == failing).all():
                verified = spacing
                break
            failing = now
    return _answer(robot, cylinder, q, verified, got)


def _evaluate(robot, method, pts, got, where, angles_deg, quiet) -> None:
    """Evaluate every point at the rotations ``angles_deg`` [deg] and gather the results."""
    pieces = pose_pieces(pts, from_degrees(angles_deg))
    # float64: the worst errors are the answer itself (a dataset keeps float32)
    fn = functools.partial(
        evaluate_poses,
        robot,
        indices_on="theoretical",
        dtype=np.float64,
        method=method,
        nonlinear="all",
        capability=any(b is not None for b in got.bounds[2:]),  # only where a pose must have a speed or force
    )

    def sink(k, res):
        code, pos, ori = _codes(res, *got.bounds)
        got.poses.append(pieces[k])
        got.code.append(code)
        got.pos.append(pos)
        got.ori.append(ori)

    run(fn, pieces, sink, quiet=quiet, label="cylinder", unit="piece", **where)


def _failing_points(got, n) -> np.ndarray:
    """Whether each of the ``n`` points fails at some rotation checked so far (bool (n,))."""
    code = np.concatenate(got.code).reshape(-1, n)
    return (code > 0).any(axis=0)


def _answer(robot, cylinder, q, verified, got) -> CylinderFit:
    placed, max_pos, max_ori = q.placed, q.max_pos, q.max_ori
    poses, code, pos, ori = got.arrays()
    exists = bool(code.size) and not np.isin(code, (1, 2)).any()  # every pose has errors: reachable, not singular
    worst_pos = float(np.max(pos)) if exists else float("nan")
    # what the drives guarantee at every pose checked (none where some pose has no K)
    cap = least_capability(robot, poses) if exists else None
    worst_ori = float(np.max(ori)) if exists and robot.turns else float("nan")
    margin = max_pos - worst_pos if max_pos is not None and np.isfinite(worst_pos) else float("nan")
    failures = {REASONS[k - 1]: int((code == k).sum()) for k in range(1, len(REASONS) + 1) if (code == k).any()}
    mid = np.array([*placed.center_mm, (placed.z_top_mm + placed.z_bottom_mm) / 2])
    if failures:
        first = int(code[code > 0].min())
        at = np.flatnonzero(code == first)
        k = at[np.argmin(np.linalg.norm(poses[at, :3] - mid, axis=1))]
        share = f"{len(at):,d} of {len(code):,d} poses"
        limiting = f"{REASONS[first - 1]} at {_pose_words(poses[k], robot.turns)} ({share})"
    else:
        limiting = _nearest_bound(poses, pos, ori, max_pos, max_ori, robot.turns)
    return CylinderFit(
        fits=not failures,
        worst_position_error_mm=worst_pos,
        worst_orientation_error_deg=worst_ori,
        margin_mm=float(margin),
        limiting=limiting,
        failures=failures,
        center_mm=placed.center_mm,
        z_top_mm=placed.z_top_mm,
        z_bottom_mm=placed.z_bottom_mm,
        diameter_mm=cylinder.diameter_mm,
        height_mm=cylinder.height_mm,
        anchor=cylinder.anchor,
        pick_height_mm=pick_height(robot),
        alpha_deg=tuple(float(a) for a in q.alpha),
        alpha_verified_step_deg=verified,
        step_mm=q.step,
        points=len(q.points),
        poses=len(code),
        max_position_error_mm=max_pos,
        max_orientation_error_deg=max_ori,
        actuator_error_arcsec=tuple(float(v) for v in to_arcsec(robot.actuator_error)),
        turns=robot.turns,
        min_speed_m_s=q.drives[0],
        min_force_N=q.drives[1],
        worst_capability=cap,
    )


def _pose_words(pose, turns=True) -> str:
    from ..units import to_degrees

    x, y, z, a = pose
    return f"({x:.0f}, {y:.0f}, {z:.0f} mm" + (f", {float(to_degrees(a)):.3g} deg)" if turns else ")")


def _nearest_bound(poses, pos, ori, max_pos, max_ori, turns=True) -> str:
    """The pose nearest to an error bound, in words ("" without bounds)."""
    shares = []
    if max_pos is not None:
        shares.append((pos / max_pos, "position error", pos, max_pos, "mm"))
    if max_ori is not None:
        shares.append((ori / max_ori, "rotation error", ori, max_ori, "deg"))
    if not shares:
        return ""
    share, what, err, bound, unit = max(shares, key=lambda s: float(np.max(s[0])))
    k = int(np.argmax(share))
    return f"accuracy: {what} {err[k]:.3g} of {bound:g} {unit} at {_pose_words(poses[k], turns)}"


def write_fit(
    robot,
    out,
    cylinder,
    alpha_deg,
    step=20.0,
    max_position_error_mm=None,
    max_orientation_error_deg=None,
    method="closed",
    workers=None,
    scheduler=None,
    quiet=False,
    min_speed_m_s=None,
    min_force_N=None,
) -> CylinderFit:
    """:func:`fit_cylinder` into the folder ``out``: ``fit.json``, by the rules of
    :class:`~workspace.runs.folder.OutputFolder`."""
    from ..json_text import json_text
    from ..runs.executor import connected, local_pool
    from ..runs.folder import OutputFolder, write_file

    check_workers(workers)
    q = _question(robot, cylinder, alpha_deg, step, max_position_error_mm, max_orientation_error_deg, method,
                  (min_speed_m_s, min_force_N))  # fmt: skip
    with connected(scheduler) as client, OutputFolder(out, "usable", identity=robot.to_dict()) as folder:
        folder.refuse_overwriting(["fit.json"])
        folder.say_followed(quiet)
        with local_pool(workers, client) as pool:
            fit = _check(robot, cylinder, q, method, dict(workers=workers, client=client, pool=pool), quiet, False)
        stage = folder.staging()
        write_file(stage / "fit.json", json_text(fit.to_dict(), indent=1))
        folder.install(stage, ["fit.json"])
    return fit
