"""Compiled inverse kinematics + inverse Jacobian (numba), the sweep's fast path.

The same equations as :mod:`workspace.kinematics` (which stays the readable
reference; the tests hold the two against each other), fused per pose and
free of per-chain trigonometry: with ``cos gamma = d_x / rho`` and
``cos beta = k / rho``, ``theta = gamma -+ beta`` gives ``cos theta`` and
``sin theta`` by the angle-difference formulas.
"""

from __future__ import annotations

import numpy as np

try:
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

OK, UNREACHABLE, SERIAL = 0, 1, 2


#: LLVM may fuse multiply-adds and reorder sums; NaN and inf keep their IEEE
#: meaning (no "nnan" / "ninf"), since NaN marks missing poses.
FASTMATH = {"contract", "reassoc", "nsz", "arcp"}


def _jit(f):
    if not HAVE_NUMBA:  # pragma: no cover
        return f
    # error_model="numpy": IEEE division (inf/NaN) instead of a zero check per division
    return numba.njit(cache=True, nogil=True, error_model="numpy", fastmath=FASTMATH)(f)


@_jit
def ik_kernel(X, phi, psi, R, r, a, b, branch, serial_tol, want_theta, theta, K, status):
    """theta (N, m) and K (N, m, 4) of poses X (N, 4); status OK / UNREACHABLE / SERIAL.

    ``psi = phi + delta`` are the attachment angles at alpha = 0; ``branch`` is
    +1 for elbow out, -1 for elbow in.  Unreachable and serially singular poses
    get NaN in K (and NaN theta when unreachable).
    """
    N = X.shape[0]
    m = phi.shape[0]
    cphi = np.cos(phi)
    sphi = np.sin(phi)
    cpsi = np.cos(psi)
    spsi = np.sin(psi)
    for t in range(N):
        x = X[t, 0]
        y = X[t, 1]
        z = X[t, 2]
        ca = np.cos(X[t, 3])
        sa = np.sin(X[t, 3])
        st = OK
        for i in range(m):
            # c_i = r (cos(psi_i + alpha), sin(psi_i + alpha), 0)
            cx = r * (cpsi[i] * ca - spsi[i] * sa)
            cy = r * (spsi[i] * ca + cpsi[i] * sa)
            Dx = x + cx - R * cphi[i]
            Dy = y + cy - R * sphi[i]
            Dz = z
            dx = Dx * cphi[i] + Dy * sphi[i]
            k = (Dx * Dx + Dy * Dy + Dz * Dz + a * a - b * b) / (2.0 * a)
            rho = np.sqrt(dx * dx + Dz * Dz)
            if not (abs(k) <= rho) or rho == 0.0:
                st = UNREACHABLE
                break
            cg = dx / rho
            sg = Dz / rho
            cb = k / rho
            sb = np.sqrt(max(0.0, 1.0 - cb * cb)) * branch
            ct = cg * cb + sg * sb  # cos(gamma - branch*beta)
            sn = sg * cb - cg * sb
            if want_theta:
                theta[t, i] = np.arctan2(sn, ct)
            # b_i = C_i - B_i, B_i = A_i + a (cos theta u_i + sin theta e_z)
            bx = Dx - a * ct * cphi[i]
            by = Dy - a * ct * sphi[i]
            bz = Dz - a * sn
            # J_theta = b_i . a (-sin theta u_i + cos theta e_z)
            jt = a * (-sn * (bx * cphi[i] + by * sphi[i]) + ct * bz)
            if abs(jt) < serial_tol * a * b:
                st = SERIAL
            inv = 1.0 / jt
            K[t, i, 0] = bx * inv
            K[t, i, 1] = by * inv
            K[t, i, 2] = bz * inv
            K[t, i, 3] = (bx * -cy + by * cx) * inv  # b_i . (e_z x c_i)
        status[t] = st
        if st != OK:
            for i in range(m):
                K[t, i, 0] = np.nan
                K[t, i, 1] = np.nan
                K[t, i, 2] = np.nan
                K[t, i, 3] = np.nan
                if want_theta and st == UNREACHABLE:
                    theta[t, i] = np.nan


def run_ik(robot, X, want_theta=True):
    """Run :func:`ik_kernel` on poses of shape (..., 4).

    Returns
    -------
    theta : (..., m) or None, K : (..., m, 4), status : (...) int8
    """
    from .kinematics import SERIAL_TOL

    batch = X.shape[:-1]
    Xf = np.ascontiguousarray(X.reshape((-1, 4)), dtype=np.float64)
    N, m = Xf.shape[0], robot.m
    phi = np.asarray(robot.base_angles, dtype=np.float64)
    psi = phi + np.asarray(robot.platform_offsets, dtype=np.float64)
    theta = np.empty((N, m) if want_theta else (0, m))
    K = np.empty((N, m, 4))
    status = np.empty(N, dtype=np.int8)
    ik_kernel(
        Xf, phi, psi, float(robot.base_radius), float(robot.platform_radius),
        float(robot.upper_arm), float(robot.forearm), 1.0 if robot.elbow == "out" else -1.0,
        SERIAL_TOL, want_theta, theta, K, status,
    )
    return (
        theta.reshape(batch + (m,)) if want_theta else None,
        K.reshape(batch + (m, 4)),
        status.reshape(batch),
    )
