"""Kinematic sensitivities and kinetostatic indices of any inverse Jacobian K.

Pure mathematics on ``K`` (shape ``(..., m, n)``, ``thetadot = K xdot``): it
knows nothing of delta robots.  The caller says which columns of K are
rotational and which translational.
"""

from ._validate import RCOND_MIN, SIGMA_KEYS
from .approximations import APPROXIMATES, svd_approximations
from .convex import support_lower_bound
from .errors import InputError, RankDeficientError, SensitivityError
from .indices import condition_number, dexterity, manipulability, surely_regular
from .kinematic import kinematic_sensitivity, kinetostatic_indices
from .result import SensitivityResult
from .vertices import polytope_vertices
from .worst import WorstCase, worst_case

__all__ = [
    "APPROXIMATES",
    "RCOND_MIN",
    "SIGMA_KEYS",
    "InputError",
    "RankDeficientError",
    "SensitivityError",
    "SensitivityResult",
    "WorstCase",
    "condition_number",
    "dexterity",
    "kinematic_sensitivity",
    "kinetostatic_indices",
    "manipulability",
    "polytope_vertices",
    "support_lower_bound",
    "surely_regular",
    "svd_approximations",
    "worst_case",
]
