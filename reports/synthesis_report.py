"""The report of a synthesis (report.md and a self-contained report.html): task, front, template, best designs."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from workspace.design.candidate import OBJECTIVES, VARIABLES, robot_document
from workspace.design.usable import UsableCylinder
from workspace.robots.robot import Robot
from workspace.runs.executor import run
from workspace.runs.folder import write_file
from workspace.units import from_degrees

from .background import Pending
from .document import Document
from .figures import render_job, write_figure
from .front_figure import plot_front
from .views import draw_robot


def _v(x, digits=4) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def _cylinder_line(ev) -> str:
    """The design's answer in words: its task cylinder's fit, and its grown usable cylinder, if measured."""
    parts = []
    if ev.fit is not None:
        parts.append(_fit_line(ev.fit))
    if ev.cylinder is not None:
        parts.append(UsableCylinder.from_dict(ev.cylinder).datasheet())
    return "; ".join(parts) if parts else f"none ({ev.reason})"


def _fit_line(fit: dict) -> str:
    worst = fit["worst_position_error_mm"]
    words = "fits" if fit["fits"] else f"does not fit ({fit['limiting']})"
    err = "" if worst is None else f", worst position error {worst:.3g} mm"
    size = f"Ø {fit['diameter_mm']:g} x {fit['height_mm']:g} mm"
    return f"task cylinder {size} at z {fit['z_top_mm']:g}-{fit['z_bottom_mm']:g} mm: {words}{err}"


def _pressing(task, summary) -> str:
    """The sentence on the variables the front presses against ("" when none)."""
    ends = {}
    for row in summary["front"]:
        for name, end in row["at_bounds"].items():
            ends.setdefault((name, end), []).append(row["rank"])
    if not ends:
        return ""
    bounds = {name: (lo, hi) for name, lo, hi in task.vary}
    words = []
    for (name, end), ranks in ends.items():
        lo, hi = bounds[name]
        limit = f"{name} >= {lo:g}" if end == "lower" else f"{name} <= {hi:g}"
        words.append(f"{limit} {VARIABLES[name].unit} ({len(ranks)} of {len(summary['front'])} designs)")
    return (
        "The front presses against " + "; ".join(words) + ": within 2% of the range's end, a wider range may hold "
        "better designs (`at_bounds` in `summary.json`). Widen the range where the robot allows it."
    )


def write_report(stage, task, summary, history, front, template, fine_step, executor=(1, None, None)) -> list[str]:
    """Write the front figure, a drawing of each objective's best design and the report into ``stage``.

    ``executor``: (workers, client, pool) of the run; with worker processes (a pool or a cluster) the
    drawings are made there while this process draws the front.  Returns the relative names written.
    """
    names = ["front.png", "front.svg", "report.md", "report.html"]
    (stage / "figures").mkdir(exist_ok=True)
    picks = _picks(task, summary, front)
    drawings = _drawings(stage, picks, (task, history, front, template, fine_step), executor)
    doc = Document(f"Dimensional synthesis: {len(front)} designs on the front")
    _task(doc, task, summary)
    doc.h2("2. The front")
    if not front:
        doc.p(
            "No design met the task: every evaluation was infeasible (see `history.csv`, column `reason`). "
            "Widen the design ranges, relax the accuracy or the cylinder's minimum size, or search longer."
        )
    else:
        doc.figure(
            "front",
            f"Grey: every feasible evaluation on the {task.step_mm:g} mm grid; blue: the front (open: search grid, "
            f"filled: re-checked at {fine_step:g} mm; numbers: ranks); red: the template robot.",
            folder="",
        )
        objectives = [n for n, _ in task.objectives]
        header = ["rank", *task.names, *(f"{n} ({fine_step:g} mm / {task.step_mm:g} mm)" for n in objectives)]
        rows = []
        for rank, c, f in front:
            vals = [f"{_v(f.values[n])} / {_v(c.values[n])}" for n in objectives]
            rows.append([rank, *(f"{v:g}" for v in c.design), *vals])
        doc.table(header, rows)
        doc.p(
            f"Ranked by the values on the {fine_step:g} mm grid: designs still feasible there first, then by "
            "non-dominated layers, then by the first objective. Each is a complete robot file in `designs/`."
        )
        pressing = _pressing(task, summary)
        if pressing:
            doc.p(pressing)
    _template(doc, task, summary, front, template, fine_step)
    names += _best(doc, task, picks)
    drawings.wait()
    doc.h2("5. Check a design")
    doc.p(
        f"`{summary['check']}` measures design RANK again with the same function: its numbers are those of "
        f"`front.csv` at {task.step_mm:g} mm (and at {fine_step:g} mm with that step). "
        "A report of the robot file (`deltasens report`) gives its full study."
    )
    write_file(stage / "report.md", doc.markdown())
    write_file(stage / "report.html", doc.html(stage))
    return names


def _meaning(task, name) -> str:
    """An objective's meaning, for the task's robot (a platform that does not turn has no rotations to go over)."""
    words = OBJECTIVES[name].meaning
    return words if task.turns else words.replace(", every rotation", "")


def _task(doc, task, summary) -> None:
    doc.h2("1. The task")
    acc = task.max_position_error_mm
    rot = task.max_orientation_error_deg
    a = sorted(task.alpha_deg)
    need = [
        f"every rotation from {a[0]:g} to {a[-1]:g} deg at every point (sampled at "
        f"{', '.join(f'{v:g}' for v in a)} deg, verified between the samples at 2 deg or finer)"
        if len(a) > 1
        else f"rotation {a[0]:g} deg at every point"
        if task.turns
        else "a platform that does not turn (a delta3)"
    ]
    need.append(f"tool position error at most {acc:g} mm" if acc else "no bound on the position error")
    if rot:
        need.append(f"rotation error at most {rot:g} deg")
    if task.cylinder is not None:
        c = task.cylinder
        where = (
            "standing on the belt (its bottom at the pick height)"
            if c.anchor == "belt"
            else f"its top at z {c.z_top_mm:g} mm"
        )
        centre = (
            "on the belt's centre line"
            if c.center_mm is None
            else f"centred at ({c.center_mm[0]:g}, {c.center_mm[1]:g}) mm"
        )
        need.append(f"the task cylinder Ø {c.diameter_mm:g} x {c.height_mm:g} mm, {where}, {centre}, at every point")
    if task.min_diameter_mm or task.min_height_mm:
        need.append(
            "a usable cylinder at least "
            + " x ".join(f"{w} {v:g} mm" for w, v in (("Ø", task.min_diameter_mm), ("H", task.min_height_mm)) if v)
        )
    doc.p(
        f"Template robot: `{task.template_name}`; what is not varied stays as it is. The task: {'; '.join(need)}. "
        f"The search: NSGA-II (pymoo), population {task.population}, {task.generations} generations, seed "
        f"{summary['seed']}, on a {task.step_mm:g} mm grid: {summary['evaluations']} evaluations of "
        f"{summary['distinct_designs']} distinct designs, {summary['feasible_designs']} of them feasible."
    )
    doc.table(
        ["variable", "min", "max", "resolution"],
        [[n, f"{lo:g}", f"{hi:g}", f"{10.0 ** -VARIABLES[n].digits:g} {VARIABLES[n].unit}"] for n, lo, hi in task.vary],
    )
    doc.table(
        ["objective", "sense", "meaning"],
        [[n, f"{s}imise", f"{_meaning(task, n)} [{OBJECTIVES[n].unit}]"] for n, s in task.objectives],
    )


def _template(doc, task, summary, front, template, fine_step) -> None:
    doc.h2("3. The template beside the front")
    t_coarse, t_fine = template
    by = summary["template"]["dominated_by"]
    design = ", ".join(f"{k} = {v:g}" for k, v in summary["template"]["design"].items())
    if not t_fine.feasible:
        verdict = f"it does not meet the task at {fine_step:g} mm ({t_fine.reason}), so every feasible design beats it"
    elif by:
        more = " ..." if len(by) > 12 else ""
        verdict = f"designs {', '.join(map(str, by[:12]))}{more} dominate it ({len(by)} of {len(summary['front'])})"
    else:
        verdict = "no design of the front dominates it"
    doc.p(f"The template ({design}), measured by the same function: {verdict}.")
    rows = []
    for name, _ in task.objectives:
        best = summary["best"].get(name)
        bv = next((f.values[name] for r, _, f in front if r == best), None)
        rows.append([name, _v(t_fine.values[name]), _v(t_coarse.values[name]), _v(bv), best or "-"])
    doc.table(
        ["objective", f"template ({fine_step:g} mm)", f"template ({task.step_mm:g} mm)", "best of the front", "rank"],
        rows,
    )
    doc.p(f"Template: {_cylinder_line(t_fine)}.")


class _Pick(NamedTuple):
    """An objective's best design: its rank, the objectives it is best in, its evaluations and what to draw."""

    rank: int
    objectives: list
    search: object  # the evaluation on the search's grid
    fine: object  # on the finer grid
    what: str  # "task cylinder" or "usable cylinder": what it is drawn in
    drawing: tuple  # the argument of _design_figure


def _picks(task, summary, front) -> list[_Pick]:
    """The best design of each objective (on the finer grid), each once, with the objectives it is best in."""
    by_rank = {rank: (c, f) for rank, c, f in front}
    objectives = {}
    for name, rank in summary["best"].items():
        objectives.setdefault(rank, []).append(name)
    picks = []
    for rank, names in objectives.items():
        c, f = by_rank[rank]
        # the task cylinder where there is one (what the design is for), else the grown usable cylinder
        shape = f.fit if f.fit is not None else UsableCylinder.from_dict(f.cylinder).to_dict()
        what = "task cylinder" if f.fit is not None else "usable cylinder"
        z = (shape["z_top_mm"] + shape["z_bottom_mm"]) / 2
        pose = [*shape["center_mm"], z, float(from_degrees(task.alpha_deg[0]))]
        drawing = (robot_document(task, c.design), pose, shape, f"design {rank} at the centre of its {what}")
        picks.append(_Pick(rank, names, c, f, what, drawing))
    return picks


def _design_figure(drawing):
    """The figure of a design at the centre of its cylinder (``drawing`` of a :class:`_Pick`): a module-level
    function, so that a worker process can draw it."""
    document, pose, shape, title = drawing
    ax = draw_robot(Robot.from_dict(document), np.array(pose))
    ax.set_title(title, fontsize=9)
    _draw_cylinder(ax, shape)
    return ax.figure


def _front_figure(arguments):
    """:func:`plot_front` of ``arguments`` (a module-level function, so that a worker process can draw it)."""
    return plot_front(*arguments)


def _drawings(stage, picks, front_arguments, executor) -> Pending:
    """The front (``stage/front.*``, beside front.csv) and the picks' figures (``stage/figures``), drawn on the
    run's workers in the background when it has processes of its own (else here, now): this process writes
    the report meanwhile, and the front, the largest figure, is no longer drawn after the rest."""
    workers, client, pool = executor
    jobs = [(_front_figure, front_arguments)] + [(_design_figure, p.drawing) for p in picks]

    def work():
        def sink(i, images):
            if i == 0:
                write_figure(images, stage, "front", folder="")
            else:
                write_figure(images, stage, f"design-{picks[i - 1].rank}")

        # elsewhere: matplotlib is not thread-safe, and this thread is not the report's
        run(render_job, jobs, sink, workers=workers, client=client, quiet=True, label="figures", pool=pool,
            elsewhere=True)  # fmt: skip

    return Pending(work, background=pool is not None or client is not None)


def _best(doc, task, picks) -> list[str]:
    doc.h2("4. The best design for each objective")
    names = []
    if not picks:
        doc.p("No design of the front stayed feasible on the finer grid.")
    for p in picks:
        design = ", ".join(f"{n} = {v:g}" for n, v in zip(task.names, p.search.design))
        doc.p(
            f"Design {p.rank} (`designs/{p.rank}.toml`), best in {', '.join(p.objectives)}: {design}. "
            f"{_cylinder_line(p.fine)}."
        )
        names += [f"figures/design-{p.rank}.png", f"figures/design-{p.rank}.svg"]
        doc.figure(f"design-{p.rank}", f"Design {p.rank} at the centre of its {p.what} (red).")
    return names


def _draw_cylinder(ax, shape: dict) -> None:
    """A cylinder (``diameter_mm``, ``center_mm``, ``z_top_mm``, ``z_bottom_mm`` of a dict) in red."""
    t = np.linspace(0, 2 * np.pi, 60)
    r = shape["diameter_mm"] / 2
    x, y = shape["center_mm"][0] + r * np.cos(t), shape["center_mm"][1] + r * np.sin(t)
    top, bottom = shape["z_top_mm"], shape["z_bottom_mm"]
    for z in (top, bottom):
        ax.plot(x, y, np.full_like(t, z), color="r", lw=1)
    for k in range(0, 60, 15):
        ax.plot([x[k]] * 2, [y[k]] * 2, [top, bottom], color="r", lw=1)
