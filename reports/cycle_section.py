"""Section 11 of the report: the standard pick-and-place cycle (docs/model.md, section 19).

The datasheets' first number: the 25 / 305 / 25 mm cycle's time at 0.1 kg, time-optimal under the drives'
speed and torque bounds, with what limits it; the same at other payloads; each joint's speed and torque along
it; and a map of the cycle time over the belt (where the robot is fastest), computed on the report's workers
while the rest of the report is.
"""

from __future__ import annotations

import numpy as np

from workspace.motion.cycle import CycleError
from workspace.motion.cycle_map import belt_positions, cycle_row, fill, map_jobs
from workspace.motion.pick_place import DEFAULT_PAYLOAD_KG, standard_cycle

from .background import in_background
from .cycle import CHECKED, plot_cycle
from .figures import save
from .style import setup

#: The payloads of the section's table [kg].
PAYLOADS_KG = (0.0, DEFAULT_PAYLOAD_KG, 1.0, 3.0)
#: The map's positions along each axis (a 10 x 10 map of whole cycles).
MAP_COUNT = 10


class CycleMapJob:
    """The map of cycle times, started on the report's workers (:meth:`get` waits for it)."""

    def __init__(self, study):
        self.cmap, self._pending = None, None
        if study.robot.redundant:
            return
        xs, ys = belt_positions(study.robot, MAP_COUNT)
        jobs, self.cmap = map_jobs(study.robot, xs, ys)
        self._pending = in_background(study, cycle_row, jobs, lambda i, row: fill(self.cmap, i, row))

    def get(self):
        if self._pending is not None:
            self._pending.wait()
        return self.cmap


def _map_figure(robot, cmap):
    plt = setup()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    t = np.ma.masked_invalid(cmap.cycle_time_s)
    if t.count():
        hi = np.nanpercentile(cmap.cycle_time_s, 95)
        im = ax.pcolormesh(cmap.x_mm, cmap.y_mm, t, shading="nearest", cmap="viridis_r", vmax=hi)
        fig.colorbar(im, ax=ax, label="cycle time [s] (lower is faster)", extend="max")
        i, j = np.unravel_index(np.nanargmin(cmap.cycle_time_s), t.shape)
        ax.plot(cmap.x_mm[j], cmap.y_mm[i], "w*", ms=12, mec="k", label=f"fastest: {cmap.cycle_time_s[i, j]:.3f} s")
        ax.legend(loc="upper right", fontsize=8)
    if robot.conveyor.enabled:
        for edge in (-1, 1):
            ax.axhline(robot.conveyor.y_center + edge * robot.conveyor.half_width, color="k", lw=0.8, ls="--")
    ax.set_xlabel("x of the way's middle [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"standard cycle at {cmap.payload_kg:g} kg over the belt (blank: no cycle there)", fontsize=9)
    ax.set_aspect("equal")
    fig.tight_layout()
    return fig


def section_cycle(doc, study, job: CycleMapJob) -> dict:
    """The section into ``doc`` (its figures into ``study.root/figures``); returns what summary.json keeps."""
    robot = study.robot
    doc.h2("11. The standard pick-and-place cycle")
    if robot.redundant:
        doc.p(
            f"Not computed: a redundant robot ({robot.m} actuators for {len(robot.dofs)} coordinates) has no unique "
            "torques (its actuators can load each other), and the cycle's time depends on how they share them."
        )
        job.get()
        return {"computed": False, "why": "redundant actuation: the torques are not unique"}
    turn = "turning the tool 90 deg on each way" if robot.turns else "without turning (a delta3 has no fourth axis)"
    try:
        cyc = standard_cycle(robot)
    except CycleError as exc:
        doc.p(f"No standard cycle at the robot's axis over the belt: {exc.detail}.")
        job.get()
        return {"computed": False, "why": exc.detail}
    rows, table = [], []
    for payload in PAYLOADS_KG:
        try:
            c = cyc if payload == DEFAULT_PAYLOAD_KG else standard_cycle(robot, payload_kg=payload)
            words = c.limiting.words().split(" (")[0] if c.limiting else "-"
            rows.append([f"{payload:g}", f"{c.cycle_time_s:.3f}", f"{c.speed_only_s:.3f}", words])
            table.append({"payload_kg": payload, "cycle_time_s": c.cycle_time_s, "limiting": words})
        except CycleError as exc:
            rows.append([f"{payload:g}", "-", "-", exc.detail])
            table.append({"payload_kg": payload, "cycle_time_s": None, "limiting": exc.detail})
    doc.p(
        f"The datasheets' cycle: from a pick point up 25 mm, 305 mm along x, down 25 mm and back, {turn}, the "
        f"corners rounded by {cyc.blend_mm:g} mm arcs, centred on the robot's axis over the belt with the tool tip "
        f"on the belt (z = {cyc.pick_mm[2]:g} mm). Run as fast as the drives allow (toppra, under each joint's "
        f"{cyc.max_speed_deg_s[0]:g} deg/s and {cyc.max_torque_Nm[0]:g} N m; the torques from the inverse "
        f"dynamics with the robot's masses): {cyc.cycle_time_s:.3f} s at {cyc.payload_kg:g} kg, limited by "
        f"{cyc.limiting.words() if cyc.limiting else 'no bound'}. The joints' speed bounds alone would allow "
        f"{cyc.speed_only_s:.3f} s. {CHECKED[0].upper() + CHECKED[1:]}. The masses and drives are the robot "
        "file's, and where section 10 lists them as assumed, the cycle time is only as good as they are; "
        "`deltasens cycle` gives the whole time profile as JSON."
    )
    doc.table(["payload [kg]", "cycle time [s]", "speed bounds alone [s]", "limiting"], rows)
    fig = plot_cycle(robot, cyc)
    save(fig, study.root, "cycle_joints")
    doc.figure(
        "cycle_joints", f"Each joint's speed and torque along the cycle at {cyc.payload_kg:g} kg, against its bounds."
    )
    cmap = job.get()
    ok = np.isfinite(cmap.cycle_time_s)
    out = {
        "computed": True,
        "cycle_time_s": cyc.cycle_time_s,
        "payload_kg": cyc.payload_kg,
        "limiting": cyc.limiting.words() if cyc.limiting else None,
        "speed_only_s": cyc.speed_only_s,
        "payloads": table,
        "map": {"positions": int(ok.size), "with_a_cycle": int(ok.sum())},
    }
    if ok.any():
        i, j = np.unravel_index(np.nanargmin(cmap.cycle_time_s), ok.shape)
        k, m = np.unravel_index(np.nanargmax(cmap.cycle_time_s), ok.shape)
        fastest = (float(cmap.x_mm[j]), float(cmap.y_mm[i]))
        out["map"].update(
            fastest_s=float(cmap.cycle_time_s[i, j]), fastest_at_mm=list(fastest),
            slowest_s=float(cmap.cycle_time_s[k, m]), slowest_at_mm=[float(cmap.x_mm[m]), float(cmap.y_mm[k])],
        )  # fmt: skip
        doc.p(
            f"Over the belt ({ok.size} centres of the way, {int(ok.sum())} with a cycle; the others leave the "
            f"workspace): fastest {cmap.cycle_time_s[i, j]:.3f} s at x = {fastest[0]:.0f}, y = {fastest[1]:.0f} mm, "
            f"slowest {cmap.cycle_time_s[k, m]:.3f} s at x = {cmap.x_mm[m]:.0f}, y = {cmap.y_mm[k]:.0f} mm."
        )
    else:
        doc.p(f"None of the map's {ok.size} centres over the belt has a whole cycle inside the workspace.")
    save(_map_figure(robot, cmap), study.root, "cycle_map")
    doc.figure("cycle_map", "The cycle time with the way centred at each point over the belt (blank: no cycle).")
    return out
