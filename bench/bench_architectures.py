"""The pipeline's speed per pose: the paper's 4-RUU robot against an older main, and the 3-DOF delta beside it.

Run by hand:  .venv/bin/python bench/bench_architectures.py --base /path/to/worktree

``--base`` is a git worktree of the main to compare with (the family issue was filed against b3ae3ec:
``git worktree add /tmp/base b3ae3ec``).  What the issue asks: the 4-RUU path no slower than the older main's,
the 3-DOF path at least as fast per pose.  Each measurement is a new process (``PYTHONPATH`` set to its
tree, one thread), timing ``evaluate_poses`` (the filters, K, every index, the exact errors at the corners)
on the same 300,000 poses of a box around the robot's workspace, and on each robot's own 40 mm grid (the
default bounds of ``deltasens workspace``, the 4-RUU robot at 0, 15, ..., 90 deg: the poses a user sweeps),
best of 5 after a warm-up.  The poses a robot reaches and those that are collision-free are counted too,
since an unreachable pose costs little and a pose in a collision stops at its first one: the ratios per
reachable and per collision-free pose compare the throughputs of those poses (poses per second times their
share).
"""

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys, time
import numpy as np
try:
    from workspace.filters.evaluate import evaluate_poses
except ImportError:  # the older layout
    from workspace.evaluate import evaluate_poses
from workspace import Robot
which, exact, box = sys.argv[1], sys.argv[2] == "exact", sys.argv[3]
robot = Robot.paper() if which == "paper" else Robot.delta3()
import inspect
if "nonlinear" in inspect.signature(evaluate_poses).parameters:  # the older main has no exact errors
    import functools
    evaluate_poses = functools.partial(evaluate_poses, nonlinear="all" if exact else "none")
rng = np.random.default_rng(0)
n = 300_000
if box == "grid":  # the robot's own 40 mm grid, as `deltasens workspace` sweeps it (the 4-RUU at 0, 15, ..., 90 deg)
    try:
        from workspace.runs.grid import Grid, default_bounds
    except ImportError:  # the older layout
        from workspace.grid import Grid, default_bounds
    alphas = np.radians(np.arange(0.0, 91.0, 15.0)) if which == "paper" else np.zeros(1)
    g = Grid.from_bounds(40.0, *default_bounds(robot, alphas), alphas)
    P = np.concatenate([g.poses(c).reshape(-1, 4) for c in g.chunks()])
    n = len(P)
elif which == "paper":
    P = np.column_stack([rng.uniform(-800, 800, (n, 2)), rng.uniform(300, 1200, n), rng.uniform(0, 1.57, n)])
else:
    P = np.column_stack([rng.uniform(-900, 900, (n, 2)), rng.uniform(500, 1600, n), np.zeros(n)])
evaluate_poses(robot, P[:1000])
times = []
for _ in range(5):
    t0 = time.perf_counter()
    evaluate_poses(robot, P)
    times.append(time.perf_counter() - t0)
best = min(times)
res = evaluate_poses(robot, P[:: max(1, n // 50_000)])  # spread over the poses (a grid's come by layers)
print(json.dumps({"poses_per_s": n / best, "reachable_share": float(res["reachable"].mean()),
                  "free_share": float(res["collision_free"].mean())}))
"""


def measure(tree: Path, which: str, exact: bool = False, box: str = "box") -> dict:
    env = {
        **os.environ,
        "PYTHONPATH": str(tree),
        **{v: "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")},
    }
    done = subprocess.run(
        [sys.executable, "-c", CHILD, which, "exact" if exact else "first", box],
        env=env,
        capture_output=True,
        text=True,
        cwd=tree,
    )
    if done.returncode:
        raise SystemExit(f"{tree} ({which}) failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", type=Path, required=True, help="a git worktree of the older main")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    configs = {
        "base": (args.base, "paper", False),
        "this": (ROOT, "paper", False),
        "delta": (ROOT, "delta3", False),
        "this_x": (ROOT, "paper", True),
        "delta_x": (ROOT, "delta3", True),
        "this_g": (ROOT, "paper", False, "grid"),
        "delta_g": (ROOT, "delta3", False, "grid"),
    }
    # interleaved rounds, the fastest of each kept: a machine's load drifts over a run
    got = {k: None for k in configs}
    for _ in range(args.rounds):
        for k, c in configs.items():
            r = measure(*c)
            if got[k] is None or r["poses_per_s"] > got[k]["poses_per_s"]:
                got[k] = r
    base, this, delta, this_x, delta_x, this_g, delta_g = (got[k] for k in configs)
    print(
        "evaluate_poses, one core, best of 5: 300,000 poses of a box around each robot's workspace, and each robot's "
        "own 40 mm grid (the default bounds of `deltasens workspace`):"
    )
    rows = (
        (f"4-RUU, {args.base}", base),
        ("4-RUU, this main", this),
        ("delta3, this main", delta),
        ("4-RUU, this main, exact errors too", this_x),
        ("delta3, this main, exact errors too", delta_x),
        ("4-RUU, this main, its own 40 mm grid", this_g),
        ("delta3, this main, its own 40 mm grid", delta_g),
    )
    for label, r in rows:
        print(
            f"  {label:<44} {r['poses_per_s'] / 1e6:6.2f} million poses/s ({r['reachable_share']:.0%} reachable, "
            f"{r['free_share']:.0%} collision-free)"
        )
    print(
        f"  4-RUU, first-order errors (what the older main computes): this main / the older = "
        f"{this['poses_per_s'] / base['poses_per_s']:.2f}"
    )
    pairs = (
        ("first-order", delta, this),
        ("with the exact errors", delta_x, this_x),
        ("each on its own 40 mm grid, first-order", delta_g, this_g),
    )
    for label, a, b in pairs:
        # throughputs of the poses of each kind: poses per second times their share
        per_reach = (a["poses_per_s"] * a["reachable_share"]) / (b["poses_per_s"] * b["reachable_share"])
        per_free = (a["poses_per_s"] * a["free_share"]) / (b["poses_per_s"] * b["free_share"])
        print(
            f"  delta3 / 4-RUU, {label}: {a['poses_per_s'] / b['poses_per_s']:.2f} per pose, "
            f"{per_reach:.2f} per reachable pose, {per_free:.2f} per collision-free pose"
        )


if __name__ == "__main__":
    main()
