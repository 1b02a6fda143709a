"""The classifier's two paths and its refusals: without numba :func:`classify` answers from the numpy reference
(masks and K, the same as the compiled kernel's), K only when asked for, and the error naming the field."""

import numpy as np
import pytest
from helpers import random_poses

from workspace import Robot
from workspace.filters import _kernel_classify
from workspace.filters.classify import MASK_COLUMNS, classify
from workspace.runs.grid import Grid


def _poses(robot, rng):
    """Poses spread over the workspace, and (for the 4-RUU) poses at a quarter turn where the methods disagree
    (the paper's test misses a link collision the exact one finds), and one out of reach."""
    P = random_poses(rng, 400, reachable_only=False)
    if robot.turns:
        g = Grid.from_bounds(40.0, (-700, 700), (-700, 700), (400, 1200), np.radians([90.0]))
        Q = g.poses(g.chunks(10**9)[0]).reshape(-1, 4)
        differ = classify(robot, Q)["link_collision"] != classify(robot, Q, collision_method="paper")["link_collision"]
        assert differ.sum() >= 5
        P = np.concatenate([P, Q[differ][:30]])
    else:
        P = P[:, :3]
    return np.concatenate([P, np.full((1, P.shape[1]), 5000.0)])


@pytest.mark.parametrize("method", ["exact", "paper"])
@pytest.mark.parametrize("name", ["paper", "delta3"])
def test_without_numba_the_same_masks_and_K(name, method, monkeypatch, rng):
    robot = Robot.paper() if name == "paper" else Robot.delta3()
    P = _poses(robot, rng)
    compiled = classify(robot, P, collision_method=method, with_K=True)
    monkeypatch.setattr(_kernel_classify, "HAVE_NUMBA", False)
    plain = classify(robot, P, collision_method=method, with_K=True)
    assert set(plain) == set(compiled) == {*MASK_COLUMNS, "K"}
    for mask in MASK_COLUMNS:
        np.testing.assert_array_equal(plain[mask], compiled[mask], err_msg=mask)
    assert plain["K"].shape == compiled["K"].shape == (len(P), robot.m, 3 if name == "delta3" else 4)
    np.testing.assert_allclose(plain["K"], compiled["K"], rtol=1e-9, atol=1e-12)
    assert np.isnan(plain["K"][~plain["reachable"]]).all() and not plain["reachable"][-1]
    for mask in ("reachable", "collision_free"):
        assert 0 < plain[mask].sum() < len(P), mask  # both verdicts among the poses
    assert "K" not in classify(robot, P[:5], collision_method=method)  # K only when asked for
    nested = classify(robot, P[:24].reshape(2, 3, 4, -1), collision_method=method)  # a batch of batches
    for mask in MASK_COLUMNS:
        np.testing.assert_array_equal(nested[mask], compiled[mask][:24].reshape(2, 3, 4), err_msg=mask)


def test_a_bad_method_or_flag_is_named():
    P = np.array([[0.0, 0.0, 850.0, 0.0]])
    with pytest.raises(ValueError) as err:
        classify(Robot.paper(), P, collision_method="fcl")
    assert str(err.value) == "`collision_method`: expected one of ('exact', 'paper', 'paper-ends'), got 'fcl'"
    with pytest.raises(ValueError) as err:
        classify(Robot.paper(), P, with_K=1)
    assert str(err.value) == "`with_K`: expected True or False, got 1"


def test_a_joint_exactly_at_its_limit_is_within_it():
    """The limits are closed: a pose whose actuated angle, elbow or tilt equals its limit to the last bit is
    within it, and one bit beyond is not."""
    import dataclasses

    from workspace.filters.limits import limit_angles, within_limits
    from workspace.robots.kinematics import jacobians

    robot = Robot.paper()
    jac = jacobians(robot, np.array([120.0, -80.0, 900.0, 0.4]))
    theta, B, C = jac["theta"], jac["B"], jac["C"]
    elbow, tilt = limit_angles(robot, B, C)
    edges = {
        "theta_min": float(theta.min()),
        "theta_max": float(theta.max()),
        "elbow_min": float(elbow.min()),
        "tilt_max": float(np.abs(tilt).max()),
    }
    beyond = {"theta_min": np.inf, "theta_max": -np.inf, "elbow_min": np.inf, "tilt_max": -np.inf}
    for name, value in edges.items():
        at = dataclasses.replace(robot, limits=dataclasses.replace(robot.limits, **{name: value}))
        assert within_limits(at, theta, B, C), name
        past = np.nextafter(value, beyond[name])
        off = dataclasses.replace(robot, limits=dataclasses.replace(robot.limits, **{name: float(past)}))
        assert not within_limits(off, theta, B, C), name


@pytest.mark.parametrize("name", ["paper", "delta3"])
def test_the_limited_angles_at_their_ends_are_angles_not_nan(name):
    """Arm and forearm in line (folded back: elbow 0; stretched: pi) and the forearm along the chain's joint axis
    (tilt +-90 deg): the cosine and the sine come out a rounding past +-1 for most directions, and the angles
    must still be the ends of their ranges, never NaN."""
    from workspace.filters.limits import limit_angles
    from workspace.robots.geometry import chain_axes

    robot = Robot.paper() if name == "paper" else Robot.delta3()
    _, w, A = chain_axes(robot)
    d = np.random.default_rng(4).normal(size=(300, 1, 3))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    B = A - robot.upper_arm * d  # B->A along d, at the arm's length
    for sign, angle in ((1.0, 0.0), (-1.0, np.pi)):
        cos = np.einsum("...ij,...ij->...i", A - B, sign * robot.forearm * d) / (robot.upper_arm * robot.forearm)
        assert (np.abs(cos) > 1.0).sum() > 100  # the rounding the clip is there for
        elbow, _ = limit_angles(robot, B, B + sign * robot.forearm * d)
        np.testing.assert_allclose(elbow, angle, atol=1e-6)  # (arccos near +-1: sqrt of the rounding)
    for sign in (1.0, -1.0):
        C = B + sign * robot.forearm * w
        rounded = (np.abs(np.einsum("...ij,ij->...i", C - B, w) / robot.forearm) > 1.0).sum()
        assert rounded > 30 or name == "delta3"  # (the delta3's sines come out exact: its axes are round numbers)
        _, tilt = limit_angles(robot, B, C)
        np.testing.assert_allclose(tilt, sign * np.pi / 2, atol=1e-6)
