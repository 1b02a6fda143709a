"""Timing for the benchmarks: the fastest of a few runs (the one least disturbed by other work)."""

import time


def best_of(fn, repeat):
    """Fastest wall time [s] of ``repeat`` calls of ``fn()``."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)
