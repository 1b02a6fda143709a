"""The compiled kernels, compiled once per machine and ahead of the work that needs them.

numba compiles a kernel at its first call and keeps the machine code in a disk
cache.  On the first run after an install every process compiled what it
needed at the moment it needed it: the report's main process the
classification (its bounds scan), then both workers the sensitivity kernels,
at once, in the middle of the sweep.  Here each group of kernels is compiled by
one process, under a file lock beside numba's cache: :func:`start` compiles
the sensitivity kernels in a process of its own while the command goes on, and
:func:`ready` (run by every local worker before its first job) waits for a
group that is being compiled elsewhere, then loads it.  With a warm cache all
of it is a few loads.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from pathlib import Path

import numpy as np

import sensitivity
from sensitivity import _jit

from .interrupts import held_from_children, ignored_here

try:
    import fcntl
except ImportError:  # pragma: no cover  (not POSIX: no locks, each process compiles what it needs)
    fcntl = None


def _sensitivity() -> None:
    from sensitivity import _kernel_square

    K = np.eye(4)[None].repeat(2, axis=0) + 0.1
    _kernel_square.run_square(K, [3], [0, 1, 2], np.ones(4), True, True, np.ones(4))
    _kernel_square.run_square(K, [3], [0, 1, 2], np.ones(4), True, False)


def _workspace() -> None:
    from ..filters.classify import classify
    from ..robots import _kernel_ik
    from ..robots.geometry import SERIAL_TOL
    from ..robots.robot import Robot

    robot = Robot.paper()
    poses = np.array([[0.0, 0.0, 850.0, 0.0], [5.0, 0.0, 800.0, 0.1]])
    classify(robot, poses, with_K=True)  # one compiled version serves both (want_K is an argument)
    _kernel_ik.run_ik(robot, poses, SERIAL_TOL)


#: The groups of kernels, by the package whose cache holds them.  The workspace's come first: the
#: main process has usually compiled most of them (its bounds scan) while :func:`start` compiles the others.
GROUPS = {"workspace": _workspace, "sensitivity": _sensitivity}


def _beside_cache(group: str, suffix: str) -> str:
    """A file beside the group's numba cache folder (one folder per digest of the group's kernel sources)."""
    package = Path(sensitivity.__file__).parent if group == "sensitivity" else Path(__file__).parent
    return _jit.cache_dir(package) + suffix


#: The packages whose kernels each group compiles (a group's stamp names their caches' digests).
_PACKAGES = {"sensitivity": ("sensitivity",), "workspace": ("filters", "robots")}


def _stamp(group: str) -> str:
    """The file that says the group's kernels were compiled here, from these sources, by this numba and Python."""
    import numba

    root = Path(__file__).parents[1]
    dirs = [
        _jit.cache_dir(Path(sensitivity.__file__).parent if p == "sensitivity" else root / p) for p in _PACKAGES[group]
    ]
    version = f"numba{numba.__version__}-py{sys.version_info[0]}.{sys.version_info[1]}"
    return os.path.join(os.path.dirname(dirs[0]), "+".join(os.path.basename(d) for d in dirs) + f".ready-{version}")


def is_warm(group: str) -> bool:
    """Whether the group's kernels are in the cache already (a load, not a compilation, in the next process).

    Only a hint: a cache emptied by hand since makes the next process compile the group itself, under the lock.
    """
    return _jit.HAVE_NUMBA and os.path.exists(_stamp(group))


@contextlib.contextmanager
def _locked(group: str):
    """Hold the group's lock (beside its numba cache) while compiling or loading it."""
    if fcntl is None:
        yield
        return
    path = _beside_cache(group, ".lock")
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        handle = open(path, "a+")
    except OSError:  # a read-only cache: nothing to share, compile here
        yield
        return
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def ready(*groups: str) -> None:
    """Compile or load the kernels of ``groups`` (default: all), waiting for any being compiled elsewhere."""
    if not _jit.HAVE_NUMBA:
        return
    for group in groups or GROUPS:
        with _locked(group):
            GROUPS[group]()
            if not is_warm(group):
                with contextlib.suppress(OSError):  # a read-only cache: no stamp, and no harm
                    Path(_stamp(group)).touch()


_started = None


def _compile_quietly(*groups: str) -> None:
    """:func:`ready` in the background process, which leaves Ctrl-C to the run (no traceback of its own)."""
    ignored_here(terminate=True)  # it started with both blocked (interrupts.held_from_children)
    ready(*groups)


def start():
    """Compile the sensitivity kernels in a background process (once per process, unless they are in the
    cache already); returns it, or None.

    A daemon: it ends with the command, and numba writes each cache file whole
    (by a rename), so stopping it half-way leaves nothing broken.
    """
    global _started
    # a warm cache is a load in each process that needs the kernels: a process of its own would only take
    # a core from the workers while they start (3 s of CPU on a 2-core machine, of a 14 s synthesis)
    if _started is None and _jit.HAVE_NUMBA and not is_warm("sensitivity"):
        _started = multiprocessing.get_context("spawn").Process(
            target=_compile_quietly, args=("sensitivity",), name="deltasens-compile", daemon=True
        )
        with held_from_children():
            _started.start()
    return _started
