"""The one numba configuration of the project's compiled kernels (also used by ``workspace``)."""

from __future__ import annotations

import functools
import hashlib
import inspect
import os
from pathlib import Path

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


@functools.cache
def cache_dir(package: Path) -> str:
    """A cache folder named by a digest of every kernel source of ``package`` (and of this file).

    numba checks only the timestamp of the file that defines a function, not of the
    kernels it calls from other files: a changed ``_kernel_ik.py`` would leave
    ``_kernel_classify.py``'s cached machine code stale.  A folder per digest
    never mixes two versions.
    """
    sources = sorted(package.glob("_kernel_*.py")) + [Path(__file__)]
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sources)).hexdigest()[:16]
    return os.path.join(cache_base(), "deltasens", "numba", f"{package.name}-{digest}")


def cache_base() -> str:
    """Where caches go: $XDG_CACHE_HOME, else ~/.cache; with neither usable (HOME empty, unset or "/"),
    a folder of this user's in the system's temporary folder (never the file system's root, nor the
    current folder, which an empty HOME would give)."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if os.path.isabs(xdg):
        return xdg
    home = os.path.expanduser("~")
    if os.path.isabs(home) and home != os.path.sep:
        return os.path.join(home, ".cache")
    import tempfile

    return os.path.join(tempfile.gettempdir(), f"deltasens-cache-{os.getuid() if hasattr(os, 'getuid') else 0}")


def jit(f=None, *, inline: bool = False):
    """Compile ``f`` with numba (cached on disk where it can be), or return it unchanged without numba.

    ``@jit(inline=True)`` inlines a small helper into its callers (numba calls
    other compiled functions through a pointer, which costs more than a short
    helper's body in a loop over poses).
    """
    if f is None:
        return functools.partial(jit, inline=inline)
    if not HAVE_NUMBA:
        return f
    # error_model="numpy": IEEE division (inf/NaN) instead of a zero check per division
    options = dict(nogil=True, error_model="numpy", fastmath=FASTMATH)
    if inline:
        options["inline"] = "always"
    saved = numba.config.CACHE_DIR
    if not os.environ.get("NUMBA_CACHE_DIR"):  # the user's own choice wins
        numba.config.CACHE_DIR = cache_dir(Path(inspect.getfile(f)).parent)
    try:
        # an unwritable folder there makes numba fall back to its other places
        return numba.njit(cache=True, **options)(f)
    except RuntimeError:
        # no cache locator at all: a read-only install and no writable home; compile in memory
        return numba.njit(**options)(f)
    finally:
        numba.config.CACHE_DIR = saved
