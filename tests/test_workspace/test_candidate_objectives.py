"""The objectives a candidate measures beyond its cylinder, on each path of its evaluation: the standard cycle on a
task cylinder (with and without a grown one), what the drives guarantee (the rotations it is taken over, a redundant
robot's forces not computed), and nothing of either for a design that fails its task cylinder."""

import math

import numpy as np
import pytest
from test_synthesis import task_doc

from workspace import Robot
from workspace.design import candidate
from workspace.design.candidate import evaluate_design, robot_document
from workspace.design.datasheet import UsableCylinder
from workspace.design.task_file import parse_task
from workspace.motion.pick_place import standard_cycle

DESIGN = [400.0, 850.0]  # not the template's own lengths (370, 810): the design's robot, not the template's
CYLINDER = {"diameter_mm": 300.0, "height_mm": 80.0, "anchor": "belt"}


@pytest.mark.parametrize("grows", [False, True])
def test_on_a_task_cylinder_the_cycle_time_is_the_designs_own(grows):
    maximize = ["cylinder_volume_l"] if grows else []
    task = parse_task(task_doc(**{
        "task.cylinder": CYLINDER, "task.alpha_deg": [-30.0, 30.0], "task.payload_kg": 0.5,
        "objectives.minimize": ["cycle_time_s", "footprint_mm"], "objectives.maximize": maximize,
    }))  # fmt: skip
    assert task.cylinder is not None and task.grows_cylinder() == grows
    ev = evaluate_design(task, DESIGN)
    assert ev.feasible, ev.reason
    robot = Robot.from_dict(robot_document(task, DESIGN))
    assert ev.values["cycle_time_s"] == pytest.approx(standard_cycle(robot, payload_kg=0.5).cycle_time_s, rel=1e-12)
    assert (ev.cylinder is not None) == grows


def test_a_design_that_fails_its_task_cylinder_states_no_capability():
    # it fails by accuracy alone, so its fit measured the drives at every pose it checked: still not an objective
    task = parse_task(task_doc(**{
        "task.cylinder": CYLINDER, "task.alpha_deg": [-30.0, 30.0], "task.max_position_error_mm": 0.01,
        "objectives.maximize": ["cylinder_tool_speed_m_s", "cylinder_tool_force_N"],
    }))  # fmt: skip
    ev = evaluate_design(task, DESIGN)
    assert ev.feasible is False and ev.reason.startswith("the task cylinder does not fit: accuracy")
    assert ev.fit["worst_capability"]["tool_speed_m_s"] > 0  # measured by the fit ...
    assert math.isnan(ev.values["cylinder_tool_speed_m_s"]) and math.isnan(ev.values["cylinder_tool_force_N"])


def test_a_design_whose_grown_cylinder_falls_short_states_no_capability():
    # its task cylinder fits (the fit states the drives), but the grown one the task also asks for is too small
    task = parse_task(task_doc(**{
        "task.cylinder": CYLINDER, "task.alpha_deg": [-30.0, 30.0], "task.min_diameter_mm": 1500.0,
        "objectives.maximize": ["cylinder_tool_speed_m_s", "cylinder_volume_l"],
    }))  # fmt: skip
    ev = evaluate_design(task, DESIGN)
    assert ev.feasible is False and "no usable cylinder as large as the task asks" in ev.reason, ev.reason
    assert ev.fit["fits"] and ev.fit["worst_capability"]["tool_speed_m_s"] > 0
    assert math.isnan(ev.values["cylinder_tool_speed_m_s"])


def test_the_grown_cylinders_capability_is_taken_at_every_rotation_its_range_was_verified_at(monkeypatch):
    task = parse_task(task_doc(**{"objectives.maximize": ["cylinder_tool_speed_m_s"]}))
    seen = []
    real = candidate.worst_capability

    def recording(cyl, robot, angles_deg, **kw):
        seen.append(np.asarray(angles_deg, dtype=float))
        told.append(kw)
        return real(cyl, robot, angles_deg, **kw)

    told = []

    monkeypatch.setattr(candidate, "worst_capability", recording)
    ev = evaluate_design(task, DESIGN)
    assert ev.feasible, ev.reason
    cyl = UsableCylinder.from_dict(ev.cylinder)
    # 0 to 45 deg halved five times: every 45/32 = 1.40625 deg, the first spacing at most 2 deg
    assert cyl.alpha_verified_step_deg == 45 / 32
    expected = np.arange(33) * 45 / 32
    assert len(seen) == 1
    np.testing.assert_allclose(seen[0], expected, rtol=0, atol=1e-12)
    # in the synthesis's worker: in its one process (no pool of its own) and without a bar of its own
    assert len(told) == 1 and _asked(real, told[0], "workers") == 1 and _asked(real, told[0], "quiet") is True


def _asked(function, keywords, name):
    """The value of the parameter ``name`` in a call of ``function`` with ``keywords``: given, or its default."""
    import inspect

    return keywords.get(name, inspect.signature(function).parameters[name].default)


def test_a_task_cylinders_fit_runs_in_the_designs_one_process_quietly(monkeypatch):
    # the fit of a design's task cylinder, inside the synthesis's worker: no pool of its own, no bar, and stopped
    # at the first failing rotations (a search needs only whether it fits)
    task = parse_task(task_doc(**{"task.cylinder": CYLINDER}))
    told, real = [], candidate.fit_cylinder

    def recording(*args, **kw):
        told.append(kw)
        return real(*args, **kw)

    monkeypatch.setattr(candidate, "fit_cylinder", recording)
    evaluate_design(task, DESIGN)
    assert len(told) == 1
    assert [_asked(real, told[0], n) for n in ("workers", "quiet", "stop_at_failure")] == [1, True, True]
    assert _asked(real, told[0], "client") is None and _asked(real, told[0], "pool") is None


def test_a_figure_the_drives_could_not_state_is_nan_never_none():
    # (a task file refuses the force objectives of a redundant robot, whose forces are not computed: an
    # evaluation with such a figure is written here by hand)
    from workspace.design.evaluation import Evaluation

    task = parse_task(task_doc(**{
        "task.cylinder": CYLINDER, "objectives.maximize": ["cylinder_tool_speed_m_s", "cylinder_tool_force_N"],
    }))  # fmt: skip
    fit = {"worst_capability": {"tool_speed_m_s": 1.5, "tool_force_N": None}}
    ev = Evaluation((370.0, 810.0), 80.0, True, "", 0.0, {"footprint_mm": 1.0}, None, fit)
    got = candidate._capable(task, None, ev)
    assert got.values["cylinder_tool_speed_m_s"] == 1.5 and got.values["footprint_mm"] == 1.0
    assert isinstance(got.values["cylinder_tool_force_N"], float) and math.isnan(got.values["cylinder_tool_force_N"])
