"""Dimensional synthesis: NSGA-II (pymoo) over a task's design variables, every evaluation saved as it finishes.

The search asks pymoo for a generation of designs, evaluates the ones it has
not seen (on the project's executor: local processes or a Dask cluster), saves
each evaluation to an :class:`EvaluationLog` the moment it comes back, and
tells pymoo the results.  pymoo's randomness is seeded and every evaluation is
a pure function of (task, design, step), so a run with the same seed asks for
the same designs: a rerun after a kill replays the saved evaluations and ends
exactly where an uninterrupted run would.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..runs.executor import check_workers, run
from .candidate import OBJECTIVES, Evaluation, evaluate_design, evaluate_template, robot_document, rounded

#: The item of :meth:`Runner.evaluate` that stands for the task's template robot.
TEMPLATE = "template"


def version() -> str:
    """The installed deltasens version (part of every evaluation's key)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("deltasens")
    except PackageNotFoundError:  # pragma: no cover - run from a source tree
        return "unknown"


class EvaluationLog:
    """Evaluations on disk, one JSON line each, keyed by design, step, task and version.

    Appended and flushed to disk as each evaluation finishes, so a killed run
    loses at most the evaluations under way; a torn last line (a kill during
    the write) is ignored when read.  Plain JSON: no pickle.
    """

    def __init__(self, path, task):
        self.path = Path(path)
        self._identity = json.dumps({"task": task.evaluation_identity(), "version": version()}, sort_keys=True)
        self.saved: dict[str, Evaluation] = {}
        if self.path.exists():
            for line in self.path.read_text().splitlines():
                try:
                    doc = json.loads(line)
                    self.saved[doc["key"]] = Evaluation.from_dict(doc["evaluation"])
                except (ValueError, KeyError, TypeError):
                    continue  # a line torn by a kill, or not ours: evaluated again

    def key(self, design, step_mm) -> str:
        text = json.dumps({"design": list(design), "step_mm": step_mm, "of": self._identity}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()

    def put(self, key: str, ev: Evaluation) -> None:
        """Append one evaluation and make it durable before returning."""
        line = json.dumps({"key": key, "evaluation": ev.to_dict()}, sort_keys=True, allow_nan=False)
        try:
            with open(self.path, "a") as f:
                f.write(line + "\n")
                f.flush()
                os.fsync(f.fileno())
        except OSError as exc:  # a full disk: say which file (write() does not)
            raise OSError(exc.errno, exc.strerror or str(exc), str(self.path)) from None
        self.saved[key] = ev


@dataclass
class Runner:
    """Where evaluations run, and the log they are saved to."""

    task: object
    log: EvaluationLog | None = None
    workers: int | None = None
    client: object = None
    pool: object = None
    quiet: bool = True
    new: int = 0  # evaluations computed (not replayed) by this run

    def __post_init__(self):
        self._memory: dict[str, Evaluation] = self.log.saved if self.log is not None else {}

    def evaluate(self, items, step_mm: float, costs=None) -> list[Evaluation]:
        """Evaluations of ``items`` (design vectors, or TEMPLATE) at ``step_mm``, in order.

        Saved ones are replayed; the rest are computed once each, on the
        executor, and saved as each one comes back.  ``costs``: see :meth:`evaluate_at`.
        """
        return self.evaluate_at([(d, step_mm) for d in items], costs)

    def evaluate_at(self, pairs, costs=None) -> list[Evaluation]:
        """Evaluations of ``(item, step_mm)`` pairs, in order: :meth:`evaluate` with a step per item (one batch
        on the executor for steps that differ, such as the template's at both steps beside the front's).

        ``costs``: a number per pair, how long its evaluation is expected to take (any unit): the work is handed
        out the longest first, so that the batch does not end on one long evaluation while the other workers
        wait (the results are in the pairs' order either way).
        """
        if costs is not None and (
            len(costs) != len(pairs)
            or not all(isinstance(c, (int, float)) and not isinstance(c, bool) and c == c for c in costs)
        ):
            raise ParameterError("costs", f"expected one number per pair ({len(pairs)}), got {costs!r}")
        pairs = [
            (TEMPLATE if isinstance(d, str) and d == TEMPLATE else rounded(self.task, d), step) for d, step in pairs
        ]
        keys = [self.log.key(d, step) if self.log else repr((d, step)) for d, step in pairs]
        todo, seen = [], set()
        for k, pair in zip(keys, pairs):
            if k not in self._memory and k not in seen:
                seen.add(k)
                todo.append((k, pair))
        if costs is not None:
            cost = dict(zip(keys, costs))
            todo.sort(key=lambda t: -cost[t[0]])  # stable: equal costs keep the pairs' order

        def sink(i, ev):
            if self.log is not None:
                self.log.put(todo[i][0], ev)
            self._memory[todo[i][0]] = ev

        run(
            functools.partial(_evaluate_pair, self.task),
            [pair for _, pair in todo],
            sink,
            workers=self.workers,
            client=self.client,
            pool=self.pool,
            quiet=self.quiet,
            label="designs",
            unit="design",
        )
        self.new += len(todo)
        return [self._memory[k] for k in keys]


def reach_cubed(task, design) -> float:
    """How long a design's evaluation is expected to take, before it is made, for :meth:`Runner.evaluate_at`'s
    order: the cube of its reach (upper arm plus forearm [mm]), which its box and usable set grow with (the
    example's evaluation times follow it with a correlation of 0.6)."""
    geometry = robot_document(task, design)["geometry"]
    return float(geometry.get("upper_arm_mm", 0.0) + geometry.get("forearm_mm", 0.0)) ** 3


def expected_cost(ev: Evaluation) -> float:
    """How long evaluating the design of ``ev`` again at a finer step is expected to take, for
    :meth:`Runner.evaluate_at`'s order: the volume of its grown cylinder [L] (each of its points is checked at
    every rotation: most of an evaluation's work), 0 without one."""
    volume = (ev.cylinder or {}).get("volume_l")
    return float(volume) if isinstance(volume, (int, float)) and volume == volume else 0.0


def _evaluate_pair(task, pair) -> Evaluation:
    item, step_mm = pair
    return _evaluate_item(task, step_mm, item)


def _evaluate_item(task, step_mm, item) -> Evaluation:
    return evaluate_template(task, step_mm) if isinstance(item, str) else evaluate_design(task, item, step_mm)


#: What pymoo sees for an error beyond the linear model [mm] (1 km: worse than any a robot has).
BEYOND_LINEAR_MM = 1e6


def objective_matrix(task, evaluations) -> tuple[np.ndarray, np.ndarray]:
    """pymoo's F (n, objectives; all minimised) and G (n, 1; <= 0 feasible) of evaluations.

    An infeasible design's objectives are 0 (pymoo ranks it by its violation
    alone); a feasible one has violation 0.  An error beyond the linear model
    (inf) is BEYOND_LINEAR_MM: worse than any real one, finite for pymoo's
    crowding distances.
    """
    F = np.zeros((len(evaluations), len(task.objectives)))
    G = np.zeros((len(evaluations), 1))
    for i, ev in enumerate(evaluations):
        if ev.feasible:
            values = {n: min(v, BEYOND_LINEAR_MM) for n, v in ev.values.items()}
            F[i] = [-values[n] if s == "max" else values[n] for n, s in task.objectives]
        else:
            G[i, 0] = ev.violation
    return F, G


def non_dominated(F: np.ndarray) -> np.ndarray:
    """Indices of the rows of F (minimised) that no other row dominates."""
    if len(F) == 0:
        return np.zeros(0, dtype=int)
    worse_eq = (F[:, None, :] >= F[None, :, :]).all(-1)
    strictly = (F[:, None, :] > F[None, :, :]).any(-1)
    dominated = (worse_eq & strictly).any(axis=1)
    return np.flatnonzero(~dominated)


@dataclass
class SearchResult:
    """A finished search.

    Attributes
    ----------
    history : [(generation, Evaluation)], every evaluation pymoo asked for, in order (generation 1 first)
    front : the feasible, non-dominated, distinct designs of the last population, as Evaluations
    """

    history: list
    front: list


def search(task, seed: int, runner: Runner, progress: Callable[[str], None] | None = None) -> SearchResult:
    """NSGA-II over the task's variables; see the module docstring."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    check_search(runner.workers, seed)
    problem = Problem(
        n_var=len(task.vary),
        n_obj=len(task.objectives),
        n_ieq_constr=1,
        xl=np.array(task.lower),
        xu=np.array(task.upper),
    )
    algorithm = NSGA2(pop_size=task.population)
    algorithm.setup(problem, termination=("n_gen", task.generations), seed=seed, verbose=False)
    history = []
    generation = 0
    while algorithm.has_next():
        generation += 1
        pop = algorithm.ask()
        X = pop.get("X")
        evs = runner.evaluate(X, task.step_mm, [reach_cubed(task, x) for x in X])
        pop.set("X", np.array([ev.design for ev in evs], dtype=float))  # what was evaluated: the rounded design
        F, G = objective_matrix(task, evs)
        Evaluator().eval(StaticProblem(problem, F=F, G=G), pop)
        algorithm.tell(infills=pop)
        history += [(generation, ev) for ev in evs]
        if progress is not None:
            progress(_progress_line(task, generation, history, runner.new))
    survivors = algorithm.pop.get("X")
    last = runner.evaluate(survivors, task.step_mm)  # all saved: replayed
    feasible = {}
    for ev in last:
        if ev.feasible:
            feasible.setdefault(ev.design, ev)
    evs = list(feasible.values())
    F, _ = objective_matrix(task, evs)
    front = [evs[i] for i in non_dominated(F)]
    front.sort(key=lambda ev: ev.design)
    return SearchResult(history, front)


def _progress_line(task, generation, history, new) -> str:
    feasible = [ev for _, ev in history if ev.feasible]
    best = []
    for name, sense in task.objectives:
        vals = [ev.values[name] for ev in feasible]
        if vals:
            v = max(vals) if sense == "max" else min(vals)
            best.append(f"{name} {v:.4g} {OBJECTIVES[name].unit}")
    tail = "best so far: " + ", ".join(best) if best else "no feasible design yet"
    return (
        f"generation {generation}/{task.generations}: {len(history)} evaluations ({new} computed, "
        f"{len(history) - new} replayed or repeated), {len(feasible)} feasible; {tail}"
    )


def rank_front(task, coarse: list, fine: list) -> list[int]:
    """The order of the front's designs by their fine-grid values: feasible first, then non-dominated
    layers (peeled one after another), then the first objective, then the design vector."""
    n = len(coarse)
    F, G = objective_matrix(task, fine)
    layer = np.full(n, n, dtype=int)
    left = [i for i in range(n) if G[i, 0] == 0]
    depth = 0
    while left:
        top = [left[j] for j in non_dominated(F[left])]
        layer[top] = depth
        left = [i for i in left if i not in top]
        depth += 1
    first = F[:, 0] if F.shape[1] else np.zeros(n)
    return sorted(range(n), key=lambda i: (bool(G[i, 0] > 0), layer[i], first[i], coarse[i].design))


#: A design variable within this share of its range from an end presses against that end.
AT_BOUND = 0.02


def at_bounds(task, design) -> dict:
    """{variable: "lower" | "upper"} for the variables of ``design`` within AT_BOUND of their range's ends: the
    front presses against the range there, and a wider one may hold better designs."""
    out = {}
    for (name, lo, hi), v in zip(task.vary, design):
        if v <= lo + AT_BOUND * (hi - lo):
            out[name] = "lower"
        elif v >= hi - AT_BOUND * (hi - lo):
            out[name] = "upper"
    return out


def check_search(workers, seed) -> None:
    """The executor's and the seed's values (before any work)."""
    check_workers(workers)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ParameterError("seed", f"expected a whole number in [0, 2^32), got {seed!r}")
