"""The inverse kinematics at the edges of its conditions, on poses built here from the closure equation: a chain
reached within a millimetre of its shoulder's axis and of the base plane (and not at the plane itself), a pose
one chain cannot reach all NaN, a stretched arm flagged serial-singular pose by pose with its K NaN, a caller's
tolerance used, and the numpy path equal to the compiled one."""

import numpy as np
import pytest
from test_kinematics import _edge_z

from workspace import Robot
from workspace.robots import _kernel_ik, kinematics
from workspace.robots.geometry import chain_axes


def _pose_for_chain0(robot, D):
    """The pose (alpha 0) whose chain 0 has C - A = D: X = A + D - c."""
    u, _, A = chain_axes(robot)
    ang = robot.base_angles[0] + robot.platform_offsets[0]
    c = robot.platform_radius * np.array([np.cos(ang), np.sin(ang), 0.0])
    return np.concatenate([A[0] + D - c, [0.0]])


def _near_the_shoulder(robot, dx, dz):
    """C - A along the shoulder's axis w (out of the arm's plane), dx and dz in it: rho = hypot(dx, dz), and the
    length along w that makes k = 0 (the forearm's sphere through the arm's circle)."""
    u, w, _ = chain_axes(robot)
    a, b = robot.upper_arm, robot.forearm
    s = np.sqrt(b * b - a * a - dx * dx - dz * dz)
    return _pose_for_chain0(robot, s * w[0] + dx * u[0] + dz * np.array([0.0, 0.0, 1.0]))


def _closure(robot, pose, theta):
    """|C - B| of chain 0 at its angle theta: the forearm's length when the angle closes the chain."""
    u, _, A = chain_axes(robot)
    ang = robot.base_angles[0] + robot.platform_offsets[0] + pose[3]
    C = pose[:3] + robot.platform_radius * np.array([np.cos(ang), np.sin(ang), 0.0])
    B = A[0] + robot.upper_arm * (np.cos(theta) * u[0] + np.sin(theta) * np.array([0.0, 0.0, 1.0]))
    return np.linalg.norm(C - B)


def test_a_chain_is_reached_within_a_millimetre_of_its_shoulders_axis_and_of_the_base_plane():
    robot = Robot.paper()
    pose = _near_the_shoulder(robot, dx=0.4, dz=0.3)  # rho 0.5 mm, the platform 0.3 mm below the base plane
    assert pose[2] == pytest.approx(0.3)
    theta = kinematics.inverse_kinematics(robot, pose)
    assert np.isfinite(theta).all()  # every chain reaches it (the others with their arms raised)
    assert _closure(robot, pose, theta[0]) == pytest.approx(robot.forearm, rel=1e-12)


def test_no_chain_is_reached_with_the_platform_at_the_base_plane():
    robot = Robot.paper()
    pose = _near_the_shoulder(robot, dx=0.5, dz=0.0)  # the same geometry, z = 0 exactly
    assert pose[2] == 0.0
    assert np.isnan(kinematics._chains(robot, pose)[0][0])


def _stretched(robot, beta=1.0, shrink=1e-3):
    """Chain 0's arm and forearm nearly in one line, pointing down at beta [rad] below the horizontal."""
    u, _, _ = chain_axes(robot)
    d = (robot.upper_arm + robot.forearm) * (1 - shrink)
    return _pose_for_chain0(robot, d * (np.cos(beta) * u[0] + np.sin(beta) * np.array([0.0, 0.0, 1.0])))


def test_a_pose_one_chain_cannot_reach_is_all_nan():
    robot = Robot.paper()
    pose = _stretched(robot)  # far out on chain 0's side: the others fall short
    per_chain = kinematics._chains(robot, pose)[0]
    assert np.isfinite(per_chain[0]) and np.isnan(per_chain[1:]).all()
    assert _closure(robot, pose, per_chain[0]) == pytest.approx(robot.forearm, rel=1e-12)
    assert np.isnan(kinematics.inverse_kinematics(robot, pose)).all()


def test_a_stretched_pose_is_flagged_pose_by_pose_at_the_callers_tolerance_and_its_K_is_nan():
    robot = Robot.paper()
    poses = np.array([[0.0, 0.0, _edge_z(robot) - 1e-6, 0.0], [0.0, 0.0, 850.0, 0.0]])
    s = np.abs(kinematics.jacobians(robot, poses[:1])["J_theta"]).min() / (robot.upper_arm * robot.forearm)
    assert 1e-6 < s < 1e-3  # not flagged at the default tolerance
    tol = 1.01 * s
    assert kinematics.jacobians(robot, poses, tol)["serial_singular"].tolist() == [True, False]
    K = kinematics.inverse_jacobian_numpy(robot, poses, serial_tol=tol)
    assert np.isnan(K[0]).all() and np.isfinite(K[1]).all()
    assert np.isfinite(kinematics.inverse_jacobian_numpy(robot, poses)).all()  # the default's: none flagged


def test_the_numpy_path_equals_the_compiled_one(monkeypatch):
    if not _kernel_ik.HAVE_NUMBA:
        pytest.skip("numba is not installed: there is only the numpy path")
    robot = Robot.paper()
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(-300, 300, (50, 2)), rng.uniform(600, 1000, 50), rng.uniform(-1, 1, 50)])
    compiled = kinematics.inverse_jacobian(robot, poses)
    monkeypatch.setattr(_kernel_ik, "HAVE_NUMBA", False)
    plain = kinematics.inverse_jacobian(robot, poses)
    assert np.isfinite(compiled).sum() > 100
    np.testing.assert_allclose(plain, compiled, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(np.isnan(plain), np.isnan(compiled))


def test_a_delta3s_own_points_are_read_as_poses_that_do_not_turn():
    d3 = Robot.delta3()
    pts = np.array([[0.0, 0.0, 800.0], [60.0, -40.0, 850.0]])
    general = np.column_stack([pts, np.zeros(2)])
    np.testing.assert_array_equal(kinematics.inverse_kinematics(d3, pts), kinematics.inverse_kinematics(d3, general))
    np.testing.assert_array_equal(kinematics.inverse_jacobian(d3, pts), kinematics.inverse_jacobian(d3, general))
    np.testing.assert_array_equal(kinematics.jacobians(d3, pts)["J_x"], kinematics.jacobians(d3, general)["J_x"])
    assert np.isfinite(kinematics.inverse_kinematics(d3, pts)).all()
