"""Exception types of the sensitivity engine, and the root of every deltasens input error.

Every error caused by the caller's input is an :class:`InputError` (a
``ValueError``), so a front end can tell bad input (the command line: one
line, exit status 2) from a fault of the environment (``OSError``) and from a
bug (anything else).  The workspace package derives its own errors from it.
"""


class InputError(ValueError):
    """Bad input to deltasens: the message names what was wrong and what was expected."""


class SensitivityError(InputError):
    """Bad input to the sensitivity engine (shape, index sets, method)."""


class RankDeficientError(SensitivityError):
    """A Jacobian ``K`` is not of full column rank (a parallel singularity).

    Raised only with ``on_singular="raise"``; with ``on_singular="inf"`` the
    pose is flagged ``"singular"`` and its sensitivities are ``inf``.
    """
