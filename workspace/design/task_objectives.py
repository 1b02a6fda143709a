"""A task's objectives checked against its template robot and its other fields (one line each, naming the field)."""

from __future__ import annotations

from .evaluation import ROTATION_OBJECTIVES, TASK_OBJECTIVES


def check_objectives(checked, robot, task: dict, fail) -> None:
    """What each objective needs: a platform that turns for a rotation objective, a task cylinder for a task
    objective, a conveyor and unique torques for the cycle, computed forces for a force; and what a field needs:
    the cycle for a payload, the grown cylinder for its anchor.

    ``checked``: the :class:`~workspace.design.task_file.Task`; ``robot``: its template; ``task``: the file's
    ``[task]`` table; ``fail(where, expected, got)`` raises its TaskFileError.
    """
    if "cylinder_tool_force_N" in checked.measured_capability() and robot.redundant:
        fail("objectives.maximize", "no force objective for a redundant robot (its forces are not computed)",
              "cylinder_tool_force_N")  # fmt: skip
    if "payload_kg" in task and not checked.measures_cycle():
        fail("task.payload_kg", "a payload only with the cycle_time_s objective (nothing else uses it)",
             task["payload_kg"])  # fmt: skip
    if "anchor" in task and not checked.grows_cylinder():  # only the grown cylinder stands where task.anchor says
        fail("task.anchor", "an anchor only with an objective or a minimum size of the grown cylinder (the task "
             "cylinder stands where cylinder.anchor says)", task["anchor"])  # fmt: skip
    if checked.measures_cycle() and not robot.conveyor.enabled:
        fail("objectives.minimize", "a cycle objective for a robot with a conveyor (the cycle picks on the belt)",
              "cycle_time_s")  # fmt: skip
    if checked.measures_cycle() and robot.redundant:
        fail(
            "objectives.minimize",
            "no cycle objective for a redundant robot (its torques are not unique)",
            "cycle_time_s",
        )
    if not robot.turns:
        if checked.max_orientation_error_deg is not None:
            fail(
                "task.max_orientation_error_deg",
                "nothing: a delta3 platform does not turn",
                task["max_orientation_error_deg"],
            )
        for name, sense in checked.objectives:
            if name in ROTATION_OBJECTIVES:
                fail(f"objectives.{sense}imize", "an objective of a platform that turns (a delta3's does not)", name)
    if checked.cylinder is None:
        for name, sense in checked.objectives:
            if name in TASK_OBJECTIVES:
                fail(
                    f"objectives.{sense}imize",
                    "an objective of the grown cylinder: a task cylinder's needs [task] cylinder = { diameter_mm = "
                    '..., height_mm = ..., anchor = "belt" }',
                    name,
                )
