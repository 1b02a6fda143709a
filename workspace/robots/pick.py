"""The pick height: where the platform is when the tool tip touches the conveyor's top (docs/model.md 13)."""

from __future__ import annotations


def pick_height(robot) -> float | None:
    """The platform's z [mm] when the tool tip touches the conveyor's top (None: the robot has no conveyor)."""
    if not robot.conveyor.enabled:
        return None
    return float(robot.conveyor.top_z - robot.bodies.tool_length)
