"""A delta3 through the pipeline: the exact errors at the corners of its error box (closed-form forward
kinematics) against the first order and their own inverse kinematics, and evaluate_poses with the robot's own
variables only (no rotation ones), its masks the filters', its indices the robot's."""

import itertools

import numpy as np
import pytest

from workspace import Robot
from workspace.filters.classify import classify
from workspace.filters.evaluate import LINEAR_CODES, ROTATION_NAMES, VARIABLES, evaluate_poses, variables
from workspace.robots import delta3
from workspace.robots.forward import nonlinear_errors
from workspace.units import from_arcsec


def _geometry(robot):
    return delta3.Delta3Geometry(
        robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm, robot.base_angles
    )


def _points(n, seed=5):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-600, 600, (n, 2)), rng.uniform(800, 1400, n)])


def test_the_corners_by_forward_kinematics():
    robot = Robot.delta3()
    g, P = _geometry(robot), _points(200)
    ok = robot.indices(P)["status"] == "ok"
    e = np.full(3, float(from_arcsec(7.0)))
    small, big = delta3.corner_errors(g, P, e), delta3.corner_errors(g, P, 8 * e)
    assert small.solved[ok].all() and ok.sum() > 100
    # first order to the exact: the gap is second order (8x the error box, about 64x the gap: 8x relative)
    rel_small = (
        np.abs(small.position_error_mm - small.linear_position_error_mm)[ok] / small.linear_position_error_mm[ok]
    )
    rel_big = np.abs(big.position_error_mm - big.linear_position_error_mm)[ok] / big.linear_position_error_mm[ok]
    assert rel_small.max() < 1e-3
    ratio = np.median(rel_big / rel_small)
    assert 5 < ratio < 12, ratio
    # the first-order error is the robot's own (sigma_p_inf_2 at the actuator errors)
    np.testing.assert_allclose(small.linear_position_error_mm[ok], robot.indices(P)["position_error_mm"][ok], rtol=1e-9)
    # each corner's pose takes the arms to exactly that corner
    theta0 = robot.ik(P[:20])
    for s in itertools.product((-1.0, 1.0), repeat=3):
        corner = delta3.forward_kinematics(g, theta0 + 8 * e * np.array(s))
        np.testing.assert_allclose(robot.ik(corner), theta0 + 8 * e * np.array(s), atol=1e-11)


def test_nonlinear_errors_of_a_delta3():
    robot, P = Robot.delta3(), _points(50)
    nl = nonlinear_errors(robot, P)
    exact = delta3.corner_errors(_geometry(robot), P, robot.actuator_error)
    # the pipeline's compiled corners (workspace.robots._kernel_fk3), to rounding of the numpy reference
    np.testing.assert_allclose(nl.position_error_mm, exact.position_error_mm, rtol=1e-9)
    assert np.isnan(nl.orientation_error_deg).all()  # no rotation: nothing to state
    assert nl.linear_model_valid[exact.solved].all()


@pytest.mark.parametrize("method", ["closed", "convex"])
def test_evaluate_poses_gives_the_robots_own_variables(method):
    robot = Robot.delta3()
    P = np.column_stack([_points(300, 6), np.zeros(300)])
    out = evaluate_poses(robot, P, method=method, dtype=np.float64)
    assert set(out) == set(variables(robot)) == set(VARIABLES) - set(ROTATION_NAMES)
    assert not any(k.startswith("sigma_r") or "orientation" in k for k in out)
    st = classify(robot, P)
    keep = out["collision_free"]
    np.testing.assert_array_equal(keep, st["collision_free"] & out["theoretical"])
    assert 50 < keep.sum() < 300
    ref = robot.indices(P[keep][:, :3])
    for key in ("sigma_p_2_2", "sigma_p_2_inf", "sigma_p_inf_2", "sigma_p_inf_inf", "dexterity", "position_error_mm"):
        np.testing.assert_allclose(out[key][keep], ref[key], rtol=1e-7)
        assert np.isnan(out[key][~keep]).all()
    np.testing.assert_allclose(out["nonlinear_position_error_mm"][keep], ref["position_error_mm"], rtol=1e-3)
    assert (out["linear_model"][keep] == LINEAR_CODES["valid"]).all()


def test_a_4ruu_keeps_every_variable():
    assert variables(Robot.paper()) == VARIABLES


def test_the_compiled_corners_are_the_closed_forms():
    # the pipeline's compiled twin against delta3.corner_errors (numpy), over reachable, unreachable and
    # near-singular points (the box reaches past the workspace on every side), with unequal joint errors
    from workspace.robots import _kernel_fk3
    from workspace.robots.geometry import SERIAL_TOL

    if not _kernel_fk3.HAVE_NUMBA:
        pytest.skip("the compiled kernels need numba")
    robot = Robot.delta3()
    rng = np.random.default_rng(11)
    P = np.column_stack([rng.uniform(-1300, 1300, (20_000, 2)), rng.uniform(-50, 1850, 20_000)])
    for e in (robot.actuator_error, from_arcsec(np.array([3.0, 40.0, 7.0]))):
        got = _kernel_fk3.run_corners(robot, P, e, SERIAL_TOL)
        ref = delta3.corner_errors(_geometry(robot), P, e)
        assert 0.2 < ref.solved.mean() < 0.8  # both kinds of point are there
        np.testing.assert_array_equal(got.solved, ref.solved)
        np.testing.assert_allclose(got.position_error_mm, ref.position_error_mm, rtol=1e-8)
        np.testing.assert_allclose(got.linear_position_error_mm, ref.linear_position_error_mm, rtol=1e-8)
        # the batch shape is kept
        assert _kernel_fk3.run_corners(robot, P[:12].reshape(3, 4, 3), e, SERIAL_TOL).solved.shape == (3, 4)
