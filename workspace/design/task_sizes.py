"""The sizes of a synthesis a task file asks for, checked before any work: the search's and its largest grid."""

from __future__ import annotations

from ..errors import ParameterError, TaskFileError
from ..sizes import MAX_EVALUATIONS, MAX_POPULATION, MAX_POSES, axis_count, check_count, check_memory

#: Bytes an evaluation holds per grid point of its box: the usable mask and the worst and summed errors.
BYTES_PER_BOX_POINT = 17


def check_sizes(task, fail) -> None:
    """The search's sizes and the largest design's grid, before any work (one line each, naming the field).

    ``task``: a :class:`~workspace.design.task_file.Task`; ``fail(where, expected, got)`` raises its
    TaskFileError.
    """
    if task.population > MAX_POPULATION:
        fail("search.population", f"at most {MAX_POPULATION:,}", task.population)
    if task.population * task.generations > MAX_EVALUATIONS:
        fail(
            "search.generations",
            f"population x generations at most {MAX_EVALUATIONS:,} evaluations "
            f"({task.population:,} x {task.generations:,} = {task.population * task.generations:,})",
            task.generations,
        )
    geometry = task.template["geometry"]
    lower = {name: lo for name, lo, _ in task.vary}
    shortest = sum(lower.get(k, geometry[k]) for k in ("upper_arm_mm", "forearm_mm"))
    if task.step_mm > shortest / 2:  # a grid of one or two layers: every design "reaches nothing"
        fail("task.step_mm", f"a step of at most half the shortest reach a + b ({shortest:g} mm)", task.step_mm)
    # the largest box a design of the ranges can have (section 14 of docs/model.md)
    upper = {name: hi for name, _, hi in task.vary}
    size = {
        k: upper.get(k, geometry[k]) for k in ("base_radius_mm", "platform_radius_mm", "upper_arm_mm", "forearm_mm")
    }
    big = sum(size.values())
    reach = size["upper_arm_mm"] + size["forearm_mm"]
    side = axis_count(-big, big, task.step_mm)
    points = side * side * axis_count(task.step_mm, max(reach, task.step_mm), task.step_mm)
    what = f"the largest design of the ranges (R + a + b + r up to {big:g} mm) on a {task.step_mm:g} mm grid"
    try:
        check_count("step_mm", f"{what}, in poses", points * len(task.alpha_deg), MAX_POSES)
        check_memory("step_mm", f"one evaluation of {what}", points * BYTES_PER_BOX_POINT)
    except ParameterError as exc:
        raise TaskFileError(
            f"task file: `task.step_mm`: {exc.detail}; use a coarser step or narrower [vary] ranges"
        ) from None
