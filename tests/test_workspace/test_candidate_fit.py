"""workspace.design.candidate on a task cylinder: what an evaluation carries (the design, the step, the fit it was
judged by), its violation from the fit's own counts, the orientation bound passed on, and the template's values.

The fit's verdicts are checked pose by pose elsewhere (test_belt_fit, test_task_synthesis); here each evaluation is
read against the fit the check command gives (``fit_cylinder``, stopped at the first failing rotations, as a search
stops) and against the violation's definition (docs/model.md 15) computed from that fit's counts.
"""

import dataclasses

import pytest
from test_synthesis import task_doc
from test_task_synthesis import belt_task

from workspace import Robot
from workspace.design.candidate import (
    VIOLATION_FIT,
    VIOLATION_FIT_ACCURACY,
    evaluate_design,
    evaluate_template,
    robot_document,
    template_design,
)
from workspace.design.fit import fit_cylinder
from workspace.design.task_file import parse_task

X = (370.0, 810.0)  # a design the belt task's cylinder fits at 80 mm


def _fit(task, x, step, stop_at_failure):
    robot = Robot.from_dict(robot_document(task, x))
    return fit_cylinder(
        robot,
        task.cylinder,
        task.alpha_deg,
        step,
        task.max_position_error_mm,
        task.max_orientation_error_deg,
        workers=1,
        stop_at_failure=stop_at_failure,
    )


def test_a_fitting_design_carries_its_design_step_and_fit():
    task = belt_task()
    ev = evaluate_design(task, X, step_mm=40.0)
    fit = _fit(task, X, 40.0, stop_at_failure=False)
    assert fit.fits and ev.feasible
    assert ev.design == X and ev.step_mm == 40.0 and ev.reason == "" and ev.violation == 0.0
    assert ev.cylinder is None and ev.fit == fit.to_dict()
    assert ev.values["task_position_error_mm"] == fit.worst_position_error_mm
    assert ev.values["task_margin_mm"] == fit.margin_mm
    # the same design with a grown objective as well: the same fit, beside the grown cylinder
    both = evaluate_design(belt_task(**{"objectives.maximize": ["cylinder_volume_l"]}), X, step_mm=40.0)
    assert both.feasible and both.design == X and both.fit == fit.to_dict() and both.cylinder is not None


@pytest.mark.parametrize(
    "changes, base, kinds",
    [
        ({"task.max_position_error_mm": 0.03}, VIOLATION_FIT_ACCURACY, {"accuracy"}),  # reached, not accurate
        ({"task.cylinder": {"diameter_mm": 1500.0, "height_mm": 80.0, "anchor": "belt"}}, VIOLATION_FIT, None),
    ],
)
def test_a_design_the_cylinder_does_not_fit_is_infeasible_by_the_fits_counts(changes, base, kinds):
    task = belt_task(**changes)
    ev = evaluate_design(task, X, step_mm=80.0)
    fit = _fit(task, X, 80.0, stop_at_failure=True)  # a search stops at the first rotations that fail
    assert not fit.fits and not ev.feasible
    assert ev.design == X and ev.step_mm == 80.0 and ev.fit == fit.to_dict()
    assert ev.reason == f"the task cylinder does not fit: {fit.limiting}"
    failures = ev.fit["failures"]
    if kinds is not None:
        assert set(failures) == kinds
    else:
        assert set(failures) - {"accuracy"}  # something other than accuracy fails
    assert ev.violation == base + sum(failures.values()) / ev.fit["poses"]
    assert base < ev.violation <= base + 1


def test_the_orientation_bound_reaches_the_fit():
    loose = belt_task(**{"task.max_orientation_error_deg": 1.0})
    tight = belt_task(**{"task.max_orientation_error_deg": 1e-4})
    assert evaluate_design(loose, X).feasible
    ev = evaluate_design(tight, X)
    assert not ev.feasible and set(ev.fit["failures"]) == {"accuracy"}
    assert ev.fit["max_orientation_error_deg"] == 1e-4


def test_the_templates_values_are_read_from_its_own_geometry():
    doc = task_doc(**{"vary": {"platform_offset_deg": [0.0, 30.0], "upper_arm_mm": [300.0, 450.0]}})
    task = parse_task(doc)
    geometry = task.template["geometry"]
    offsets = geometry["platform_offsets_deg"]
    assert offsets[0] == -offsets[1] != 0  # the +d, -d, +d, -d pattern: d is the first
    assert template_design(task) == (float(offsets[0]), float(geometry["upper_arm_mm"]))
    turned = dataclasses.replace(
        task, template={**task.template, "geometry": {**geometry, "platform_offsets_deg": [12.0, -12.0, 12.0, -12.0]}}
    )
    assert template_design(turned) == (12.0, float(geometry["upper_arm_mm"]))
    ev = evaluate_template(task, step_mm=160.0)
    assert ev.design == template_design(task) and ev.step_mm == 160.0
