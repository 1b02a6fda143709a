"""Exception types of the workspace package: bad input (:class:`~sensitivity.errors.InputError`), or a folder in use."""

from sensitivity.errors import InputError


class RobotFileError(InputError):
    """A robot description (TOML file or keyword) is malformed; the message names the field."""


class PoseError(InputError):
    """Poses of the wrong shape or with non-numbers."""


class ParameterError(InputError):
    """A function's argument breaks its rule.

    The message names the parameter as the library spells it (``step``,
    ``alpha``); :attr:`parameter` and :attr:`detail` let a front end (the
    command line) name its own flag instead.
    """

    def __init__(self, parameter: str, detail: str):
        super().__init__(f"`{parameter}`: {detail}")
        self.parameter = parameter
        self.detail = detail


class EmptyWorkspaceError(InputError):
    """The robot reaches no pose at all, so no grid can be laid over its workspace."""


class FolderBusyError(ParameterError):
    """Another deltasens run is writing to the output folder; the message names it (and the folder's parameter)."""


class TaskFileError(InputError):
    """A synthesis task file is malformed; the message names the field."""
