"""Compiled forward kinematics at the corners of the actuator-error box (numba): the sweeps' fast path.

The same numbers as :func:`workspace.robots.forward.nonlinear_errors_numpy` (the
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

#: Chord steps (on the nominal pose's J_x) before Newton's own (each with its J_x inverted).
CHORD_STEPS = 4


@jit(inline=True)
def _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, i, R, r, a, b, branch, serial_tol):
    """One chain's (ok, theta, K row) at one pose; not ok where it does not reach or is serially singular
    (``|J_theta,ii| < serial_tol a b``, as :func:`workspace.robots.kinematics.jacobians` flags it)."""
    reach, ct, sn, Dx, Dy, Dz, cx, cy = solve_chain(
        x, y, z, ca, sa, cphi[i], sphi[i], cpsi[i], spsi[i], R, r, a, b, branch
    )
    jt, k0, k1, k2, k3 = chain_row(Dx, Dy, Dz, ct, sn, cx, cy, cphi[i], sphi[i], a)
    return reach and abs(jt) >= serial_tol * a * b, math.atan2(sn, ct), k0, k1, k2, k3


@jit(inline=True)
def _ik4(x, y, z, al, cphi, sphi, cpsi, spsi, R, r, a, b, branch, serial_tol):
    """theta (4-tuple) and K (row-major 16-tuple) of one pose; ok False where a chain does not reach, or is
    serially singular."""
    ca = math.cos(al)
    sa = math.sin(al)
    o0, t0, a0, a1, a2, a3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 0, R, r, a, b, branch, serial_tol)
    o1, t1, b0, b1, b2, b3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 1, R, r, a, b, branch, serial_tol)
    o2, t2, c0, c1, c2, c3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 2, R, r, a, b, branch, serial_tol)
    o3, t3, d0, d1, d2, d3 = _chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, 3, R, r, a, b, branch, serial_tol)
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
def _elbow(ct, st, cphi, sphi, R, a):
    """The elbow B_i of a chain at the angle whose cosine and sine are ct, st (x, y, z)."""
    c = a * ct
    return (R + c) * cphi, (R + c) * sphi, a * st


@jit(inline=True)
def _turned(c, s, cd, sd):
    """cos and sin of an angle plus another, from both's cosines and sines."""
    return c * cd - s * sd, s * cd + c * sd


@jit(inline=True)
def _cos_sin_near(c0, s0, d):
    """cos and sin of al0 + d from those of al0: a Taylor series of d where it is small (exact to 1e-20
    below 0.01 rad, and no trigonometry in Newton's loop), else the library's."""
    if abs(d) < 0.01:
        d2 = d * d
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)))
        sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))))
    else:
        cd = math.cos(d)
        sd = math.sin(d)
    return _turned(c0, s0, cd, sd)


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
def _closure(x, y, z, ca, sa, E, cpsi, spsi, r, b):
    """g (4-tuple) and J_x (row-major 16-tuple) of the closure |C_i(X) - B_i| = b with the elbows E fixed
    (the platform turned by the angle whose cosine and sine are ca, sa)."""
    g0, a0, a1, a2, a3 = _closure_row(x, y, z, ca, sa, cpsi[0], spsi[0], r, E[0], E[1], E[2], b)
    g1, b0, b1, b2, b3 = _closure_row(x, y, z, ca, sa, cpsi[1], spsi[1], r, E[3], E[4], E[5], b)
    g2, c0, c1, c2, c3 = _closure_row(x, y, z, ca, sa, cpsi[2], spsi[2], r, E[6], E[7], E[8], b)
    g3, d0, d1, d2, d3 = _closure_row(x, y, z, ca, sa, cpsi[3], spsi[3], r, E[9], E[10], E[11], b)
    return (g0, g1, g2, g3), (a0, a1, a2, a3, b0, b1, b2, b3, c0, c1, c2, c3, d0, d1, d2, d3)


@jit(inline=True)
def _elbows(c, s, cphi, sphi, R, a):
    """The four elbows at the angles whose cosines and sines are c, s (4-tuples), as a 12-tuple (x, y, z each)."""
    e0 = _elbow(c[0], s[0], cphi[0], sphi[0], R, a)
    e1 = _elbow(c[1], s[1], cphi[1], sphi[1], R, a)
    e2 = _elbow(c[2], s[2], cphi[2], sphi[2], R, a)
    e3 = _elbow(c[3], s[3], cphi[3], sphi[3], R, a)
    return (e0[0], e0[1], e0[2], e1[0], e1[1], e1[2], e2[0], e2[1], e2[2], e3[0], e3[1], e3[2])


@jit(inline=True)
def _jtheta(x, y, z, ca, sa, cpsi, spsi, r, Bx, By, Bz, ct, st, cphi, sphi, a):
    """J_theta,ii = b_i . dB_i/dtheta of one chain (its sign is the IK branch it is on)."""
    bx = x + r * (cpsi * ca - spsi * sa) - Bx
    by = y + r * (spsi * ca + cpsi * sa) - By
    bz = z - Bz
    return a * (-st * (bx * cphi + by * sphi) + ct * bz)


@jit(inline=True)
def _jtheta_signs(x, y, z, ca, sa, E, c, s, cphi, sphi, cpsi, spsi, r, a):
    """The signs of the four J_theta,ii at a pose whose elbows are E at the angles of cosines and sines c, s."""
    j0 = _jtheta(x, y, z, ca, sa, cpsi[0], spsi[0], r, E[0], E[1], E[2], c[0], s[0], cphi[0], sphi[0], a)
    j1 = _jtheta(x, y, z, ca, sa, cpsi[1], spsi[1], r, E[3], E[4], E[5], c[1], s[1], cphi[1], sphi[1], a)
    j2 = _jtheta(x, y, z, ca, sa, cpsi[2], spsi[2], r, E[6], E[7], E[8], c[2], s[2], cphi[2], sphi[2], a)
    j3 = _jtheta(x, y, z, ca, sa, cpsi[3], spsi[3], r, E[9], E[10], E[11], c[3], s[3], cphi[3], sphi[3], a)
    return (j0 > 0.0, j1 > 0.0, j2 > 0.0, j3 > 0.0)


@jit(inline=True)
def _same_branches(x, y, z, ca, sa, E, c, s, sg, cphi, sphi, cpsi, spsi, r, a):
    """Whether every chain of the pose is on the IK branch of the nominal pose (signs ``sg``)."""
    g = _jtheta_signs(x, y, z, ca, sa, E, c, s, cphi, sphi, cpsi, spsi, r, a)
    return g[0] == sg[0] and g[1] == sg[1] and g[2] == sg[2] and g[3] == sg[3]


@jit
def fk_corner_kernel(X, e, phi, psi, R, r, a, b, branch, tol, steps, lin_tol, serial_tol, out):
    """For each pose of X (N, 4): out (N, 6) = nonlinear position [mm], orientation [rad] errors, the
    first-order ones, solved (0/1), linear model valid (0/1); NaN errors where unreachable, serially singular
    (``serial_tol``) or failed.

    Each corner's pose solves the closure equations |C_i(X) - B_i(theta*_i)| = b with the elbows at the
    corner's angles, by Newton on J_x (no IK inside the loop); the answer is kept when every chain's
    J_theta,ii has the nominal pose's sign (the robot's working mode) and det J_x kept its sign (its
    assembly mode).
    """
    N = X.shape[0]
    cphi, sphi, cpsi, spsi = chain_trig(phi, psi)
    scale = a + b
    ce = (math.cos(e[0]), math.cos(e[1]), math.cos(e[2]), math.cos(e[3]))
    se = (math.sin(e[0]), math.sin(e[1]), math.sin(e[2]), math.sin(e[3]))
    for t in range(N):
        x0, y0, z0, al0 = X[t, 0], X[t, 1], X[t, 2], X[t, 3]
        ok, th, K0 = _ik4(x0, y0, z0, al0, cphi, sphi, cpsi, spsi, R, r, a, b, branch, serial_tol)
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
        ct = (math.cos(th[0]), math.cos(th[1]), math.cos(th[2]), math.cos(th[3]))
        st = (math.sin(th[0]), math.sin(th[1]), math.sin(th[2]), math.sin(th[3]))
        ca0 = math.cos(al0)
        sa0 = math.sin(al0)
        E0 = _elbows(ct, st, cphi, sphi, R, a)
        detx0, Jx0inv = inverse4(_closure(x0, y0, z0, ca0, sa0, E0, cpsi, spsi, r, b)[1])
        sg = _jtheta_signs(x0, y0, z0, ca0, sa0, E0, ct, st, cphi, sphi, cpsi, spsi, r, a)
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
            # the corner's angles th + e s, as cosines and sines (no trigonometry per corner)
            c0, n0 = _turned(ct[0], st[0], ce[0], s0 / e[0] * se[0])
            c1, n1 = _turned(ct[1], st[1], ce[1], s1 / e[1] * se[1])
            c2, n2 = _turned(ct[2], st[2], ce[2], s2 / e[2] * se[2])
            c3, n3 = _turned(ct[3], st[3], ce[3], s3 / e[3] * se[3])
            cc = (c0, c1, c2, c3)
            sc = (n0, n1, n2, n3)
            E = _elbows(cc, sc, cphi, sphi, R, a)
            x, y, z, al = x0 + f0, y0 + f1, z0 + f2, al0 + f3
            done = False
            detk = detx0
            # chord steps first, on the nominal pose's J_x (the corner is micrometres away: each step gains
            # about the ratio of that to the distance from a singularity), then Newton where they stall
            for k in range(steps + CHORD_STEPS):
                ca, sa = _cos_sin_near(ca0, sa0, al - al0)
                g, Jx = _closure(x, y, z, ca, sa, E, cpsi, spsi, r, b)
                Jinv = Jx0inv
                if k >= CHORD_STEPS:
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
            ca, sa = _cos_sin_near(ca0, sa0, al - al0)
            if done and k < CHORD_STEPS:  # the assembly mode where the chord steps ended
                detk = inverse4(_closure(x, y, z, ca, sa, E, cpsi, spsi, r, b)[1])[0]
            if done:  # the same working mode: no J_theta,ii changed sign (the elbows did not flip)
                done = _same_branches(x, y, z, ca, sa, E, cc, sc, sg, cphi, sphi, cpsi, spsi, r, a)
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


def run_fk_corners(robot, X, tol: float, steps: int, lin_tol: float, serial_tol: float) -> CornerErrors:
    """Run :func:`fk_corner_kernel` on validated poses X of shape (..., 4) of a 4-chain robot."""
    batch = X.shape[:-1]
    Xf = np.ascontiguousarray(X.reshape((-1, 4)), dtype=np.float64)
    out = np.empty((len(Xf), 6))
    e = np.ascontiguousarray(robot.actuator_error, dtype=np.float64)
    fk_corner_kernel(Xf, e, *chain_geometry(robot), tol, steps, lin_tol, serial_tol, out)
    cols = [out[:, c].reshape(batch) for c in range(6)]
    return CornerErrors(*cols[:4], cols[4] > 0.5, cols[5] > 0.5)
