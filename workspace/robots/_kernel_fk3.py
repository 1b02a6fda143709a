"""A delta3's exact errors at the corners of its actuator-error box, compiled (numba).

The twin of :func:`workspace.robots.delta3.corner_errors` (numpy, the readable reference the tests hold this
to): per point, the inverse kinematics and K = J_theta^-1 J_x of the general chain's compiled kernel
(:mod:`workspace.robots._kernel_ik`, at alpha 0 with every offset 0) and K's inverse, then at each of the
8 corners theta0 + e s (s in {-1, 1}^3) the closed-form forward kinematics (the intersection of three spheres
of radius b, the point below their centres' plane) and the first-order image J (e s) beside it.  Without
numba the numpy reference is used.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sensitivity._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test HAVE_NUMBA here)
from sensitivity._kernel_linalg import invert3

from ._kernel_ik import chain_row, solve_chain

#: A point's own angles must give back the point to this share of R + a + b (the working assembly).
SELF_TOL = 1e-9


@jit
def _forward(t0, t1, t2, cphi, sphi, R, r, a, b, scale):
    """(found, x, y, z) of the angles (t0, t1, t2): the trilateration of :func:`delta3.forward_kinematics`."""
    S = np.empty((3, 3))
    S[0, 2], S[1, 2], S[2, 2] = a * math.sin(t0), a * math.sin(t1), a * math.sin(t2)
    reach = (R + a * math.cos(t0) - r, R + a * math.cos(t1) - r, R + a * math.cos(t2) - r)
    for i in range(3):
        S[i, 0] = reach[i] * cphi[i]
        S[i, 1] = reach[i] * sphi[i]
    d12x, d12y, d12z = S[1, 0] - S[0, 0], S[1, 1] - S[0, 1], S[1, 2] - S[0, 2]
    d13x, d13y, d13z = S[2, 0] - S[0, 0], S[2, 1] - S[0, 1], S[2, 2] - S[0, 2]
    d = math.sqrt(d12x * d12x + d12y * d12y + d12z * d12z)
    if not (d > 1e-12 * scale):
        return False, 0.0, 0.0, 0.0
    ex, ey, ez = d12x / d, d12y / d, d12z / d
    i = ex * d13x + ey * d13y + ez * d13z
    wx, wy, wz = d13x - i * ex, d13y - i * ey, d13z - i * ez
    j = math.sqrt(wx * wx + wy * wy + wz * wz)
    if not (j > 1e-12 * scale):
        return False, 0.0, 0.0, 0.0
    fx, fy, fz = wx / j, wy / j, wz / j
    nx, ny, nz = ey * fz - ez * fy, ez * fx - ex * fz, ex * fy - ey * fx
    x = d / 2.0
    y = (i * i + j * j) / (2.0 * j) - i * x / j
    h2 = b * b - x * x - y * y
    if not (h2 >= 0.0):
        return False, 0.0, 0.0, 0.0
    h = math.sqrt(h2) * (1.0 if nz >= 0.0 else -1.0)  # the mirror image below the spheres' plane (z down)
    return (
        True,
        S[0, 0] + x * ex + y * fx + h * nx,
        S[0, 1] + x * ey + y * fy + h * ny,
        S[0, 2] + x * ez + y * fz + h * nz,
    )


@jit
def corners_kernel(P, phi, R, r, a, b, branch, e, serial_tol, pos, lin, solved):
    """The corners' errors of points P (N, 3) [mm] into ``pos``, ``lin`` (N,) [mm] and ``solved`` (N,) bool."""
    N = P.shape[0]
    cphi, sphi = np.cos(phi), np.sin(phi)
    scale = R + a + b
    K = np.empty((3, 3))
    J = np.empty((3, 3))
    theta = np.empty(3)
    for t in range(N):
        px, py, pz = P[t, 0], P[t, 1], P[t, 2]
        ok = True
        for i in range(3):
            # the general chain's compiled IK and K row (alpha 0, every offset 0: psi_i = phi_i)
            reached, ct, st, Dx, Dy, Dz, cx, cy = solve_chain(
                px, py, pz, 1.0, 0.0, cphi[i], sphi[i], cphi[i], sphi[i], R, r, a, b, branch
            )
            if not reached:
                ok = False
                break
            jt, K[i, 0], K[i, 1], K[i, 2], _ = chain_row(Dx, Dy, Dz, ct, st, cx, cy, cphi[i], sphi[i], a)
            if abs(jt) < serial_tol * a * b:
                ok = False
                break
            theta[i] = math.atan2(st, ct)
        if not ok:
            pos[t] = np.nan
            lin[t] = np.nan
            solved[t] = False
            continue
        # J = K^-1 by the adjugate (np.linalg.inv's answer to rounding); a singular K has no finite J
        if invert3(K, J) == 0.0:
            J[:, :] = np.inf
        found, x, y, z = _forward(theta[0], theta[1], theta[2], cphi, sphi, R, r, a, b, scale)
        good = found and math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2) <= SELF_TOL * scale
        worst = -np.inf
        first = -np.inf
        for code in range(8):
            s0 = 1.0 if code & 4 else -1.0
            s1 = 1.0 if code & 2 else -1.0
            s2 = 1.0 if code & 1 else -1.0
            d0, d1, d2 = e[0] * s0, e[1] * s1, e[2] * s2
            gx = J[0, 0] * d0 + J[0, 1] * d1 + J[0, 2] * d2
            gy = J[1, 0] * d0 + J[1, 1] * d1 + J[1, 2] * d2
            gz = J[2, 0] * d0 + J[2, 1] * d1 + J[2, 2] * d2
            first = max(first, math.sqrt(gx * gx + gy * gy + gz * gz))
            if good:
                found, x, y, z = _forward(theta[0] + d0, theta[1] + d1, theta[2] + d2, cphi, sphi, R, r, a, b, scale)
                if found:
                    worst = max(worst, math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2))
                else:
                    good = False
        lin[t] = first
        pos[t] = worst if good else np.nan
        solved[t] = good


class Corners(NamedTuple):
    """What :func:`run_corners` returns, with the points' batch shape."""

    position_error_mm: np.ndarray
    linear_position_error_mm: np.ndarray
    solved: np.ndarray


def run_corners(robot, points, e, serial_tol) -> Corners:
    """:func:`corners_kernel` on validated points (..., 3) [mm] of a delta3 ``robot``, actuator errors ``e`` [rad]."""
    batch = points.shape[:-1]
    Pf = np.ascontiguousarray(points.reshape((-1, 3)), dtype=np.float64)
    N = Pf.shape[0]
    pos, lin, solved = np.empty(N), np.empty(N), np.empty(N, dtype=np.bool_)
    branch = 1.0 if robot.elbow == "out" else -1.0
    phi = np.ascontiguousarray(robot.base_angles, dtype=np.float64)
    geometry = (float(robot.base_radius), float(robot.platform_radius), float(robot.upper_arm), float(robot.forearm))
    e = np.ascontiguousarray(e, dtype=np.float64)
    corners_kernel(Pf, phi, *geometry, branch, e, float(serial_tol), pos, lin, solved)
    return Corners(pos.reshape(batch), lin.reshape(batch), solved.reshape(batch))
