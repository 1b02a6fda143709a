"""Every size a run may ask for, checked before anything is allocated or computed.

A grid's points, its rotations, the heights of its slices, a synthesis's
evaluations, the worker processes: each is counted first (as a Python number,
from the bounds and the step, never by building the array) and refused with
one line that says what was asked for and the limit.  The limits are far
beyond any study (the paper's robot on a 5 mm grid is 1.9e8 poses), so they
only stop a typing slip (a step of 0.001 mm, a population of 1e10) before it
becomes a MemoryError, or minutes of work before one.
"""

from __future__ import annotations

import math
import os

from .errors import ParameterError

#: Poses of one grid (every rotation counted): 1e10 would take about an hour and a
#: half on 2 cores and need 1.4 TB of chunk files.
MAX_POSES = 10**10
#: Rotations of one run: 0.1 deg apart over a whole turn.
MAX_ROTATIONS = 3601
#: Designs a synthesis evaluates (population x generations), and the population alone.
MAX_EVALUATIONS = 10**6
MAX_POPULATION = 10**5
#: Local worker processes: more than this is no longer "one per core" on any machine.
MAX_WORKERS = 256


def available_memory() -> int:
    """Bytes of memory available now (Linux), or a large number if unknown."""
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 1 << 62


def check_count(parameter: str, what: str, count, limit: int, hint: str = "") -> None:
    """Refuse ``count`` (a number, possibly inf) of ``what`` above ``limit``, naming ``parameter``."""
    if not count <= limit:
        shown = f"{count:,.0f}" if math.isfinite(count) else "more than can be counted"
        raise ParameterError(
            parameter, f"{what}: {shown}, more than the limit of {limit:,}" + (f"; {hint}" if hint else "")
        )


def check_memory(parameter: str, what: str, nbytes, hint: str = "") -> None:
    """Refuse work that holds ``nbytes`` at once when that is more than half the memory available now."""
    have = available_memory()
    if not nbytes <= 0.5 * have:
        need = f"{nbytes / 2**30:,.1f} GiB" if math.isfinite(nbytes) else "more memory than can be counted"
        raise ParameterError(
            parameter,
            f"{what} needs {need}, more than half the memory available ({have / 2**30:.1f} GiB)"
            + (f"; {hint}" if hint else ""),
        )


def axis_count(lo: float, hi: float, step: float) -> float:
    """How many multiples of ``step`` lie in [lo, hi] (a float: inf when the step is too small to count)."""
    span, a, b = (hi - lo) / step, lo / step, hi / step
    if not (math.isfinite(span) and math.isfinite(a) and math.isfinite(b)) or span > 1e18:
        return math.inf
    return float(max(0, math.floor(b + 1e-9) - math.ceil(a - 1e-9) + 1))
