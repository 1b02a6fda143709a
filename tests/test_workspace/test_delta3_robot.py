"""A 3-DOF delta as a workspace.Robot (architecture = "delta3"): its file, its kinematics through the general
chain model against the independent implementation of workspace.robots.delta3, its translation-only indices
against hand formulas, and a refusal, before any work, wherever it is not analysed yet."""

import itertools

import numpy as np
import pytest

from workspace import Robot
from workspace.design.task_file import TaskFileError, load_task
from workspace.errors import ParameterError, PoseError, RobotFileError
from workspace.robots import delta3
from workspace.robots.kinematics import inverse_kinematics
from workspace.robots.robot_file import to_toml
from workspace.units import from_arcsec, to_degrees


def _geometry(robot):
    return delta3.Delta3Geometry(
        robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm, robot.base_angles
    )


def _points(n=400, seed=3):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-700, 700, (n, 2)), rng.uniform(700, 1600, n)])


def test_the_built_in_robot_is_williams_irb360_estimate():
    # R. L. Williams II (2016), pp. 16 and 19: the file's robot gives his printed angles
    robot = Robot.delta3()
    assert robot.architecture == "delta3" and robot.m == 3 and robot.dofs == ("x", "y", "z")
    np.testing.assert_allclose(to_degrees(robot.ik([0.0, 0.0, 900.0])), [-20.5] * 3, atol=0.06)
    np.testing.assert_allclose(to_degrees(robot.ik([300.0, 500.0, 1100.0])), [47.5, -11.6, 21.4], atol=0.06)


def test_the_readmes_delta3_numbers():
    robot = Robot.delta3()
    assert to_degrees(robot.ik([0.0, 0.0, 900.0])) == pytest.approx([-20.55] * 3, abs=0.005)
    assert robot.indices([[0.0, 0.0, 900.0]])["position_error_mm"] == pytest.approx([0.0314], abs=5e-5)


def test_the_chain_model_is_the_independent_delta3_kinematics():
    robot = Robot.delta3()
    g, P = _geometry(robot), _points()
    theta = robot.ik(P)
    ok = ~np.isnan(theta).any(axis=-1)
    assert 0.3 < ok.mean() < 1.0
    np.testing.assert_allclose(theta, delta3.inverse_kinematics(g, P), rtol=0, atol=1e-12)
    K, ref = robot.inverse_jacobian(P), delta3.jacobians(g, P)
    assert K.shape == (len(P), 3, 3)
    np.testing.assert_allclose(K[ok], ref.K[ok], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(robot.jacobians(P)["J_x"][ok], ref.J_x[ok], rtol=1e-12, atol=1e-9)
    assert np.isnan(K[~ok]).all()


def _sigmas_by_hand(K):
    """The four translation sensitivities of a square K from their definitions: over ||K p|| <= 1, p = K^-1 s."""
    Ki = np.linalg.inv(K)
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))  # the inf-ball's vertices
    images = corners @ Ki.T
    return {
        "sigma_p_2_2": 1.0 / np.linalg.svd(K, compute_uv=False)[-1],  # the largest singular value of K^-1
        "sigma_p_2_inf": np.linalg.norm(Ki, axis=1).max(),  # max_i max_{|s|<=1} e_i . K^-1 s
        "sigma_p_inf_2": np.linalg.norm(images, axis=1).max(),  # a convex norm peaks at a vertex
        "sigma_p_inf_inf": np.abs(images).max(),
    }


@pytest.mark.parametrize("method", ["closed", "convex"])
def test_the_indices_are_translation_only_and_right(method):
    robot = Robot.delta3()
    P = np.array([[0.0, 0.0, 1000.0], [250.0, -400.0, 1250.0], [-500.0, 100.0, 900.0]])
    out = robot.indices(P, method=method)
    assert not [k for k in out if k.startswith("sigma_r") or k == "orientation_error_deg"]  # absent, not null
    assert (out["status"] == "ok").all()
    e = float(from_arcsec(7.0))
    for i, K in enumerate(out["K"]):
        hand = _sigmas_by_hand(K)
        for key, value in hand.items():
            assert out[key][i] == pytest.approx(value, rel=1e-7), key
        assert out["position_error_mm"][i] == pytest.approx(e * hand["sigma_p_inf_2"], rel=1e-7)
    accuracy = robot.accuracy(P)
    assert accuracy.orientation_error_deg is None
    np.testing.assert_allclose(accuracy.position_error_mm, out["position_error_mm"])


def test_the_robot_file_reads_back_bit_for_bit(tmp_path):
    robot = Robot.delta3()
    doc = robot.to_dict()
    assert doc["architecture"] == "delta3" and "platform_offsets_deg" not in doc["geometry"]
    assert "architecture" not in Robot.paper().to_dict()  # the paper's files as they were
    path = tmp_path / "d.toml"
    path.write_text(to_toml(doc))
    assert Robot.from_toml(path) == robot


def _doc(**changes):
    doc = Robot.delta3().to_dict()
    for where, value in changes.items():
        section, _, key = where.rpartition(".")
        (doc.setdefault(section, {}) if section else doc)[key] = value
    return doc


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"geometry.platform_offsets_deg": [0.0, 0.0, 0.0]}, r"`geometry.platform_offsets_deg`: a delta3 robot has no"),
        ({"geometry.base_angles_deg": [0.0, 90.0, 180.0, 270.0]}, "exactly 3 chains"),
        ({"architecture": "delta-3"}, r'`architecture`: expected one of "4ruu-3t1r", "delta3"'),
        ({"geometry.forearm_width_mm": -1.0}, r"`geometry.forearm_width_mm`: expected a number >= 0"),
    ],
)
def test_bad_delta3_files_are_named(changes, match):
    with pytest.raises(RobotFileError, match=match):
        Robot.from_dict(_doc(**changes))


def test_a_delta3_file_states_its_parallelograms_width():
    # without it every rod would be its centre line, into the platform plate at every pose: no silent default
    doc = _doc()
    del doc["geometry"]["forearm_width_mm"]
    with pytest.raises(RobotFileError, match="forearm_width_mm"):
        Robot.from_dict(doc)


def test_a_4ruu_file_has_no_parallelogram():
    doc = Robot.paper().to_dict()
    doc["geometry"]["forearm_width_mm"] = 50.0
    with pytest.raises(RobotFileError, match="a 4ruu-3t1r robot has no such key"):
        Robot.from_dict(doc)
    with pytest.raises(RobotFileError, match="single rods"):
        Robot(forearm_width=50.0)
    with pytest.raises(RobotFileError, match="does not turn"):
        Robot(architecture="delta3", base_angles=(0.0, 2.0, 4.0), platform_offsets=(0.1, 0.0, 0.0))


def test_poses_of_the_wrong_shape_or_turning_are_refused():
    robot = Robot.delta3()
    with pytest.raises(PoseError, match=r"shape \(\.\.\., 3\)"):
        robot.ik([0.0, 0.0, 900.0, 0.0, 1.0])
    for call in (robot.ik, robot.indices, lambda p: inverse_kinematics(robot, p)):
        with pytest.raises(PoseError, match="does not turn: alpha must be 0"):
            call([0.0, 0.0, 900.0, 0.1])
    # a general pose with alpha 0 (the grids' form) is the point itself
    np.testing.assert_array_equal(robot.ik([0.0, 0.0, 900.0, 0.0]), robot.ik([0.0, 0.0, 900.0]))


def test_the_3t1r_newton_refuses_a_delta3_before_work(tmp_path):
    # the 4-RUU's forward kinematics by Newton is its own; a delta3 has its closed form (delta3.forward_kinematics)
    from workspace.robots.forward import forward_kinematics

    with pytest.raises(ParameterError, match="`robot`: a delta3 robot is not analysed here yet"):
        forward_kinematics(Robot.delta3(), np.zeros(4), [0.0, 0.0, 1000.0, 0.0])
    # and a task file names the variables of its template's architecture
    path = tmp_path / "d.toml"
    path.write_text(to_toml(Robot.delta3().to_dict()))
    task = tmp_path / "t.toml"
    task.write_text(
        f'robot = "{path}"\n\n[vary]\nplatform_offset_deg = [0.0, 20.0]\n\n[task]\n'
        '\n[objectives]\nmaximize = ["cylinder_volume_l"]\n'
    )
    with pytest.raises(TaskFileError, match="`vary.platform_offset_deg`: expected a variable of a delta3 robot"):
        load_task(task)
