"""The result of a sensitivity computation: values with their per-pose status."""

from __future__ import annotations

import numpy as np

#: Status strings (per pose).  Anything other than ``OK`` comes with NaN or inf
#: values, never with a number presented as exact.
OK = "ok"
NAN_INPUT = "nan_input"  # K had NaN entries (e.g. an unreachable pose)
SINGULAR = "singular"  # K not of full column rank: sensitivities are inf

#: The same statuses as the compiled kernels write them (int8), one code per name.
CODE_OK, CODE_NAN_INPUT, CODE_SINGULAR = 0, 1, 2
STATUS_OF_CODE = (OK, NAN_INPUT, SINGULAR)


class SensitivityResult(dict):
    """Mapping ``"sigma_{p|r}_{c}_{f}"`` -> ndarray of shape ``(...)``.

    Attributes
    ----------
    status : ndarray of str, shape (...)
        ``"ok"``, ``"nan_input"``, ``"singular"`` or, for the convex method, a
        solver status such as ``"solver:MaxIterations"`` or ``"certificate"``
        (the per-pose duality gap or feasibility check failed).  Values are
        NaN wherever the status is not ``"ok"`` (``inf`` for ``"singular"``).
    method : str
        ``"closed"`` or ``"convex"``.
    """

    def __init__(self, values: dict, status: np.ndarray, method: str):
        super().__init__(values)
        self.status = status
        self.method = method

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the poses with exact values, shape (...)."""
        return self.status == OK

    def __repr__(self) -> str:
        shape = self.status.shape
        return f"SensitivityResult(method={self.method!r}, shape={shape}, keys={list(self)})"


def status_from_codes(codes: np.ndarray) -> np.ndarray:
    """Status strings (same shape) from the kernels' CODE_* array."""
    return np.asarray(np.array(STATUS_OF_CODE)[codes])


def status_from_masks(nan: np.ndarray, singular: np.ndarray) -> np.ndarray:
    """Status strings (same shape) from the NaN-input and singular masks."""
    return status_from_codes(np.where(nan, CODE_NAN_INPUT, np.where(singular, CODE_SINGULAR, CODE_OK)))
