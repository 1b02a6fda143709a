"""Compiled closed forms of the kinetostatic capability (numba) for a stack of square K: the pipeline's fast path.

The formulas of :mod:`sensitivity.capability` (the numpy reference; the tests hold the two together), per pose:
the speeds from K's rows, the forces from the columns of J = K^-1 by pivoted elimination, with the engine's rank
test (:func:`rcond` of the equilibrated K, RCOND_MIN): a K of lower rank holds no force in some direction (0).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test HAVE_NUMBA here)
from ._kernel_linalg import equilibrate, invert, rcond
from ._kernel_minors import minors3, minors4, to_array, trusted
from ._validate import RCOND_MIN


@jit(inline=True)
def _every_direction(M, idx, bound, by_row):
    """1 / max over joints i of |M_i on the coordinates idx|_2 / bound_i: a joint a row of M (K, by_row) or a
    column (J)."""
    worst = 0.0
    for i in range(bound.shape[0]):
        acc = 0.0
        for k in idx:
            acc += ((M[i, k] if by_row else M[k, i]) / bound[i]) ** 2
        worst = max(worst, acc)
    return 1.0 / math.sqrt(worst)


@jit(inline=True)
def _along(M, j, bound, by_row):
    """1 / max over joints i of |M_ij| / bound_i (joints as in :func:`_every_direction`)."""
    most = 0.0
    for i in range(bound.shape[0]):
        most = max(most, abs(M[i, j] if by_row else M[j, i]) / bound[i])
    return 1.0 / most


@jit(inline=True)
def _figures(M, trans, rot, bound, by_row, every, axes, about, t):
    """Pose t's figures from M (K's rows, or J's columns): every direction, along each translation axis, about
    each rotation axis."""
    every[t] = _every_direction(M, trans, bound, by_row)
    for a in range(trans.shape[0]):
        axes[t, a] = _along(M, trans[a], bound, by_row)
    for a in range(rot.shape[0]):
        about[t, a] = _along(M, rot[a], bound, by_row)


@jit
def capability_kernel(K, trans, rot, rate, effort, speed, speed_axes, rotation_speed, force, force_axes, torque):
    """Every closed-form capability of K (N, n, n); outputs as :class:`sensitivity.capability.Capability`'s."""
    N, m, n = K.shape
    W = np.empty((n, n))
    Ji = np.empty((n, n))
    ri = np.empty(n)
    cn = np.empty(n)
    for t in range(N):
        Kt = K[t]
        total = 0.0
        for i in range(m):
            for j in range(n):
                total += Kt[i, j]
        if math.isnan(total):
            speed[t] = force[t] = np.nan
            speed_axes[t, :] = rotation_speed[t, :] = force_axes[t, :] = torque[t, :] = np.nan
            continue
        _figures(Kt, trans, rot, rate, True, speed, speed_axes, rotation_speed, t)
        # by minors where they are trusted (their rcond is then far above RCOND_MIN), else by pivoted
        # elimination with the engine's rank test
        regular = False
        if n == 3:
            _, det, J, rc, deq = minors3(Kt)
            regular = det != 0.0 and trusted(rc, deq)
            if regular:
                to_array(J, Ji, 3)
        elif n == 4:
            _, det, J, rc, deq = minors4(Kt)
            regular = det != 0.0 and trusted(rc, deq)
            if regular:
                to_array(J, Ji, 4)
        if not regular:
            regular = invert(Kt, W, Ji) != 0.0
        if regular:
            equilibrate(Kt, ri, cn)
            regular = rcond(Kt, Ji, ri, cn) >= RCOND_MIN
        if not regular:  # some direction is held by no torque
            force[t] = 0.0
            force_axes[t, :] = torque[t, :] = 0.0
            continue
        _figures(Ji, trans, rot, effort, False, force, force_axes, torque, t)
