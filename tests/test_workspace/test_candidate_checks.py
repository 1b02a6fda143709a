"""workspace.design.candidate's checks and sizes: a design vector at its range's ends (within a billionth of
it) and beyond them, its shape, the step, the resolution a design is rounded to, and the footprint and link
length computed here from the robot file's own lengths."""

import math

import pytest
from test_synthesis import task_doc

from workspace.design.candidate import _sizes, _step, robot_document, rounded
from workspace.design.task_file import parse_task
from workspace.errors import ParameterError


@pytest.fixture(scope="module")
def task():
    return parse_task(task_doc())  # upper_arm_mm in [300, 450], forearm_mm in [700, 900]


def test_the_ends_of_a_range_are_in_it(task):
    assert rounded(task, (300.0, 900.0)) == (300.0, 900.0)
    # within a billionth of the range (relative, or absolute below 1): rounding of the search's own numbers
    assert rounded(task, (300.0 - 2.9e-7, 900.0 + 8.9e-7)) == (300.0, 900.0)


@pytest.mark.parametrize(
    "design, words",
    [
        ((299.999, 800.0), "upper_arm_mm = 299.999 is outside the task's range [300, 450]"),
        ((300.0 - 3.1e-7, 800.0), "upper_arm_mm = 299.99999969 is outside"),
        ((400.0, 900.0 + 9.1e-7), "forearm_mm = 900.00000091 is outside the task's range [700, 900]"),
        ((400.0,), "expected 2 finite numbers (['upper_arm_mm', 'forearm_mm']), got (400.0,)"),
        ((400.0, math.nan), "expected 2 finite numbers"),
        ((400.0, 800.0, 1.0), "expected 2 finite numbers"),
    ],
)
def test_a_design_outside_its_ranges_is_named(task, design, words):
    with pytest.raises(ParameterError, match=r"^`design`: ") as err:
        rounded(task, design)
    assert words in str(err.value)


def test_a_design_is_rounded_to_its_resolution(task):
    # lengths to 1e-3 mm (docs/model.md 15): the robot file holds what the evaluation measured
    assert rounded(task, (333.33349, 777.7774)) == (333.333, 777.777)
    doc = robot_document(task, (333.33349, 777.7774))
    assert doc["geometry"]["upper_arm_mm"] == 333.333 and doc["geometry"]["forearm_mm"] == 777.777


@pytest.mark.parametrize("step", [0, -40.0, math.inf, math.nan, True, "40"])
def test_a_bad_step_is_named(task, step):
    with pytest.raises(ParameterError, match=r"^`step_mm`: expected a positive number of mm, got "):
        _step(task, step)


def test_the_step_is_the_tasks_unless_given(task):
    assert _step(task, None) == 80.0 and _step(task, 25) == 25.0 and type(_step(task, 25)) is float


def test_the_sizes_of_a_design():
    g = {"base_radius_mm": 212.345, "upper_arm_mm": 494.485, "forearm_mm": 919.175}
    assert _sizes(g) == {"footprint_mm": 1413.66, "link_length_mm": 1413.66}  # not 1413.6599999999999
    g = {"base_radius_mm": 300.0, "upper_arm_mm": 370.0, "forearm_mm": 810.0}
    assert _sizes(g) == {"footprint_mm": 2 * (300.0 + 370.0), "link_length_mm": 370.0 + 810.0}


def test_near_zero_the_slack_is_a_billionth_absolute():
    task = parse_task(task_doc(**{"vary": {"platform_offset_deg": [0.0, 30.0]}}))
    assert rounded(task, (-0.5e-9,)) == (0.0,)
    with pytest.raises(ParameterError, match="platform_offset_deg = -1.5e-09 is outside the task's range"):
        rounded(task, (-1.5e-9,))


def test_a_design_exactly_at_its_ranges_slack_is_in_it(task):
    # the slack is a billionth of the end (or absolute below 1): a value exactly on it is in the range
    lo, hi = 300.0 - 1e-9 * 300.0, 900.0 + 1e-9 * 900.0
    assert rounded(task, (lo, hi)) == (300.0, 900.0)


def test_below_one_the_slack_is_a_billionth_absolute_at_the_upper_end_too():
    task = parse_task(task_doc(**{"vary": {"platform_offset_deg": [0.0, 0.5]}}))
    assert rounded(task, (0.5 + 0.9e-9,)) == (0.5,)
    with pytest.raises(ParameterError, match="platform_offset_deg = 0.5000000015 is outside"):
        rounded(task, (0.5 + 1.5e-9,))


def test_whole_numbers_are_read_as_floats(task):
    got = rounded(task, (300, 800))
    assert got == (300.0, 800.0) and all(type(v) is float for v in got)


def test_a_step_under_a_millimetre_is_a_step(task):
    assert _step(task, 0.5) == 0.5


def test_a_templates_own_lengths_are_sized_to_a_millionth_of_a_millimetre():
    # the template is not rounded to the variables' 1e-3 mm: its sizes are rounded to 1e-6 mm, as documented
    g = {"base_radius_mm": 212.3456789, "upper_arm_mm": 400.0000004, "forearm_mm": 800.0}
    assert _sizes(g) == {"footprint_mm": 1224.691359, "link_length_mm": 1200.0}


def test_each_architecture_has_its_own_variables():
    from workspace.design.candidate import own_variables

    four = own_variables("4ruu-3t1r")
    three = own_variables("delta3")
    assert "platform_offset_deg" in four and "forearm_width_mm" not in four
    assert "forearm_width_mm" in three and "platform_offset_deg" not in three
    assert {"base_radius_mm", "platform_radius_mm", "upper_arm_mm", "forearm_mm"} <= set(four) & set(three)


def test_an_invalid_robot_carries_its_design_and_step(task):
    import dataclasses

    from workspace.design.candidate import VIOLATION_INVALID, evaluate_design

    bad = dataclasses.replace(task, template={**task.template, "indices": {"characteristic_length_mm": -1.0}})
    ev = evaluate_design(bad, (370.0, 810.0), step_mm=60.0)
    assert not ev.feasible and ev.violation == VIOLATION_INVALID and ev.reason.startswith("invalid robot: ")
    assert ev.design == (370.0, 810.0) and ev.step_mm == 60.0
