"""A task's objectives against its template and its other fields (workspace.design.task_objectives): each rule
refuses in one line naming the field, what it expected and what it got, and lets the tasks beside it pass."""

import pytest

from workspace import Robot
from workspace.design.task_file import parse_task
from workspace.errors import TaskFileError
from workspace.robots.robot_file import to_toml

CYLINDER = {"diameter_mm": 300.0, "height_mm": 80.0, "anchor": "belt"}


def _robot_file(tmp_path, name):
    doc = Robot.delta3().to_dict() if name == "delta3" else Robot.paper().to_dict()
    if name == "five":  # redundant: five chains
        doc["geometry"]["base_angles_deg"] = [0.0, 72.0, 144.0, 216.0, 288.0]
        doc["geometry"]["platform_offsets_deg"] = [15.0, -15.0, 15.0, -15.0, 15.0]
    if name == "no belt":
        doc["conveyor"]["enabled"] = False
    path = tmp_path / f"{name.replace(' ', '-')}.toml"
    path.write_text(to_toml(doc))
    return str(path)


def _doc(robot, maximize=(), minimize=("footprint_mm",), **task):
    return {
        "robot": robot,
        "vary": {"upper_arm_mm": [300.0, 450.0], "forearm_mm": [700.0, 900.0]},
        "task": {"alpha_deg": [0.0, 45.0], "max_position_error_mm": 1.0, "step_mm": 80.0, **task},
        "objectives": {"maximize": list(maximize), "minimize": list(minimize)},
        "search": {"population": 6, "generations": 3},
    }


def _refused(doc, line):
    with pytest.raises(TaskFileError) as exc:
        parse_task(doc)
    assert str(exc.value) == line


def test_a_redundant_robot_has_no_force_objective_but_its_speed(tmp_path):
    five = _robot_file(tmp_path, "five")
    _refused(
        _doc(five, maximize=["cylinder_tool_force_N"]),
        "task file: `objectives.maximize`: expected no force objective for a redundant robot (its forces are not "
        "computed), got 'cylinder_tool_force_N'",
    )
    assert parse_task(_doc(five, maximize=["cylinder_tool_speed_m_s"])).measured_capability() == [
        "cylinder_tool_speed_m_s"
    ]


def test_a_payload_needs_the_cycle_objective():
    _refused(
        _doc("paper", payload_kg=0.3),
        "task file: `task.payload_kg`: expected a payload only with the cycle_time_s objective (nothing else uses "
        "it), got 0.3",
    )
    assert parse_task(_doc("paper", minimize=["cycle_time_s"], payload_kg=0.3)).payload_kg == 0.3


def test_the_grown_cylinders_anchor_needs_the_grown_cylinder():
    # with a task cylinder and nothing asked of the grown one, no cylinder is grown: its anchor would be ignored
    for anchor in ("belt", "none"):
        _refused(
            _doc("paper", cylinder=CYLINDER, anchor=anchor),
            "task file: `task.anchor`: expected an anchor only with an objective or a minimum size of the grown "
            f"cylinder (the task cylinder stands where cylinder.anchor says), got {anchor!r}",
        )
    # taken where a cylinder is grown: an objective of it, a minimum size, or no task cylinder at all
    assert parse_task(_doc("paper", maximize=["cylinder_volume_l"], cylinder=CYLINDER, anchor="belt")).anchor == "belt"
    assert parse_task(_doc("paper", cylinder=CYLINDER, anchor="belt", min_diameter_mm=200.0)).anchor == "belt"
    assert parse_task(_doc("paper", anchor="belt")).anchor == "belt"
    assert parse_task(_doc("paper", cylinder=CYLINDER)).anchor == "none"  # not given: the default, unused


def test_the_cycle_needs_a_conveyor_and_unique_torques(tmp_path):
    _refused(
        _doc(_robot_file(tmp_path, "no belt"), minimize=["cycle_time_s"]),
        "task file: `objectives.minimize`: expected a cycle objective for a robot with a conveyor (the cycle picks "
        "on the belt), got 'cycle_time_s'",
    )
    _refused(
        _doc(_robot_file(tmp_path, "five"), minimize=["cycle_time_s"]),
        "task file: `objectives.minimize`: expected no cycle objective for a redundant robot (its torques are not "
        "unique), got 'cycle_time_s'",
    )
    assert parse_task(_doc("paper", minimize=["cycle_time_s"])).measures_cycle()
    # a robot without a conveyor still takes every other objective
    assert parse_task(_doc(_robot_file(tmp_path, "no belt"), maximize=["cylinder_volume_l"])).grows_cylinder()


def test_a_delta3_has_no_orientation_bound_nor_rotation_objective(tmp_path):
    d3 = _robot_file(tmp_path, "delta3")
    doc = _doc(d3, alpha_deg=[0.0], max_orientation_error_deg=0.1)
    _refused(
        doc, "task file: `task.max_orientation_error_deg`: expected nothing: a delta3 platform does not turn, got 0.1"
    )
    doc = _doc(d3, minimize=["task_orientation_error_deg"], alpha_deg=[0.0], cylinder=CYLINDER)
    _refused(
        doc,
        "task file: `objectives.minimize`: expected an objective of a platform that turns (a delta3's does not), "
        "got 'task_orientation_error_deg'",
    )
    doc = _doc(d3, minimize=["task_position_error_mm"], alpha_deg=[0.0], cylinder=CYLINDER)
    assert parse_task(doc).objectives == (("task_position_error_mm", "min"),)
    doc = _doc("paper", minimize=["task_orientation_error_deg"], cylinder=CYLINDER, max_orientation_error_deg=0.1)
    assert parse_task(doc).objectives == (("task_orientation_error_deg", "min"),)  # a platform that turns: taken


@pytest.mark.parametrize(
    "name, sense",
    [
        ("task_position_error_mm", "minimize"),
        ("task_orientation_error_deg", "minimize"),
        ("task_margin_mm", "maximize"),
    ],
)
def test_a_task_objective_needs_a_task_cylinder(name, sense):
    doc = _doc("paper", minimize=[])
    doc["objectives"][sense] = [name]
    _refused(
        doc,
        f"task file: `objectives.{sense}`: expected an objective of the grown cylinder: a task cylinder's needs "
        '[task] cylinder = { diameter_mm = ..., height_mm = ..., anchor = "belt" }, got ' + repr(name),
    )
    doc["task"]["cylinder"] = CYLINDER
    assert parse_task(doc).objectives == ((name, sense[:3]),)
