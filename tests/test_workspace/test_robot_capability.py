"""The robot's capability at a pose (docs/model.md, section 18) by another route: finite differences of the
inverse kinematics (the joint rates of a tool moving at the answer) and of the forward kinematics (the joint
torques of a force, by virtual work); its units and its robot-file fields; a delta3's, without rotation."""

import dataclasses

import numpy as np
import pytest

from workspace import Robot
from workspace.errors import ParameterError, RobotFileError
from workspace.robots.capability import robot_capability
from workspace.robots.drives import Drives
from workspace.robots.forward import forward_kinematics
from workspace.units import from_degrees

POSES = [(0.0, 0.0, 900.0, 0.0), (150.0, -80.0, 820.0, 0.6), (-220.0, 140.0, 1000.0, -0.9)]


def _joint_rates(robot, pose, v_mm_s, h=1e-6):
    """thetadot [rad/s] of the tool moving at v [mm/s] with the rotation held still, by central differences."""
    p = np.asarray(pose, dtype=float)
    d = np.zeros_like(p)
    d[:3] = v_mm_s * h
    return (robot.ik(p + d) - robot.ik(p - d)) / (2 * h)


@pytest.mark.parametrize("pose", POSES)
def test_the_tool_speed_by_the_joint_rates(rng, pose):
    """At the guaranteed speed no joint is beyond its bound in any of 2,000 directions, and one is at it in the
    worst of them; along x, y, z likewise.  The drives differ per joint, so the bounds are each joint's own."""
    robot = dataclasses.replace(Robot.paper(), drives=Drives(max_speed=tuple(from_degrees([300, 360, 420, 390]))))
    cap = robot_capability(robot, pose)
    omega = np.asarray(robot.drives.max_speed)
    U = rng.normal(size=(2000, 3))
    U /= np.linalg.norm(U, axis=1, keepdims=True)
    share = np.array([np.abs(_joint_rates(robot, pose, u * cap.tool_speed_m_s * 1000)) / omega for u in U])
    assert share.max() <= 1 + 1e-6 and share.max() >= 0.97  # the worst of 2,000 directions comes near
    for j in range(3):
        e = np.eye(3)[j] * cap.speed_axes_m_s[j] * 1000
        assert (np.abs(_joint_rates(robot, pose, e)) / omega).max() == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize("pose", POSES)
def test_the_tool_force_by_virtual_work(rng, pose):
    """tau_i = f . dx/dtheta_i (the platform's motion when joint i alone turns, by forward kinematics): at the
    guaranteed force no joint torque is beyond its bound in any direction, and one reaches it; about z the
    moment's torques likewise."""
    robot = Robot.paper()
    cap = robot_capability(robot, pose)
    theta = robot.ik(pose)
    h = 1e-6
    cols = []
    for i in range(4):
        d = np.eye(4)[i] * h
        plus = forward_kinematics(robot, theta + d, pose).pose
        minus = forward_kinematics(robot, theta - d, pose).pose
        cols.append((plus - minus) / (2 * h))  # dX/dtheta_i: mm/rad and rad/rad
    dX = np.array(cols)  # (joint, coordinate)
    tau_max = np.asarray(robot.drives.max_torque) * 1000  # N mm
    U = rng.normal(size=(4000, 3))
    U /= np.linalg.norm(U, axis=1, keepdims=True)
    share = np.abs(U * cap.tool_force_N @ dX[:, :3].T) / tau_max
    assert share.max() <= 1 + 1e-5 and share.max() >= 0.97
    for j in range(3):
        assert (np.abs(dX[:, j]) * cap.force_axes_N[j]).max() == pytest.approx(tau_max[0], rel=1e-5)
    assert (np.abs(dX[:, 3]) * cap.tool_torque_Nm * 1000).max() == pytest.approx(tau_max[0], rel=1e-5)
    # the rotation's speed: the joint rates of alpha turning at it
    rates = (robot.ik(np.add(pose, [0, 0, 0, 1e-5])) - robot.ik(np.subtract(pose, [0, 0, 0, 1e-5]))) / 2e-5
    w = np.radians(cap.tool_rotation_speed_deg_s)
    assert np.abs(rates * w).max() == pytest.approx(robot.drives.max_speed[0], rel=1e-6)


def test_units_and_bounds(rng):
    """Twice the speed bound, twice every speed; half the torque, half every force; the convex programs agree."""
    robot = Robot.paper()
    P = np.array(POSES)
    a = robot_capability(robot, P)
    faster = dataclasses.replace(robot, drives=Drives(max_speed=2 * robot.drives.max_speed[0], max_torque=75.0))
    b = robot_capability(faster, P)
    np.testing.assert_allclose(b.tool_speed_m_s, 2 * a.tool_speed_m_s)
    np.testing.assert_allclose(b.tool_rotation_speed_deg_s, 2 * a.tool_rotation_speed_deg_s)
    np.testing.assert_allclose(b.tool_force_N, a.tool_force_N / 2)
    np.testing.assert_allclose(b.tool_torque_Nm, a.tool_torque_Nm / 2)
    c = robot_capability(robot, P, method="convex")
    assert c.certified.all()
    for k in a.to_dict():
        np.testing.assert_allclose(c.to_dict()[k], a.to_dict()[k], rtol=1e-7, err_msg=k)
    # a speed of metres per second and a force of hundreds of newtons: a robot's, not a unit slip
    assert (0.5 < a.tool_speed_m_s).all() and (a.tool_speed_m_s < 10).all() and (100 < a.tool_force_N).all()
    assert np.isnan(robot_capability(robot, [0, 0, 3000, 0]).tool_speed_m_s)  # out of reach


def test_a_delta3_has_no_rotation_figures():
    robot = Robot.delta3()
    cap = robot_capability(robot, [50.0, -20.0, 1000.0])
    assert set(cap.to_dict()) == {"tool_speed_m_s", "speed_axes_m_s", "tool_force_N", "force_axes_N"}
    v = cap.tool_speed_m_s * 1000
    U = np.eye(3)
    rates = [np.abs(robot.ik(np.array([50.0, -20.0, 1000.0]) + u * v * 1e-4) - robot.ik([50.0, -20.0, 1000.0])) / 1e-4
             for u in U]  # fmt: skip
    assert max(r.max() for r in rates) <= robot.drives.max_speed[0] * (1 + 1e-3)


def test_the_robot_file_keys():
    doc = Robot.paper().to_dict()
    assert doc["actuators"]["max_speed_deg_s"] == 360.0 and doc["actuators"]["max_torque_Nm"] == 150.0
    doc["actuators"].update(max_speed_deg_s=[300, 310, 320, 330], max_torque_Nm=90)
    robot = Robot.from_dict(doc)
    np.testing.assert_allclose(robot.drives.max_speed, from_degrees([300, 310, 320, 330]))
    assert robot.drives.max_torque == (90.0,) * 4
    # the file's values decide the answers: 90 of 150 N m, 90/150 of every force; each joint its own speed
    base, got = robot_capability(Robot.paper(), POSES[1]), robot_capability(robot, POSES[1])
    assert got.tool_force_N == pytest.approx(base.tool_force_N * 90 / 150)
    assert base.tool_speed_m_s * 300 / 360 < got.tool_speed_m_s < base.tool_speed_m_s * 330 / 360
    again = robot.to_dict()["actuators"]
    assert again["max_speed_deg_s"] == [300.0, 310.0, 320.0, 330.0] and again["max_torque_Nm"] == 90.0
    bad_values = (
        ([1, 2], "one per chain (4)"),
        (-5, "positive"),
        (True, "a number"),
        ([], "positive number"),
        (1e300, "[0.001, 100000]"),  # beyond every drive: the figures would leave the float32 datasets
        ([360, 360, 360, 1e-9], "[0.001, 100000]"),
        (10**400, "a finite number"),  # TOML reads it as an integer no float holds
    )
    for bad, word in bad_values:
        d = Robot.paper().to_dict()
        d["actuators"]["max_speed_deg_s"] = bad
        with pytest.raises(RobotFileError, match=r"actuators\.max_speed_deg_s") as err:
            Robot.from_dict(d)
        assert word in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(ParameterError, match="method"):
        robot_capability(robot, POSES[0], method="lp")


def test_the_convex_programs_are_certified_where_the_statics_are_degenerate(rng):
    """Near the singularity at alpha = 89 deg two joints bind at once and the LPs are degenerate (Clarabel may
    end them "AlmostSolved"): every pose is still certified by weak duality and equals the closed forms, one
    pose at a time and 300 stacked."""
    robot = Robot.paper()
    P = np.array([[0.0, 0.0, 900.0, np.radians(a)] for a in (50, 60, 80, 85, 88, 89, 89.03)])
    Q = np.column_stack([rng.uniform(-500, 500, (300, 2)), rng.uniform(600, 1100, 300), rng.uniform(-1.6, 1.6, 300)])
    for poses in [*P[:, None, :], Q]:
        closed, convex = robot_capability(robot, poses), robot_capability(robot, poses, method="convex")
        ok = np.isfinite(closed.tool_speed_m_s)
        assert ok.any() and convex.certified[ok].all()
        for k in closed.to_dict():
            np.testing.assert_allclose(convex.to_dict()[k][ok], closed.to_dict()[k][ok], rtol=1e-8, err_msg=k)
