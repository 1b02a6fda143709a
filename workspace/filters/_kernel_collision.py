"""Compiled collision tests (numba): segment-segment distance, the paper's projection test, the conveyor.

Scalar forms of :mod:`workspace.filters.collision` (the numpy reference; the tests
hold the two together, and the segment distance against python-fcl).
"""

from __future__ import annotations

import numpy as np

from sensitivity._jit import jit


@jit
def seg_dist(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, parallel_eps):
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
def paper_hit(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, reach, parallel_eps, ext1, ext2):
    """The paper's projection test (see :func:`workspace.filters.collision.paper_collides`).

    ``ext1``, ``ext2``: lengths [mm] each segment is taken longer by at both ends
    (0: the paper's strict reading; the radii: its thickness counted at the ends).
    """
    d1x, d1y, d1z = q1x - p1x, q1y - p1y, q1z - p1z
    d2x, d2y, d2z = q2x - p2x, q2y - p2y, q2z - p2z
    rx, ry, rz = p1x - p2x, p1y - p2y, p1z - p2z
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    bb = d1x * d2x + d1y * d2y + d1z * d2z
    c = d1x * rx + d1y * ry + d1z * rz
    denom = a * e - bb * bb
    u1 = ext1 / np.sqrt(a)  # the extensions as parameters of each segment
    u2 = ext2 / np.sqrt(e)
    if not (denom > parallel_eps * a * e):
        t0 = f / e
        t1 = (f + bb) / e
        w = ext1 / np.sqrt(e)  # segment 1 longer by ext1, along segment 2's line
        if max(t0, t1) + w < -u2 or min(t0, t1) - w > 1.0 + u2:
            return False
        gx, gy, gz = rx - d2x * t0, ry - d2y * t0, rz - d2z * t0
        return np.sqrt(gx * gx + gy * gy + gz * gz) < reach
    s = (bb * f - c * e) / denom
    t = (a * f - bb * c) / denom
    if s < -u1 or s > 1.0 + u1 or t < -u2 or t > 1.0 + u2:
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
def conveyor_dist(py, pz, qy, qz, y_lo, y_hi, z_top):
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


@jit(inline=True)
def clears(gap, reach):
    """Whether a lower bound ``gap`` of a distance shows it at least ``reach``, with 1e-9 of it to spare (so that
    rounding cannot turn a touching body into a miss): then the distance need not be measured."""
    return gap >= reach + 1e-9 * (1.0 + reach)


@jit
def near_conveyor(py, pz, qy, qz, con, reach):
    """Whether the y-z segment pq comes closer than ``reach`` to the conveyor box of ``con``: a segment wholly
    at least ``reach`` above its top is not measured (its distance is at least that height)."""
    if clears(con.z_top - max(pz, qz), reach):
        return False
    return conveyor_dist(py, pz, qy, qz, con.y_lo, con.y_hi, con.z_top) < reach


@jit
def segment_distance_kernel(P1, Q1, P2, Q2, parallel_eps, out):
    """:func:`_seg_dist` over stacks of segments (N, 3), for the tests."""
    for t in range(P1.shape[0]):
        out[t] = seg_dist(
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
def cyl_dist(px, py, pz, cx, cy, radius, z_lo, z_hi):
    """Distance of a point to a solid vertical cylinder (0 inside), scalar form."""
    dr = max(np.sqrt((px - cx) * (px - cx) + (py - cy) * (py - cy)) - radius, 0.0)
    dz = max(z_lo - pz, pz - z_hi, 0.0)
    return np.sqrt(dr * dr + dz * dz)


@jit
def capsule_enters_cylinder(px, py, pz, qx, qy, qz, reach, cx, cy, radius, z_lo, z_hi):
    """Whether segment pq comes closer than ``reach`` to a solid vertical cylinder.

    Golden section on the distance along the segment (convex), stopped as soon
    as the answer is sure: a point closer than ``reach`` (it enters), or a
    lower bound of the minimum at least ``reach`` (the distance is 1-Lipschitz
    in space, so over the bracket it falls at most |pq| times its width below
    the best value seen).  See :func:`workspace.filters.plates.segment_cylinder_distance`.
    """
    dx, dy, dz = qx - px, qy - py, qz - pz
    # two lower bounds of the distance first, in closed form: the gap between the segment's z range and the
    # cylinder's, and the 2-D gap between the segment seen from above and the disc
    if clears(max(z_lo - max(pz, qz), min(pz, qz) - z_hi), reach):
        return False
    ux, uy = px - cx, py - cy
    dd = dx * dx + dy * dy
    t = min(1.0, max(0.0, -(ux * dx + uy * dy) / dd)) if dd > 0.0 else 0.0
    ex, ey = ux + t * dx, uy + t * dy
    if clears(np.sqrt(ex * ex + ey * ey) - radius, reach):
        return False
    length = np.sqrt(dx * dx + dy * dy + dz * dz)
    fp = cyl_dist(px, py, pz, cx, cy, radius, z_lo, z_hi)
    fq = cyl_dist(qx, qy, qz, cx, cy, radius, z_lo, z_hi)
    if fp < reach or fq < reach:
        return True
    if min(fp, fq) - length >= reach:
        return False
    g = 0.6180339887498949
    lo, hi = 0.0, 1.0
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa = cyl_dist(px + dx * a, py + dy * a, pz + dz * a, cx, cy, radius, z_lo, z_hi)
    fb = cyl_dist(px + dx * b, py + dy * b, pz + dz * b, cx, cy, radius, z_lo, z_hi)
    for _ in range(200):
        if fa < reach or fb < reach:
            return True
        if min(fa, fb) - length * (hi - lo) >= reach:
            return False
        if hi - lo < 1e-18:
            break
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = cyl_dist(px + dx * a, py + dy * a, pz + dz * a, cx, cy, radius, z_lo, z_hi)
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = cyl_dist(px + dx * b, py + dy * b, pz + dz * b, cx, cy, radius, z_lo, z_hi)
    return min(fa, fb) < reach


@jit
def beyond_point(px, py, pz, qx, qy, qz, length):
    """The start of segment pq's part from ``length`` past p on (q where the segment is shorter)."""
    dx, dy, dz = qx - px, qy - py, qz - pz
    n = np.sqrt(dx * dx + dy * dy + dz * dz)
    if n <= length:
        return qx, qy, qz
    f = length / n
    return px + dx * f, py + dy * f, pz + dz * f


@jit
def rises_into(ax, ay, dx, dy, dz, radius, thickness):
    """Whether the segment from (ax, ay, 0) along (dx, dy, dz) enters the plate (see plates.rises_into)."""
    if not dz < 0.0:
        return False
    t1 = min(1.0, thickness / -dz)
    dd = dx * dx + dy * dy
    t = min(max(-(ax * dx + ay * dy) / dd, 0.0), t1) if dd > 0.0 else 0.0
    px = ax + t * dx
    py = ay + t * dy
    return px * px + py * py < radius * radius


@jit
def tool_or_plate_meets_base(x, y, z, tip, half, Rb, top, bod):
    """Whether the tool (P down to ``tip``) enters the base plate (radius Rb, from z = ``top`` to 0), or the
    platform plate (half thickness ``half``) comes within the clearance of it (both kernels' last body tests)."""
    gap = bod.clearance
    if capsule_enters_cylinder(x, y, z, x, y, tip, bod.tool_radius + gap, 0.0, 0.0, Rb, top, 0.0):
        return True
    apart_xy = np.sqrt(x * x + y * y) - Rb - bod.disc_radius
    apart_z = max(z - half, top - (z + half))
    if apart_xy < 0.0 and apart_z < 0.0:
        return True
    dr = max(apart_xy, 0.0)
    dz = max(apart_z, 0.0)
    return np.sqrt(dr * dr + dz * dz) < gap


@jit
def platform_enters_conveyor(y, z, bod, con):
    """Whether the platform disc or the tool of a platform at (y, z) enters the conveyor box (seen along x)."""
    # platform disc seen along x: |y' - y| <= disc radius, |z' - z| <= thickness / 2
    if max(con.y_lo - y, y - con.y_hi) < bod.disc_radius and z + 0.5 * bod.disc_thickness > con.z_top:
        return True
    tip_centre = z + bod.tool_length - bod.tool_radius
    return near_conveyor(y, z, y, tip_centre, con, bod.tool_radius)


@jit
def arm_meets_plate_or_tool(ax, ay, bx, by, bz, x, y, z, tip, half, bod, parallel_eps):
    """Whether the upper arm from (ax, ay, 0) to its elbow (bx, by, bz) enters the platform plate (half thickness
    ``half`` about z) or comes near the tool (P down to ``tip``): the arm's body tests of both kernels."""
    gap = bod.clearance
    if capsule_enters_cylinder(
        ax, ay, 0.0, bx, by, bz, bod.arm_radius + gap, x, y, bod.disc_radius, z - half, z + half
    ):
        return True
    return seg_dist(x, y, z, x, y, tip, ax, ay, 0.0, bx, by, bz, parallel_eps) < bod.tool_radius + bod.arm_radius + gap
