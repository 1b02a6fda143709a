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
from dataclasses import dataclass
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
from .datasheet import ROTATION_KEYS
from .rotation_range import MAX_HALVINGS, ROTATION_STEP_MAX
from .task_cylinder import TaskCylinder, cylinder_points
from .usable_set import check_alphas, check_bound, check_turning, rotation_words, true_errors

#: Why a pose fails, in the order of the filters (the first that applies is its reason); code 0 passes.
REASONS = (*FILTER_REASONS, "accuracy")


def _number(v):
    return float(v) if v is not None and np.isfinite(v) else None


@dataclass(frozen=True)
class CylinderFit:
    """The answer of a fit check.

    Attributes
    ----------
    fits : every pose passes (every point, every rotation checked)
    worst_position_error_mm, worst_orientation_error_deg : the largest tool errors over the cylinder and
        every rotation checked (NaN where some pose has none: out of reach, or singular; inf beyond the
        linear model: some corner of the actuator-error box has no pose in the robot's assembly mode)
    margin_mm : the position bound minus the worst position error (NaN without a bound or a worst error)
    limiting : what fails first and where (the first reason of REASONS that any pose has, at the failing
        pose nearest the cylinder's centre); when it fits, the pose nearest to an error bound; "" when it fits
        and no bound was given
    failures : {reason: number of poses}, for the reasons some pose fails by
    center_mm, z_top_mm, z_bottom_mm, diameter_mm, height_mm : the cylinder [mm] (z down)
    anchor, pick_height_mm : "belt" or "none"; the pick height [mm] (None: no conveyor)
    alpha_deg, alpha_verified_step_deg : the task's rotations; the spacing the range was verified at (None:
        one angle, or a check stopped at its first failure)
    step_mm, points, poses : the spacing of the points [mm]; how many points and poses were checked
    max_position_error_mm, max_orientation_error_deg, actuator_error_arcsec : the bounds and the errors
    turns : whether the platform turns; a delta3's does not, and its answer has no orientation keys
    """

    fits: bool
    worst_position_error_mm: float
    worst_orientation_error_deg: float
    margin_mm: float
    limiting: str
    failures: dict
    center_mm: tuple
    z_top_mm: float
    z_bottom_mm: float
    diameter_mm: float
    height_mm: float
    anchor: str
    pick_height_mm: float | None
    alpha_deg: tuple
    alpha_verified_step_deg: float | None
    step_mm: float
    points: int
    poses: int
    max_position_error_mm: float | None
    max_orientation_error_deg: float | None
    actuator_error_arcsec: tuple
    turns: bool = True

    def to_dict(self) -> dict:
        """JSON-ready (NaN as None); a platform that does not turn has no orientation keys (absent, not null)."""
        doc = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "turns"}
        for k in ("worst_position_error_mm", "worst_orientation_error_deg", "margin_mm"):
            doc[k] = _number(doc[k])
        doc["center_mm"] = list(self.center_mm)
        doc["alpha_deg"] = list(self.alpha_deg)
        doc["actuator_error_arcsec"] = [round(v, 9) for v in self.actuator_error_arcsec]
        doc["failures"] = dict(self.failures)
        # a worst error beyond the linear model (some corner of the error box has no pose) is no number
        doc["beyond_linear_model"] = bool(np.isinf(self.worst_position_error_mm))
        if not self.turns:  # absent, not null: a platform that does not turn has no rotation to state
            for k in ("worst_orientation_error_deg", *ROTATION_KEYS):
                del doc[k]
        return doc

    def words(self) -> str:
        """The answer in a few lines, as the command line prints it."""
        cx, cy = self.center_mm
        where = f"z {self.z_top_mm:g}-{self.z_bottom_mm:g} mm" + (" (on the belt)" if self.anchor == "belt" else "")
        rot = ", " + rotation_words(self.alpha_deg, self.alpha_verified_step_deg) if self.turns else ""
        lines = [
            f"task cylinder Ø {self.diameter_mm:g} x {self.height_mm:g} mm, {where}, centre ({cx:g}, {cy:g}){rot}: "
            + ("fits" if self.fits else "does not fit"),
        ]
        if np.isfinite(self.worst_position_error_mm):
            err = f"worst position error {self.worst_position_error_mm:.3g} mm"
            if self.turns:
                err += f", rotation error {self.worst_orientation_error_deg:.3g} deg"
            if np.isfinite(self.margin_mm):
                err += f" (margin {self.margin_mm:+.3g} mm to {self.max_position_error_mm:g} mm)"
            lines.append(err)
        elif np.isinf(self.worst_position_error_mm):
            lines.append("worst errors: beyond the linear model (some corner of the actuator-error box has no pose)")
        else:
            lines.append("worst errors: none (some pose of the cylinder is out of reach or singular)")
        if self.limiting:
            lines.append(("limiting: " if self.fits else "fails first: ") + self.limiting)
        if self.failures:
            lines.append("failing poses: " + ", ".join(f"{n:,d} {r}" for r, n in self.failures.items()))
        if self.pick_height_mm is not None:
            lines.append(f"pick height (tool tip on the belt): z {self.pick_height_mm:g} mm")
        lines.append(f"checked at {self.points:,d} points ({self.step_mm:g} mm apart), {self.poses:,d} poses")
        return "\n".join(lines)


def _codes(res: dict, max_pos, max_ori) -> tuple:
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
    tests = (*filter_failures(res), bad)
    code = np.zeros(pos.shape, dtype=np.int8)
    for k in range(len(tests) - 1, -1, -1):  # the first reason that applies wins
        code[tests[k]] = k + 1
    return code, pos, ori


class _Poses:
    """The results gathered so far: the poses checked, their reason codes and their errors."""

    def __init__(self, max_pos, max_ori):
        self.bounds = (max_pos, max_ori)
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


def _question(robot, cylinder, alpha_deg, step, max_position_error_mm, max_orientation_error_deg, method):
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
    return _Question(alpha, max_pos, max_ori, placed, pts, float(step))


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

    Returns
    -------
    CylinderFit
    """
    q = _question(robot, cylinder, alpha_deg, step, max_position_error_mm, max_orientation_error_deg, method)
    check_workers(workers)
    return _check(robot, cylinder, q, method, dict(workers=workers, client=client, pool=pool), quiet, stop_at_failure)


def _check(robot, cylinder, q, method, where, quiet, stop_at_failure) -> CylinderFit:
    pts = q.points
    got = _Poses(q.max_pos, q.max_ori)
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
        capability=False,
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
) -> CylinderFit:
    """:func:`fit_cylinder` into the folder ``out``: ``fit.json``, by the rules of
    :class:`~workspace.runs.folder.OutputFolder`."""
    from ..json_text import json_text
    from ..runs.executor import connected, local_pool
    from ..runs.folder import OutputFolder, write_file

    check_workers(workers)
    q = _question(robot, cylinder, alpha_deg, step, max_position_error_mm, max_orientation_error_deg, method)
    with connected(scheduler) as client, OutputFolder(out, "usable", identity=robot.to_dict()) as folder:
        folder.refuse_overwriting(["fit.json"])
        folder.say_followed(quiet)
        with local_pool(workers, client) as pool:
            fit = _check(robot, cylinder, q, method, dict(workers=workers, client=client, pool=pool), quiet, False)
        stage = folder.staging()
        write_file(stage / "fit.json", json_text(fit.to_dict(), indent=1))
        folder.install(stage, ["fit.json"])
    return fit
