"""Exception types of the sensitivity engine.

Every error is a ``ValueError`` so that callers who do not care about the
distinction can catch one type; the command line turns any of them into a
one-line message and exit status 2.
"""


class SensitivityError(ValueError):
    """Bad input to the sensitivity engine (shape, index sets, method)."""


class RankDeficientError(SensitivityError):
    """A Jacobian ``K`` is not of full column rank (a parallel singularity).

    Raised only with ``on_singular="raise"``; with ``on_singular="inf"`` the
    pose is flagged ``"singular"`` and its sensitivities are ``inf``.
    """
