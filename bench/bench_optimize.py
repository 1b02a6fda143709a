"""Speed of the synthesis, in one run: evaluations per second per core, and 2 local workers against 1.

Run by hand:  .venv/bin/python bench/bench_optimize.py [--quick]

What the synthesis issue asks to measure: the evaluations per second per core
at the example task's grid (examples/task.toml), the speed-up of 2 local
workers over 1, and from them the time of a 10,000-evaluation study.  Each
evaluation is also set beside the full usable-cylinder sweep of the same
design (what it would cost without the incremental sweep), to show the saving.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from workspace.design import evaluate_design, robot_document
from workspace.executor import local_pool
from workspace.robot import Robot
from workspace.synthesis import Runner
from workspace.task_file import load_task
from workspace.usable import usable_cylinder

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "task.toml"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    task = load_task(EXAMPLE)
    n = 24 if args.quick else 96
    rng = np.random.default_rng(0)
    designs = [tuple(rng.uniform(task.lower, task.upper)) for _ in range(n)]
    evaluate_design(task, designs[0])  # numba's cache, imports
    t = time.perf_counter()
    evs = [evaluate_design(task, d) for d in designs]
    serial = time.perf_counter() - t
    feasible = sum(ev.feasible for ev in evs)
    full = []
    for d in designs[:8]:
        robot = Robot.from_dict(robot_document(task, d))
        t = time.perf_counter()
        usable_cylinder(robot, task.alpha_deg, task.step_mm, task.max_position_error_mm, workers=1)
        full.append(time.perf_counter() - t)
    one = serial / n
    print(f"example task ({task.step_mm:g} mm grid, {len(task.alpha_deg)} rotations): {n} designs, {feasible} feasible")
    print(f"  one process: {one * 1e3:.0f} ms per evaluation = {1 / one:.1f} evaluations/s per core")
    print(f"  full usable-cylinder sweep of the same design: {np.mean(full) * 1e3:.0f} ms ({np.mean(full) / one:.1f}x)")
    times = {}
    for workers in (1, 2):
        with local_pool(workers) as pool:
            runner = Runner(task, workers=workers, pool=pool)
            runner.evaluate(designs[:2], task.step_mm)  # start the workers (spawn, imports, numba's cache)
            runner = Runner(task, workers=workers, pool=pool)
            t = time.perf_counter()
            got = runner.evaluate(designs, task.step_mm)
            times[workers] = time.perf_counter() - t
        same = [json.dumps(a.to_dict()) == json.dumps(b.to_dict()) for a, b in zip(got, evs)]
        assert all(same), "the executor changed an evaluation"
    speedup = times[1] / times[2]
    print(f"  Runner, 1 worker: {n / times[1]:.1f} evaluations/s; 2 workers: {n / times[2]:.1f} evaluations/s")
    print(f"  speed-up of 2 workers over 1: {speedup:.2f}x")
    rate = n / times[2]
    print(
        f"  a 10,000-evaluation study on this machine (2 cores): {10_000 / rate / 60:.0f} min of evaluations; "
        f"on N workers about {10_000 / (n / times[1]) / 60:.0f} min / N (plus the fine re-check of the front)"
    )


if __name__ == "__main__":
    main()
