"""The standard cycle's speed: one cycle under 1 s, a map of 100 cycle positions under 1 min on 2 cores.

Run by hand:  .venv/bin/python bench/bench_cycle.py [--repeat 5]

What the motion issue asks: a cycle computed in under 1 s, and a map of 100 cycle positions in under 1 min on
2 cores.  Measured: ``deltasens cycle`` as a user runs it (a new process, imports and all, best of the repeats),
``standard_cycle`` in a warm process (best of the repeats), and ``cycle_map`` of the report's 10 x 10 centres over
the belt on 1 and 2 local processes (the workers started inside the timing).  Both robots.
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from timing import best_and_result, best_of  # noqa: E402

from workspace import Robot  # noqa: E402
from workspace.motion.cycle_map import belt_positions, cycle_map  # noqa: E402
from workspace.motion.pick_place import standard_cycle  # noqa: E402


def _command(args, repeat):
    def once():
        subprocess.run([sys.executable, "-m", "reports.cli", "cycle", *args], check=True, capture_output=True, cwd=ROOT)

    return best_of(once, repeat)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    out = {}
    for name, robot, file in (
        ("paper", Robot.paper(), []),
        ("delta3", Robot.delta3(), ["--robot", str(ROOT / "workspace/robots/delta3.toml")]),
    ):
        standard_cycle(robot)  # warm
        warm, cyc = best_and_result(lambda r=robot: standard_cycle(r), args.repeat)
        cold = _command(file, args.repeat)
        xs, ys = belt_positions(robot, 10)
        maps = {}
        for workers in (1, 2):
            t0 = time.perf_counter()
            cmap = cycle_map(robot, xs, ys, workers=workers)
            maps[workers] = time.perf_counter() - t0
        out[name] = {
            "cycle_time_s": cyc.cycle_time_s,
            "one_cycle_warm_s": warm,
            "deltasens_cycle_command_s": cold,
            "map_100_positions_1_process_s": maps[1],
            "map_100_positions_2_processes_s": maps[2],
            "map_positions_with_a_cycle": int((cmap.cycle_time_s == cmap.cycle_time_s).sum()),
        }
        print(
            f"{name}: cycle {cyc.cycle_time_s:.3f} s; computed in {warm * 1e3:.0f} ms warm, "
            f"`deltasens cycle` {cold:.2f} s; a map of 100 positions {maps[1]:.1f} s on 1 process, "
            f"{maps[2]:.1f} s on 2 ({out[name]['map_positions_with_a_cycle']} with a cycle)",
            flush=True,
        )
    print(json.dumps({"cpus": os.cpu_count(), **out}, indent=1))


if __name__ == "__main__":
    main()
