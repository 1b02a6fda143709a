"""The synthesis's speed against an older main, in one run: the example task end to end, and its evaluations.

Run by hand:  .venv/bin/python bench/bench_synthesis.py --base /path/to/worktree [--dask]

``--base`` is a git worktree of the main to compare with (the belt issue was filed against b3ae3ec:
``git worktree add /tmp/base b3ae3ec``).  What the issue asks:

- ``deltasens optimize examples/task.toml`` (16 x 8 designs on the 40 mm grid, 4 rotations, the front re-checked
  at 20 mm) as a new process on each side, run by the side's own ``deltasens`` script (its pyproject's entry
  point: what a user runs), its own example file each, twice after a warm-up (numba's cache), the two sides in
  turn; the fastest run of each is kept, and the ratio printed (target: 4x faster than
  b3ae3ec; this main verifies every design's rotation range between the samples, which the older one did not);
- the evaluations per second per core of this main (the example's designs, one process), the speed-up of
  2 local workers over 1, and a 10,000-evaluation study's wall time on this machine;
- with ``--dask``: the same designs on a local Dask cluster of 1 and of 2 workers (one thread each), and the
  study's time on N workers from that measured scaling;
- 1 and 2 workers (local, and Dask) are measured in turn, three rounds, the fastest of each kept; with
  ``--evaluations-only`` only these (after one run of this main, for its designs).
"""

import argparse
import contextlib
import csv
import functools
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def entry_point(tree: Path) -> str:
    """The Python code that runs the tree's installed ``deltasens`` script (its pyproject's entry point: what
    pip's script calls), so that each side is timed as a user runs it."""
    module, _, function = tomllib.loads((tree / "pyproject.toml").read_text())["project"]["scripts"][
        "deltasens"
    ].partition(":")
    return f"import sys\nfrom {module} import {function}\nsys.exit({function}())"


def optimize_wall(tree: Path) -> float:
    """Wall time [s] of ``deltasens optimize examples/task.toml`` of the tree ``tree``, in a fresh folder."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-c", entry_point(tree), "optimize", str(tree / "examples" / "task.toml")]
            + ["--out", f"{tmp}/out", "--quiet", "--workers", "2"],
            cwd=tmp,
            env=env,
            capture_output=True,
        )
        wall = time.perf_counter() - t
        if done.returncode:
            raise SystemExit(f"{tree}: optimize failed:\n{done.stderr.decode()[-2000:]}")
        if tree == ROOT:
            with open(Path(tmp) / "out" / "history.csv") as f:
                rows = list(csv.DictReader(f))
            optimize_wall.designs = rows
    return wall


def _designs(task, rows):
    return [tuple(float(r[n]) for n in task.names) for r in rows]


def where_the_time_goes(task, designs, step_mm) -> None:
    """Each evaluation's poses (first-order screens, and those checked by forward kinematics too), what they cost
    at the pose rate of a large batch (the kernels' floor), and what the rest costs (the search's own work)."""
    import numpy as np

    import workspace.design.seeded as seeded
    from workspace.design.candidate import evaluate_design
    from workspace.filters.evaluate import evaluate_poses

    counts = {"first": 0, "fk": 0}

    def counted(robot, poses, **kw):
        counts["first" if kw.get("nonlinear") == "none" else "fk"] += len(poses)
        return evaluate_poses(robot, poses, **kw)

    seeded.evaluate_poses = counted
    try:
        t = time.perf_counter()
        for d in designs:
            evaluate_design(task, d, step_mm)
        per = (time.perf_counter() - t) / len(designs)
    finally:
        seeded.evaluate_poses = evaluate_poses
    from workspace.design.candidate import robot_document
    from workspace.robots.robot import Robot

    robot = Robot.from_dict(robot_document(task, designs[0]))
    rng = np.random.default_rng(0)
    P = np.column_stack([rng.uniform(-200, 200, 20000), rng.uniform(-200, 200, 20000), rng.uniform(650, 850, 20000)])
    P = np.column_stack([P, rng.uniform(0, np.pi / 2, 20000)])
    rate = {}
    for kind, nl in (("first", "none"), ("fk", (None, None))):
        evaluate_poses(robot, P[:100], nonlinear=nl, capability=False)
        t = time.perf_counter()
        evaluate_poses(robot, P, nonlinear=nl, capability=False)
        rate[kind] = (time.perf_counter() - t) / len(P)
    n = {k: v / len(designs) for k, v in counts.items()}
    floor = n["first"] * rate["first"] + n["fk"] * rate["fk"]
    print(
        f"  where the time goes: {per * 1e3:.0f} ms an evaluation; {n['first']:.0f} poses screened to first order "
        f"({rate['first'] * 1e6:.1f} us each in a large batch) and {n['fk']:.0f} checked by forward kinematics "
        f"({rate['fk'] * 1e6:.1f} us each): {floor * 1e3:.0f} ms of kernels, {(per - floor) * 1e3:.0f} ms the search's "
        f"own (at {step_mm:g} mm)"
    )


def evaluations(rows, dask: bool) -> None:
    from workspace.design.candidate import evaluate_design
    from workspace.design.synthesis import Runner
    from workspace.design.task_file import load_task
    from workspace.runs.executor import local_pool

    task = load_task(ROOT / "examples" / "task.toml")
    designs = _designs(task, rows)
    evaluate_design(task, designs[0])  # numba's cache, imports
    t = time.perf_counter()
    for d in designs:
        evaluate_design(task, d)
    one = (time.perf_counter() - t) / len(designs)
    print(f"  one process: {one * 1e3:.0f} ms per evaluation = {1 / one:.1f} evaluations/s per core")
    where_the_time_goes(task, designs, task.step_mm)
    where_the_time_goes(task, sorted(set(designs))[:8], task.step_mm / 2)
    # each configuration in turn, ROUNDS times, the fastest of each kept: this machine's speed drifts by a third
    # within minutes, which one measurement each (1 worker, then 2) read as a scaling above 2x or below 1.6x
    with local_pool(1) as p1, local_pool(2) as p2:
        pools = {1: p1, 2: p2}
        for workers, pool in pools.items():
            Runner(task, workers=workers, pool=pool).evaluate(designs[:2], task.step_mm)  # start the workers
        times = _in_turn(
            {n: functools.partial(_timed, task, designs, workers=n, pool=pool) for n, pool in pools.items()}
        )
    rate = len(designs) / times[2]
    print(
        f"  Runner, 1 local worker: {len(designs) / times[1]:.1f} evaluations/s; 2: {rate:.1f} evaluations/s "
        f"(speed-up {times[1] / times[2]:.2f}x; the fastest of {ROUNDS} rounds each, taken in turn)"
    )
    print(f"  a 10,000-evaluation study on this machine (2 cores): {10_000 / rate / 60:.1f} min of evaluations")
    if not dask:
        return
    from dask.distributed import Client, LocalCluster

    with contextlib.ExitStack() as stack:
        clients = {}
        for n in (1, 2):
            cluster = stack.enter_context(
                LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
            )
            clients[n] = stack.enter_context(Client(cluster))
            Runner(task, client=clients[n]).evaluate(designs[:n], task.step_mm)  # the workers' imports and caches
        got = _in_turn({n: functools.partial(_timed, task, designs, client=c) for n, c in clients.items()})
    per_worker = len(designs) / got[1]
    scaling = got[1] / got[2]
    print(
        f"  Dask, 1 worker: {per_worker:.1f} evaluations/s; 2 workers: {len(designs) / got[2]:.1f} evaluations/s "
        f"(speed-up {scaling:.2f}x of 2; the fastest of {ROUNDS} rounds each, taken in turn)"
    )
    print(
        f"  a 10,000-evaluation study on N Dask workers: about {10_000 / per_worker / 60:.1f} min / N "
        f"(at the measured {scaling / 2:.0%} efficiency of 2 workers)"
    )


#: Rounds of each executor configuration, taken in turn (the fastest of each kept).
ROUNDS = 3


def _timed(task, designs, **executor) -> float:
    """Wall time [s] of evaluating ``designs`` afresh (a new Runner: nothing replayed) on ``executor``."""
    from workspace.design.synthesis import Runner

    runner = Runner(task, **executor)
    t = time.perf_counter()
    runner.evaluate(designs, task.step_mm)
    return time.perf_counter() - t


def _in_turn(measures: dict) -> dict:
    """{key: the fastest of ROUNDS calls of measures[key]()}, the keys taken in turn in each round."""
    best = dict.fromkeys(measures, float("inf"))
    for _ in range(ROUNDS):
        for key, measure in measures.items():
            best[key] = min(best[key], measure())
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", type=Path, required=True, help="a git worktree of the older main")
    ap.add_argument("--dask", action="store_true", help="also a local Dask cluster of 1 and 2 workers")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--evaluations-only", action="store_true", help="no timing of the two sides' runs")
    args = ap.parse_args()
    if args.evaluations_only:
        optimize_wall(ROOT)  # the designs of this main's run
        print("the example's evaluations (this main, the designs of its own run):")
        evaluations(optimize_wall.designs, args.dask)
        return
    for tree in (args.base, ROOT):
        optimize_wall(tree)  # warm-up: numba's cache of each tree
    # the two sides in turn, not each one's runs together: this machine's speed drifts by a third within minutes
    runs = {args.base: [], ROOT: []}
    for _ in range(args.runs):
        for tree in (args.base, ROOT):
            runs[tree].append(optimize_wall(tree))
    walls = {tree: min(v) for tree, v in runs.items()}
    ratio = walls[args.base] / walls[ROOT]
    print("deltasens optimize examples/task.toml (2 workers, fastest of", args.runs, "runs, taken in turn):")
    print(f"  {args.base}: {walls[args.base]:.1f} s;  this main: {walls[ROOT]:.1f} s;  {ratio:.2f}x faster")
    print("  every run: " + "; ".join(f"{'base' if t == args.base else 'main'} " + ", ".join(f"{w:.1f}" for w in v)
                                     for t, v in runs.items()))  # fmt: skip
    print("the example's evaluations (this main, the designs of its own run):")
    evaluations(optimize_wall.designs, args.dask)


if __name__ == "__main__":
    main()
