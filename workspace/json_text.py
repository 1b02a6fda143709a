"""JSON text the way every output of the project is written: an undefined number is null, never NaN.

JSON has no NaN or infinity (Python's ``json`` writes them as bare ``NaN``,
which other readers refuse).  Every non-finite float becomes null; the
document says why beside it (a status, a reason).
"""

from __future__ import annotations

import json
import math

import numpy as np


def finite_or_none(value):
    """``value`` with every non-finite float (NaN, inf, numpy scalars too) replaced by None, recursively."""
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    if isinstance(value, np.ndarray):
        return finite_or_none(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def json_text(doc, **options) -> str:
    """``json.dumps`` of ``doc`` with non-finite numbers as null (and refused if any slipped through)."""
    return json.dumps(finite_or_none(doc), allow_nan=False, **options)
