"""The one numba configuration of the project's compiled kernels (also used by ``workspace``)."""

from __future__ import annotations

import os

try:  # numba is a declared dependency; the fallback keeps the packages importable
    import numba

    #: With numba's own switch NUMBA_DISABLE_JIT=1 the kernels would run as plain
    #: Python, about 1000x slower than the batched numpy references: use those.
    HAVE_NUMBA = os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

#: LLVM may fuse multiply-adds and reorder sums; NaN and inf keep their IEEE
#: meaning (no "nnan" / "ninf"), since NaN marks missing poses.
FASTMATH = {"contract", "reassoc", "nsz", "arcp"}


def jit(f):
    """Compile ``f`` with numba (cached on disk), or return it unchanged without numba."""
    if not HAVE_NUMBA:
        return f
    # error_model="numpy": IEEE division (inf/NaN) instead of a zero check per division
    return numba.njit(cache=True, nogil=True, error_model="numpy", fastmath=FASTMATH)(f)
