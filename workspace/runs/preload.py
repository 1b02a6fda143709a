"""What the fork server loads before it forks the local workers (:mod:`.fork_server`): every module a worker
runs, and the compiled kernels.

It acts in the fork server only (imported anywhere else it does nothing).  Its
first act is the run's ``sys.path`` (Python 3.11's server keeps the working
folder first, where a user's ``random.py`` or ``queue.py`` would be loaded in
place of the library's).  The server then ignores Ctrl-C and SIGTERM, as its
workers do from their first instant (they inherit it): the run's own process
stops the pool, and the server ends when that process does, without the
teardown of an interpreter that holds numpy, scipy, numba and the kernels
(0.3-0.5 s, during which the run's output pipes stayed open: a caller reading
them waited for it).
"""

import sys


def _server_frame():
    """The frame of multiprocessing.forkserver.main that is importing this module, or None (not the server)."""
    server = sys.modules.get("multiprocessing.forkserver")
    frame = sys._getframe()
    while server is not None and frame is not None:
        if frame.f_code is server.main.__code__:
            return frame
        frame = frame.f_back
    return None


_server = _server_frame()
IN_THE_SERVER = _server is not None
if IN_THE_SERVER and isinstance(_server.f_locals.get("sys_path"), list):
    sys.path[:] = _server.f_locals["sys_path"]  # the run's path, before anything else is looked for
del _server  # (no frame kept)

import atexit  # noqa: E402  (after the path: a user's module of the same name is not the library's)
import contextlib  # noqa: E402
import importlib  # noqa: E402
import os  # noqa: E402
import traceback  # noqa: E402

from . import interrupts  # noqa: E402
from .fork_server import MODULES  # noqa: E402


def _quiet_when_the_run_is_gone(kind, value, tb) -> None:
    """The fork server's (and its children's) ``sys.excepthook``: nothing when a worker could not start because
    the run that asked for it has ended (its semaphores gone, or its data cut short), else the usual traceback.

    A run stopped (Ctrl-C, SIGTERM) as its workers start leaves their requests
    with the server, which forks them while the run goes: each printed a
    traceback of a start whose semaphores the run had just removed.
    """
    frames = [f.filename.replace(os.sep, "/") for f in traceback.extract_tb(tb)]
    in_start = any(f.endswith("multiprocessing/spawn.py") for f in frames)
    semaphores_gone = isinstance(value, FileNotFoundError) and frames and frames[-1].endswith("synchronize.py")
    if not (in_start and (semaphores_gone or isinstance(value, EOFError))):
        sys.__excepthook__(kind, value, tb)


def load() -> None:
    """Ignore the group's signals, load every module of MODULES and the kernels, and end without teardown."""
    interrupts.ignored_here()  # started with both blocked (fork_server.start): a signal of the load is dropped
    # registered before the modules load: their own exit handlers run first (exit handlers run last-in first-out),
    # then this one ends the server (multiprocessing's, registered earlier, has no process of the server's to join)
    atexit.register(os._exit, 0)
    sys.excepthook = _quiet_when_the_run_is_gone
    for name in MODULES:
        importlib.import_module(name)
    # a failure here (a read-only cache, a compiler's fault) is met again, and reported, by each worker's own ready()
    with contextlib.suppress(Exception):
        importlib.import_module(".warmup", __package__).ready()


if IN_THE_SERVER:
    load()
