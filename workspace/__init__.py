"""The robot and its workspace: geometry, kinematics, the filters, grids and sweeps.

Frame at the base centre, z down (workspace points have z > 0); lengths in
mm, angles in rad (degrees only at the user's edge, see :mod:`.units`).  The
model is docs/model.md.
"""

from .errors import EmptyWorkspaceError, ParameterError, PoseError, RobotFileError
from .geometry import PARALLEL_EPS, SERIAL_TOL
from .indices import PARALLEL_TOL, ROTATION, TRANSLATION, Accuracy, robot_accuracy, robot_indices
from .kinematics import inverse_jacobian, inverse_kinematics, jacobians
from .robot import Robot
from .usable import UsableCylinder, usable_cylinder

__all__ = [
    "PARALLEL_EPS",
    "PARALLEL_TOL",
    "ROTATION",
    "SERIAL_TOL",
    "TRANSLATION",
    "Accuracy",
    "EmptyWorkspaceError",
    "ParameterError",
    "PoseError",
    "Robot",
    "UsableCylinder",
    "RobotFileError",
    "inverse_jacobian",
    "inverse_kinematics",
    "jacobians",
    "robot_accuracy",
    "robot_indices",
    "usable_cylinder",
]
