"""What the fork server loads before it forks the local workers (:mod:`.fork_server`): every module a worker
runs, and the compiled kernels.

It acts in the fork server only (imported anywhere else it does nothing).  The
server then ignores Ctrl-C and SIGTERM, as its workers do from their first
instant (they inherit it): the run's own process stops the pool, and the server
ends when that process does, without the teardown of an interpreter that holds
numpy, scipy, numba and the kernels (0.3-0.5 s, during which the run's output
pipes stayed open: a caller reading them waited for it).
"""

import atexit
import contextlib
import importlib
import os
import sys
import traceback

from . import interrupts
from .fork_server import MODULES


def _in_the_fork_server() -> bool:
    """Whether this import is the fork server's own (multiprocessing.forkserver.main loads the preload)."""
    import multiprocessing.forkserver

    frame = sys._getframe()
    while frame is not None:
        if frame.f_code is multiprocessing.forkserver.main.__code__:
            return True
        frame = frame.f_back
    return False


def _quiet_when_the_run_is_gone(kind, value, tb) -> None:
    """The fork server's (and its children's) ``sys.excepthook``: nothing when a worker could not start because
    the run that asked for it has ended (its semaphores gone, or its data cut short), else the usual traceback.

    A run stopped (Ctrl-C, SIGTERM) while the server still loads leaves its
    workers' requests queued; the server forks them once loaded, after the run
    has said its one line and gone, and each printed a traceback of its start.
    """
    frames = [f.filename.replace(os.sep, "/") for f in traceback.extract_tb(tb)]
    in_start = any(f.endswith("multiprocessing/spawn.py") for f in frames)
    semaphores_gone = isinstance(value, FileNotFoundError) and frames and frames[-1].endswith("synchronize.py")
    if not (in_start and (semaphores_gone or isinstance(value, EOFError))):
        sys.__excepthook__(kind, value, tb)


def load() -> None:
    """Ignore the group's signals, load every module of MODULES and the kernels, and end without teardown."""
    interrupts.ignored_here()  # started with both blocked (held_from_children): a signal of the load is dropped
    atexit.register(os._exit, 0)  # the last registered, so the first to run: nothing of the server's is left
    sys.excepthook = _quiet_when_the_run_is_gone
    for name in MODULES:
        importlib.import_module(name)
    # a failure here (a read-only cache, a compiler's fault) is met again, and reported, by each worker's own ready()
    with contextlib.suppress(Exception):
        importlib.import_module(".warmup", __package__).ready()


if _in_the_fork_server():
    load()
