"""Every flag of every command, and every field of the robot file, changes a result in some test, and that
result is checked against an answer computed apart from the code under test.

:data:`FLAGS` and :data:`FIELDS` name the tests; ``test_every_flag_is_named`` and
``test_every_field_is_named`` fail when a flag or a field is added without one.  The tests in this file
cover what no other test did: each checks the command's answer against the robot's own per-pose calls
(IK, classification, indices, which their own tests check against finite differences and python-fcl),
or against the model's equations written here.
"""

import ast
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from helpers import cylinder_points, usable_pose_by_pose

from reports.cli import build_parser, main
from sensitivity import SIGMA_KEYS
from workspace import Robot
from workspace.filters.classify import classify
from workspace.robots.robot_file import FIELDS as ROBOT_FIELDS

ROOT = Path(__file__).resolve().parents[2]
HERE = "tests/test_reports/test_every_option.py"

#: (command, flag) -> the tests (file::function) in which the flag changes a checked result
FLAGS = {
    ("pose", "X"): [f"{HERE}::test_pose_coordinates_and_robot_close_every_chain"],
    ("pose", "Y"): [f"{HERE}::test_pose_coordinates_and_robot_close_every_chain"],
    ("pose", "Z"): [f"{HERE}::test_pose_coordinates_and_robot_close_every_chain"],
    ("pose", "ALPHA_DEG"): [f"{HERE}::test_pose_coordinates_and_robot_close_every_chain"],
    ("pose", "--robot"): [f"{HERE}::test_pose_coordinates_and_robot_close_every_chain"],
    ("pose", "--json"): [f"{HERE}::test_pose_json_and_text_say_the_same"],
    ("pose", "--method"): ["tests/test_reports/test_cli_pose.py::test_convex_method_agrees"],
    ("pose", "--worst-case"): ["tests/test_reports/test_cli_pose.py::test_pose_worst_case"],
    **{
        ("usable", flag): [f"{HERE}::test_usable_flags_against_the_poses_one_by_one"]
        for flag in (
            "--robot",
            "--step",
            "--alpha",
            "--x",
            "--y",
            "--z",
            "--max-error",
            "--max-rotation-error",
            "--min-diameter",
            "--min-height",
            "--workers",
        )
    },
    **{
        ("usable", flag): [
            "tests/test_workspace/test_usable_drives.py::test_the_flags",
            "tests/test_workspace/test_usable_drives.py::test_the_usable_set_is_the_pose_by_pose_one",
        ]
        for flag in ("--min-speed", "--min-force")
    },
    ("usable", "--method"): ["tests/test_workspace/test_convex_grids.py::test_convex_usable_equals_the_closed_one"],
    ("usable", "--scheduler"): [
        "tests/test_workspace/test_convex_grids.py::test_report_and_usable_on_a_dask_cluster_equal_the_local_run"
    ],
    ("usable", "--out"): ["tests/test_workspace/test_usable.py::test_usable_command"],
    ("usable", "--json"): ["tests/test_workspace/test_usable.py::test_usable_command"],
    ("usable", "--anchor"): [
        "tests/test_reports/test_cli_belt.py::test_anchor_belt_stands_the_cylinder_on_the_pick_layer"
    ],
    **{
        ("usable", flag): [
            "tests/test_reports/test_cli_belt.py::"
            "test_fit_center_and_z_top_place_the_cylinder_and_its_verdict_holds_pose_by_pose"
        ]
        for flag in ("--fit", "--center", "--z-top")
    },
    ("usable", "--quiet"): ["tests/test_reports/test_trust.py::test_quiet_keeps_the_results_and_says_nothing_else"],
    **{
        ("workspace", flag): [f"{HERE}::test_workspace_flags_against_the_poses_one_by_one"]
        for flag in ("--robot", "--step", "--alpha", "--x", "--y", "--z", "--collision", "--workers", "--out")
    },
    ("workspace", "--method"): [f"{HERE}::test_workspace_convex_dataset_equals_the_closed_one"],
    ("workspace", "--scheduler"): ["tests/test_workspace/test_sweep.py::test_processes_and_dask_equal_serial"],
    ("workspace", "--quiet"): [
        "tests/test_workspace/test_resume.py::test_killed_workspace_run_resumes_to_identical_files"
    ],
    **{
        ("report", flag): [f"{HERE}::test_report_flags_change_what_they_say"]
        for flag in (
            "--robot",
            "--out",
            "--step",
            "--alpha",
            "--z",
            "--slice-step",
            "--certificate-poses",
            "--x",
            "--y",
            "--z-bounds",
            "--workers",
            "--quiet",
        )
    },
    ("report", "--method"): ["tests/test_workspace/test_convex_grids.py::test_report_says_which_method"],
    ("report", "--scheduler"): [
        "tests/test_workspace/test_convex_grids.py::test_report_and_usable_on_a_dask_cluster_equal_the_local_run"
    ],
    ("optimize", "TASK"): ["tests/test_reports/test_optimize.py::test_design_files_give_back_their_rows"],
    ("optimize", "--out"): ["tests/test_reports/test_optimize.py::test_outputs_and_their_agreement"],
    ("optimize", "--seed"): ["tests/test_reports/test_optimize.py::test_same_seed_same_bytes_other_seed_other_search"],
    ("optimize", "--workers"): [
        "tests/test_reports/test_optimize.py::test_local_cluster_and_processes_equal_one_process"
    ],
    ("optimize", "--scheduler"): [
        "tests/test_reports/test_optimize.py::test_local_cluster_and_processes_equal_one_process"
    ],
    ("optimize", "--quiet"): ["tests/test_reports/test_trust.py::test_a_design_file_the_user_edited_is_theirs"],
    **{
        ("slice", flag): [f"{HERE}::test_slice_flags_against_the_poses_one_by_one"]
        for flag in ("--z", "--alpha", "--index", "--robot", "--step", "--out")
    },
    ("slice", "--method"): ["tests/test_reports/test_trust.py::test_slice_counts_its_uncertified_poses"],
    **{
        ("cycle", flag): ["tests/test_reports/test_cli_cycle.py::test_each_flag_changes_the_answer_as_the_library_says"]
        for flag in ("--robot", "--payload", "--at", "--height", "--dwell", "--turn", "--blend")
    },
    ("cycle", "--json"): ["tests/test_reports/test_cli_cycle.py::test_the_default_cycle_in_json_and_in_words"],
    ("cycle", "--plot"): [
        "tests/test_reports/test_cli_cycle.py::test_the_plot_is_written_marked_and_never_over_a_users_file"
    ],
}

_FIELD = "tests/test_workspace/test_field_oracles.py"
#: robot-file field -> the tests in which it changes a checked result
FIELDS = {
    "name": ["tests/test_reports/test_report.py::test_never_overwrites_another_robots_report"],
    **{
        f"geometry.{k}": [f"{HERE}::test_pose_coordinates_and_robot_close_every_chain"]
        for k in (
            "base_radius_mm",
            "platform_radius_mm",
            "upper_arm_mm",
            "forearm_mm",
            "base_angles_deg",
            "platform_offsets_deg",
            "elbow",
        )
    },
    "indices.characteristic_length_mm": ["tests/test_sensitivity/test_indices.py::test_dexterity_against_svd"],
    **{
        f"limits.{k}": [f"{_FIELD}::test_joint_limits_pose_by_pose"]
        for k in ("theta_min_deg", "theta_max_deg", "elbow_min_deg", "forearm_tilt_max_deg")
    },
    "bodies.arm_radius_mm": [f"{_FIELD}::test_self_collisions_against_fcl"],
    "bodies.forearm_radius_mm": [f"{_FIELD}::test_self_collisions_against_fcl"],
    "bodies.clearance_mm": [f"{_FIELD}::test_self_collisions_against_fcl"],
    **{
        f"bodies.{k}": [
            f"{_FIELD}::test_the_conveyor_against_fcl_boxes",
            f"{HERE}::test_every_body_field_bites",
            f"{_FIELD}::test_self_collisions_against_fcl",
            f"{_FIELD}::test_each_body_removes_poses_of_its_own",
        ]
        for k in ("platform_disc_radius_mm", "platform_thickness_mm", "tool_radius_mm", "tool_length_mm")
    },
    **{
        f"bodies.{k}": [
            f"{_FIELD}::test_self_collisions_against_fcl",
            f"{_FIELD}::test_each_body_removes_poses_of_its_own",
        ]
        for k in ("base_plate_radius_mm", "base_plate_thickness_mm")
    },
    **{
        f"conveyor.{k}": [f"{_FIELD}::test_the_conveyor_against_fcl_boxes"]
        for k in ("enabled", "y_center_mm", "width_mm", "top_z_mm")
    },
    "actuators.error_arcsec": [
        "tests/test_sensitivity/test_actuator_errors.py::test_per_actuator_bounds_are_the_sigma_of_the_weighted_K"
    ],
    "actuators.max_speed_deg_s": [
        "tests/test_workspace/test_robot_capability.py::test_the_robot_file_keys",
        "tests/test_workspace/test_robot_capability.py::test_the_tool_speed_by_the_joint_rates",
        "tests/test_workspace/test_cycle.py::test_never_faster_than_the_speed_bounds_and_near_them_with_huge_torques",
    ],
    "actuators.max_torque_Nm": [
        "tests/test_workspace/test_robot_capability.py::test_the_robot_file_keys",
        "tests/test_workspace/test_robot_capability.py::test_the_tool_force_by_virtual_work",
        "tests/test_workspace/test_cycle.py::test_never_faster_than_the_speed_bounds_and_near_them_with_huge_torques",
    ],
    **{
        f"{k}": [
            "tests/test_workspace/test_dynamics.py::test_the_torques_satisfy_lagranges_equations",
            "tests/test_workspace/test_dynamics.py::test_each_field_changes_the_torques",
            "tests/test_workspace/test_dynamics.py::test_the_robot_file_keys_and_their_errors",
        ]
        for k in (
            "actuators.rotor_inertia_kgm2",
            "masses.upper_arm_kg",
            "masses.upper_arm_com_mm",
            "masses.upper_arm_inertia_kgm2",
            "masses.forearm_kg",
            "masses.platform_kg",
            "masses.platform_inertia_kgm2",
        )
    },
    "architecture": [
        "tests/test_workspace/test_delta3_robot.py::test_the_chain_model_is_the_independent_delta3_kinematics",
        "tests/test_workspace/test_delta3_robot.py::test_bad_delta3_files_are_named",
    ],
    "geometry.forearm_width_mm": [
        "tests/test_workspace/test_delta3_bodies.py::test_self_collisions_against_fcl",
        "tests/test_workspace/test_delta3_bodies.py::test_the_rods_width_decides",
    ],
}


def _defined(ref: str) -> bool:
    path, name = ref.split("::")
    tree = ast.parse((ROOT / path).read_text())
    return any(isinstance(n, ast.FunctionDef) and n.name == name for n in tree.body)


def test_every_flag_is_named():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    flags = {
        (command, a.option_strings[0] if a.option_strings else a.dest)
        for command, p in sub.choices.items()
        for a in p._actions
        if a.dest != "help"
    }
    assert flags == set(FLAGS), (sorted(flags - set(FLAGS)), sorted(set(FLAGS) - flags))
    missing = [ref for refs in FLAGS.values() for ref in refs if not _defined(ref)]
    assert not missing, missing


def test_every_field_is_named():
    fields = {f.where for f in ROBOT_FIELDS}
    assert fields == set(FIELDS), (sorted(fields - set(FIELDS)), sorted(set(FIELDS) - fields))
    missing = [ref for refs in FIELDS.values() for ref in refs if not _defined(ref)]
    assert not missing, missing


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def _robot_file(tmp_path, name="robot", **geometry):
    doc = Robot.paper().to_dict()
    doc["geometry"].update(geometry)
    from workspace.robots.robot_file import to_toml

    path = tmp_path / f"{name}.toml"
    path.write_text(to_toml(doc))
    return path


# -- pose ----------------------------------------------------------------------------------------------
def _closure(geometry, pose, theta_deg):
    """|C_i - B_i| - b for each chain, from docs/model.md's equations written out here."""
    R, r, a, b = (geometry[k] for k in ("base_radius_mm", "platform_radius_mm", "upper_arm_mm", "forearm_mm"))
    x, y, z, alpha = pose
    gaps = []
    for phi, delta, th in zip(geometry["base_angles_deg"], geometry["platform_offsets_deg"], theta_deg):
        phi, delta, th, al = np.radians([phi, delta, th, alpha])
        u = np.array([np.cos(phi), np.sin(phi), 0.0])
        B = R * u + a * (np.cos(th) * u + np.sin(th) * np.array([0.0, 0.0, 1.0]))
        C = np.array([x, y, z]) + r * np.array([np.cos(phi + delta + al), np.sin(phi + delta + al), 0.0])
        gaps.append(np.linalg.norm(C - B) - b)
    return np.array(gaps)


@pytest.mark.parametrize("elbow", ["out", "in"])
def test_pose_coordinates_and_robot_close_every_chain(tmp_path, capsys, elbow):
    geometry = dict(
        base_radius_mm=260.0,
        platform_radius_mm=120.0,
        upper_arm_mm=400.0,
        forearm_mm=850.0,
        base_angles_deg=[10.0, 100.0, 190.0, 280.0],
        platform_offsets_deg=[20.0, -20.0, 20.0, -20.0],
        elbow=elbow,
    )
    path = _robot_file(tmp_path, **geometry)
    seen = set()
    for pose in ((0.0, 0.0, 850.0, 0.0), (-120.0, 75.0, 700.0, -25.0), (60.0, -140.0, 950.0, 40.0)):
        res = json.loads(_run(capsys, "pose", *pose, "--robot", path, "--json"))
        assert res["reachable"], pose
        assert np.abs(_closure(geometry, pose, res["theta_deg"])).max() < 1e-7
        paper = json.loads(_run(capsys, "pose", *pose, "--json"))
        assert paper["theta_deg"] != res["theta_deg"]  # the robot file made the difference
        seen.add(tuple(np.round(res["theta_deg"], 9)))
    assert len(seen) == 3
    # the working mode: the other branch of every chain (theta = gamma -+ arccos)
    other = json.loads(
        _run(
            capsys,
            "pose",
            0,
            0,
            850,
            0,
            "--robot",
            _robot_file(tmp_path, "flipped", **{**geometry, "elbow": "out" if elbow == "in" else "in"}),
            "--json",
        )
    )
    mine = json.loads(_run(capsys, "pose", 0, 0, 850, 0, "--robot", path, "--json"))
    assert (np.array(mine["theta_deg"]) > np.array(other["theta_deg"])).all() == (elbow == "in")


def test_pose_json_and_text_say_the_same(capsys):
    res = json.loads(_run(capsys, "pose", 50, -80, 900, 30, "--json"))
    text = _run(capsys, "pose", 50, -80, 900, 30)
    assert "theta [deg]: " + "  ".join(f"{t:.6f}" for t in res["theta_deg"]) in text
    for key in SIGMA_KEYS:
        assert f"{res[key]:.9g}" in text, key
    assert f"{res['kappa']:.9g}" in text and f"{res['manipulability']:.9g}" in text


# -- usable ----------------------------------------------------------------------------------------------
USABLE = ["usable", "--step", "80", "--alpha", "0,90", "--max-error", "1.0", "--quiet"]


def _usable(capsys, tmp_path, name, *extra):
    return json.loads(_run(capsys, *USABLE, *extra, "--out", tmp_path / name, "--json"))


def test_usable_flags_against_the_poses_one_by_one(tmp_path, capsys):
    from types import SimpleNamespace

    robot = Robot.paper()
    base = _usable(capsys, tmp_path, "base", "--workers", "1")

    def holds(doc, robot=robot, alpha=(0.0, 90.0), max_error=1.0, max_rotation=None):
        cyl = SimpleNamespace(**{k: doc[k] for k in ("step_mm", "center_mm", "diameter_mm", "z_top_mm", "z_bottom_mm")})
        pts = cylinder_points(cyl, robot)
        return usable_pose_by_pose(robot, pts, list(alpha), max_error, max_rotation).all()

    assert holds(base)
    # --workers: two processes, the same answer
    assert _usable(capsys, tmp_path, "two", "--workers", "2") == base
    # --step: the answer is that of the finer grid, and holds there
    fine = _usable(capsys, tmp_path, "fine", "--workers", "1", "--step", "60")
    assert fine["step_mm"] == 60.0 and fine["diameter_mm"] != base["diameter_mm"] and holds(fine)
    # --alpha: one rotation asks less
    one = _usable(capsys, tmp_path, "one", "--workers", "1", "--alpha", "0")
    assert one["usable_points"] > base["usable_points"] and holds(one, alpha=(0.0,))
    # --max-error and --max-rotation-error: tighter, fewer points, and the cylinder meets the bound
    tight = _usable(capsys, tmp_path, "tight", "--workers", "1", "--max-error", "0.3")
    assert tight["usable_points"] < base["usable_points"] and holds(tight, max_error=0.3)
    rot = _usable(capsys, tmp_path, "rot", "--workers", "1", "--max-rotation-error", "0.05")
    assert rot["usable_points"] < base["usable_points"] and holds(rot, max_rotation=0.05)
    assert rot["max_orientation_error_deg"] == 0.05
    # --min-diameter, --min-height: the cylinder is at least that big, and holds
    wide = _usable(capsys, tmp_path, "wide", "--workers", "1", "--min-diameter", "300")
    tall = _usable(capsys, tmp_path, "tall", "--workers", "1", "--min-height", "320")
    assert wide["diameter_mm"] >= 300 and holds(wide) and tall["height_mm"] >= 320 and holds(tall)
    # --x, --y, --z: the grid's bounds; the cylinder stays inside them
    box = _usable(capsys, tmp_path, "box", "--workers", "1", "--x=-400,0", "--y=-400,0", "--z=560,880")
    cx, cy = box["center_mm"]
    assert -400 <= cx - box["diameter_mm"] / 2 and cx + box["diameter_mm"] / 2 <= 0 and cy <= 0
    assert 560 <= box["z_top_mm"] <= box["z_bottom_mm"] <= 880 and holds(box)
    assert box["usable_points"] < base["usable_points"]
    # --robot: another robot's cylinder, which holds for it
    other = Robot.from_toml(_robot_file(tmp_path, forearm_mm=760.0, upper_arm_mm=330.0))
    doc = _usable(capsys, tmp_path, "other", "--workers", "1", "--robot", tmp_path / "robot.toml")
    assert doc["usable_points"] != base["usable_points"] and holds(doc, robot=other)


# -- workspace ----------------------------------------------------------------------------------------------
WS = ["workspace", "--step", "80", "--alpha", "0,60", "--quiet"]


def _grid_truth(robot, ds, collision_method="exact"):
    """collision_free at every grid point of the dataset, from the robot's own per-pose calls."""
    Z, Y, X = np.meshgrid(ds["z"].values, ds["y"].values, ds["x"].values, indexing="ij")
    out = []
    for a in np.radians(ds["alpha"].values):
        P = np.stack([X, Y, Z, np.full_like(X, a)], axis=-1)
        free = classify(robot, P, collision_method=collision_method)["collision_free"]
        out.append(free & ~robot.indices(P)["singular"])
    return np.stack(out)


def test_workspace_flags_against_the_poses_one_by_one(tmp_path, capsys):
    robot = Robot.paper()
    _run(capsys, *WS, "--workers", "1", "--out", tmp_path / "base")
    ds = xr.open_dataset(tmp_path / "base" / "workspace.nc")
    np.testing.assert_array_equal(ds["collision_free"].values.astype(bool), _grid_truth(robot, ds))
    assert ds.attrs["step_mm"] == 80.0 and list(ds["alpha"].values) == [0.0, 60.0]
    assert all((ds[c].values % 80 == 0).all() for c in ("x", "y", "z"))  # multiples of the step
    # --workers: the same bytes
    _run(capsys, *WS, "--workers", "2", "--out", tmp_path / "two")
    for name in ("workspace.nc", "cfw.csv"):
        assert (tmp_path / "two" / name).read_bytes() == (tmp_path / "base" / name).read_bytes()
    # --x, --y, --z, --step, --alpha: the grid asked for, and the masks there
    _run(
        capsys,
        "workspace",
        "--step",
        "60",
        "--alpha",
        "30",
        "--x=-300,300",
        "--y=0,420",
        "--z=600,900",
        "--workers",
        "1",
        "--quiet",
        "--out",
        tmp_path / "box",
    )
    box = xr.open_dataset(tmp_path / "box" / "workspace.nc")
    assert list(box["x"].values) == list(np.arange(-300, 301, 60.0)) and list(box["y"].values) == list(
        np.arange(0, 421, 60.0)
    )
    assert list(box["z"].values) == list(np.arange(600, 901, 60.0)) and list(box["alpha"].values) == [30.0]
    np.testing.assert_array_equal(box["collision_free"].values.astype(bool), _grid_truth(robot, box))
    # --collision paper: the paper's masks (test_field_oracles holds them to its words); never more collisions
    _run(capsys, *WS, "--workers", "1", "--collision", "paper", "--out", tmp_path / "paper")
    paper = xr.open_dataset(tmp_path / "paper" / "workspace.nc")
    np.testing.assert_array_equal(paper["collision_free"].values.astype(bool), _grid_truth(robot, paper, "paper"))
    assert (paper["collision_free"].values >= ds["collision_free"].values).all()
    # --robot
    other = Robot.from_toml(_robot_file(tmp_path, forearm_mm=760.0))
    _run(capsys, *WS, "--workers", "1", "--robot", tmp_path / "robot.toml", "--out", tmp_path / "other")
    ods = xr.open_dataset(tmp_path / "other" / "workspace.nc")
    np.testing.assert_array_equal(ods["collision_free"].values.astype(bool), _grid_truth(other, ods))
    assert int(ods["collision_free"].sum()) != int(ds["collision_free"].sum())


def test_workspace_convex_dataset_equals_the_closed_one(tmp_path, capsys):
    common = ["workspace", "--step", "120", "--alpha", "0", "--workers", "1", "--quiet"]
    _run(capsys, *common, "--out", tmp_path / "closed")
    _run(capsys, *common, "--method", "convex", "--out", tmp_path / "convex")
    a, b = (xr.open_dataset(tmp_path / n / "workspace.nc") for n in ("closed", "convex"))
    free = a["collision_free"].values.astype(bool)
    assert free.sum() > 50 and b.attrs["sensitivity_method"] == "convex"
    for key in SIGMA_KEYS:
        np.testing.assert_allclose(b[key].values[free], a[key].values[free], rtol=2e-7, err_msg=key)


# -- report ----------------------------------------------------------------------------------------------
REPORT = ["report", "--step", "80", "--alpha", "0", "--z", "850", "--slice-step", "80", "--certificate-poses", "20"]


@pytest.mark.slow
def test_report_flags_change_what_they_say(tmp_path, capsys):
    _run(capsys, *REPORT, "--workers", "1", "--quiet", "--out", tmp_path / "base")
    base = json.loads((tmp_path / "base" / "summary.json").read_text())
    argv = ["report", "--step", "100", "--alpha", "0,45", "--z", "700,900", "--slice-step", "50"]
    argv += ["--certificate-poses", "35", "--x=-500,500", "--y=-400,400", "--z-bounds=500,1000"]
    argv += ["--robot", _robot_file(tmp_path, forearm_mm=760.0), "--workers", "2"]
    out = _run(capsys, *argv, "--out", tmp_path / "other")
    other = json.loads((tmp_path / "other" / "summary.json").read_text())
    g = other["grid"]
    assert g["step_mm"] == 100 and g["alpha_deg"] == [0.0, 45.0] and other["robot"]["geometry"]["forearm_mm"] == 760.0
    assert g["bounds_mm"] == {"x": [-500.0, 500.0], "y": [-400.0, 400.0], "z": [500.0, 1000.0]}
    assert other["slices"] == {"z_mm": [700.0, 900.0], "step_mm": 50.0}
    assert other["certificate"]["poses"] == 35 and base["certificate"]["poses"] == 20
    ds = xr.open_dataset(tmp_path / "other" / "workspace.nc")
    assert ds["x"].values.min() >= -500 and ds["x"].values.max() <= 500 and ds["z"].values.max() <= 1000
    # the CFW table counts what the robot's own calls find on that grid
    truth = _grid_truth(Robot.from_toml(tmp_path / "robot.toml"), ds)
    assert [r["collision_free"] for r in other["cfw"]] == truth.sum(axis=(1, 2, 3)).tolist()
    assert "largest collision-free workspace" in out
    # --quiet: without it, the progress lines on stderr
    main([str(a) for a in REPORT] + ["--workers", "1", "--out", str(tmp_path / "base")])
    assert "deltasens report:" in capsys.readouterr().err


# -- slice ----------------------------------------------------------------------------------------------
def test_slice_flags_against_the_poses_one_by_one(tmp_path, capsys):
    from reports.slices import compute_slices

    robot = Robot.paper()
    images = {}
    for name, argv in {
        "base": ["--z", "850", "--alpha", "0", "--index", "dexterity", "--step", "60"],
        "z": ["--z", "700", "--alpha", "0", "--index", "dexterity", "--step", "60"],
        "alpha": ["--z", "850", "--alpha", "-45", "--index", "dexterity", "--step", "60"],
        "index": ["--z", "850", "--alpha", "0", "--index", "sigma_p_inf_2", "--step", "60"],
        "step": ["--z", "850", "--alpha", "0", "--index", "dexterity", "--step", "40"],
        "robot": [
            "--z",
            "850",
            "--alpha",
            "0",
            "--index",
            "dexterity",
            "--step",
            "60",
            "--robot",
            _robot_file(tmp_path, forearm_mm=760.0),
        ],
    }.items():
        _run(capsys, "slice", *argv, "--out", tmp_path / f"{name}.png")
        images[name] = (tmp_path / f"{name}.png").read_bytes()
    assert len(set(images.values())) == len(images)  # each flag changed the map
    # what the map draws: the indices of the poses at the slice's points, by the robot's own call
    (sl,) = compute_slices(robot, [700.0], [np.radians(-45.0)], 60.0, ((-600, 600), (-600, 600)), workers=1)
    X, Y = np.meshgrid(sl["x"], sl["y"])
    P = np.stack([X, Y, np.full_like(X, 700.0), np.full_like(X, np.radians(-45.0))], axis=-1)
    ind = robot.indices(P)
    theo = sl["theoretical"]
    assert theo.sum() > 20
    np.testing.assert_array_equal(theo, ind["reachable"] & ~ind["singular"])
    np.testing.assert_allclose(sl["dexterity"][theo], ind["dexterity"][theo], rtol=1e-12)
    shutil.rmtree(tmp_path)


# -- the bodies that only the conveyor meets ----------------------------------------------------------------
def test_every_body_field_bites():
    # each field of the platform and the tool, made larger, removes poses near the belt (the fcl test holds
    # each removal to the bodies' real shapes)
    import dataclasses

    from workspace.robots.robot import Bodies, Conveyor

    # a belt the platform can reach beside it (on the paper's, at 1050 mm, the forearms or the tool meet it first)
    belt = dataclasses.replace(Robot.paper(), conveyor=Conveyor(top_z=900.0))
    g = np.random.default_rng(5)
    poses = np.column_stack(
        [g.uniform(-300, 300, 6000), g.uniform(-650, 650, 6000), g.uniform(700, 960, 6000), g.uniform(-1, 1, 6000)]
    )
    poses = poses[classify(belt, poses)["reachable"]]
    base = classify(belt, poses)["conveyor_collision"].sum()
    for change in (
        dict(platform_disc_radius=260.0),
        dict(platform_thickness=120.0),
        dict(tool_radius=70.0),
        dict(tool_length=220.0),
    ):
        robot = dataclasses.replace(belt, bodies=Bodies(**change))
        assert classify(robot, poses)["conveyor_collision"].sum() > base + 20, change
