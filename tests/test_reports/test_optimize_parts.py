"""reports.optimize's parts against references written here, in milliseconds (the command end to end is
``test_optimize.py``'s): the front's and the history's CSV cell by cell, the summary's best designs, counts and
dominance verdict by a pairwise loop, and the Python check call, run, giving back the evaluation it checks."""

import csv
import io
import math

import pytest
from helpers import task_doc

import workspace
from reports import optimize
from workspace import Robot
from workspace.design.candidate import evaluate_design, robot_document, template_design
from workspace.design.evaluation import Evaluation
from workspace.design.task_cylinder import TaskCylinder
from workspace.design.task_file import parse_task
from workspace.robots.robot_file import to_toml


@pytest.fixture(scope="module")
def task():
    return parse_task(task_doc())


def _ev(task, design, feasible=True, step=80.0, reason="", violation=0.0, **values):
    """A stand-in evaluation: every reported value NaN but those given."""
    vals = {n: math.nan for n in task.reported()} | values
    return Evaluation(tuple(design), step, feasible, reason, violation, vals, None)


def _rows(text):
    return list(csv.reader(io.StringIO(text)))


def test_the_front_csv_cell_by_cell(task):
    c1 = _ev(task, (300.0, 700.0), usable_volume_l=12.5, footprint_mm=1340.0)
    f1 = _ev(task, (300.0, 700.0), step=40.0, usable_volume_l=11.25, footprint_mm=1340.0)
    c2 = _ev(task, (450.0, 812.5), usable_volume_l=0.1 + 0.2, footprint_mm=1500.0)
    f2 = _ev(task, (450.0, 812.5), False, 40.0, "no point is usable at every rotation")
    rows = _rows(optimize._front_csv(task, [(1, c1, f1), (2, c2, f2)], 40.0))
    names = task.reported()
    assert rows[0][:5] == ["rank", "upper_arm_mm", "forearm_mm", "feasible@80mm", "feasible@40mm"]
    assert rows[0][5:-2] == [f"{n}@{s}mm" for n in names for s in (80, 40)]
    assert rows[0][-2:] == ["reason@80mm", "reason@40mm"]
    head = rows[0]
    one, two = (dict(zip(head, r)) for r in rows[1:])
    assert len(rows) == 3
    assert (one["rank"], one["upper_arm_mm"], one["forearm_mm"]) == ("1", "300.0", "700.0")
    assert (one["feasible@80mm"], one["feasible@40mm"], two["feasible@40mm"]) == ("1", "1", "0")
    assert (one["usable_volume_l@80mm"], one["usable_volume_l@40mm"]) == ("12.5", "11.25")
    assert two["usable_volume_l@80mm"] == "0.30000000000000004"  # exact: the shortest text that reads back
    assert two["usable_volume_l@40mm"] == "" and one["diameter_mm@80mm"] == ""  # NaN: empty
    assert (two["forearm_mm"], two["reason@80mm"], two["reason@40mm"]) == (
        "812.5",
        "",
        "no point is usable at every rotation",
    )


def test_the_history_csv_cell_by_cell(task):
    history = [
        (1, _ev(task, (300.0, 700.0), usable_volume_l=2.0, footprint_mm=1400.0)),
        (1, _ev(task, (310.0, 710.0), False, reason="why", violation=1.375)),
        (2, _ev(task, (320.0, 720.0), usable_volume_l=3.5, footprint_mm=1500.0)),
    ]
    rows = _rows(optimize._history_csv(task, history))
    assert rows[0] == ["evaluation", "generation", "upper_arm_mm", "forearm_mm", "feasible", "violation",
                       *task.reported(), "reason"]  # fmt: skip
    got = [dict(zip(rows[0], r)) for r in rows[1:]]
    assert [(g["evaluation"], g["generation"]) for g in got] == [("1", "1"), ("2", "1"), ("3", "2")]
    assert [(g["upper_arm_mm"], g["forearm_mm"], g["feasible"]) for g in got] == [
        ("300.0", "700.0", "1"),
        ("310.0", "710.0", "0"),
        ("320.0", "720.0", "1"),
    ]
    assert [g["violation"] for g in got] == ["0.0", "1.375", "0.0"]
    assert [g["usable_volume_l"] for g in got] == ["2.0", "", "3.5"] and got[1]["reason"] == "why"


def _dominates_by_hand(task, a, b):
    if not a.feasible:
        return False
    if not b.feasible:
        return True
    better = False
    for name, sense in task.objectives:
        x, y = a.values[name], b.values[name]
        if (x < y) if sense == "max" else (x > y):
            return False
        better |= (x > y) if sense == "max" else (x < y)
    return better


def test_the_summary_by_hand(task):
    designs = [(300.0, 700.0), (449.0, 710.0), (380.0, 899.0), (400.0, 800.0), (420.0, 850.0)]
    fine = [
        _ev(task, designs[0], step=40.0, usable_volume_l=5.0, footprint_mm=1300.0),
        _ev(task, designs[1], step=40.0, usable_volume_l=9.0, footprint_mm=1700.0),
        _ev(task, designs[2], False, 40.0, "short", usable_volume_l=50.0, footprint_mm=100.0),  # infeasible: no best
        _ev(task, designs[3], step=40.0, usable_volume_l=9.0, footprint_mm=1300.0),  # ties rank 2's volume
        _ev(task, designs[4], step=40.0, usable_volume_l=4.0, footprint_mm=1400.0),  # the template's equal
    ]
    coarse = [_ev(task, d, usable_volume_l=1.0, footprint_mm=1.0) for d in designs]
    front = [(k + 1, c, f) for k, (c, f) in enumerate(zip(coarse, fine))]
    history = [(1, c) for c in coarse] + [(2, coarse[0]), (2, _ev(task, (333.0, 777.0), False))]
    t_coarse = _ev(task, template_design(task), usable_volume_l=4.0, footprint_mm=1400.0)
    t_fine = _ev(task, template_design(task), step=40.0, usable_volume_l=4.0, footprint_mm=1400.0)
    s = optimize._summary(task, 7, history, front, (t_coarse, t_fine), 40.0)
    assert s["seed"] == 7 and s["steps_mm"] == [80.0, 40.0] and s["task"] == task.to_dict()
    assert (s["evaluations"], s["distinct_designs"], s["feasible_designs"]) == (7, 6, 5)
    # the best of each objective among the feasible rows (the first of equals): the largest volume, rank 2 before
    # rank 4; the least footprint, rank 1 before rank 4; never the infeasible rank 3
    assert s["best"] == {"usable_volume_l": 2, "footprint_mm": 1}
    expected = [rank for rank, _, f in front if _dominates_by_hand(task, f, t_fine)]
    # the template (4 L, 1400 mm): rank 2 holds more but is wider, rank 3 is not feasible, rank 5 its equal
    assert s["template"]["dominated_by"] == expected == [1, 4]
    assert s["template"]["design"] == dict(zip(task.names, template_design(task)))
    assert s["template"]["fine"]["values"]["usable_volume_l"] == 4.0 and s["template"]["search"]["feasible"]
    rows = s["front"]
    assert [r["rank"] for r in rows] == [1, 2, 3, 4, 5] and [r["file"] for r in rows] == [
        f"designs/{k}.toml" for k in (1, 2, 3, 4, 5)
    ]
    assert rows[1]["design"] == {"upper_arm_mm": 449.0, "forearm_mm": 710.0}
    # within 2% of a range's end (300-450 and 700-900 mm: 3 and 4 mm)
    assert [r["at_bounds"] for r in rows] == [
        {"upper_arm_mm": "lower", "forearm_mm": "lower"},
        {"upper_arm_mm": "upper"},
        {"forearm_mm": "upper"},
        {},
        {},
    ]
    assert rows[2]["fine"]["feasible"] is False and rows[2]["fine"]["reason"] == "short"
    assert rows[0]["search"]["values"]["diameter_mm"] is None  # NaN is no JSON: null


def test_no_feasible_row_has_no_best(task):
    f = _ev(task, (300.0, 700.0), False, 40.0, "short")
    s = optimize._summary(task, 1, [(1, f)], [(1, f, f)], (f, f), 40.0)
    assert s["best"] == {} and s["template"]["dominated_by"] == []


def _run_call(call, folder):
    """Run a check call as a user would paste it, in the folder its file name is relative to."""
    import os

    here = os.getcwd()
    os.chdir(folder)
    try:
        return eval(call, {"workspace": workspace, "Robot": Robot, "TaskCylinder": TaskCylinder})  # noqa: S307
    finally:
        os.chdir(here)


def _write_design(path, task, design):
    """A design's robot file, as optimize writes designs/N.toml."""
    path.parent.mkdir(exist_ok=True)
    path.write_text(to_toml(robot_document(task, design)))


def test_the_check_call_of_a_grown_cylinder_gives_back_the_evaluation(tmp_path):
    task = parse_task(task_doc(**{"task.min_diameter_mm": 150.0, "task.anchor": "belt"}))
    design = (400.0, 850.0)  # not the template's own (370, 810): the file must be the design's robot
    call = optimize.check_call(task, "designs/1.toml", 80.0)
    assert call == (
        "workspace.usable_cylinder(Robot.from_toml('designs/1.toml'), alpha_deg=[0.0, 45.0], step=80.0, "
        'max_position_error_mm=1.0, min_diameter_mm=150.0, anchor="belt")'
    )
    _write_design(tmp_path / "designs" / "1.toml", task, design)
    cyl = _run_call(call, tmp_path)
    ev = evaluate_design(task, design, 80.0)
    assert ev.feasible and cyl.found
    assert ev.values["cylinder_volume_l"] == cyl.volume_l and ev.values["diameter_mm"] == cyl.diameter_mm
    assert ev.values["worst_position_error_mm"] == cyl.worst_position_error_mm


def test_the_check_call_of_a_task_cylinder_gives_back_the_evaluation(tmp_path):
    task = parse_task(task_doc(**{
        "task.cylinder": {"diameter_mm": 300.0, "height_mm": 80.0, "anchor": "belt"},
        "task.max_orientation_error_deg": 0.05, "objectives.maximize": [],
        "objectives.minimize": ["task_position_error_mm", "footprint_mm"],
    }))  # fmt: skip
    design = (400.0, 850.0)  # not the template's own (370, 810): the file must be the design's robot
    call = optimize.check_call(task, "designs/2.toml", 40.0)
    assert call == (
        "workspace.design.fit.fit_cylinder(Robot.from_toml('designs/2.toml'), TaskCylinder(**{'diameter_mm': "
        "300.0, 'height_mm': 80.0, 'anchor': 'belt'}), alpha_deg=[0.0, 45.0], step=40.0, "
        "max_position_error_mm=1.0, max_orientation_error_deg=0.05)"
    )
    also = parse_task(task_doc(**{
        "task.cylinder": {"diameter_mm": 300.0, "height_mm": 80.0, "anchor": "belt"}, "task.anchor": "belt",
        "task.min_diameter_mm": 150.0,  # (a grown cylinder too: else its anchor is refused)
        "task.max_orientation_error_deg": 0.05, "objectives.maximize": [],
        "objectives.minimize": ["task_position_error_mm", "footprint_mm"],
    }))  # fmt: skip
    # the grown cylinder's anchor and size are not the fit's
    assert optimize.check_call(also, "designs/2.toml", 40.0) == call
    _write_design(tmp_path / "designs" / "2.toml", task, design)
    import workspace.design.fit  # noqa: F401  (the call names the module: as a user's session would have it)

    fit = _run_call(call, tmp_path)
    ev = evaluate_design(task, design, 40.0)
    assert ev.feasible == fit.fits
    assert ev.values["task_position_error_mm"] == fit.worst_position_error_mm
