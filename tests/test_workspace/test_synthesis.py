"""The task file, one design's evaluation, and the search (small grids, small populations)."""

import dataclasses
import json

import numpy as np
import pytest
from helpers import task_doc  # other test files import it from here too

from workspace import Robot, usable_cylinder
from workspace.design.candidate import (
    OBJECTIVES,
    TASK_OBJECTIVES,
    VIOLATION_INACCURATE,
    VIOLATION_INVALID,
    VIOLATION_SHORT,
    VIOLATION_UNREACHABLE,
    Evaluation,
    evaluate_design,
    evaluate_template,
    robot_document,
)
from workspace.design.synthesis import EvaluationLog, Runner, non_dominated, objective_matrix, search
from workspace.design.task_file import load_task, parse_task
from workspace.errors import ParameterError, TaskFileError
from workspace.filters.evaluate import evaluate_poses
from workspace.runs.grid import Grid, default_bounds
from workspace.units import from_degrees


@pytest.fixture(scope="module")
def task():
    return parse_task(task_doc())


# -- the task file ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "changes, words",
    [
        ({"vary.upper_arm_mm": [450.0, 300.0]}, "`vary.upper_arm_mm`: expected [min, max] with min < max"),
        ({"vary.upper_arm_mm": [300.0, 300.0]}, "min < max"),
        ({"vary.upper_arm_mm": "300"}, "`vary.upper_arm_mm`: expected [min, max]"),
        ({"vary.upper_arm_mm": [300.0, True]}, "`vary.upper_arm_mm`: expected a finite number"),
        ({"vary.upper_arm_mm": [-5.0, 300.0]}, "values in [0.001, 1e+06] mm"),
        ({"vary.upperarm_mm": [300.0, 400.0]}, "unknown key `vary.upperarm_mm` (did you mean `vary.upper_arm_mm`"),
        ({"vary": {}}, "`vary`: expected at least one design variable"),
        ({"task.alpha_deg": None}, "missing key `task.alpha_deg`"),
        ({"task.alpha_deg": [0.0, 0.0]}, "`task.alpha_deg`: expected distinct angles"),
        ({"task.alpha_deg": [0.0, 200.0]}, "[-180, 180]"),
        ({"task.step_mm": -1.0}, "`task.step_mm`: expected a positive number"),
        ({"task.max_position_error_mm": "0.1"}, "`task.max_position_error_mm`: expected a finite number"),
        ({"task.min_diameter_mm": 0.0}, "`task.min_diameter_mm`: expected a positive number"),
        ({"objectives.maximize": ["volume"]}, "`objectives.maximize`: expected names of"),
        ({"objectives.maximize": ["footprint_mm"]}, "is to be minimised"),
        ({"objectives.minimize": ["footprint_mm", "footprint_mm"]}, "each objective once"),
        ({"objectives.maximize": None, "objectives.minimize": None}, "expected at least one objective"),
        ({"objectives.maximize": "usable_volume_l"}, "a list of objective names"),
        ({"search.population": 2}, "`search.population`: expected a whole number >= 4"),
        ({"search.generations": 1.5}, "`search.generations`: expected a whole number >= 1"),
        ({"robot": 3}, '`robot`: expected "paper", "delta3" or the path of a robot file'),
        ({"seed": 3}, "unknown key `seed`"),
    ],
)
def test_task_file_errors_name_the_field(changes, words):
    with pytest.raises(TaskFileError) as err:
        parse_task(task_doc(**changes))
    msg = str(err.value)
    assert msg.startswith("task file: ") and words in msg and "\n" not in msg, msg


def test_task_file_reads_toml_and_a_relative_robot(tmp_path):
    robot = Robot(forearm=850.0, name="mine")
    from workspace.robots.robot_file import to_toml

    (tmp_path / "r.toml").write_text(to_toml(robot.to_dict()))
    text = (
        'robot = "r.toml"\n[vary]\nforearm_mm = [700.0, 900.0]\n[task]\nalpha_deg = [0.0]\n'
        '[objectives]\nminimize = ["link_length_mm"]\n'
    )
    (tmp_path / "t.toml").write_text(text)
    t = load_task(tmp_path / "t.toml")
    assert t.template == robot.to_dict() and t.template_name == "r.toml"
    assert (t.step_mm, t.population, t.generations, t.max_position_error_mm) == (40.0, 40, 30, None)
    for bad, words in (("x = [", "is not valid TOML"), (text.replace("r.toml", "missing.toml"), "`robot`: robot file")):
        (tmp_path / "bad.toml").write_text(bad)
        with pytest.raises(TaskFileError, match=words):
            load_task(tmp_path / "bad.toml")
    with pytest.raises(TaskFileError, match="cannot read"):
        load_task(tmp_path / "nothing.toml")


# -- one design -------------------------------------------------------------------------------
def test_design_robot_file_round_trip(task):
    import tomllib

    from workspace.robots.robot_file import to_toml

    doc = robot_document(task, [333.33349, 812.5])
    assert doc["geometry"]["upper_arm_mm"] == 333.333 and doc["geometry"]["forearm_mm"] == 812.5
    back = Robot.from_dict(tomllib.loads(to_toml(doc)))
    assert back == Robot.from_dict(doc)  # bit for bit: the file gives back the evaluated robot
    t = parse_task(task_doc(**{"vary": {"platform_offset_deg": [0.0, 30.0]}}))
    offsets = robot_document(t, [12.5])["geometry"]["platform_offsets_deg"]
    assert offsets == [12.5, -12.5, 12.5, -12.5]
    with pytest.raises(ParameterError, match="outside the task's range"):
        robot_document(task, [200.0, 800.0])
    with pytest.raises(ParameterError, match="expected 2 finite numbers"):
        robot_document(task, [300.0])


@pytest.mark.parametrize("constrained", [False, True])
def test_evaluation_equals_the_usable_cylinder_of_the_full_sweep(constrained):
    # the incremental sweep (box at the first rotation, then the usable points only) against
    # usable_cylinder, which sweeps the default bounds at every rotation
    changes = {"task.step_mm": 40.0, "task.alpha_deg": [0.0, 30.0, 90.0], "task.max_position_error_mm": 0.5}
    if constrained:
        changes.update({"task.min_diameter_mm": 250.0, "task.min_height_mm": 40.0})
    t = parse_task(task_doc(**changes))
    for design in ([370.0, 810.0], [420.0, 700.0]):
        ev = evaluate_design(t, design)
        robot = Robot.from_dict(robot_document(t, design))
        cyl = usable_cylinder(
            robot,
            t.alpha_deg,
            40.0,
            0.5,
            min_diameter_mm=t.min_diameter_mm,
            min_height_mm=t.min_height_mm,
            workers=1,
        )
        assert ev.feasible == (cyl.diameter_mm > 0)
        # (the command's answer states what the drives guarantee inside; a design's, only when its task asks)
        drop = "worst_capability"
        got = {k: v for k, v in (ev.cylinder or {}).items() if k != drop}
        assert got == {k: v for k, v in cyl.to_dict().items() if k != drop} if ev.feasible else True
        if ev.feasible:
            assert ev.values["cylinder_volume_l"] == cyl.volume_l
            assert ev.values["usable_volume_l"] == cyl.usable_volume_l
            assert ev.values["worst_position_error_mm"] == cyl.worst_position_error_mm
            assert ev.values["mean_position_error_mm"] == cyl.mean_position_error_mm
            if constrained:
                assert cyl.diameter_mm >= 250.0 and cyl.height_mm >= 40.0
        # by hand: R = 300 mm, footprint 2 (R + a), links a + b
        assert (ev.values["footprint_mm"], ev.values["link_length_mm"]) == {
            (370.0, 810.0): (1340.0, 1180.0),
            (420.0, 700.0): (1440.0, 1120.0),
        }[tuple(design)]


def test_mean_error_counted_from_the_dataset():
    # the cylinder's mean error from the poses at its points and every rotation the range 0-45 deg was verified
    # at, counted here (every pose inside holds the linear model within 10%, so the larger error is a number)
    robot = Robot.paper()
    alpha = [0.0, 45.0]
    cyl = usable_cylinder(robot, alpha, 40.0, 0.5, workers=1)
    angles = np.linspace(0.0, 45.0, round(45.0 / cyl.alpha_verified_step_deg) + 1)
    grid = Grid.from_bounds(40.0, *default_bounds(robot, from_degrees(alpha)), [0.0])
    Z, Y, X = np.meshgrid(grid.z, grid.y, grid.x, indexing="ij")
    cx, cy = cyl.center_mm
    inside = ((X - cx) ** 2 + (Y - cy) ** 2 <= (cyl.diameter_mm / 2) ** 2 * (1 + 1e-12)) & (
        (Z >= cyl.z_top_mm) & (Z <= cyl.z_bottom_mm)
    )
    pts = np.column_stack([X[inside], Y[inside], Z[inside]])
    # the error counted: the larger of the first-order one and forward kinematics' at the box's corners
    picked = []
    for a in from_degrees(angles):
        r = evaluate_poses(robot, np.column_stack([pts, np.full(len(pts), a)]))  # stored as the sweep stores
        picked.append(np.maximum(r["position_error_mm"], r["nonlinear_position_error_mm"]).astype(np.float64))
    picked = np.concatenate(picked)
    assert len(pts) > 10 and np.isfinite(picked).all() and picked.max() <= 0.5
    assert cyl.mean_position_error_mm == pytest.approx(picked.mean(), rel=1e-12)
    assert cyl.worst_position_error_mm == pytest.approx(picked.max(), rel=1e-12)


def test_infeasible_designs_are_marked_never_raised(task):
    cases = [
        (dict(task_doc(**{"vary": {"forearm_mm": [1.0, 5.0]}})), [2.0], VIOLATION_UNREACHABLE, "collision-free"),
        (task_doc(**{"task.max_position_error_mm": 1e-6}), [370.0, 810.0], VIOLATION_INACCURATE, "usable"),
        (task_doc(**{"task.min_diameter_mm": 5000.0}), [370.0, 810.0], VIOLATION_SHORT, "as large as"),
    ]
    for doc, design, violation, words in cases:
        ev = evaluate_design(parse_task(doc), design)
        assert not ev.feasible and words in ev.reason
        assert violation <= ev.violation < violation + 1.0 + 1e-12
        assert np.isnan(ev.values["cylinder_volume_l"]) and np.isfinite(ev.values["footprint_mm"])
    bad = dataclasses.replace(task, template={**task.template, "indices": {"characteristic_length_mm": -1.0}})
    ev = evaluate_design(bad, [370.0, 810.0])
    assert not ev.feasible and ev.violation == VIOLATION_INVALID and ev.reason.startswith("invalid robot")


def test_evaluation_json_round_trip_is_exact(task):
    ev = evaluate_design(task, [371.123, 808.0])
    back = Evaluation.from_dict(json.loads(json.dumps(ev.to_dict())))
    assert back.values == ev.values and back.design == ev.design and back == ev
    assert evaluate_template(task).design == (370.0, 810.0)


# -- the search ----------------------------------------------------------------------------------
def test_non_dominated_against_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(20):
        F = rng.integers(0, 5, size=(30, 3)).astype(float)
        keep = set(non_dominated(F).tolist())
        for i in range(len(F)):
            dominated = any((F[j] <= F[i]).all() and (F[j] < F[i]).any() for j in range(len(F)))
            assert (i in keep) == (not dominated)


def test_search_finds_a_known_front():
    # one variable, two objectives: the forearm trades reach for size.  The true front is
    # found by evaluating a dense sweep of the variable; the search must come close to it.
    doc = task_doc(
        **{
            "vary": {"forearm_mm": [650.0, 950.0]},
            "objectives.maximize": ["usable_volume_l"],
            "objectives.minimize": ["link_length_mm"],
            "search.population": 8,
            "search.generations": 6,
        }
    )
    t = parse_task(doc)
    runner = Runner(t, workers=1)
    dense = runner.evaluate([[v] for v in np.linspace(650.0, 950.0, 31)], t.step_mm)
    F, _ = objective_matrix(t, dense)
    truth = [dense[i] for i in non_dominated(F)]
    res = search(t, 1, runner)
    found = np.array([[ev.values["link_length_mm"], -ev.values["usable_volume_l"]] for ev in res.front])
    true = np.array([[ev.values["link_length_mm"], -ev.values["usable_volume_l"]] for ev in truth])
    assert len(truth) >= 5 and len(res.front) >= 4
    ref = np.array([1800.0, 0.0])

    def hv(P):  # 2-D hypervolume, both minimised, against ref
        P = P[np.argsort(P[:, 0])]
        best, area = ref[1], 0.0
        for k in range(len(P)):
            if P[k, 1] < best:
                area += (ref[0] - P[k, 0]) * (best - P[k, 1])
                best = P[k, 1]
        return area

    assert hv(found) >= 0.95 * hv(true)
    # both ends of the trade are found: the shortest links and the largest volume
    assert found[:, 0].min() <= true[:, 0].min() + 0.05 * np.ptp(true[:, 0])
    assert -found[:, 1].min() >= 0.95 * -true[:, 1].min()


def test_front_is_non_dominated_and_feasible(task):
    res = search(task, 2, Runner(task, workers=1))
    F, G = objective_matrix(task, res.front)
    assert (G == 0).all() and len(non_dominated(F)) == len(F)
    assert len(res.history) == task.population * task.generations
    assert [g for g, _ in res.history] == [k // task.population + 1 for k in range(len(res.history))]


def test_log_replays_and_keys_on_task_step_and_design(tmp_path, task):
    log = EvaluationLog(tmp_path / "log.jsonl", task)
    runner = Runner(task, log, workers=1)
    first = runner.evaluate([[370.0, 810.0], [400.0, 800.0], [370.0, 810.0]], 80.0)
    assert runner.new == 2 and first[0] == first[2]
    with open(tmp_path / "log.jsonl", "a") as f:
        f.write('{"key": "torn')  # a kill during a write
    again = Runner(task, EvaluationLog(tmp_path / "log.jsonl", task), workers=1)
    assert again.evaluate([[400.0, 800.0], [370.0, 810.0]], 80.0) == [first[1], first[0]] and again.new == 0
    keys = {
        log.key((370.0, 810.0), 80.0),
        log.key((370.0, 810.0), 40.0),
        log.key((370.0, 810.1), 80.0),
        EvaluationLog(tmp_path / "x", parse_task(task_doc(**{"task.alpha_deg": [0.0]}))).key((370.0, 810.0), 80.0),
    }
    assert len(keys) == 4
    longer = parse_task(task_doc(**{"search.generations": 9, "objectives.minimize": ["link_length_mm"]}))
    assert EvaluationLog(tmp_path / "y", longer).key((370.0, 810.0), 80.0) == log.key((370.0, 810.0), 80.0)
    assert (
        set(task.reported())
        == set(first[0].values)
        == set(OBJECTIVES) - set(TASK_OBJECTIVES) - {"cycle_time_s", "cylinder_tool_speed_m_s", "cylinder_tool_force_N"}
    )


def test_the_longest_evaluations_are_handed_out_first_and_the_answers_stay_in_order(tmp_path, task, monkeypatch):
    from workspace.design import synthesis

    done = []
    real = synthesis._evaluate_pair

    def recorded(t, pair):
        done.append(pair)
        return real(t, pair)

    monkeypatch.setattr(synthesis, "_evaluate_pair", recorded)
    log = EvaluationLog(tmp_path / "log.jsonl", task)
    designs = [[370.0, 810.0], [400.0, 800.0], [380.0, 700.0], [370.0, 810.0]]
    plain = Runner(task, workers=1).evaluate(designs, 80.0)
    done.clear()
    runner = Runner(task, log, workers=1)
    got = runner.evaluate(designs, 80.0, costs=[1.0, 3.0, 2.0, 5.0])
    assert got == plain  # the pairs' order, whatever the work's
    # by cost, the longest first; the repeated design once, at its last cost (5)
    assert [d for d, _ in done] == [(370.0, 810.0), (400.0, 800.0), (380.0, 700.0)]
    saved = [json.loads(line)["key"] for line in (tmp_path / "log.jsonl").read_text().splitlines()]
    assert saved == [log.key(d, 80.0) for d, _ in done]  # saved as each came back
    for bad in ([1.0, 2.0], [1.0, 2.0, float("nan"), 1.0], [1.0, "2", 3.0, 4.0], [True, 1.0, 2.0, 3.0]):
        with pytest.raises(ParameterError, match="costs"):
            runner.evaluate(designs, 80.0, costs=bad)
    # the search's estimate grows with the reach: a longer arm and forearm cost more
    from workspace.design.synthesis import reach_cubed

    assert reach_cubed(task, (370.0, 810.0)) == pytest.approx(1180.0**3)
    assert reach_cubed(task, (400.0, 810.0)) > reach_cubed(task, (370.0, 810.0))


def test_a_rotation_range_has_one_answer_however_it_is_sampled():
    # the range 0-90 deg is verified between its samples: four samples or nineteen give (nearly) the same
    # usable set (test_usable shows the samples alone keep more)
    docs = {n: task_doc(**{"task.alpha_deg": list(np.linspace(0.0, 90.0, n)), "task.step_mm": 60.0}) for n in (4, 19)}
    evs = {n: evaluate_template(parse_task(d)) for n, d in docs.items()}
    for ev in evs.values():
        assert ev.feasible and 0 < ev.cylinder["alpha_verified_step_deg"] <= 2.0
    coarse, fine = (evs[n].values["usable_volume_l"] for n in (4, 19))
    assert coarse == pytest.approx(fine, rel=0.03)
    # and the same set as the usable command's for that range
    robot = Robot.paper()
    sampled = usable_cylinder(robot, [0.0, 30.0, 60.0, 90.0], 60.0, 1.0, workers=1)
    assert sampled.usable_volume_l == pytest.approx(coarse, rel=1e-12)
