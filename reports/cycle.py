"""``deltasens cycle``: the standard cycle's time in words, as JSON, and its figure (each joint's speed and
torque along the cycle against its bounds)."""

from __future__ import annotations

import json

import numpy as np

from workspace.json_text import finite_or_none
from workspace.motion.cycle import CHECKS_PER_STEP
from workspace.motion.path import LIFT_MM, WAY_MM
from workspace.units import to_degrees

from .figure_file import save_marked
from .style import setup

#: The mark a cycle figure carries in its metadata (a rerun replaces its own file, never a user's).
CYCLE_MARK = "deltasens cycle"
#: What the checked bounds mean, said beside every answer.
CHECKED = (
    f"the bounds hold at toppra's grid points and at {CHECKS_PER_STEP} points between each two (the path velocity "
    "toppra's: sdot^2 linear in s on each step), both sides of each blend's ends; its steps are halved where a "
    "bound was passed between them"
)


def _profile(cycle) -> dict:
    """Both ways at toppra's grid points (the checked points between them left out), the clock running on through
    the dwell."""
    out = {k: [] for k in ("way", "t_s", "s_mm", "x_mm", "y_mm", "z_mm", "sdot_mm_s", "theta_dot_deg_s", "tau_Nm")}
    if cycle.ways[0].X.shape[1] == 4:
        out["alpha_deg"] = []
    start = cycle.dwell_s
    for name, leg in zip(("there", "back"), cycle.ways):
        k = np.arange(0, len(leg.t), CHECKS_PER_STEP + 2)
        k = np.append(k, len(leg.t) - 1)
        out["way"] += [name] * len(k)
        out["t_s"] += (start + leg.t[k]).tolist()
        out["s_mm"] += leg.s_mm[k].tolist()
        for j, key in enumerate(("x_mm", "y_mm", "z_mm")):
            out[key] += leg.X[k, j].tolist()
        if "alpha_deg" in out:
            out["alpha_deg"] += to_degrees(leg.X[k, 3]).tolist()
        out["sdot_mm_s"] += leg.sdot[k].tolist()
        out["theta_dot_deg_s"] += to_degrees(leg.theta_dot[k]).tolist()
        out["tau_Nm"] += leg.tau[k].tolist()
        start += leg.time_s + 2 * cycle.dwell_s
    return out


def _binding(b) -> dict:
    return {
        "joint": b.joint,
        "limit": b.limit,
        "share_of_time": b.share_of_time,
        "stretches": [{"way": w, "from_mm": lo, "to_mm": hi} for w, lo, hi in b.stretches_mm],
    }


def cycle_dict(robot, cycle) -> dict:
    """The answer of ``deltasens cycle`` as JSON."""
    there, back = cycle.ways
    return finite_or_none(
        {
            "robot": robot.name,
            "architecture": robot.architecture,
            "cycle_time_s": cycle.cycle_time_s,
            "ways_s": {"there": there.time_s, "back": back.time_s},
            "dwell_s": cycle.dwell_s,
            "payload_kg": cycle.payload_kg,
            "speed_only_s": cycle.speed_only_s,
            "path": {
                "of": "the platform's centre P (the tool tip is the tool's length below it)",
                "pick_mm": list(cycle.pick_mm),
                "place_mm": list(cycle.place_mm),
                "lift_mm": LIFT_MM,
                "way_mm": WAY_MM,
                "blend_mm": cycle.blend_mm,
                "turn_deg": cycle.turn_deg,
            },
            "limiting": _binding(cycle.limiting) if cycle.limiting else None,
            "binding": [_binding(b) for b in cycle.binding],
            "peak_joint_speed_deg_s": cycle.peak_speed_deg_s,
            "peak_joint_torque_Nm": cycle.peak_torque_Nm,
            "max_speed_deg_s": cycle.max_speed_deg_s,
            "max_torque_Nm": cycle.max_torque_Nm,
            "checked": CHECKED,
            "profile": _profile(cycle),
        }
    )


def format_json(robot, cycle) -> str:
    return json.dumps(cycle_dict(robot, cycle), indent=1)


def _numbers(values, digits=0) -> str:
    # whole numbers where they are large, three digits where they are not (0.01 deg/s is not 0)
    return "  ".join(f"{v:.{digits}f}" if abs(v) >= 10 ** (3 - digits) else f"{v:.3g}" for v in values)


def format_text(robot, cycle, pick_words: str) -> str:
    """The answer in words, one fact a line."""
    there, back = cycle.ways
    x = 0.5 * (cycle.pick_mm[0] + cycle.place_mm[0])
    y, z = cycle.pick_mm[1], cycle.pick_mm[2]
    dwell = f", {cycle.dwell_s:g} s at each end" if cycle.dwell_s else ", no dwell"
    turn = (
        f"the tool turns {cycle.turn_deg:g} deg on each way "
        f"({-cycle.turn_deg / 2 + 0.0:g} to {cycle.turn_deg / 2:g} deg)"
        if robot.turns
        else f"the tool does not turn (a {robot.architecture} platform translates only)"
    )
    lines = [
        f"robot {robot.name!r}: the standard cycle {LIFT_MM:g} / {WAY_MM:g} / {LIFT_MM:g} mm centred at "
        f"x = {x:g}, y = {y:g} mm, picking at z = {z:g} mm ({pick_words}), payload {cycle.payload_kg:g} kg",
        f"cycle time {cycle.cycle_time_s:.3f} s (there {there.time_s:.3f} s, back {back.time_s:.3f} s{dwell}); "
        f"the joints' speed bounds alone would allow {cycle.speed_only_s:.3f} s",
        f"{turn}; corners blended by {cycle.blend_mm:g} mm arcs",
    ]
    if cycle.limiting:
        lines.append(f"limiting: {cycle.limiting.words()}")
        for b in cycle.binding[1:4]:
            lines.append(f"  also binding: {b.words()}")
    lines += [
        f"peak joint speeds [deg/s]:  {_numbers(cycle.peak_speed_deg_s)}  (bounds {_numbers(cycle.max_speed_deg_s)})",
        f"peak joint torques [N m]:   {_numbers(cycle.peak_torque_Nm, 1)}  (bounds {_numbers(cycle.max_torque_Nm, 1)})",
        f"({CHECKED})",
    ]
    return "\n".join(lines)


def plot_cycle(robot, cycle):
    """Each joint's speed and torque along the cycle against its bounds: a row per joint. Returns the figure."""
    plt = setup()
    m = len(cycle.max_torque_Nm)
    fig, axes = plt.subplots(m, 2, figsize=(9, 1.9 * m + 0.6), sharex=True, squeeze=False)
    start = cycle.dwell_s
    for name, leg, colour in zip(("there", "back"), cycle.ways, ("tab:blue", "tab:orange")):
        t = start + leg.t
        for i in range(m):
            axes[i, 0].plot(t, to_degrees(leg.theta_dot[:, i]), color=colour, lw=1.2, label=name if i == 0 else None)
            axes[i, 1].plot(t, leg.tau[:, i], color=colour, lw=1.2)
        start += leg.time_s + 2 * cycle.dwell_s
    for i in range(m):
        for ax, bound, unit in (
            (axes[i, 0], cycle.max_speed_deg_s[i], "deg/s"),
            (axes[i, 1], cycle.max_torque_Nm[i], "N m"),
        ):
            for sign in (1, -1):
                ax.axhline(sign * bound, color="k", ls="--", lw=0.8)
            ax.set_ylabel(f"joint {i + 1} [{unit}]")
            ax.set_ylim(-1.12 * bound, 1.12 * bound)
            ax.grid(alpha=0.3)
    axes[0, 0].set_title("joint speed (dashed: its bound)")
    axes[0, 1].set_title("joint torque (dashed: its bound)")
    axes[0, 0].legend(loc="lower left", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(
        f"{robot.name}: standard cycle {cycle.cycle_time_s:.3f} s at {cycle.payload_kg:g} kg "
        f"(limiting: {cycle.limiting.words().split(',')[0] if cycle.limiting else 'none'})",
        fontsize=10,
    )
    fig.tight_layout()
    return fig


def save_cycle_figure(robot, cycle, path) -> None:
    plt = setup()
    fig = plot_cycle(robot, cycle)
    try:
        save_marked(fig, path, CYCLE_MARK)
    finally:
        plt.close(fig)
