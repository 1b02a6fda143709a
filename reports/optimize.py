"""``deltasens optimize``: a synthesis run into its folder: the front, its robot files, the history, a report.

The search is :func:`workspace.design.synthesis.search`; this module re-checks the
front on a grid twice as fine, ranks it, measures the template beside it and
writes every output through an :class:`~workspace.runs.folder.OutputFolder`.
"""

from __future__ import annotations

import math
import sys

from workspace.csv_text import csv_text, number
from workspace.design.candidate import robot_document, template_design
from workspace.design.synthesis import (
    TEMPLATE,
    EvaluationLog,
    Runner,
    at_bounds,
    check_search,
    expected_cost,
    objective_matrix,
    rank_front,
    search,
)
from workspace.json_text import json_text
from workspace.robots.robot_file import to_toml
from workspace.runs.executor import connected, local_pool
from workspace.runs.folder import OutputFolder, write_file

#: The evaluations of a folder's runs, kept after the run (a rerun or another seed replays them).
LOG = ".deltasens-evaluations.jsonl"
FIXED = ["front.csv", "history.csv", "summary.json", "front.png", "front.svg", "report.md", "report.html"]
#: The names of FIXED that the report writes (the rest are written here).
REPORT_FILES = ("front.png", "front.svg", "report.md", "report.html")


def _num(v) -> str:
    """A float as the shortest text that reads back to it (CSV files: exact, and byte-stable); NaN empty."""
    return number(v)


def check_call(task, robot_file: str, step: float) -> str:
    """The Python call that re-measures a design file at ``step`` (its numbers: front.csv's): the fit of
    the task cylinder when the task has one, else the grown cylinder's search.

    The command line passes its own ``check`` to :func:`run_optimization`,
    which says the same as a ``deltasens usable`` command.
    """
    args = [f"Robot.from_toml({robot_file!r})"]
    if task.cylinder is not None:
        args.append(f"TaskCylinder(**{task.cylinder.to_dict()!r})")
    args += [f"alpha_deg={list(task.alpha_deg)}", f"step={float(step)!r}"]
    names = ["max_position_error_mm", "max_orientation_error_deg"]
    if task.cylinder is None:
        names += ["min_diameter_mm", "min_height_mm"]
    for name in names:
        if getattr(task, name) is not None:
            args.append(f"{name}={float(getattr(task, name))!r}")
    if task.cylinder is None and task.anchor == "belt":
        args.append('anchor="belt"')
    what = "workspace.usable_cylinder" if task.cylinder is None else "workspace.design.fit.fit_cylinder"
    return f"{what}({', '.join(args)})"


def run_optimization(
    task, out, seed: int = 1, workers=None, scheduler=None, quiet: bool = False, check=check_call
) -> dict:
    """Search, re-check, rank and write the outputs of ``task`` into the folder ``out``; returns the summary.

    Parameters
    ----------
    task : workspace.design.task_file.Task
    out : output folder (the rules of :class:`~workspace.runs.folder.OutputFolder`)
    seed : pymoo's seed (the same seed gives the same files, bytes included)
    workers, scheduler : local processes, or a Dask scheduler's address
    quiet : no progress on stderr
    check : (task, robot file, step) -> the words that re-measure a design (see :func:`check_call`)
    """
    check_search(workers, seed)
    with connected(scheduler) as client:
        return _run(task, out, seed, workers, client, quiet, check)


def _run(task, out, seed, workers, client, quiet, check) -> dict:

    def progress(text):
        if not quiet:
            print(f"deltasens: {text}", file=sys.stderr, flush=True)

    with OutputFolder(out, "optimize", identity=task.evaluation_identity()) as folder:
        # the designs and their drawings are numbered by rank: no file of the user's may stand among them
        folder.refuse_overwriting(FIXED, folders=("designs", "figures"))
        folder.say_followed(quiet)
        log = EvaluationLog(folder.path / LOG, task)
        if log.saved:
            progress(f"resuming: {len(log.saved)} evaluations were saved by an earlier run; replaying them")
        fine_step = task.step_mm / 2
        with local_pool(workers, client) as pool:
            runner = Runner(task, log, workers, client, pool, quiet)
            result = search(task, seed, runner, progress)
            progress(f"re-checking the {len(result.front)} designs of the front and the template at {fine_step:g} mm")
            # one batch: the front and the template at the finer step, and the template at the search's
            pairs = [(TEMPLATE, task.step_mm)] + [(ev.design, fine_step) for ev in result.front]
            # the longest first: the template at the finer step (its size unknown), then the largest cylinders
            costs = [0.0] + [expected_cost(ev) for ev in result.front] + [math.inf]
            t_coarse, *fine = runner.evaluate_at(pairs + [(TEMPLATE, fine_step)], costs)
            # the workers stay for the report: they draw the best designs while this process draws the front
            return _write(folder, task, seed, result, t_coarse, fine, fine_step, check, (workers, client, pool))


def _write(folder, task, seed, result, t_coarse, fine, fine_step, check, executor) -> dict:
    """Rank the re-checked front and write every output into the folder (``executor``: workers, client and
    pool, where the report's drawings are made)."""
    t_fine = fine.pop()
    order = rank_front(task, result.front, fine)
    front = [(k + 1, result.front[i], fine[i]) for k, i in enumerate(order)]
    summary = _summary(task, seed, result.history, front, (t_coarse, t_fine), fine_step)
    summary["check"] = check(task, "designs/RANK.toml", task.step_mm)
    stage = folder.staging()
    names = [n for n in FIXED if n not in REPORT_FILES]
    (stage / "designs").mkdir()
    for rank, c, _ in front:
        header = (
            f"Design {rank} of the front of a deltasens synthesis (seed {seed}).\n"
            f"Check it: {check(task, f'designs/{rank}.toml', task.step_mm)}"
        )
        doc = robot_document(task, c.design)
        doc["name"] = f"design-{rank}"
        write_file(stage / "designs" / f"{rank}.toml", to_toml(doc, header))
        names.append(f"designs/{rank}.toml")
    write_file(stage / "front.csv", _front_csv(task, front, fine_step))
    write_file(stage / "history.csv", _history_csv(task, result.history))
    write_file(stage / "summary.json", json_text(summary, indent=1, sort_keys=True) + "\n")
    from .synthesis_report import write_report

    names += write_report(stage, task, summary, result.history, front, (t_coarse, t_fine), fine_step, executor)
    folder.install(stage, names)
    return summary


def _front_csv(task, front, fine_step) -> str:
    steps = (task.step_mm, fine_step)
    header = ["rank", *task.names]
    header += [f"feasible@{s:g}mm" for s in steps]
    header += [f"{name}@{s:g}mm" for name in task.reported() for s in steps]
    header += [f"reason@{s:g}mm" for s in steps]
    rows = []
    for rank, c, f in front:
        row = [rank, *(_num(v) for v in c.design), int(c.feasible), int(f.feasible)]
        row += [_num(ev.values[name]) for name in task.reported() for ev in (c, f)]
        rows.append(row + [c.reason, f.reason])
    return csv_text(header, rows)


def _history_csv(task, history) -> str:
    header = ["evaluation", "generation", *task.names, "feasible", "violation", *task.reported(), "reason"]
    rows = [
        [k + 1, gen, *(_num(v) for v in ev.design), int(ev.feasible), _num(ev.violation)]
        + [_num(ev.values[n]) for n in task.reported()]
        + [ev.reason]
        for k, (gen, ev) in enumerate(history)
    ]
    return csv_text(header, rows)


def _values(ev) -> dict:
    """What summary.json keeps of an evaluation (its JSON form, NaN as None)."""
    doc = ev.to_dict()
    return {k: doc[k] for k in ("feasible", "reason", "values", "cylinder", "fit")}


def dominates(task, a, b) -> bool:
    """Whether evaluation ``a`` is at least as good as ``b`` in every objective and better in one
    (a feasible design dominates an infeasible one; an infeasible one dominates nothing)."""
    if not a.feasible:
        return False
    if not b.feasible:
        return True
    F, _ = objective_matrix(task, [a, b])  # every objective as minimised
    return bool((F[0] <= F[1]).all() and (F[0] < F[1]).any())


def _summary(task, seed, history, front, template, fine_step) -> dict:
    t_coarse, t_fine = template
    best = {}
    for name, sense in task.objectives:
        ok = [(rank, f.values[name]) for rank, _, f in front if f.feasible]
        if ok:
            best[name] = (max if sense == "max" else min)(ok, key=lambda rv: rv[1])[0]
    distinct = {ev.design for _, ev in history}
    return {
        "task": task.to_dict(),
        "seed": seed,
        "steps_mm": [task.step_mm, fine_step],
        "evaluations": len(history),
        "distinct_designs": len(distinct),
        "feasible_designs": len({ev.design for _, ev in history if ev.feasible}),
        "front": [
            {
                "rank": rank,
                "design": dict(zip(task.names, c.design)),
                "file": f"designs/{rank}.toml",
                "at_bounds": at_bounds(task, c.design),
                "search": _values(c),
                "fine": _values(f),
            }
            for rank, c, f in front
        ],
        "best": best,
        "template": {
            "design": dict(zip(task.names, template_design(task))),
            "search": _values(t_coarse),
            "fine": _values(t_fine),
            "dominated_by": [rank for rank, _, f in front if dominates(task, f, t_fine)],
        },
    }
