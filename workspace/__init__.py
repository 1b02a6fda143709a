"""The robot: geometry, inverse kinematics and Jacobians of the 4-DOF delta robot.

Frame at the base centre, z down (workspace points have z > 0); lengths in
mm, angles in rad (degrees only at the user's edge, see :mod:`.units`).
"""

from .errors import PoseError, RobotFileError
from .indices import PARALLEL_TOL, ROTATION, TRANSLATION, robot_indices
from .kinematics import SERIAL_TOL, inverse_jacobian, inverse_kinematics, jacobians
from .robot import Robot

__all__ = [
    "PARALLEL_TOL",
    "ROTATION",
    "SERIAL_TOL",
    "TRANSLATION",
    "PoseError",
    "Robot",
    "RobotFileError",
    "inverse_jacobian",
    "inverse_kinematics",
    "jacobians",
    "robot_indices",
]
