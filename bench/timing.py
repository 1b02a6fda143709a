"""Timing for the benchmarks: the fastest of a few runs (the one least disturbed by other work)."""

import time


def best_and_result(fn, repeat):
    """Fastest wall time [s] of ``repeat`` calls of ``fn()``, and what the last call returned."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def best_of(fn, repeat):
    """Fastest wall time [s] of ``repeat`` calls of ``fn()``."""
    return best_and_result(fn, repeat)[0]
