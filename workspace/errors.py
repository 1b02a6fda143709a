"""Exception types of the workspace package."""


class RobotFileError(ValueError):
    """A robot description (TOML file or keyword) is malformed; the message names the field."""


class PoseError(ValueError):
    """Poses of the wrong shape or with non-numbers."""
