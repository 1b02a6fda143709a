"""The vertex enumeration's blocks of poses (sensitivity.vertices.vertex_sigmas) at their two sizings, in one run.

Each block holds K x for every candidate vertex of its poses, C(m, n) 2^(n-1) candidates of m entries each. The
sizing before stop 35 counted n entries a candidate (and 2^n candidates), so a robot of many chains held m / (2 n)
times BLOCK_ENTRIES; today's counts m. For redundant 3T1R K of 5 to 24 rows this prints, for both sizings, the
poses a block holds, the time and the peak of traced memory, and checks that both give the same sigmas.

    .venv/bin/python bench/bench_vertices.py
"""

import math
import time
import tracemalloc

import numpy as np

from sensitivity import vertices

LIMIT = vertices.BLOCK_ENTRIES


def _measure(Ks, idx, block, per_pose):
    vertices.BLOCK_ENTRIES = block * per_pose  # a limit that gives exactly this many poses a block
    tracemalloc.start()
    t = time.perf_counter()
    got = vertices.vertex_sigmas(Ks, idx)
    seconds = time.perf_counter() - t
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return got, seconds, peak


def main():
    rng = np.random.default_rng(0)
    idx = np.arange(3)
    n = 4
    print(f"{'m':>3} {'poses':>6} | {'before: block':>13} {'s':>6} {'MB':>6} | {'today: block':>12} {'s':>6} {'MB':>6}")
    try:
        for m, poses in ((5, 40000), (6, 20000), (8, 4000), (12, 400), (24, 40)):
            Ks = rng.normal(size=(poses, m, n))
            candidates = math.comb(m, n) * 2 ** (n - 1)
            before = max(1, LIMIT // (math.comb(m, n) * 2**n * n))
            today = max(1, LIMIT // (candidates * m))
            a, ta, ma = _measure(Ks, idx, before, candidates * m)
            b, tb, mb = _measure(Ks, idx, today, candidates * m)
            np.testing.assert_array_equal(a[0], b[0])
            np.testing.assert_array_equal(a[1], b[1])
            print(f"{m:>3} {poses:>6} | {before:>13} {ta:>6.2f} {ma:>6.0f} | {today:>12} {tb:>6.2f} {mb:>6.0f}")
    finally:
        vertices.BLOCK_ENTRIES = LIMIT


if __name__ == "__main__":
    main()
