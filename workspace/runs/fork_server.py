"""The process the local workers are forked from: it loads what they need once, and forks each one ready.

A spawned worker started Python and loaded numpy, scipy, numba, this package and
the kernels before its first chunk (about 1.3 s of CPU on this machine), each
worker on its own: a 2-worker synthesis spent 2.6 s of CPU on it, 1.3 s of wall
time before its first evaluation.  multiprocessing's fork server is one process,
spawned clean (none of the run's threads are copied), that loads all of it once
(:mod:`.preload`) and forks each worker from itself.  The ``deltasens`` console
starts it as the command line begins to load, so that its loading and the run's
own overlap on two cores (:func:`reports.console.main`).

On Python 3.11 the fork server's ``sys.path`` begins with the working folder
(``python -c``; newer Pythons give it the run's path): :mod:`.preload` gives it
the run's path first thing, and where the working folder holds another
``workspace`` package (found before that) the workers are spawned as before
(:func:`shadowed`).
"""

from __future__ import annotations

import importlib.util
import multiprocessing
import multiprocessing.forkserver
import multiprocessing.resource_tracker
import os
import signal

from . import interrupts

#: The module the fork server loads before it forks the first worker.
PRELOAD = "workspace.runs.preload"
#: The modules a worker runs, which the fork server loads: the synthesis's evaluations, the usable cylinder's and
#: a sweep's chunks, and the pool's own (the worker's first step).
MODULES = ("workspace.design.synthesis", "workspace.design.usable", "workspace.runs.sweep", "workspace.runs.executor")
#: The package the fork server finds by its own path (the working folder first, on Python 3.11), before
#: :mod:`.preload` gives it the run's path for everything else.
PACKAGES = ("workspace",)


def shadowed(folder: str | None = None) -> bool:
    """Whether ``folder`` (default: the working folder) holds a package or module named as one of PACKAGES
    that is not the one this process loads (the fork server would load it instead)."""
    if folder is not None and not isinstance(folder, (str, os.PathLike)):
        # (not a ParameterError: this module loads nothing of the package's, for the console's head start)
        raise TypeError(f"folder: expected a path or None, got {folder!r}")
    try:
        folder = os.getcwd() if folder is None else os.fspath(folder)
    except OSError:  # a working folder removed: no fork server (it would start there)
        return True
    for name in PACKAGES:
        spec = importlib.util.find_spec(name)
        ours = os.path.realpath(spec.origin) if spec is not None and spec.origin else None
        for there in (os.path.join(folder, name, "__init__.py"), os.path.join(folder, name + ".py")):
            if os.path.exists(there) and os.path.realpath(there) != ours:
                return True
    return False


def available() -> bool:
    """Whether the workers can be forked from the fork server here (POSIX, and no package of ours shadowed)."""
    return "forkserver" in multiprocessing.get_all_start_methods() and not shadowed()


def prepare() -> None:
    """Name the module the fork server loads (it applies when the server starts: at the first worker's start
    unless the console started it before)."""
    multiprocessing.forkserver.set_forkserver_preload([PRELOAD])


def start() -> None:
    """Start the fork server now, unless running (the console's head start; a pool starts it with its first
    worker, in a submit that holds the signals), born with the group's signals blocked (it ignores them once
    its load begins: :mod:`.preload`).

    multiprocessing's resource tracker is started first: its own start ends by
    unblocking both signals, which would leave the server's first instants open
    to a Ctrl-C (a traceback of its load).
    """
    prepare()
    multiprocessing.resource_tracker.ensure_running()
    with interrupts.held_from_children():
        multiprocessing.forkserver.ensure_running()


def stop() -> None:
    """Kill the fork server if this process started one (it holds nothing: the end of a run, which must not
    leave it loading, or holding the run's output open, after the run)."""
    pid = getattr(multiprocessing.forkserver._forkserver, "_forkserver_pid", None)
    if pid is not None:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:  # gone already
            pass
