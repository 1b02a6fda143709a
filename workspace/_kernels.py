"""Compiled inverse kinematics + inverse Jacobian (numba), the sweep's fast path.

The same equations as :mod:`workspace.kinematics` (which stays the readable
reference; the tests hold the two against each other), fused per pose and
free of per-chain trigonometry: with ``cos gamma = d_x / rho`` and
``cos beta = k / rho``, ``theta = gamma -+ beta`` gives ``cos theta`` and
``sin theta`` by the angle-difference formulas.
"""

from __future__ import annotations

import numpy as np

from sensitivity._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test _kernels.HAVE_NUMBA)

OK, UNREACHABLE, SERIAL = 0, 1, 2


@jit
def _solve_chain(x, y, z, ca, sa, cphi, sphi, cpsi, spsi, R, r, a, b, branch):
    """IK of one chain at one pose, without trigonometry.

    Returns ``ok, cos theta, sin theta, D (C_i - A_i), c_i (platform vector)``;
    ``ok`` is False when the chain cannot reach.
    """
    # c_i = r (cos(psi_i + alpha), sin(psi_i + alpha), 0)
    cx = r * (cpsi * ca - spsi * sa)
    cy = r * (spsi * ca + cpsi * sa)
    Dx = x + cx - R * cphi
    Dy = y + cy - R * sphi
    Dz = z
    dx = Dx * cphi + Dy * sphi
    k = (Dx * Dx + Dy * Dy + Dz * Dz + a * a - b * b) / (2.0 * a)
    rho = np.sqrt(dx * dx + Dz * Dz)
    if not (abs(k) <= rho) or rho == 0.0:
        return False, 0.0, 0.0, Dx, Dy, Dz, cx, cy
    cg = dx / rho
    sg = Dz / rho
    cb = k / rho
    sb = np.sqrt(max(0.0, 1.0 - cb * cb)) * branch
    return True, cg * cb + sg * sb, sg * cb - cg * sb, Dx, Dy, Dz, cx, cy


@jit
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
        ca = np.cos(X[t, 3])
        sa = np.sin(X[t, 3])
        st = OK
        for i in range(m):
            ok, ct, sn, Dx, Dy, Dz, cx, cy = _solve_chain(
                X[t, 0], X[t, 1], X[t, 2], ca, sa, cphi[i], sphi[i], cpsi[i], spsi[i], R, r, a, b, branch
            )
            if not ok:
                st = UNREACHABLE
                break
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


def _geometry(robot):
    """The chain geometry as the kernels take it: phi, psi = phi + delta, R, r, a, b, branch."""
    phi = np.asarray(robot.base_angles, dtype=np.float64)
    psi = phi + np.asarray(robot.platform_offsets, dtype=np.float64)
    dims = (float(robot.base_radius), float(robot.platform_radius), float(robot.upper_arm), float(robot.forearm))
    return (phi, psi, *dims, 1.0 if robot.elbow == "out" else -1.0)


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
    theta = np.empty((N, m) if want_theta else (0, m))
    K = np.empty((N, m, 4))
    status = np.empty(N, dtype=np.int8)
    ik_kernel(Xf, *_geometry(robot), SERIAL_TOL, want_theta, theta, K, status)
    return (
        theta.reshape(batch + (m,)) if want_theta else None,
        K.reshape(batch + (m, 4)),
        status.reshape(batch),
    )


@jit
def _seg_dist(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, parallel_eps):
    """Closest distance of two segments (Ericson, RTCD 5.1.9), scalar form."""
    d1x, d1y, d1z = q1x - p1x, q1y - p1y, q1z - p1z
    d2x, d2y, d2z = q2x - p2x, q2y - p2y, q2z - p2z
    rx, ry, rz = p1x - p2x, p1y - p2y, p1z - p2z
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    tiny = 2.2250738585072014e-308
    if a <= tiny and e <= tiny:
        s = 0.0
        t = 0.0
    elif a <= tiny:
        s = 0.0
        t = min(1.0, max(0.0, f / e))
    else:
        c = d1x * rx + d1y * ry + d1z * rz
        if e <= tiny:
            t = 0.0
            s = min(1.0, max(0.0, -c / a))
        else:
            bb = d1x * d2x + d1y * d2y + d1z * d2z
            denom = a * e - bb * bb
            s = min(1.0, max(0.0, (bb * f - c * e) / denom)) if denom > parallel_eps * a * e else 0.0
            t = (bb * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(1.0, max(0.0, -c / a))
            elif t > 1.0:
                t = 1.0
                s = min(1.0, max(0.0, (bb - c) / a))
    ex = rx + d1x * s - d2x * t
    ey = ry + d1y * s - d2y * t
    ez = rz + d1z * s - d2z * t
    return np.sqrt(ex * ex + ey * ey + ez * ez)


@jit
def _paper_hit(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, reach, parallel_eps):
    """The paper's projection test (see :func:`workspace.collision.paper_collides`)."""
    d1x, d1y, d1z = q1x - p1x, q1y - p1y, q1z - p1z
    d2x, d2y, d2z = q2x - p2x, q2y - p2y, q2z - p2z
    rx, ry, rz = p1x - p2x, p1y - p2y, p1z - p2z
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    bb = d1x * d2x + d1y * d2y + d1z * d2z
    c = d1x * rx + d1y * ry + d1z * rz
    denom = a * e - bb * bb
    if not (denom > parallel_eps * a * e):
        t0 = f / e
        t1 = (f + bb) / e
        if max(t0, t1) < 0.0 or min(t0, t1) > 1.0:
            return False
        gx, gy, gz = rx - d2x * t0, ry - d2y * t0, rz - d2z * t0
        return np.sqrt(gx * gx + gy * gy + gz * gz) < reach
    s = (bb * f - c * e) / denom
    t = (a * f - bb * c) / denom
    if s < 0.0 or s > 1.0 or t < 0.0 or t > 1.0:
        return False
    nx = d1y * d2z - d1z * d2y
    ny = d1z * d2x - d1x * d2z
    nz = d1x * d2y - d1y * d2x
    return abs(rx * nx + ry * ny + rz * nz) / np.sqrt(nx * nx + ny * ny + nz * nz) < reach


@jit
def _region_dist(y, z, y_lo, y_hi, z_top):
    dy = max(y_lo - y, y - y_hi, 0.0)
    dz = max(z_top - z, 0.0)
    return np.sqrt(dy * dy + dz * dz)


@jit
def _corner_dist(cy, cz, py, pz, qy, qz):
    dy = qy - py
    dz = qz - pz
    dd = dy * dy + dz * dz
    t = 0.0
    if dd > 0.0:
        t = min(1.0, max(0.0, ((cy - py) * dy + (cz - pz) * dz) / dd))
    ey = py + dy * t - cy
    ez = pz + dz * t - cz
    return np.sqrt(ey * ey + ez * ez)


@jit
def _conveyor_dist(py, pz, qy, qz, y_lo, y_hi, z_top):
    """Distance of the y-z segment pq to {y_lo <= y <= y_hi, z >= z_top}; 0 if they meet."""
    # Liang-Barsky clipping against the three half-planes
    t_lo = 0.0
    t_hi = 1.0
    dy = qy - py
    dz = qz - pz
    meets = True
    for j in range(3):
        if j == 0:
            coef, bound = -dy, py - y_lo
        elif j == 1:
            coef, bound = dy, y_hi - py
        else:
            coef, bound = -dz, pz - z_top
        if coef == 0.0:
            if bound < 0.0:
                meets = False
        elif coef > 0.0:
            t_hi = min(t_hi, bound / coef)
        else:
            t_lo = max(t_lo, bound / coef)
    if meets and t_lo <= t_hi:
        return 0.0
    d = min(_region_dist(py, pz, y_lo, y_hi, z_top), _region_dist(qy, qz, y_lo, y_hi, z_top))
    d = min(d, _corner_dist(y_lo, z_top, py, pz, qy, qz))
    return min(d, _corner_dist(y_hi, z_top, py, pz, qy, qz))


@jit
def segment_distance_kernel(P1, Q1, P2, Q2, parallel_eps, out):
    """:func:`_seg_dist` over stacks of segments (N, 3), for the tests."""
    for t in range(P1.shape[0]):
        out[t] = _seg_dist(
            P1[t, 0],
            P1[t, 1],
            P1[t, 2],
            Q1[t, 0],
            Q1[t, 1],
            Q1[t, 2],
            P2[t, 0],
            P2[t, 1],
            P2[t, 2],
            Q2[t, 0],
            Q2[t, 1],
            Q2[t, 2],
            parallel_eps,
        )


@jit
def classify_kernel(X, phi, psi, R, r, a, b, branch, serial_tol, lim, bod, con, paper, parallel_eps, out):
    """The workspace masks of poses X (N, 4), written to ``out`` (N, 5) bool.

    Columns: reachable (and not serially singular), within_limits,
    link_collision, conveyor_collision, collision_free.  ``lim`` = (theta_min,
    theta_max, cos elbow_min, sin tilt_max); ``bod`` = (arm radius, forearm radius,
    clearance, disc radius, disc thickness, tool radius, tool length); ``con`` =
    (enabled, y_lo, y_hi, z_top).
    """
    N = X.shape[0]
    m = phi.shape[0]
    cphi = np.cos(phi)
    sphi = np.sin(phi)
    cpsi = np.cos(psi)
    spsi = np.sin(psi)
    Ax = R * cphi
    Ay = R * sphi
    B = np.empty((m, 3))
    C = np.empty((m, 3))
    for t in range(N):
        x = X[t, 0]
        y = X[t, 1]
        z = X[t, 2]
        ca = np.cos(X[t, 3])
        sa = np.sin(X[t, 3])
        reach = True
        limits = True
        for i in range(m):
            ok, ct, sn, Dx, Dy, Dz, cx, cy = _solve_chain(
                x, y, z, ca, sa, cphi[i], sphi[i], cpsi[i], spsi[i], R, r, a, b, branch
            )
            if not ok:
                reach = False
                break
            B[i, 0] = Ax[i] + a * ct * cphi[i]
            B[i, 1] = Ay[i] + a * ct * sphi[i]
            B[i, 2] = a * sn
            C[i, 0] = x + cx
            C[i, 1] = y + cy
            C[i, 2] = z
            bx = C[i, 0] - B[i, 0]
            by = C[i, 1] - B[i, 1]
            bz = C[i, 2] - B[i, 2]
            jt = a * (-sn * (bx * cphi[i] + by * sphi[i]) + ct * bz)
            if abs(jt) < serial_tol * a * b:
                reach = False
                break
            th = np.arctan2(sn, ct)
            if th < lim[0] or th > lim[1]:
                limits = False
            # elbow angle >= elbow_min  <=>  cos(angle) <= cos(elbow_min)
            cos_elbow = ((Ax[i] - B[i, 0]) * bx + (Ay[i] - B[i, 1]) * by + (0.0 - B[i, 2]) * bz) / (a * b)
            if cos_elbow > lim[2]:
                limits = False
            # |asin(b_hat . w)| <= tilt_max  <=>  |b_hat . w| <= sin(tilt_max)
            if abs(-sphi[i] * bx + cphi[i] * by) / b > lim[3]:
                limits = False
        out[t, 0] = reach
        if not reach:
            out[t, 1] = False
            out[t, 2] = False
            out[t, 3] = False
            out[t, 4] = False
            continue
        out[t, 1] = limits
        # link collisions: every pair of links of two different chains
        link = False
        for i in range(m):
            for j in range(i + 1, m):
                for k in range(2):
                    for l2 in range(2):
                        if k == 0:
                            p1x, p1y, p1z = Ax[i], Ay[i], 0.0
                            q1x, q1y, q1z = B[i, 0], B[i, 1], B[i, 2]
                        else:
                            p1x, p1y, p1z = B[i, 0], B[i, 1], B[i, 2]
                            q1x, q1y, q1z = C[i, 0], C[i, 1], C[i, 2]
                        if l2 == 0:
                            p2x, p2y, p2z = Ax[j], Ay[j], 0.0
                            q2x, q2y, q2z = B[j, 0], B[j, 1], B[j, 2]
                        else:
                            p2x, p2y, p2z = B[j, 0], B[j, 1], B[j, 2]
                            q2x, q2y, q2z = C[j, 0], C[j, 1], C[j, 2]
                        rsum = bod[k] + bod[l2] + bod[2]
                        if paper:
                            hit = _paper_hit(
                                p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, rsum, parallel_eps
                            )
                        else:
                            hit = (
                                _seg_dist(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, parallel_eps)
                                < rsum
                            )
                        if hit:
                            link = True
                            break
                    if link:
                        break
                if link:
                    break
            if link:
                break
        out[t, 2] = link
        conv = False
        if con[0] > 0.5:
            y_lo, y_hi, z_top = con[1], con[2], con[3]
            for i in range(m):
                if _conveyor_dist(Ay[i], 0.0, B[i, 1], B[i, 2], y_lo, y_hi, z_top) < bod[0]:
                    conv = True
                if _conveyor_dist(B[i, 1], B[i, 2], C[i, 1], C[i, 2], y_lo, y_hi, z_top) < bod[1]:
                    conv = True
            # platform disc seen along x: |y' - y| <= disc radius, |z' - z| <= thickness / 2
            if max(y_lo - y, y - y_hi) < bod[3] and z + 0.5 * bod[4] > z_top:
                conv = True
            if _conveyor_dist(y, z, y, z + bod[6] - bod[5], y_lo, y_hi, z_top) < bod[5]:
                conv = True
        out[t, 3] = conv
        out[t, 4] = limits and not link and not conv


def run_classify(robot, X, paper=False):
    """Run :func:`classify_kernel` on poses (..., 4); returns a bool array (..., 5)."""
    from .collision import PARALLEL_EPS
    from .kinematics import SERIAL_TOL

    batch = X.shape[:-1]
    Xf = np.ascontiguousarray(X.reshape((-1, 4)), dtype=np.float64)
    L, Bd, Cv = robot.limits, robot.bodies, robot.conveyor
    lim = np.array([L.theta_min, L.theta_max, np.cos(L.elbow_min), np.sin(L.tilt_max)])
    bod = np.array(
        [
            Bd.arm_radius,
            Bd.forearm_radius,
            Bd.clearance,
            Bd.platform_disc_radius,
            Bd.platform_thickness,
            Bd.tool_radius,
            Bd.tool_length,
        ]
    )
    con = np.array([1.0 if Cv.enabled else 0.0, Cv.y_center - Cv.half_width, Cv.y_center + Cv.half_width, Cv.top_z])
    out = np.empty((Xf.shape[0], 5), dtype=np.bool_)
    classify_kernel(Xf, *_geometry(robot), SERIAL_TOL, lim, bod, con, bool(paper), PARALLEL_EPS, out)
    return out.reshape(batch + (5,))
