"""Flag texts into parameters: angle lists, bounds, numbers; and the flag of each library parameter.

Every malformed value is a :class:`~.parser.UsageError` whose message starts
with the flag.
"""

from __future__ import annotations

import math

import numpy as np

from workspace.sizes import MAX_ROTATIONS
from workspace.units import from_degrees

from .parser import UsageError

#: The flag of each library parameter, to name in an error message.
FLAGS = {
    "alpha": "--alpha",
    "anchor": "--anchor",
    "center_mm": "--center",
    "diameter_mm": "--fit",
    "height_mm": "--fit",
    "z_top_mm": "--z-top",
    "certificate_poses": "--certificate-poses",
    "collision_method": "--collision",
    "method": "--method",
    "index": "--index",
    "alpha_deg": "--alpha",
    "max_position_error_mm": "--max-error",
    "max_orientation_error_deg": "--max-rotation-error",
    "min_diameter_mm": "--min-diameter",
    "min_height_mm": "--min-height",
    "min_speed_m_s": "--min-speed",
    "min_force_N": "--min-force",
    "seed": "--seed",
    "out": "--out",
    "scheduler": "--scheduler",
    "slice_step": "--slice-step",
    "step": "--step",
    "workers": "--workers",
    "x": "--x",
    "y": "--y",
    "z": "--z",
    "zs": "--z",
}
#: Where a command names a parameter's flag otherwise.
COMMAND_FLAGS = {
    "report": {"z": "--z-bounds"},
    "slice": {"z": "--z"},
    "cycle": {
        "at": "--at", "path": "the cycle", "height": "--height", "payload_kg": "--payload", "dwell_s": "--dwell",
        "turn_deg": "--turn", "blend": "--blend", "plot": "--plot", "robot": "--robot",
    },
}  # fmt: skip


def parse_alphas(text: str) -> np.ndarray:
    """Alpha values in degrees from ``"0,15,30"`` or ``"0,15,...,90"``; returns radians.

    Raises UsageError naming the flag for an empty item, a non-number, a value
    outside [-180, 180], a range whose LAST is not FIRST plus a whole number of
    steps (it would drop or invent an angle), -180 beside 180 (one rotation
    twice), or more rotations than :data:`~workspace.sizes.MAX_ROTATIONS` (counted
    before any list is built).
    """
    parts = [p.strip() for p in text.split(",")]
    if any(not p for p in parts):
        raise UsageError(f"--alpha: {text!r} has an empty item; expected angles in degrees, separated by commas")
    if "..." in parts:
        if len(parts) != 4 or parts[2] != "...":
            raise UsageError("--alpha: the range form is FIRST,SECOND,...,LAST (e.g. 0,15,...,90)")
        try:
            a, b, c = float(parts[0]), float(parts[1]), float(parts[3])
        except ValueError:
            raise UsageError(f"--alpha: expected numbers, got {text!r}") from None
        if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
            raise UsageError(f"--alpha: every angle must be in [-180, 180] degrees; got {text!r}")
        if not b != a or (c - a) / (b - a) < 0:
            raise UsageError(f"--alpha: {text!r} does not step from {a:g} towards {c:g}")
        steps = (c - a) / (b - a)
        if not steps + 1 <= MAX_ROTATIONS:
            raise UsageError(
                f"--alpha: {text!r} is {steps + 1:,.0f} rotations, more than the limit of {MAX_ROTATIONS:,}"
            )
        count = round(steps)
        if abs(steps - count) > 1e-9 * max(1.0, steps):
            last = a + (b - a) * math.floor(steps + 1e-9)
            raise UsageError(
                f"--alpha: {text!r}: {c:g} is not {a:g} plus a whole number of {b - a:g} deg steps "
                f"(the range would stop at {last:g}); give a LAST on the steps"
            )
        values = a + (b - a) * np.arange(count + 1)
        values[-1] = c  # the LAST as typed, not as the steps round it
    else:
        if len(parts) > MAX_ROTATIONS:
            raise UsageError(f"--alpha: {len(parts):,} rotations, more than the limit of {MAX_ROTATIONS:,}")
        try:
            values = np.array([float(p) for p in parts])
        except ValueError:
            raise UsageError(f"--alpha: expected numbers in degrees, got {text!r}") from None
    if not np.isfinite(values).all() or (np.abs(values) > 180).any():
        raise UsageError(f"--alpha: every angle must be in [-180, 180] degrees; got {text!r}")
    if -180.0 in values and 180.0 in values:
        raise UsageError("--alpha: -180 and 180 deg are the same rotation; give one of them")
    return from_degrees(values + 0.0)  # + 0.0: -0 is 0 (it printed as "alpha = -0")


def floats(text, flag):
    try:
        values = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise UsageError(f"{flag}: expected comma-separated numbers, got {text!r}") from None
    if not values:
        raise UsageError(f"{flag}: expected at least one number")
    return values


def fit_size(text: str) -> tuple:
    """``--fit DxH``: (diameter, height) [mm] from ``"800x200"``."""
    parts = text.lower().replace("×", "x").split("x")
    try:
        d, h = (float(p) for p in parts)
    except ValueError:
        raise UsageError(f"--fit: expected DIAMETERxHEIGHT in mm (e.g. 800x200), got {text!r}") from None
    if not (math.isfinite(d) and d > 0 and math.isfinite(h) and h >= 0):
        raise UsageError(f"--fit: expected a positive diameter and a height >= 0 in mm, got {text!r}")
    return d, h


def center(text, flag: str = "--center"):
    """``--center X,Y`` [mm] (or another flag's X,Y; None: not given)."""
    if text is None:
        return None
    try:
        x, y = (float(p) for p in text.split(","))
    except ValueError:
        raise UsageError(f"{flag}: expected X,Y in mm, got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise UsageError(f"{flag}: expected finite numbers, got {text!r}")
    return (x + 0.0, y + 0.0)


def bounds(text, flag):
    if text is None:
        return None
    parts = text.split(",")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise UsageError(f"{flag}: expected MIN,MAX in mm, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise UsageError(f"{flag}: expected finite MIN <= MAX, got {text!r}")
    return (lo, hi)


def grid_bounds(robot, alpha, texts, flags):
    """The grid bounds the flags give, the rest from the geometry (scanned only when one is missing)."""
    from workspace.runs.grid import default_bounds

    given = [bounds(t, f) for t, f in zip(texts, flags)]
    if all(g is None for g in given):
        return None
    if any(g is None for g in given):
        auto = default_bounds(robot, alpha)
        given = [g if g is not None else a for g, a in zip(given, auto)]
    return tuple(given)


def exact(value) -> str:
    """A number as the shortest text that reads back to it (55.5555555, not %g's 55.5556; 40, not 40.0)."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def usable_command(task, robot_file: str, step: float) -> str:
    """The ``deltasens usable`` command that re-measures a design file of a synthesis at ``step``: the fit of
    the task cylinder when the task has one (its ``task_*`` values), else the grown cylinder's search; and
    ``deltasens cycle`` when the task times the cycle (``cycle_time_s``)."""
    parts = ["deltasens usable --robot", robot_file, FLAGS["step"], exact(step)]
    if task.turns:  # a delta3's one rotation is the command's default
        parts += [FLAGS["alpha_deg"], ",".join(exact(a) for a in task.alpha_deg)]
    names = ["max_position_error_mm", "max_orientation_error_deg"]
    if task.cylinder is None:
        names += ["min_diameter_mm", "min_height_mm"]
    for name in names:
        if getattr(task, name) is not None:
            parts += [FLAGS[name], exact(getattr(task, name))]
    c = task.cylinder
    if c is None and task.anchor == "belt":
        parts += [FLAGS["anchor"], "belt"]
    if c is not None:
        parts += [FLAGS["diameter_mm"], f"{exact(c.diameter_mm)}x{exact(c.height_mm)}"]
        parts += [FLAGS["anchor"], c.anchor]
        if c.z_top_mm is not None:
            parts += [FLAGS["z_top_mm"], exact(c.z_top_mm)]
        if c.center_mm is not None:
            parts += [FLAGS["center_mm"], ",".join(exact(v) for v in c.center_mm)]
    if task.measures_cycle():  # and the cycle's time, which no grid decides
        parts += ["&& deltasens cycle --robot", robot_file, "--payload", exact(task.payload_kg)]
    return " ".join(parts)


def to_degrees_list(alpha) -> list:
    from workspace.units import display_degrees

    return [float(a) for a in display_degrees(alpha)]
