"""Exception types of the workspace package (all ``ValueError``: bad input, never a fault of the machine)."""


class RobotFileError(ValueError):
    """A robot description (TOML file or keyword) is malformed; the message names the field."""


class PoseError(ValueError):
    """Poses of the wrong shape or with non-numbers."""


class ParameterError(ValueError):
    """A function's argument breaks its rule.

    The message names the parameter as the library spells it (``step``,
    ``alpha``); :attr:`parameter` and :attr:`detail` let a front end (the
    command line) name its own flag instead.
    """

    def __init__(self, parameter: str, detail: str):
        super().__init__(f"`{parameter}`: {detail}")
        self.parameter = parameter
        self.detail = detail


class EmptyWorkspaceError(ValueError):
    """The robot reaches no pose of the region searched (a legal robot can; its analysis says so)."""
