"""Ctrl-C (and SIGTERM) that is never lost: an interrupt is remembered, raised again where a run can stop,
and held off while finished outputs are being put in place.

Python turns SIGINT into a KeyboardInterrupt raised wherever the main thread
happens to be, and some places swallow it: a finaliser or weakref callback (it
is printed as "Exception ignored" and dropped), or a compiled extension that
clears the errors of a call it makes.  A run would then go on and exit 0 as if
nothing had happened.  With :func:`install` (the command line calls it) the
handler records every interrupt before it raises, and :func:`check`, called by
the executor between chunks and by an output folder before it installs, raises
it again if it was lost.  :func:`deferred` holds an interrupt off for a short
block that must be all or nothing (the renames of an install); it is raised,
or reported as come too late, when the block is done.

Without :func:`install` (the library used from Python) none of this is active:
the interpreter's own handler is left alone.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

_installed = False
_received = False  # an interrupt arrived (set by the handler before it raises)
_signal = None  # which: SIGINT or SIGTERM
_depth = 0  # nesting of deferred() blocks


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, a scheduler's time limit): stopped like Ctrl-C, with its own exit status."""


def _exception():
    return Terminated() if _signal == signal.SIGTERM else KeyboardInterrupt()


def _handler(signum, frame):
    global _received, _signal
    _received, _signal = True, signum
    if _depth == 0:
        raise _exception()


def _unraisable(hook):
    """sys.unraisablehook that drops a KeyboardInterrupt lost in a finaliser (it is remembered, and raised again)."""

    def quiet(unraisable):
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            return
        hook(unraisable)

    return quiet


def install() -> None:
    """Take over SIGINT for this process (main thread only) and forget any earlier interrupt.

    A process started with SIGINT ignored keeps it ignored, as Unix programs do
    (a background job of a non-interactive shell is started so, that a Ctrl-C
    meant for the foreground does not stop it; Python itself keeps it ignored).
    """
    global _installed, _received, _signal
    if threading.current_thread() is not threading.main_thread():
        return
    _received, _signal = False, None
    if not _installed:
        for sig in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(sig) is not signal.SIG_IGN:
                signal.signal(sig, _handler)
        sys.unraisablehook = _unraisable(sys.unraisablehook)
        _installed = True


def terminated() -> bool:
    """Whether the interrupt that arrived was SIGTERM."""
    return _signal == signal.SIGTERM


def received() -> bool:
    """Whether an interrupt arrived since :func:`install` (raised or not)."""
    return _received


def check() -> None:
    """Raise KeyboardInterrupt if an interrupt arrived and was lost on its way (outside deferred blocks)."""
    if _received and _depth == 0:
        raise _exception()


@contextlib.contextmanager
def deferred():
    """An interrupt during the block waits until it is done; the block should be short (renames, a manifest).

    It is not raised at the end: what the block finished stands, and the caller
    (the command line, through :func:`received`) says the run finished first.
    """
    global _depth
    check()
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1


#: The signals a whole process group receives from a terminal (Ctrl-C) or a batch system (SIGTERM).
_GROUP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def held_from_children():
    """Block SIGINT and SIGTERM in this thread while it starts worker processes.

    A process inherits its parent's signal mask through fork and exec, so a
    worker starts with both blocked and a signal sent to the whole group waits in
    it until :func:`ignored_here` (its first step) drops it.  Without this, a
    Ctrl-C in the second or two of a worker's imports printed 20-100 lines of its
    traceback, and a worker that died so could leave the pool waiting for it.
    This process still hears the signal: another thread takes it, or it waits
    the few milliseconds of a start and is raised here when the block ends.
    """
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover  (not POSIX)
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _GROUP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def ignored_here(terminate: bool = False) -> None:
    """A worker's first step: ignore SIGINT (and SIGTERM, unless ``terminate``), then unblock both.

    A signal that reached the worker while it started (see
    :func:`held_from_children`) is dropped; ``terminate=True`` leaves SIGTERM
    to its default, for a helper that may simply die (the kernels' compiler).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL if terminate else signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _GROUP_SIGNALS)
