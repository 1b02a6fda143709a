"""The ``deltasens`` console script: a Ctrl-C while the command's modules load gives the one line of any interrupt.

Loading the command line takes 1-2 s (numpy, scipy, numba, the kernels); a
Ctrl-C or SIGTERM then, before :func:`reports.cli.main` takes the signals over,
printed the interpreter's traceback of whatever import it stopped (15-50 lines).
This module imports nothing heavy, holds the signals while the rest loads
(remembering each one, in case a module being loaded swallows what it raised),
and hands over to :func:`reports.cli.main`.
"""

import os
import signal
import sys

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: The commands that run grids on local worker processes, whose fork server this module
#: starts before the command line loads (:func:`_start_fork_server`).
POOLED = ("optimize", "report", "usable", "workspace")


class _Stopped(BaseException):
    """A signal that came while the command line was loading (which: the last of ``_came``)."""


_came = []  # the signals that came while loading: a module that swallows what it catches would lose one


def _stop(signum, frame):
    _came.append(signum)
    raise _Stopped()


def main(argv=None) -> int:
    """Load :mod:`reports.cli` and run its ``main(argv)``; 130 (Ctrl-C) or 143 (SIGTERM) if stopped while loading."""
    before = {sig: signal.getsignal(sig) for sig in _SIGNALS}
    for sig, handler in before.items():
        if handler is not signal.SIG_IGN:  # an ignored signal stays ignored (a background job)
            signal.signal(sig, _stop)
    try:
        try:
            _start_fork_server(sys.argv[1:] if argv is None else argv)
            from .cli import main as run
        finally:
            for sig, handler in before.items():
                signal.signal(sig, handler)
    except (_Stopped, KeyboardInterrupt):  # (the interpreter's own, between the restore and the hand-over)
        return _stopped(signal.SIGTERM in _came)
    if _came:  # raised, and swallowed on its way by a module being loaded
        return _stopped(signal.SIGTERM in _came)
    return run(argv)


def command():
    """The installed ``deltasens`` script: :func:`main` on the command line's arguments, then :func:`finish`
    (a command's own early exit too, such as its help)."""
    try:
        status = main()
    except SystemExit as done:
        status = done.code
    finish(status)


def finish(status) -> None:
    """End the process with ``status`` (an exit status, or None: 0) without the interpreter's teardown.

    A process that loaded numpy, scipy, numba and the kernels spent 0.2-0.5 s
    tearing its modules down after the command's last word.  Everything an
    ordinary exit does for the outside world still happens, in its order: the
    exit handlers run (multiprocessing's, logging's, every finaliser's), then
    the standard streams are flushed (quietly: a reader that went away, such as
    ``| head``, has all it asked for).  A thread still running gets the
    ordinary exit, which waits for it (no command leaves one).
    """
    import threading

    status = 0 if status is None else status
    others = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon]
    if not isinstance(status, int) or any(t.is_alive() for t in others):
        sys.exit(status)
    import atexit

    if "multiprocessing.forkserver" in sys.modules:
        from workspace.runs import fork_server

        fork_server.stop()  # (a server still loading would hold this run's output open after it)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:  # a reader that went away has all it asked for
            pass
        except (OSError, ValueError):  # a full disk, a closed stream: as an ordinary exit, status 120
            status = status or 120
        except AttributeError:  # (no stream at all)
            pass
    os._exit(status & 0xFF)


def _stopped(terminated: bool) -> int:
    what = "terminated (SIGTERM)" if terminated else "interrupted"
    sys.stderr.write(f"deltasens: error: {what} while starting; nothing was written\n")
    return 143 if terminated else 130


def _start_fork_server(argv) -> None:
    """Start the local workers' fork server (workspace.runs.fork_server) now, when the command is one that runs
    them: it loads what the workers need while this process loads the command line, the two on two cores.

    Only a head start: a pool starts the server itself when it is not running.  The
    command is the first word that is not an option; a run that will not use local
    workers (one worker asked for, a Dask scheduler, a grid of one chunk) leaves the server idle:
    a second of another core's time, and no wrong number (:func:`finish` stops
    it).  The server starts with the group's signals blocked, and ignores them from
    its load on (workspace.runs.fork_server.start, workspace.runs.preload).
    """
    command = next((a for a in argv if isinstance(a, str) and not a.startswith("-")), None)
    if command not in POOLED or (os.cpu_count() or 1) < 2 or not hasattr(signal, "pthread_sigmask"):
        return
    try:
        from workspace.runs import fork_server  # (light: the package's own imports are what the server loads)
    except ImportError:  # pragma: no cover  (an install without the library: the command says so itself)
        return
    if not fork_server.available():
        return
    try:
        fork_server.start()
    except OSError:  # no server (no room for a process, say): the pool will start one, or say why
        pass
