"""Compiled forward kinematics at the corners of the actuator-error box (numba): the sweeps' fast path.

The same numbers as :func:`workspace.forward.nonlinear_errors_numpy` (the
readable reference, Newton on the IK; the tests hold the two against each
other), by another route, fused per pose: the IK and K at the nominal pose,
then for each of the 16 corners ``theta0 + e s`` the elbows are fixed at the
corner's angles and Newton solves the closure equations ``|C_i - B_i| = b`` on
J_x (no trigonometry but alpha's in the loop) from the first-order image
``X0 + J0 e s``; the answer's elbows must be on the nominal pose's branches
(the sign of every J_theta,ii: the working mode) and det J_x keep its sign
(the assembly mode).
For the 4-chain robot only (a redundant robot's corners are over-determined).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sensitivity._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test HAVE_NUMBA here)
from sensitivity._kernel_linalg import inverse4

from ._kernel_ik import chain_geometry, chain_row, chain_trig, solve_chain


@jit(inline=True)
def _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, i, R, r, a, b, branch):
    """One chain's (ok, theta, K row) at one pose."""
    reach, ct, sn, Dx, Dy, Dz, cx, cy = solve_chain(
        x, y, z, ca, sa, cphi[i], sphi[i], cpsi[i], spsi[i], R, r, a, b, branch
    )
    jt, k0, k1, k2, k3 = chain_row(Dx, Dy, Dz, ct, sn, cx, cy, cphi[i], sphi[i], a)
    return reach, math.atan2(sn, ct), k0, k1, k2, k3


@jit(inline=True)
def _ik4(x, y, z, al, cphi, sphi, cpsi, spsi, R, r, a, b, branch):
    """theta (4-tuple) and K (row-major 16-tuple) of one pose; ok False where a chain does not reach."""
    ca = math.cos(al)
    sa = math.sin(al)
    o0, t0, a0, a1, a2, a3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 0, R, r, a, b, branch)
    o1, t1, b0, b1, b2, b3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 1, R, r, a, b, branch)
    o2, t2, c0, c1, c2, c3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 2, R, r, a, b, branch)
    o3, t3, d0, d1, d2, d3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 3, R, r, a, b, branch)
    K = (a0, a1, a2, a3, b0, b1, b2, b3, c0, c1, c2, c3, d0, d1, d2, d3)
    return o0 and o1 and o2 and o3, (t0, t1, t2, t3), K


@jit(inline=True)
def _wrap(d):
    return (d + math.pi) % (2.0 * math.pi) - math.pi


@jit(inline=True)
def _mul(J, v0, v1, v2, v3):
    """J v for a row-major 16-tuple J."""
    return (
        J[0] * v0 + J[1] * v1 + J[2] * v2 + J[3] * v3,
        J[4] * v0 + J[5] * v1 + J[6] * v2 + J[7] * v3,
        J[8] * v0 + J[9] * v1 + J[10] * v2 + J[11] * v3,
        J[12] * v0 + J[13] * v1 + J[14] * v2 + J[15] * v3,
    )


@jit(inline=True)
def _elbow(th, cphi, sphi, R, a):
    """The elbow B_i of a chain at the angle th (x, y, z)."""
    c = a * math.cos(th)
    return (R + c) * cphi, (R + c) * sphi, a * math.sin(th)


@jit(inline=True)
def _closure_row(x, y, z, ca, sa, cpsi, spsi, r, Bx, By, Bz, b):
    """(g, row) of one chain: g = (|C - B|^2 - b^2) / 2 and its gradient in X, the chain's row of J_x."""
    cx = r * (cpsi * ca - spsi * sa)
    cy = r * (spsi * ca + cpsi * sa)
    bx = x + cx - Bx
    by = y + cy - By
    bz = z - Bz
    return 0.5 * (bx * bx + by * by + bz * bz - b * b), bx, by, bz, by * cx - bx * cy


@jit(inline=True)
def _closure(x, y, z, al, E, cpsi, spsi, r, b):
    """g (4-tuple) and J_x (row-major 16-tuple) of the closure |C_i(X) - B_i| = b with the elbows E fixed."""
    ca = math.cos(al)
    sa = math.sin(al)
    g0, a0, a1, a2, a3 = _closure_row(x, y, z, ca, sa, cpsi[0], spsi[0], r, E[0], E[1], E[2], b)
    g1, b0, b1, b2, b3 = _closure_row(x, y, z, ca, sa, cpsi[1], spsi[1], r, E[3], E[4], E[5], b)
    g2, c0, c1, c2, c3 = _closure_row(x, y, z, ca, sa, cpsi[2], spsi[2], r, E[6], E[7], E[8], b)
    g3, d0, d1, d2, d3 = _closure_row(x, y, z, ca, sa, cpsi[3], spsi[3], r, E[9], E[10], E[11], b)
    return (g0, g1, g2, g3), (a0, a1, a2, a3, b0, b1, b2, b3, c0, c1, c2, c3, d0, d1, d2, d3)


@jit(inline=True)
def _elbows(t0, t1, t2, t3, cphi, sphi, R, a):
    """The four elbows at the angles t0..t3, as a 12-tuple (x, y, z each)."""
    e0 = _elbow(t0, cphi[0], sphi[0], R, a)
    e1 = _elbow(t1, cphi[1], sphi[1], R, a)
    e2 = _elbow(t2, cphi[2], sphi[2], R, a)
    e3 = _elbow(t3, cphi[3], sphi[3], R, a)
    return (e0[0], e0[1], e0[2], e1[0], e1[1], e1[2], e2[0], e2[1], e2[2], e3[0], e3[1], e3[2])


@jit(inline=True)
def _jtheta(x, y, z, ca, sa, cpsi, spsi, r, Bx, By, Bz, th, cphi, sphi, a):
    """J_theta,ii = b_i . dB_i/dtheta of one chain (its sign is the IK branch it is on)."""
    bx = x + r * (cpsi * ca - spsi * sa) - Bx
    by = y + r * (spsi * ca + cpsi * sa) - By
    bz = z - Bz
    s = math.sin(th)
    c = math.cos(th)
    return a * (-s * (bx * cphi + by * sphi) + c * bz)


@jit(inline=True)
def _jtheta_signs(x, y, z, al, E, t0, t1, t2, t3, cphi, sphi, cpsi, spsi, r, a):
    """The signs of the four J_theta,ii at a pose whose elbows are E at the angles t0..t3, as a 4-tuple."""
    ca = math.cos(al)
    sa = math.sin(al)
    j0 = _jtheta(x, y, z, ca, sa, cpsi[0], spsi[0], r, E[0], E[1], E[2], t0, cphi[0], sphi[0], a)
    j1 = _jtheta(x, y, z, ca, sa, cpsi[1], spsi[1], r, E[3], E[4], E[5], t1, cphi[1], sphi[1], a)
    j2 = _jtheta(x, y, z, ca, sa, cpsi[2], spsi[2], r, E[6], E[7], E[8], t2, cphi[2], sphi[2], a)
    j3 = _jtheta(x, y, z, ca, sa, cpsi[3], spsi[3], r, E[9], E[10], E[11], t3, cphi[3], sphi[3], a)
    return (j0 > 0.0, j1 > 0.0, j2 > 0.0, j3 > 0.0)


@jit(inline=True)
def _same_branches(x, y, z, al, E, t0, t1, t2, t3, sg, cphi, sphi, cpsi, spsi, r, a):
    """Whether every chain of the pose is on the IK branch of the nominal pose (signs ``sg``)."""
    s = _jtheta_signs(x, y, z, al, E, t0, t1, t2, t3, cphi, sphi, cpsi, spsi, r, a)
    return s[0] == sg[0] and s[1] == sg[1] and s[2] == sg[2] and s[3] == sg[3]


@jit
def fk_corner_kernel(X, e, phi, psi, R, r, a, b, branch, tol, steps, lin_tol, out):
    """For each pose of X (N, 4): out (N, 6) = nonlinear position [mm], orientation [rad] errors, the
    first-order ones, solved (0/1), linear model valid (0/1); NaN errors where unreachable or failed.

    Each corner's pose solves the closure equations |C_i(X) - B_i(theta*_i)| = b with the elbows at the
    corner's angles, by Newton on J_x (no IK inside the loop); the answer is kept when every chain's
    J_theta,ii has the nominal pose's sign (the robot's working mode) and det J_x kept its sign (its
    assembly mode).
    """
    N = X.shape[0]
    cphi, sphi, cpsi, spsi = chain_trig(phi, psi)
    scale = a + b
    for t in range(N):
        x0, y0, z0, al0 = X[t, 0], X[t, 1], X[t, 2], X[t, 3]
        ok, th, K0 = _ik4(x0, y0, z0, al0, cphi, sphi, cpsi, spsi, R, r, a, b, branch)
        det0 = 0.0
        J0 = K0
        if ok:
            det0, J0 = inverse4(K0)
        if not ok or not (det0 != 0.0) or not math.isfinite(det0):
            for c in range(6):
                out[t, c] = np.nan
            out[t, 4] = 0.0
            out[t, 5] = 0.0
            continue
        E0 = _elbows(th[0], th[1], th[2], th[3], cphi, sphi, R, a)
        detx0 = inverse4(_closure(x0, y0, z0, al0, E0, cpsi, spsi, r, b)[1])[0]
        sg = _jtheta_signs(x0, y0, z0, al0, E0, th[0], th[1], th[2], th[3], cphi, sphi, cpsi, spsi, r, a)
        pos = 0.0
        ori = 0.0
        lpos = 0.0
        lori = 0.0
        solved = True
        for s in range(16):
            s0 = e[0] * (1.0 if s & 1 else -1.0)
            s1 = e[1] * (1.0 if s & 2 else -1.0)
            s2 = e[2] * (1.0 if s & 4 else -1.0)
            s3 = e[3] * (1.0 if s & 8 else -1.0)
            f0, f1, f2, f3 = _mul(J0, s0, s1, s2, s3)
            lpos = max(lpos, math.sqrt(f0 * f0 + f1 * f1 + f2 * f2))
            lori = max(lori, abs(f3))
            if not solved:
                continue
            E = _elbows(th[0] + s0, th[1] + s1, th[2] + s2, th[3] + s3, cphi, sphi, R, a)
            x, y, z, al = x0 + f0, y0 + f1, z0 + f2, al0 + f3
            done = False
            detk = detx0
            for _ in range(steps):
                g, Jx = _closure(x, y, z, al, E, cpsi, spsi, r, b)
                detk, Jinv = inverse4(Jx)
                if not (detk != 0.0) or not math.isfinite(detk):
                    break
                d0, d1, d2, d3 = _mul(Jinv, g[0], g[1], g[2], g[3])
                x -= d0
                y -= d1
                z -= d2
                al -= d3
                if max(max(abs(d0), abs(d1)), abs(d2)) / scale + abs(d3) < tol:
                    done = True
                    break
            if done:  # the same working mode: no J_theta,ii changed sign (the elbows did not flip)
                done = _same_branches(
                    x, y, z, al, E, th[0] + s0, th[1] + s1, th[2] + s2, th[3] + s3, sg, cphi, sphi, cpsi, spsi, r, a
                )
            if not done or (detk > 0.0) != (detx0 > 0.0):  # no pose here, or another assembly mode
                solved = False
                continue
            dx, dy, dz = x - x0, y - y0, z - z0
            pos = max(pos, math.sqrt(dx * dx + dy * dy + dz * dz))
            ori = max(ori, abs(_wrap(al - al0)))
        out[t, 2] = lpos
        out[t, 3] = lori
        out[t, 4] = 1.0 if solved else 0.0
        if solved:
            out[t, 0] = pos
            out[t, 1] = ori
            valid = abs(pos - lpos) <= lin_tol * lpos and abs(ori - lori) <= lin_tol * lori
            out[t, 5] = 1.0 if valid else 0.0
        else:
            out[t, 0] = np.nan
            out[t, 1] = np.nan
            out[t, 5] = 0.0


class CornerErrors(NamedTuple):
    """What :func:`run_fk_corners` returns, each with the poses' batch shape (...)."""

    position: np.ndarray  # [mm]
    orientation: np.ndarray  # [rad]
    linear_position: np.ndarray  # [mm]
    linear_orientation: np.ndarray  # [rad]
    solved: np.ndarray  # bool
    valid: np.ndarray  # bool


def run_fk_corners(robot, X, tol: float, steps: int, lin_tol: float) -> CornerErrors:
    """Run :func:`fk_corner_kernel` on validated poses X of shape (..., 4) of a 4-chain robot."""
    batch = X.shape[:-1]
    Xf = np.ascontiguousarray(X.reshape((-1, 4)), dtype=np.float64)
    out = np.empty((len(Xf), 6))
    e = np.ascontiguousarray(robot.actuator_error, dtype=np.float64)
    fk_corner_kernel(Xf, e, *chain_geometry(robot), tol, steps, lin_tol, out)
    cols = [out[:, c].reshape(batch) for c in range(6)]
    return CornerErrors(*cols[:4], cols[4] > 0.5, cols[5] > 0.5)
