"""Compiled closed forms of the kinetostatic capability (numba) for a stack of square K: the pipeline's fast path.

The formulas of :mod:`sensitivity.capability` (the numpy reference; the tests hold the two together), per pose:
the speeds from K's rows, the forces from the columns of J = K^-1 by pivoted elimination, with the engine's rank
test (:func:`rcond` of the equilibrated K, RCOND_MIN): a K of lower rank holds no force in some direction (0).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test HAVE_NUMBA here)
from ._kernel_block import _rcond4
from ._kernel_linalg import ADJUGATE_RCOND, MINORS_DET_MIN, equilibrate, inverse4, invert, rcond
from ._kernel_tri import _inverse3, _rcond3
from ._validate import RCOND_MIN


@jit(inline=True)
def _trusted(rc, deq):
    """Whether an inverse by minors is trusted, as the closed-form kernels trust it."""
    return rc >= ADJUGATE_RCOND and deq >= MINORS_DET_MIN


@jit
def _minors3(Kt, Ji):
    """J = K^-1 into Ji by the 3x3 adjugate where trusted; False (Ji meaningless) elsewhere."""
    A = (Kt[0, 0], Kt[0, 1], Kt[0, 2], Kt[1, 0], Kt[1, 1], Kt[1, 2], Kt[2, 0], Kt[2, 1], Kt[2, 2])
    det, J = _inverse3(A)
    if det == 0.0:
        return False
    rc, deq = _rcond3(A, J, det)
    if not _trusted(rc, deq):
        return False
    for k in range(9):
        Ji[k // 3, k % 3] = J[k]
    return True


@jit
def _minors4(Kt, Ji):
    """J = K^-1 into Ji by the 4x4 adjugate where trusted; False (Ji meaningless) elsewhere."""
    A = (
        Kt[0, 0], Kt[0, 1], Kt[0, 2], Kt[0, 3], Kt[1, 0], Kt[1, 1], Kt[1, 2], Kt[1, 3],
        Kt[2, 0], Kt[2, 1], Kt[2, 2], Kt[2, 3], Kt[3, 0], Kt[3, 1], Kt[3, 2], Kt[3, 3],
    )  # fmt: skip
    det, J = inverse4(A)
    if det == 0.0:
        return False
    rc, deq = _rcond4(A, J, det)
    if not _trusted(rc, deq):
        return False
    for k in range(16):
        Ji[k // 4, k % 4] = J[k]
    return True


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
        worst = 0.0
        for i in range(m):
            acc = 0.0
            for j in trans:
                acc += (Kt[i, j] / rate[i]) ** 2
            worst = max(worst, acc)
        speed[t] = 1.0 / math.sqrt(worst)
        for a in range(trans.shape[0]):
            most = 0.0
            for i in range(m):
                most = max(most, abs(Kt[i, trans[a]]) / rate[i])
            speed_axes[t, a] = 1.0 / most
        for a in range(rot.shape[0]):
            most = 0.0
            for i in range(m):
                most = max(most, abs(Kt[i, rot[a]]) / rate[i])
            rotation_speed[t, a] = 1.0 / most
        # by minors where they are trusted (their rcond is then far above RCOND_MIN), else by pivoted
        # elimination with the engine's rank test
        regular = _minors4(Kt, Ji) if n == 4 else _minors3(Kt, Ji) if n == 3 else False
        if not regular:
            regular = invert(Kt, W, Ji) != 0.0
        if regular:
            equilibrate(Kt, ri, cn)
            regular = rcond(Kt, Ji, ri, cn) >= RCOND_MIN
        if not regular:  # some direction is held by no torque
            force[t] = 0.0
            force_axes[t, :] = torque[t, :] = 0.0
            continue
        worst = 0.0
        for i in range(n):
            acc = 0.0
            for k in trans:
                acc += (Ji[k, i] / effort[i]) ** 2
            worst = max(worst, acc)
        force[t] = 1.0 / math.sqrt(worst)
        for a in range(trans.shape[0]):
            most = 0.0
            for i in range(n):
                most = max(most, abs(Ji[trans[a], i]) / effort[i])
            force_axes[t, a] = 1.0 / most
        for a in range(rot.shape[0]):
            most = 0.0
            for i in range(n):
                most = max(most, abs(Ji[rot[a], i]) / effort[i])
            torque[t, a] = 1.0 / most
