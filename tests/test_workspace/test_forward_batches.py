"""Forward kinematics and the corners' errors on awkward batches: poses that fail mixed with poses that succeed
in one call (each answer must be the one it has alone), batches of batches, angles given with whole turns added,
a start across a parallel singularity, a pose at a serial singularity, and the errors' exact words."""

import dataclasses

import numpy as np
import pytest
from helpers import random_poses
from test_kinematics import _edge_z

from workspace import Robot
from workspace.robots.forward import FK_STEPS, forward_kinematics, nonlinear_errors, nonlinear_errors_numpy


def _mixed(robot, rng):
    """Angles and starts of twelve cases, each kind twice: a start a millimetre off, a start far off (the
    platform 430 mm higher), angles no pose has, NaN angles, an unreachable start, and the start on the answer."""
    X = np.array([[0.0, 0.0, 850.0, 0.0], [120.0, -80.0, 900.0, 0.4]])
    th = robot.ik(X)
    theta, start = [], []
    for i in range(2):
        theta += [th[i], th[i] - 1.5, th[i] + [1.0, -1.0, 1.0, -1.0], np.full(4, np.nan), th[i], th[i]]
        start += [X[i] + [1.0, -1.0, 0.5, 0.002], X[i], X[i], X[i], [0.0, 0.0, 3000.0, 0.0], X[i]]
    order = rng.permutation(12)
    return np.array(theta)[order], np.array(start)[order]


def test_a_mixed_batch_answers_each_pose_as_alone(robot, rng):
    theta, start = _mixed(robot, rng)
    alone = [forward_kinematics(robot, theta[k], start[k]) for k in range(len(theta))]
    together = forward_kinematics(robot, theta.reshape(3, 4, 4), start.reshape(3, 4, 4))
    assert together.pose.shape == (3, 4, 4) and together.converged.shape == together.steps.shape == (3, 4)
    np.testing.assert_array_equal(together.converged.ravel(), [a.converged for a in alone])
    np.testing.assert_array_equal(together.steps.ravel(), [a.steps for a in alone])
    np.testing.assert_allclose(together.pose.reshape(-1, 4), [a.pose for a in alone], atol=1e-9)
    ok = together.converged.ravel()
    assert ok.sum() == 6  # the near, far and exact starts; the rest fail, and say so
    np.testing.assert_allclose(robot.ik(together.pose.reshape(-1, 4)[ok]), theta[ok], atol=1e-12)
    assert np.isnan(together.pose.reshape(-1, 4)[~ok]).all()


def test_newton_counts_its_steps(robot):
    X = np.array([0.0, 0.0, 850.0, 0.0])
    th = robot.ik(X)
    assert forward_kinematics(robot, th, X).steps == 1  # the start is the answer: one step of size zero
    near = forward_kinematics(robot, th, X + [1.0, 0.0, 0.0, 0.0])
    far = forward_kinematics(robot, th - 1.5, X)
    assert 3 <= near.steps < far.steps <= FK_STEPS and near.converged and far.converged
    none = forward_kinematics(robot, th + [1.0, -1.0, 1.0, -1.0], X)
    assert not none.converged and none.steps >= 1
    assert near.steps.dtype.kind == "i"  # a count


def test_angles_with_whole_turns_added_give_the_same_pose(robot, rng):
    P = random_poses(rng, 200, robot)
    P = P[robot.indices(P)["status"] == "ok"][:100]
    th = robot.ik(P)
    turns = rng.integers(-2, 3, th.shape) * 2 * np.pi  # an encoder's reading in [0, 2 pi), or several turns on
    fk = forward_kinematics(robot, th + turns, P + [0.5, -0.5, 0.5, 0.001])
    assert fk.converged.all() and (turns != 0).any(-1).mean() > 0.5
    np.testing.assert_allclose(fk.pose, P, atol=1e-8)


def test_the_answer_keeps_the_start_s_assembly_mode(robot, rng):
    """Starts a thousandth of a degree short of a parallel singularity in rotation (det K changes sign at it),
    the angles of a pose 2 deg beyond it: Newton finds a pose with those angles on the start's side, or it steps
    across, and forward kinematics then fails rather than answer with the other assembly mode's pose."""
    n = 300
    base = np.column_stack([rng.uniform(-200, 200, n), rng.uniform(-200, 200, n), rng.uniform(750, 950, n)])

    def det(alpha):
        return np.linalg.det(robot.inverse_jacobian(np.column_stack([base, alpha])))

    lo, hi = np.full(n, np.radians(86.0)), np.full(n, np.radians(92.0))
    crossing = np.sign(det(lo)) != np.sign(det(hi))
    for _ in range(60):  # the singular rotation of each point, by bisection on det K
        mid = (lo + hi) / 2
        same = np.sign(det(mid)) == np.sign(det(lo))
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    start = np.column_stack([base, lo - np.radians(1e-3)])[crossing]
    target = np.column_stack([base, hi + np.radians(2.0)])[crossing]
    fk = forward_kinematics(robot, robot.ik(target), start)
    side = np.sign(np.linalg.det(robot.inverse_jacobian(start)))
    assert crossing.sum() > 100
    got = fk.converged
    np.testing.assert_array_equal(np.sign(np.linalg.det(robot.inverse_jacobian(fk.pose[got]))), side[got])
    np.testing.assert_allclose(robot.ik(fk.pose[got]), robot.ik(target[got]), atol=1e-12)
    assert 0.01 < (~got).mean() < 0.5  # those whose Newton stepped across: the target itself was their answer


def test_a_serial_singularity_is_not_solved(robot):
    """Arms and forearms in line: the angles exist but K does not (NaN), so no corner is solved."""
    P = np.array([[0.0, 0.0, _edge_z(robot), 0.0], [0.0, 0.0, 850.0, 0.0]])  # the last reachable z
    assert np.isfinite(robot.ik(P)).all() and np.isnan(robot.inverse_jacobian(P[0])).all()
    for nl in (nonlinear_errors(robot, P), nonlinear_errors_numpy(robot, P)):
        assert nl.solved.tolist() == [False, True] and nl.linear_model_valid.tolist() == [False, True]
        assert np.isnan(nl.linear_position_error_mm[0]) and nl.position_error_mm[1] > 0


def test_the_corners_keep_the_batch_s_shape(robot, rng):
    P = random_poses(rng, 24, robot).reshape(2, 3, 4, 4)
    flat = nonlinear_errors_numpy(robot, P.reshape(-1, 4))
    for nl in (nonlinear_errors(robot, P), nonlinear_errors_numpy(robot, P)):
        for name, got in nl._asdict().items():
            assert got.shape == (2, 3, 4), name
            np.testing.assert_allclose(got.ravel(), getattr(flat, name), rtol=1e-8, err_msg=name)


def test_the_errors_name_their_field():
    six = dataclasses.replace(
        Robot.paper(),
        base_angles=tuple(np.radians([0, 60, 120, 180, 240, 300.0])),
        platform_offsets=tuple(np.radians([15, -15] * 3)),
        actuator_error=None,
    )
    X = np.array([0.0, 0.0, 850.0, 0.0])
    with pytest.raises(ValueError) as err:
        forward_kinematics(six, np.zeros(6), X)
    assert str(err.value) == "`robot`: forward kinematics needs 4 chains (one per coordinate), got 6"
    with pytest.raises(ValueError) as err:
        nonlinear_errors(dataclasses.replace(six, actuator_error=1e-5), X)
    assert str(err.value) == "`robot`: the corners' forward kinematics needs 4 chains, got 6"
    with pytest.raises(ValueError) as err:
        forward_kinematics(Robot.paper(), np.zeros((2, 4)), X)
    assert str(err.value) == "`theta`: expected the shape of `guess` (4,), got (2, 4)"


@pytest.mark.parametrize("name", ["paper", "delta3", "delta3-in"])
def test_without_numba_the_same_numbers(name, monkeypatch, rng):
    """The readable references answer where numba is missing: the 4-RUU's Newton in numpy, a delta3's closed
    forms (workspace.robots.delta3), the same numbers as the compiled kernels."""
    from workspace.robots import _kernel_fk, _kernel_fk3

    robot = Robot.paper() if name == "paper" else Robot.delta3()
    if name == "delta3-in":  # the other working mode: the elbows inward
        robot = dataclasses.replace(robot, elbow="in")
    if name == "paper":
        P = random_poses(rng, 300, robot)
        P = P[robot.indices(P)["dexterity"] > 1e-2][:200]
    else:
        P = np.column_stack([rng.uniform(-600, 600, (300, 2)), rng.uniform(800, 1400, 300), np.zeros(300)])
    P = np.concatenate([P, [[0.0, 0.0, 3000.0, 0.0]]])  # and an unreachable pose
    compiled = nonlinear_errors(robot, P)
    monkeypatch.setattr(_kernel_fk, "HAVE_NUMBA", False)
    monkeypatch.setattr(_kernel_fk3, "HAVE_NUMBA", False)
    plain = nonlinear_errors(robot, P)
    np.testing.assert_array_equal(plain.solved, compiled.solved)
    np.testing.assert_array_equal(plain.linear_model_valid, compiled.linear_model_valid)
    for field, got in plain._asdict().items():
        np.testing.assert_allclose(got, getattr(compiled, field), rtol=1e-8, err_msg=field)
    assert compiled.solved[:-1].mean() > 0.9 and not compiled.solved[-1]


def test_a_delta3_s_errors_follow_the_linear_rule(rng, monkeypatch):
    """A delta3 (no rotation: its orientation errors are NaN) with a joint error of a degree, and the rule's
    tolerance brought down to 0.5% so that both verdicts are common: valid where solved and the exact error is
    within the tolerance of the first-order one."""
    from workspace.robots import forward

    monkeypatch.setattr(forward, "LINEAR_TOL", 0.005)
    robot = dataclasses.replace(Robot.delta3(), actuator_error=float(np.radians(1.0)))
    P = np.column_stack([rng.uniform(-700, 700, (3000, 2)), rng.uniform(700, 1700, 3000)]).reshape(3, 1000, 3)
    nl = nonlinear_errors(robot, P)
    assert nl.orientation_error_deg.shape == nl.linear_orientation_error_deg.shape == (3, 1000)
    assert np.isnan(nl.orientation_error_deg).all() and np.isnan(nl.linear_orientation_error_deg).all()
    rel = np.abs(nl.position_error_mm - nl.linear_position_error_mm) / nl.linear_position_error_mm
    with np.errstate(invalid="ignore"):
        expected = nl.solved & (rel <= 0.005)
    np.testing.assert_array_equal(nl.linear_model_valid, expected)
    assert 100 < nl.linear_model_valid.sum() < nl.solved.sum() - 100  # both verdicts among the solved points
    assert 100 < nl.solved.sum() < P.size / 3 - 100


def test_the_linear_rule_holds_each_error_by_itself(robot, rng):
    """At 0.2 deg of joint error, some poses have a position error more than 10% off its first-order value while
    the orientation's is within 10%, and some the reverse: neither is valid, in the kernel and the reference."""
    big = dataclasses.replace(robot, actuator_error=float(np.radians(0.2)))
    P = random_poses(rng, 700, big)
    for nl in (nonlinear_errors(big, P), nonlinear_errors_numpy(big, P)):
        rel_p = np.abs(nl.position_error_mm / nl.linear_position_error_mm - 1)
        rel_r = np.abs(nl.orientation_error_deg / nl.linear_orientation_error_deg - 1)
        with np.errstate(invalid="ignore"):
            p_ok, r_ok = rel_p <= 0.10, rel_r <= 0.10
        np.testing.assert_array_equal(nl.linear_model_valid, nl.solved & p_ok & r_ok)
        assert (nl.solved & ~p_ok & r_ok).sum() >= 3 and (nl.solved & p_ok & ~r_ok).sum() >= 2
        assert (nl.solved & p_ok & r_ok).sum() > 300


def test_a_start_that_cannot_begin_takes_no_step(robot):
    X = np.array([[0.0, 0.0, 850.0, 0.0], [0.0, 0.0, 3000.0, 0.0]])
    th = robot.ik(X[:1]).repeat(2, 0)
    th[0] = np.nan  # NaN angles from a reachable start; and finite angles from one out of reach
    fk = forward_kinematics(robot, th, X)
    assert fk.steps.tolist() == [0, 0] and not fk.converged.any()


def test_the_compiled_corners_answer_where_numba_is(robot, monkeypatch):
    """The numpy reference is the fallback only: with numba the kernel answers (the reference is not called), and
    without it the reference does."""
    from workspace.robots import _kernel_fk, forward

    calls = []
    real = forward.nonlinear_errors_numpy
    monkeypatch.setattr(forward, "nonlinear_errors_numpy", lambda *a: calls.append(a) or real(*a))
    P = np.array([[0.0, 0.0, 850.0, 0.0]])
    if _kernel_fk.HAVE_NUMBA:
        forward.nonlinear_errors(robot, P)
        assert calls == []
    monkeypatch.setattr(_kernel_fk, "HAVE_NUMBA", False)
    forward.nonlinear_errors(robot, P)
    assert len(calls) == 1
