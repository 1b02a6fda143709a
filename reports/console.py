"""The ``deltasens`` console script: a Ctrl-C while the command's modules load gives the one line of any interrupt.

Loading the command line takes 1-2 s (numpy, scipy, numba, the kernels); a
Ctrl-C or SIGTERM then, before :func:`reports.cli.main` takes the signals over,
printed the interpreter's traceback of whatever import it stopped (15-50 lines).
This module imports nothing heavy, holds the signals while the rest loads
(remembering each one, in case a module being loaded swallows what it raised),
and hands over to :func:`reports.cli.main`.
"""

import signal
import sys

_SIGNALS = (signal.SIGINT, signal.SIGTERM)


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
            from .cli import main as run
        finally:
            for sig, handler in before.items():
                signal.signal(sig, handler)
    except (_Stopped, KeyboardInterrupt):  # (the interpreter's own, between the restore and the hand-over)
        return _stopped(signal.SIGTERM in _came)
    if _came:  # raised, and swallowed on its way by a module being loaded
        return _stopped(signal.SIGTERM in _came)
    return run(argv)


def _stopped(terminated: bool) -> int:
    what = "terminated (SIGTERM)" if terminated else "interrupted"
    sys.stderr.write(f"deltasens: error: {what} while starting; nothing was written\n")
    return 143 if terminated else 130
