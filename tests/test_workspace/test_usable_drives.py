"""The drives' capability as conditions of a usable point (``min_speed_m_s``, ``min_force_N``; docs/model.md 13
and 18): the usable set is the pose-by-pose one with each pose's tool speed and force at least the bounds, the
cylinder and the fit hold them at every point, and the command line's flags say so."""

import dataclasses
import json
from types import SimpleNamespace

import numpy as np
import pytest
from helpers import cylinder_points, usable_pose_by_pose

from reports.cli import main
from workspace import Robot
from workspace.design.fit import fit_cylinder
from workspace.design.rotation_range import fold_rotations
from workspace.design.task_cylinder import TaskCylinder
from workspace.design.usable import first_rotation, usable_cylinder
from workspace.design.usable_set import UsableSet
from workspace.errors import ParameterError
from workspace.robots.capability import robot_capability
from workspace.runs.sweep import plan, sweep_reduce


def _drives_hold(robot, pts, alpha_deg, speed=None, force=None):
    """Each point's tool speed and force in every direction at least the bounds at every rotation given."""
    ok = np.ones(len(pts), dtype=bool)
    for a in np.radians(alpha_deg):
        cap = robot_capability(robot, np.column_stack([pts, np.full(len(pts), a)]))
        if speed is not None:
            ok &= cap.tool_speed_m_s >= speed
        if force is not None:
            ok &= cap.tool_force_N >= force
    return ok


@pytest.mark.parametrize("speed, force", [(1.6, None), (None, 50.0), (1.4, 40.0)])
def test_the_usable_set_is_the_pose_by_pose_one(speed, force):
    robot = Robot.paper()
    alphas = [0.0, 90.0]
    grid = plan(robot, 60.0, np.radians(alphas))
    acc = UsableSet(grid, 1.0, None, speed, force)
    sweep_reduce(robot, first_rotation(grid), acc.add, workers=1)
    fold_rotations([acc], robot, alphas[1:])
    Z, Y, X = np.meshgrid(grid.z, grid.y, grid.x, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    want = usable_pose_by_pose(robot, pts, alphas, 1.0) & _drives_hold(robot, pts, alphas, speed, force)
    assert 0 < want.sum() < usable_pose_by_pose(robot, pts, alphas, 1.0).sum()  # the bound bites, not wholly
    assert np.array_equal(acc.usable.ravel(), want)


def test_the_cylinder_and_the_fit_hold_the_bounds_at_every_point():
    robot = Robot.paper()
    free = usable_cylinder(robot, (0, 90), 40.0, 1.0, workers=1)
    cyl = usable_cylinder(robot, (0, 90), 40.0, 1.0, workers=1, min_speed_m_s=1.7)
    assert cyl.found and cyl.min_speed_m_s == 1.7 and cyl.volume_l < free.volume_l
    keys = ("step_mm", "center_mm", "diameter_mm", "z_top_mm", "z_bottom_mm")
    pts = cylinder_points(SimpleNamespace(**{k: getattr(cyl, k) for k in keys}), robot)
    angles = np.arange(0.0, 90.0 + 1e-9, cyl.alpha_verified_step_deg)  # every rotation the range was verified at
    assert _drives_hold(robot, pts, angles, speed=1.7).all()
    assert "every point at least 1.7 m/s in every direction" in cyl.datasheet()
    assert json.loads(json.dumps(cyl.to_dict()))["min_speed_m_s"] == 1.7
    # the fit: a cylinder that fits without the bound fails by the drives with it, and by nothing else
    task = TaskCylinder(200.0, 80.0, (-240.0, -240.0), 600.0, "none")
    plain = fit_cylinder(robot, task, (0, 90), 40.0, 1.0)
    assert plain.fits
    weak = fit_cylinder(robot, task, (0, 90), 40.0, 1.0, min_speed_m_s=3.0)
    assert not weak.fits and set(weak.failures) == {"the drives' speed or force"}
    assert weak.to_dict()["min_speed_m_s"] == 3.0 and "asked of every pose: the tool at least 3 m/s" in weak.words()
    # what the drives guarantee at every pose the fit checked: the least over its points and its rotations
    from workspace.design.task_cylinder import cylinder_points as task_points

    pts = task_points(task.placed(robot), task.diameter_mm, 40.0)
    angles = np.linspace(0.0, 90.0, round(90.0 / plain.alpha_verified_step_deg) + 1)
    least = min(float(robot_capability(robot, np.column_stack([pts, np.full(len(pts), a)])).tool_speed_m_s.min())
                for a in np.radians(angles))  # fmt: skip
    assert plain.worst_capability["tool_speed_m_s"] == pytest.approx(least, rel=1e-12)
    assert weak.worst_capability["tool_speed_m_s"] < 3.0 and "the drives guarantee at every pose" in weak.words()
    assert fit_cylinder(robot, task, (0, 90), 40.0, 1.0, min_speed_m_s=0.01).fits  # a loose bound holds


def test_bad_bounds_are_named():
    robot = Robot.paper()
    with pytest.raises(ParameterError, match="min_speed_m_s"):
        usable_cylinder(robot, (0,), 80.0, min_speed_m_s=-1.0)
    redundant = dataclasses.replace(
        robot, base_angles=(0.0, 1.2, 2.4, 3.6, 4.8), platform_offsets=(0.26, -0.26, 0.26, -0.26, 0.26),
        actuator_error=robot.actuator_error[0],
    )  # fmt: skip
    with pytest.raises(ParameterError, match="min_force_N.*redundant"):
        usable_cylinder(redundant, (0,), 80.0, min_force_N=100.0)


def test_the_flags(tmp_path, capsys):
    args = ["usable", "--step", "40", "--alpha", "0,90", "--max-error", "1", "--workers", "1", "--quiet", "--json"]
    code = main([*args, "--min-speed", "1.7", "--out", str(tmp_path / "a")])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["min_speed_m_s"] == 1.7 and doc["min_force_N"] is None
    want = usable_cylinder(Robot.paper(), (0, 90), 40.0, 1.0, workers=1, min_speed_m_s=1.7)
    assert doc["diameter_mm"] == want.diameter_mm and doc["usable_points"] == want.usable_points
    code = main([*args, "--min-force", "50", "--out", str(tmp_path / "b")])
    doc = json.loads(capsys.readouterr().out)
    want = usable_cylinder(Robot.paper(), (0, 90), 40.0, 1.0, workers=1, min_force_N=50.0)
    assert code == 0 and doc["min_force_N"] == 50 and doc["usable_points"] == want.usable_points
    code = main([*args, "--min-force", "-3", "--out", str(tmp_path / "c")])
    assert code == 2 and "--min-force: expected a positive number" in capsys.readouterr().err


def test_what_the_drives_guarantee_inside_the_cylinder_is_the_least_pose_by_pose():
    """The cylinder's worst capability: the least of each figure over its grid points (written here) and every
    rotation the range was verified at, each pose's figure the robot's own (tested by finite differences)."""
    robot = Robot.paper()
    cyl = usable_cylinder(robot, (0, 90), 40.0, 1.0, workers=1)
    keys = ("step_mm", "center_mm", "diameter_mm", "z_top_mm", "z_bottom_mm")
    pts = cylinder_points(SimpleNamespace(**{k: getattr(cyl, k) for k in keys}), robot)
    angles = np.arange(0.0, 90.0 + 1e-9, cyl.alpha_verified_step_deg)
    caps = [robot_capability(robot, np.column_stack([pts, np.full(len(pts), a)])) for a in np.radians(angles)]
    for name in ("tool_speed_m_s", "tool_force_N", "tool_rotation_speed_deg_s", "tool_torque_Nm"):
        want = min(float(getattr(c, name).min()) for c in caps)
        assert cyl.worst_capability[name] == pytest.approx(want, rel=1e-12), name
    assert f"at least {cyl.worst_capability['tool_speed_m_s']:.3g} m/s" in cyl.capability_words()
    # a search with a speed bound keeps it inside: its worst is at least the bound
    held = usable_cylinder(robot, (0, 90), 40.0, 1.0, workers=1, min_speed_m_s=1.7)
    assert held.worst_capability["tool_speed_m_s"] >= 1.7
