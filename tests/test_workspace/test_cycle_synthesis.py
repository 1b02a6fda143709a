"""The standard cycle as a synthesis objective (``cycle_time_s``): each design's value is its robot's own
cycle, a design without a cycle is infeasible and says why, the task file's ``payload_kg`` decides it, and a task
that does not ask for it measures and saves what it did before."""

import dataclasses

import pytest
from test_synthesis import task_doc

from reports.cli import usable_command
from workspace import Robot
from workspace.design.candidate import VIOLATION_NO_CYCLE, evaluate_design, robot_document
from workspace.design.task_file import parse_task
from workspace.errors import TaskFileError
from workspace.motion.pick_place import standard_cycle


def cycle_task(**changes):
    return parse_task(task_doc(**({"objectives.minimize": ["cycle_time_s", "footprint_mm"]} | changes)))


def test_each_design_carries_its_own_cycle_time():
    task = cycle_task(**{"task.payload_kg": 1.5})
    assert "cycle_time_s" in task.reported() and task.measures_cycle()
    for design in ([320.0, 760.0], [400.0, 850.0]):
        ev = evaluate_design(task, design)
        robot = Robot.from_dict(robot_document(task, design))
        assert ev.feasible, ev.reason
        assert ev.values["cycle_time_s"] == pytest.approx(standard_cycle(robot, payload_kg=1.5).cycle_time_s, rel=1e-12)
    light = evaluate_design(cycle_task(), [320.0, 760.0])
    heavy = evaluate_design(task, [320.0, 760.0])
    assert heavy.values["cycle_time_s"] > light.values["cycle_time_s"]  # 1.5 kg against 0.1 kg, the same design


def test_a_design_whose_drives_cannot_run_the_cycle_is_infeasible():
    task = cycle_task()
    weak = dict(task.template, actuators={**task.template["actuators"], "max_torque_Nm": 2.0})
    task = dataclasses.replace(task, template=weak)
    ev = evaluate_design(task, [320.0, 760.0])
    assert ev.feasible is False and ev.violation == VIOLATION_NO_CYCLE and ev.reason.startswith("no standard cycle: ")


def test_a_task_without_the_objective_measures_what_it_did():
    plain = parse_task(task_doc())
    assert "cycle_time_s" not in plain.reported() and "cycle_payload_kg" not in plain.evaluation_identity()
    assert "payload_kg" not in plain.to_dict()
    assert "cycle_time_s" not in evaluate_design(plain, [320.0, 760.0]).values
    timed = cycle_task()
    assert timed.evaluation_identity()["cycle_payload_kg"] == 0.1
    command = usable_command(timed, "designs/1.toml", 80.0)
    assert command.endswith("&& deltasens cycle --robot designs/1.toml --payload 0.1")


@pytest.mark.parametrize(
    "changes, words",
    [
        ({"task.payload_kg": -1.0}, "`task.payload_kg`: expected a number of kg"),
        ({"task.payload_kg": "heavy"}, "`task.payload_kg`: expected a number of kg"),
        ({"objectives.maximize": ["cycle_time_s"]}, "'cycle_time_s' is to be minimised"),
    ],
)
def test_task_file_errors_name_the_field(changes, words):
    with pytest.raises(TaskFileError, match=words.replace("(", r"\(").replace(")", r"\)")):
        cycle_task(**changes)


def test_a_redundant_template_has_no_cycle_objective(tmp_path):
    from workspace.robots.robot_file import to_toml

    doc = Robot.paper().to_dict()
    doc["geometry"]["base_angles_deg"] = [0.0, 72.0, 144.0, 216.0, 288.0]
    doc["geometry"]["platform_offsets_deg"] = [15.0, -15.0, 15.0, -15.0, 15.0]
    (tmp_path / "five.toml").write_text(to_toml(doc))
    with pytest.raises(TaskFileError, match="redundant"):
        cycle_task(robot=str(tmp_path / "five.toml"))


def test_what_the_drives_guarantee_in_the_grown_cylinder_as_objectives():
    """cylinder_tool_speed_m_s, cylinder_tool_force_N: the least tool speed and force over the design's grown
    cylinder's grid points (written here) and its rotations, each pose's the robot's own figure."""
    from types import SimpleNamespace

    import numpy as np
    from helpers import cylinder_points

    from workspace.design.datasheet import UsableCylinder
    from workspace.robots.capability import robot_capability

    task = parse_task(task_doc(**{"objectives.maximize": ["cylinder_tool_speed_m_s", "cylinder_tool_force_N"]}))
    assert task.grows_cylinder() and {"cylinder_tool_speed_m_s", "cylinder_tool_force_N"} <= set(task.reported())
    ev = evaluate_design(task, [370.0, 810.0])
    assert ev.feasible, ev.reason
    robot = Robot.from_dict(robot_document(task, [370.0, 810.0]))
    cyl = UsableCylinder.from_dict(ev.cylinder)
    keys = ("step_mm", "center_mm", "diameter_mm", "z_top_mm", "z_bottom_mm")
    pts = cylinder_points(SimpleNamespace(**{k: getattr(cyl, k) for k in keys}), robot)
    lo, hi = min(task.alpha_deg), max(task.alpha_deg)
    step = cyl.alpha_verified_step_deg
    angles = np.linspace(lo, hi, int(np.ceil((hi - lo) / step - 1e-9)) + 1)
    caps = [robot_capability(robot, np.column_stack([pts, np.full(len(pts), a)])) for a in np.radians(angles)]
    speed = min(float(c.tool_speed_m_s.min()) for c in caps)
    force = min(float(c.tool_force_N.min()) for c in caps)
    assert ev.values["cylinder_tool_speed_m_s"] == pytest.approx(speed, rel=1e-12)
    assert ev.values["cylinder_tool_force_N"] == pytest.approx(force, rel=1e-12)
    assert "cylinder_tool_speed_m_s" not in parse_task(task_doc()).reported()


def test_on_a_task_cylinder_the_capability_objectives_are_its_fits(tmp_path):
    """With [task] cylinder, cylinder_tool_speed_m_s is the fit's worst capability (what the check command's
    usable --fit prints), and no grown cylinder is computed for it; a payload without the cycle objective, and the
    cycle objective without a conveyor, are refused."""
    from workspace.design.fit import fit_cylinder

    task = parse_task(task_doc(**{
        "task.cylinder": {"diameter_mm": 300.0, "height_mm": 80.0, "anchor": "belt"},
        "task.alpha_deg": [-30.0, 30.0], "objectives.maximize": ["cylinder_tool_speed_m_s"],
    }))  # fmt: skip
    assert not task.grows_cylinder()
    ev = evaluate_design(task, [370.0, 810.0])
    assert ev.feasible, ev.reason
    robot = Robot.from_dict(robot_document(task, [370.0, 810.0]))
    fit = fit_cylinder(robot, task.cylinder, task.alpha_deg, task.step_mm, task.max_position_error_mm, workers=1)
    assert ev.values["cylinder_tool_speed_m_s"] == fit.worst_capability["tool_speed_m_s"]
    with pytest.raises(TaskFileError, match="task.payload_kg"):
        parse_task(task_doc(**{"task.payload_kg": 0.3}))
    from workspace.robots.robot_file import to_toml

    doc = Robot.paper().to_dict()
    doc["conveyor"]["enabled"] = False
    (tmp_path / "bare.toml").write_text(to_toml(doc))
    with pytest.raises(TaskFileError, match="conveyor"):
        cycle_task(robot=str(tmp_path / "bare.toml"))
