"""The fit check against its conditions pose by pose, reason by reason: every pose of the cylinder at every
rotation checked gets the first reason it fails by (out of reach, singular, a joint limit, a link collision,
the conveyor, accuracy), from the per-pose API (classify, the indices, forward kinematics at the corners);
the fit's counts, verdict, worst errors, margin and limiting pose must be those, with bounds met exactly
(a bound equal to the worst error fits) and the orientation bound deciding alone."""

import math

import numpy as np
import pytest

from workspace import Robot
from workspace.design.fit import REASONS, fit_cylinder
from workspace.design.rotation_range import ROTATION_STEP_MAX
from workspace.design.task_cylinder import TaskCylinder, cylinder_points
from workspace.filters.classify import classify
from workspace.robots.capability import robot_capability
from workspace.robots.forward import nonlinear_errors


def reasons_pose_by_pose(robot, pts, angles_deg, max_pos=None, max_ori=None, speed=None, force=None):
    """(reason index per pose, 0 passes, k fails by REASONS[k - 1]; poses (n, 4); position and rotation errors).

    The poses in the order point-major within each angle, angle by angle; the errors are the larger of the
    first-order and the exact ones, inf where a corner of the error box has no pose.
    """
    out_code, out_poses, out_pos, out_ori = [], [], [], []
    for a in np.radians(angles_deg):
        P = np.column_stack([pts, np.full(len(pts), a)])
        masks = classify(robot, P)
        ind = robot.indices(P)
        nl = nonlinear_errors(robot, P)
        pos = np.maximum(ind["position_error_mm"], np.where(nl.solved, nl.position_error_mm, np.inf))
        if robot.turns:
            ori = np.maximum(ind["orientation_error_deg"], np.where(nl.solved, nl.orientation_error_deg, np.inf))
        else:
            ori = np.zeros(len(P))
        with np.errstate(invalid="ignore"):
            bad = np.zeros(len(P), dtype=bool)
            if max_pos is not None:
                bad |= ~(pos <= max_pos)
            if max_ori is not None:
                bad |= ~(ori <= max_ori)
        weak = np.zeros(len(P), dtype=bool)
        if speed is not None or force is not None:
            cap = robot_capability(robot, P)
            with np.errstate(invalid="ignore"):
                if speed is not None:
                    weak |= ~(cap.tool_speed_m_s >= speed)
                if force is not None:
                    weak |= ~(cap.tool_force_N >= force)
        tests = [
            ~masks["reachable"],
            ind["singular"] & masks["reachable"],
            ~masks["within_limits"],
            masks["link_collision"],
            masks["conveyor_collision"],
            bad,
            weak,
        ]
        code = np.zeros(len(P), dtype=int)
        for k, t in enumerate(tests):
            code = np.where((code == 0) & t, k + 1, code)
        out_code.append(code)
        out_poses.append(P)
        out_pos.append(pos)
        out_ori.append(ori)
    return tuple(np.concatenate(v) for v in (out_code, out_poses, out_pos, out_ori))


def _angles(fit):
    """The rotations the fit checked: its samples, and every halving down to the spacing it verified at."""
    a = np.asarray(fit.alpha_deg)
    if len(a) == 1:
        return a
    step = fit.alpha_verified_step_deg
    assert step is not None and step <= ROTATION_STEP_MAX
    return np.concatenate([np.arange(lo, hi, step) for lo, hi in zip(a[:-1], a[1:])] + [a[-1:]])


def _check(robot, task, alpha, max_pos=None, max_ori=None, step=40.0, speed=None, force=None):
    fit = fit_cylinder(robot, task, alpha, step, max_pos, max_ori, min_speed_m_s=speed, min_force_N=force)
    pts = cylinder_points(task.placed(robot), task.diameter_mm, step)
    angles = _angles(fit)
    code, poses, pos, ori = reasons_pose_by_pose(robot, pts, angles, max_pos, max_ori, speed, force)
    assert fit.points == len(pts) and fit.poses == len(code)
    expected = {REASONS[k - 1]: int((code == k).sum()) for k in range(1, len(REASONS) + 1) if (code == k).any()}
    assert fit.failures == expected
    assert fit.fits == (not expected)
    return fit, code, poses, pos, ori


def _assert_nearest_the_centre(fit, placed, failing):
    """The fit's limiting pose is, of the poses ``failing`` (n, 4) by its reason, one nearest the cylinder's
    centre (printed to the millimetre)."""
    centre = np.array([*placed.center_mm, (placed.z_top_mm + placed.z_bottom_mm) / 2])
    x, y, z = (float(v) for v in fit.limiting.split(" at (")[1].split(" mm")[0].split(", "))
    nearest = np.linalg.norm(failing[:, :3] - centre, axis=1).min()
    assert math.dist((x, y, z), centre) == pytest.approx(nearest, abs=1.0)


@pytest.fixture(scope="module")
def paper():
    return Robot.paper()


MIDDLE = TaskCylinder(200.0, 80.0, z_top_mm=560.0, anchor="none")


def test_every_reason_counted_where_a_cylinder_reaches_past_the_workspace(paper):
    # wide and low, over the belt: beyond reach at its rim, into joint limits, link collisions and the belt
    task = TaskCylinder(1100.0, 200.0, z_top_mm=800.0, anchor="none")
    fit, code, poses, pos, _ = _check(paper, task, (0.0, 90.0), max_pos=0.5)
    assert {"out of reach", "joint limit", "collision with the conveyor"} <= set(fit.failures), fit.failures
    # the limiting pose: the first reason any pose has, at the failing pose of it nearest the centre
    first = int(code[code > 0].min())
    assert fit.limiting.startswith(f"{REASONS[first - 1]} at (")
    assert (fit.z_top_mm, fit.z_bottom_mm) == (task.placed(paper).z_top_mm, task.placed(paper).z_bottom_mm)
    _assert_nearest_the_centre(fit, task.placed(paper), poses[code == first])
    # some pose has no error: no worst error is stated
    assert math.isnan(fit.worst_position_error_mm) and math.isnan(fit.margin_mm)


def test_the_orientation_bound_decides_alone(paper):
    free = _check(paper, MIDDLE, (0.0, 90.0))[0]
    assert free.fits and math.isfinite(free.worst_orientation_error_deg)
    tight = free.worst_orientation_error_deg * 0.7
    fit, code, poses, pos, ori = _check(paper, MIDDLE, (0.0, 90.0), max_pos=10.0, max_ori=tight)
    assert not fit.fits and fit.failures == {"accuracy": int((ori > tight).sum())} and (pos <= 10.0).all()
    assert fit.limiting.startswith("accuracy at (")
    _assert_nearest_the_centre(fit, MIDDLE.placed(paper), poses[code > 0])
    assert fit.worst_orientation_error_deg == pytest.approx(float(ori.max()), rel=1e-9)
    assert fit.worst_position_error_mm == pytest.approx(float(pos.max()), rel=1e-9)
    assert fit.margin_mm == pytest.approx(10.0 - float(pos.max()), rel=1e-9)


def test_a_bound_equal_to_the_worst_error_fits(paper):
    free = _check(paper, MIDDLE, (0.0, 45.0))[0]
    worst_pos, worst_ori = free.worst_position_error_mm, free.worst_orientation_error_deg
    at = _check(paper, MIDDLE, (0.0, 45.0), max_pos=worst_pos, max_ori=worst_ori)[0]
    assert at.fits and at.margin_mm == 0.0
    # the pose nearest a bound is named, with its share of it: both errors meet theirs here; one of them is named
    assert at.limiting.startswith("accuracy: ") and (
        f"{worst_pos:.3g} of {worst_pos:g} mm" in at.limiting or f"{worst_ori:.3g} of {worst_ori:g} deg" in at.limiting
    )
    below = _check(paper, MIDDLE, (0.0, 45.0), max_pos=worst_pos * (1 - 1e-9))[0]
    assert not below.fits and below.failures["accuracy"] >= 1


def test_the_nearest_bound_is_the_larger_share(paper):
    free = _check(paper, MIDDLE, (0.0,))[0]
    p, o = free.worst_position_error_mm, free.worst_orientation_error_deg
    # the rotation bound loose, the position bound near: the position error is named, and the other way round
    near_pos = _check(paper, MIDDLE, (0.0,), max_pos=1.25 * p, max_ori=10 * o)[0]
    assert near_pos.limiting.startswith(f"accuracy: position error {p:.3g} of {1.25 * p:g} mm at (")
    near_ori = _check(paper, MIDDLE, (0.0,), max_pos=10 * p, max_ori=1.25 * o)[0]
    assert near_ori.limiting.startswith(f"accuracy: rotation error {o:.3g} of {1.25 * o:g} deg at (")
    assert near_pos.limiting.endswith(" deg)")  # the pose with its rotation
    assert _check(paper, MIDDLE, (0.0,))[0].limiting == ""  # no bound: nothing to be near


def test_a_delta3_fit_reason_by_reason():
    robot = Robot.delta3()
    task = TaskCylinder(2700.0, 300.0, z_top_mm=1200.0, anchor="none")  # past its reach and into its belt
    fit, code, _, _, _ = _check(robot, task, (0.0,), max_pos=0.06, step=100.0)
    assert {"out of reach", "joint limit", "collision with the conveyor", "accuracy"} <= set(fit.failures)
    assert " deg" not in fit.limiting  # its poses are points


def test_the_record_states_its_question(paper):
    fit = _check(paper, MIDDLE, (0.0, 30.0), max_pos=0.7, max_ori=0.05)[0]
    assert (fit.diameter_mm, fit.height_mm, fit.anchor, fit.step_mm) == (200.0, 80.0, "none", 40.0)
    assert (fit.max_position_error_mm, fit.max_orientation_error_deg, fit.turns) == (0.7, 0.05, True)
    assert fit.pick_height_mm == paper.conveyor.top_z - paper.bodies.tool_length
    assert (fit.z_top_mm, fit.z_bottom_mm) == (560.0, 640.0) and fit.alpha_deg == (0.0, 30.0)


def test_a_convex_fit_takes_its_errors_from_the_programs(paper, monkeypatch):
    # Clarabel starved: no program is certified, so no pose of a convex fit has an error within a bound, where the
    # closed forms' fit holds at every pose (the method reaches the evaluations)
    from helpers import starve_clarabel

    assert fit_cylinder(paper, MIDDLE, (0.0,), 40.0, 10.0).fits
    starve_clarabel(monkeypatch)
    fit = fit_cylinder(paper, MIDDLE, (0.0,), 40.0, 10.0, method="convex")
    assert not fit.fits and fit.failures == {"accuracy": fit.poses} and math.isnan(fit.worst_position_error_mm)


def test_the_default_step_is_20_mm(paper):
    fit = fit_cylinder(paper, MIDDLE, (0.0,))
    assert fit.step_mm == 20.0 and fit.points == len(cylinder_points(MIDDLE.placed(paper), MIDDLE.diameter_mm, 20.0))


def test_the_range_is_verified_at_the_first_spacing_within_two_degrees(paper):
    # a cylinder that fits: the halvings stop at the first spacing of at most 2 deg (2 itself included)
    # (0, 3): the first halving is already fine enough, and the range is verified by it
    for alpha, spacing in (((0.0, 90.0), 90 / 64), ((0.0, 64.0), 2.0), ((-10.0, 10.0, 20.0), 1.25), ((0.0, 3.0), 1.5)):
        fit = fit_cylinder(paper, MIDDLE, alpha, 40.0)
        assert fit.fits and fit.alpha_verified_step_deg == spacing


def test_the_halvings_go_on_while_the_failing_points_change(paper):
    # a range wider than the robot turns through: more points fail (joint limits, collisions) at each halving,
    # past 2 deg too, and the range is verified only at the first spacing within 2 deg whose halving changed no
    # point's verdict.  The rule computed here from the pose-by-pose reasons on the finest grid, subsampled
    pts = cylinder_points(MIDDLE.placed(paper), MIDDLE.diameter_mm, 40.0)
    fine = np.linspace(-120.0, 120.0, 257)  # spacing 240/256 deg
    code, _, _, _ = reasons_pose_by_pose(paper, pts, fine, max_pos=10.0)
    fails = code.reshape(len(fine), len(pts)) > 0
    failing = {k: fails[:: 256 >> k].any(axis=0) for k in range(1, 9)}  # at the rotations 240/2^k deg apart
    first = next(k for k in range(1, 9) if 240 / 2**k <= 2.0)
    assert (failing[first] != failing[first - 1]).any()  # the first fine enough halving still changes the set
    want = next((240 / 2**k for k in range(first, 9) if (failing[k] == failing[k - 1]).all()), None)
    assert want is not None and want < 240 / 2**first
    fit = _check(paper, MIDDLE, (-120.0, 120.0), max_pos=10.0)[0]
    assert fit.alpha_verified_step_deg == want and not fit.fits
    # wide and just above the belt, turning 30 deg: a point out of reach at some rotations fails, whatever its
    # other rotations say (every reason counts, the reach too: without it the rule would halve once more)
    edge = TaskCylinder(1000.0, 80.0, z_top_mm=900.0, anchor="none")
    at = cylinder_points(edge.placed(paper), edge.diameter_mm, 80.0)
    levels = {}
    for k in range(7):
        c = reasons_pose_by_pose(paper, at, np.linspace(0.0, 30.0, 2**k + 1), 10.0)[0].reshape(2**k + 1, len(at))
        levels[k] = (c > 0).any(axis=0), (c > 1).any(axis=0)
    first = next(k for k in range(7) if 30 / 2**k <= 2.0)
    want, blind = (next(30 / 2**k for k in range(first, 7) if (levels[k][i] == levels[k - 1][i]).all()) for i in (0, 1))
    assert want != blind
    assert fit_cylinder(paper, edge, (0.0, 30.0), 80.0, 10.0).alpha_verified_step_deg == want
    # a search's check stops at the first set of rotations some pose fails at: the same verdict, fewer poses
    # (+-120 here: some pose fails at the samples already; 30-110 deg just above the belt: first at a halving)
    near = TaskCylinder(200.0, 80.0, z_top_mm=850.0, anchor="none")
    for task, (lo, hi) in ((MIDDLE, (-120.0, 120.0)), (near, (30.0, 110.0))):
        at = cylinder_points(task.placed(paper), task.diameter_mm, 40.0)
        k = next(j for j in range(8) if reasons_pose_by_pose(paper, at, np.linspace(lo, hi, 2**j + 1), 10.0)[0].any())
        assert (k == 0) == (task is MIDDLE)
        stopped = fit_cylinder(paper, task, (lo, hi), 40.0, 10.0, stop_at_failure=True)
        assert not stopped.fits and stopped.poses == len(at) * (2**k + 1) and stopped.alpha_verified_step_deg is None


def test_a_tight_position_bound_with_a_loose_rotation_bound_fails_by_position(paper):
    free = _check(paper, MIDDLE, (0.0,))[0]
    p, o = free.worst_position_error_mm, free.worst_orientation_error_deg
    fit, code, _, pos, ori = _check(paper, MIDDLE, (0.0,), max_pos=0.8 * p, max_ori=10 * o)
    assert fit.failures == {"accuracy": int((pos > 0.8 * p).sum())} and (ori <= 10 * o).all()


def test_a_cylinder_every_pose_of_which_is_reached_has_its_worst_errors_where_it_fails(paper):
    # into the belt over its centre: the conveyor fails some poses, every pose is reached and regular, so the
    # worst errors are stated over all of them (the failing ones too), and the limiting pose names its rotation
    task = TaskCylinder(120.0, 80.0, z_top_mm=890.0, anchor="none")
    fit, code, poses, pos, ori = _check(paper, task, (0.0, 20.0))
    assert "collision with the conveyor" in fit.failures and not {"out of reach", "singular"} & set(fit.failures)
    assert fit.worst_position_error_mm == pytest.approx(float(pos.max()), rel=1e-9)
    assert fit.worst_orientation_error_deg == pytest.approx(float(ori.max()), rel=1e-9)
    first = int(code[code > 0].min())
    assert fit.limiting.endswith(f" deg) ({int((code == first).sum()):,d} of {len(code):,d} poses)")


@pytest.mark.parametrize("which", ["speed", "force", "both"])
def test_the_drives_bounds_reason_by_reason(paper, which):
    # each bound between the cylinder's least and greatest figure, so that some poses fail by it; with both,
    # the speed's bound fails some poses the force's passes and the other way round (one may not mask the other)
    task = TaskCylinder(400.0, 80.0, z_top_mm=600.0, anchor="none")
    pts = cylinder_points(task.placed(paper), task.diameter_mm, 40.0)
    checked = _angles(_check(paper, task, (0.0, 45.0), max_pos=5.0)[0])  # every rotation a fit checks
    figures = [robot_capability(paper, np.column_stack([pts, np.full(len(pts), a)])) for a in np.radians(checked)]
    speeds = np.concatenate([c.tool_speed_m_s for c in figures])
    forces = np.concatenate([c.tool_force_N for c in figures])
    speed = float(np.quantile(speeds, 0.3)) if which in ("speed", "both") else None
    force = float(np.quantile(forces, 0.3)) if which in ("force", "both") else None
    if which == "both":
        assert ((speeds < speed) & (forces >= force)).any() and ((forces < force) & (speeds >= speed)).any()
    fit, code, _, pos, _ = _check(paper, task, (0.0, 45.0), max_pos=5.0, speed=speed, force=force)
    assert (fit.min_speed_m_s, fit.min_force_N) == (speed, force)  # the record states its question
    weak = REASONS.index("the drives' speed or force") + 1
    assert not fit.fits and set(fit.failures) == {"the drives' speed or force"}
    assert fit.failures["the drives' speed or force"] == int((code == weak).sum()) > 0 and (pos <= 5.0).all()
    assert fit.limiting.startswith("the drives' speed or force at (")
    # a bound every pose meets (the least figure itself: at least, not more than) fits
    at = _check(paper, task, (0.0, 45.0), max_pos=5.0, speed=float(speeds.min()) if speed else None,
                force=float(forces.min()) if force else None)[0]  # fmt: skip
    assert at.fits


def test_a_cylinder_of_singular_poses_has_no_worst_error(paper):
    # no platform offsets: on the robot's axis at rotation 0 every forearm is radial and none holds the rotation
    # (K loses rank): the poses of a column on the axis are reached, within limits and singular.  No pose has an
    # error, so none is stated (not the inf of the singular poses)
    import dataclasses

    flat = dataclasses.replace(paper, platform_offsets=(0.0,) * 4)
    column = TaskCylinder(1e-6, 80.0, z_top_mm=560.0, anchor="none")  # its axis, its rim a nanometre off it
    fit, code, poses, _, _ = _check(flat, column, (0.0,), max_pos=0.5)
    assert fit.failures == {"singular": len(code)} and not fit.fits
    assert math.isnan(fit.worst_position_error_mm) and math.isnan(fit.worst_orientation_error_deg)
    assert math.isnan(fit.margin_mm) and fit.limiting.startswith("singular at (")
    assert fit.worst_capability is None and fit.to_dict()["worst_capability"] is None  # no pose has a figure
    # every layer fails: the pose named is the middle layer's, at the centre itself
    _assert_nearest_the_centre(fit, column.placed(flat), poses)
    assert fit.limiting.startswith("singular at (0, 0, 600 mm")


def test_the_questions_errors_name_their_parameter(paper):
    from workspace.errors import ParameterError

    for kwargs, name in (
        (dict(cylinder=(200.0, 80.0)), "`cylinder`: expected a TaskCylinder, got tuple"),
        (dict(max_orientation_error_deg=-1.0), "`max_orientation_error_deg`"),
    ):
        args = dict(cylinder=MIDDLE, alpha_deg=(0.0, 90.0), step=40.0) | kwargs
        with pytest.raises(ParameterError, match=name):
            fit_cylinder(paper, **args)
    with pytest.raises(ParameterError, match="`max_orientation_error_deg`: a delta3 platform does not turn"):
        fit_cylinder(Robot.delta3(), TaskCylinder(400.0, 100.0), (0.0,), 80.0, 0.1, 0.05)


def test_the_drives_bounds_and_the_pose_count_are_checked_before_work(paper, monkeypatch):
    import workspace.design.fit as fit_module
    from workspace.errors import ParameterError

    for kwargs, words in (
        (dict(min_speed_m_s=-1.0), "^`min_speed_m_s`: expected a positive number, got -1.0$"),
        (dict(min_force_N="50"), "^`min_force_N`: expected a positive number or None, got '50'$"),
    ):
        with pytest.raises(ParameterError, match=words):
            fit_cylinder(paper, MIDDLE, (0.0,), 40.0, **kwargs)
    import dataclasses

    redundant = dataclasses.replace(
        paper, base_angles=(0.0, 1.2, 2.4, 3.6, 4.8), platform_offsets=(0.26, -0.26, 0.26, -0.26, 0.26),
        actuator_error=paper.actuator_error[0],
    )  # fmt: skip
    with pytest.raises(ParameterError, match="^`min_force_N`: a redundant robot's forces are not computed; its"):
        fit_cylinder(redundant, MIDDLE, (0.0,), 40.0, min_force_N=50.0)
    assert fit_cylinder(redundant, MIDDLE, (0.0,), 40.0, min_speed_m_s=0.01).min_speed_m_s == 0.01  # its speeds are
    # the poses of the samples counted against the limit (made small here): the points times the rotations
    n = len(cylinder_points(MIDDLE.placed(paper), MIDDLE.diameter_mm, 40.0))
    monkeypatch.setattr(fit_module, "MAX_POSES", 3 * n)
    assert fit_cylinder(paper, MIDDLE, (0.0, 10.0, 20.0), 40.0).poses >= 3 * n  # at the limit: checked
    words = f"^`step`: a 40 mm spacing gives {n:,d} points: {4 * n:,d}, more than the limit of {3 * n:,d}$"
    with pytest.raises(ParameterError, match=words):
        fit_cylinder(paper, MIDDLE, (0.0, 10.0, 20.0, 30.0), 40.0)


def test_write_fit_is_the_check_into_its_folder(tmp_path, paper):
    import json

    from workspace.design.fit import write_fit
    from workspace.errors import ParameterError

    out = tmp_path / "fit-out"
    args = (paper, out, MIDDLE, (0.0, 30.0), 40.0, 0.7, 0.05)
    fit = write_fit(*args, workers=1, quiet=True)
    assert fit == fit_cylinder(paper, MIDDLE, (0.0, 30.0), 40.0, 0.7, 0.05)  # the same check, computed again
    assert json.loads((out / "fit.json").read_text()) == json.loads(json.dumps(fit.to_dict()))
    assert fit.max_orientation_error_deg == 0.05 and fit.step_mm == 40.0
    # a rerun replaces its own file; a file of the user's by that name is never overwritten
    again = write_fit(paper, out, MIDDLE, (0.0,), 40.0, 0.7, workers=1, quiet=True)
    assert json.loads((out / "fit.json").read_text())["alpha_deg"] == [0.0] and again.alpha_deg == (0.0,)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "fit.json").write_text("{}")
    with pytest.raises(ParameterError, match="fit.json"):
        write_fit(paper, mine, MIDDLE, (0.0,), 40.0, workers=1, quiet=True)
    assert (mine / "fit.json").read_text() == "{}"
    # a folder holds one robot's runs of one command: another robot's fit, or a workspace, is refused there
    import dataclasses

    other = dataclasses.replace(paper, name="other")
    with pytest.raises(ParameterError, match="different robot"):
        write_fit(other, out, MIDDLE, (0.0,), 40.0, workers=1, quiet=True)
    from workspace.runs.study import write_workspace

    ws = tmp_path / "ws"
    write_workspace(paper, ws, step=200.0, alpha=[0.0], workers=1, quiet=True)
    with pytest.raises(ParameterError, match="workspace"):
        write_fit(paper, ws, MIDDLE, (0.0,), 40.0, workers=1, quiet=True)
        # its arguments are checked before any work, the folder left alone
    for kwargs, name in ((dict(workers=0), "workers"), (dict(method="exact"), "method")):
        with pytest.raises(ParameterError, match=f"`{name}`"):
            write_fit(paper, tmp_path / "never", MIDDLE, (0.0,), 40.0, quiet=True, **kwargs)
        assert not (tmp_path / "never").exists()
    # a usable search's folder takes a fit (one command, usable, writes both; the search's files, stale now, go),
    # and the drives' bounds are written
    from workspace.design.usable import write_usable

    both = tmp_path / "both"
    write_usable(paper, both, (0.0,), 80.0, 0.7, workers=1, quiet=True)
    held = write_fit(paper, both, MIDDLE, (0.0,), 40.0, 0.7, workers=1, quiet=True, min_speed_m_s=0.5)
    assert held == fit_cylinder(paper, MIDDLE, (0.0,), 40.0, 0.7, min_speed_m_s=0.5) and held.fits
    assert json.loads((both / "fit.json").read_text())["min_speed_m_s"] == 0.5
    assert not (both / "usable.json").exists()
    weak = write_fit(paper, both, MIDDLE, (0.0, 30.0), 40.0, 0.7, workers=1, quiet=True, min_force_N=1e6)
    assert not weak.fits and set(weak.failures) == {"the drives' speed or force"}
    assert weak == fit_cylinder(paper, MIDDLE, (0.0, 30.0), 40.0, 0.7, min_force_N=1e6)  # every halving checked
    # a delta3's file has no rotation keys
    d3 = write_fit(
        Robot.delta3(), tmp_path / "d3", TaskCylinder(400.0, 100.0), (0.0,), 80.0, 0.1, workers=1, quiet=True
    )
    doc = json.loads((tmp_path / "d3" / "fit.json").read_text())
    assert doc == json.loads(json.dumps(d3.to_dict())) and not [k for k in doc if "alpha" in k or "orient" in k]
