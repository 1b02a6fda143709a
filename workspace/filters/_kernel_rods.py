"""Compiled link, body and conveyor tests of a robot whose forearms are parallelograms (a delta3): two rods each.

The twins of :func:`workspace.filters._kernel_classify`'s single-rod tests for forearms made of two rods, B_i C_i
moved by +h w_i and -h w_i (h half the parallelogram's width, w_i the actuated axis; docs/model.md 17).  Apart
from them so that the 4-RUU robot's kernels stay as they were (their loops over two links a chain, unrolled).
"""

from __future__ import annotations

from sensitivity._jit import jit

from ._kernel_collision import (
    arm_meets_plate_or_tool,
    beyond_point,
    capsule_enters_cylinder,
    near_conveyor,
    paper_hit,
    platform_enters_conveyor,
    rises_into,
    seg_dist,
    tool_or_plate_meets_base,
)


@jit
def rod_link_ends(link, i, Ax, Ay, B, C, cphi, sphi, h):
    """End points (p, q) of link ``link`` of chain i: 0 the upper arm A_i B_i, 1 and 2 the parallelogram's rods,
    B_i C_i moved by +h w_i and by -h w_i, w_i = (-sin phi_i, cos phi_i, 0) the actuated axis."""
    if link == 0:
        return Ax[i], Ay[i], 0.0, B[i, 0], B[i, 1], B[i, 2]
    d = h if link == 1 else -h
    ox, oy = -sphi[i] * d, cphi[i] * d
    return B[i, 0] + ox, B[i, 1] + oy, B[i, 2], C[i, 0] + ox, C[i, 1] + oy, C[i, 2]


@jit
def _clamp01(v):
    return min(1.0, max(0.0, v))


@jit
def offsets_near(p1x, p1y, p1z, d1x, d1y, d1z, o1x, o1y, o1z, p2x, p2y, p2z, d2x, d2y, d2z, o2x, o2y, o2z, two1, reach,
                 parallel_eps):  # fmt: skip
    """Whether a segment p1 + s d1 moved by +o1 or (``two1``) by -o1 comes closer than ``reach`` to p2 + t d2 moved by
    +o2 or -o2 (s, t in [0, 1]): the parallel rods of parallelograms, an arm against a parallelogram's two rods.

    :func:`seg_dist` (Ericson, RTCD 5.1.9) of each pair, on what the pairs share: the directions, so the Gram
    entries and the denominator are computed once, and the products with r are those of the unmoved pair plus
    the offsets' (r = p1 - p2 + k o1 - n o2).  A segment that is a point (a tool no longer than its radius) takes
    :func:`seg_dist`'s own cases.
    """
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    tiny = 2.2250738585072014e-308
    if a <= tiny or e <= tiny:
        for k in (1.0, -1.0):
            if k < 0.0 and not two1:
                break
            for n in (1.0, -1.0):
                q1x, q1y, q1z = p1x + k * o1x, p1y + k * o1y, p1z + k * o1z
                q2x, q2y, q2z = p2x + n * o2x, p2y + n * o2y, p2z + n * o2z
                if seg_dist(q1x, q1y, q1z, q1x + d1x, q1y + d1y, q1z + d1z, q2x, q2y, q2z, q2x + d2x, q2y + d2y,
                            q2z + d2z, parallel_eps) < reach:  # fmt: skip
                    return True
        return False
    bb = d1x * d2x + d1y * d2y + d1z * d2z
    denom = a * e - bb * bb
    skew = denom > parallel_eps * a * e
    rx0, ry0, rz0 = p1x - p2x, p1y - p2y, p1z - p2z
    c0 = d1x * rx0 + d1y * ry0 + d1z * rz0
    f0 = d2x * rx0 + d2y * ry0 + d2z * rz0
    c1 = d1x * o1x + d1y * o1y + d1z * o1z
    c2 = d1x * o2x + d1y * o2y + d1z * o2z
    f1 = d2x * o1x + d2y * o1y + d2z * o1z
    f2 = d2x * o2x + d2y * o2y + d2z * o2z
    reach2 = reach * reach
    for k in (1.0, -1.0):
        if k < 0.0 and not two1:
            break
        for n in (1.0, -1.0):
            rx = rx0 + k * o1x - n * o2x
            ry = ry0 + k * o1y - n * o2y
            rz = rz0 + k * o1z - n * o2z
            c = c0 + k * c1 - n * c2
            f = f0 + k * f1 - n * f2
            s = _clamp01((bb * f - c * e) / denom) if skew else 0.0
            t = (bb * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / a)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((bb - c) / a)
            ex = rx + d1x * s - d2x * t
            ey = ry + d1y * s - d2y * t
            ez = rz + d1z * s - d2z * t
            if ex * ex + ey * ey + ez * ez < reach2:
                return True
    return False


@jit
def rods_collide(m, Ax, Ay, B, C, cphi, sphi, bod, paper, parallel_eps):
    """Whether any two links of different chains (arms and rods) come closer than their radii plus the clearance.

    In the exact test, an arm against the other chain's two rods, and the four pairs of two parallelograms' rods,
    are measured on what they share (:func:`offsets_near`).
    """
    if paper:
        return _rods_collide_paper(m, Ax, Ay, B, C, cphi, sphi, bod, paper, parallel_eps)
    h = bod.rod_offset
    gap = bod.clearance
    ra, rf = bod.arm_radius, bod.forearm_radius
    for i in range(m):
        oix, oiy = -sphi[i] * h, cphi[i] * h
        dix, diy, diz = C[i, 0] - B[i, 0], C[i, 1] - B[i, 1], C[i, 2] - B[i, 2]
        for j in range(i + 1, m):
            if seg_dist(Ax[i], Ay[i], 0.0, B[i, 0], B[i, 1], B[i, 2], Ax[j], Ay[j], 0.0, B[j, 0], B[j, 1], B[j, 2],
                        parallel_eps) < 2.0 * ra + gap:  # fmt: skip
                return True
            ojx, ojy = -sphi[j] * h, cphi[j] * h
            djx, djy, djz = C[j, 0] - B[j, 0], C[j, 1] - B[j, 1], C[j, 2] - B[j, 2]
            for p, q in ((i, j), (j, i)):  # the arm of one against the other's rods
                oqx, oqy = (ojx, ojy) if q == j else (oix, oiy)
                dqx, dqy, dqz = (djx, djy, djz) if q == j else (dix, diy, diz)
                if offsets_near(Ax[p], Ay[p], 0.0, B[p, 0] - Ax[p], B[p, 1] - Ay[p], B[p, 2], 0.0, 0.0, 0.0,
                                B[q, 0], B[q, 1], B[q, 2], dqx, dqy, dqz, oqx, oqy, 0.0, False, ra + rf + gap,
                                parallel_eps):  # fmt: skip
                    return True
            if offsets_near(B[i, 0], B[i, 1], B[i, 2], dix, diy, diz, oix, oiy, 0.0,
                            B[j, 0], B[j, 1], B[j, 2], djx, djy, djz, ojx, ojy, 0.0, True, 2.0 * rf + gap,
                            parallel_eps):  # fmt: skip
                return True
    return False


@jit
def _rods_collide_paper(m, Ax, Ay, B, C, cphi, sphi, bod, paper, parallel_eps):
    """:func:`rods_collide` by the paper's projection test (``paper`` 1: strict, 2: each segment longer by its
    radius at both ends), pair by pair: it measures no distance, so no pair can be skipped by one."""
    h = bod.rod_offset
    for i in range(m):
        for j in range(i + 1, m):
            for k in range(3):
                p1x, p1y, p1z, q1x, q1y, q1z = rod_link_ends(k, i, Ax, Ay, B, C, cphi, sphi, h)
                r1 = bod.arm_radius if k == 0 else bod.forearm_radius
                for n in range(3):
                    p2x, p2y, p2z, q2x, q2y, q2z = rod_link_ends(n, j, Ax, Ay, B, C, cphi, sphi, h)
                    r2 = bod.arm_radius if n == 0 else bod.forearm_radius
                    rsum = r1 + r2 + bod.clearance
                    e1 = r1 if paper == 2 else 0.0
                    e2 = r2 if paper == 2 else 0.0
                    args = (rsum, parallel_eps, e1, e2)
                    if paper_hit(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, *args):
                        return True
    return False


@jit
def rod_bodies_collide(m, x, y, z, Ax, Ay, B, C, cphi, sphi, bod, parallel_eps):
    """Whether a link or the tool enters a plate, the tool touches a link, or the plates touch.

    The tests of :func:`workspace.filters.plates.body_collision`, in the same order (each of a parallelogram's
    rods as a forearm).
    """
    gap = bod.clearance
    half = 0.5 * bod.disc_thickness
    tip = z + bod.tool_length - bod.tool_radius
    Rb = bod.base_plate_radius
    for i in range(m):
        for k in (1, 2):
            bx, by, bz, cx, cy, cz = rod_link_ends(k, i, Ax, Ay, B, C, cphi, sphi, bod.rod_offset)
            # the platform plate: the forearm beyond its joint
            sx, sy, sz = beyond_point(cx, cy, cz, bx, by, bz, bod.forearm_radius)
            reach = bod.forearm_radius + gap
            if capsule_enters_cylinder(sx, sy, sz, bx, by, bz, reach, x, y, bod.disc_radius, z - half, z + half):
                return True
        # the platform plate: the arm whole
        if arm_meets_plate_or_tool(Ax[i], Ay[i], B[i, 0], B[i, 1], B[i, 2], x, y, z, tip, half, bod, parallel_eps):
            return True
        # the tool against the forearm's two rods
        h = bod.rod_offset
        reach = bod.tool_radius + bod.forearm_radius + gap
        dx, dy, dz = C[i, 0] - B[i, 0], C[i, 1] - B[i, 1], C[i, 2] - B[i, 2]
        if offsets_near(x, y, z, 0.0, 0.0, tip - z, 0.0, 0.0, 0.0, B[i, 0], B[i, 1], B[i, 2], dx, dy, dz,
                        -sphi[i] * h, cphi[i] * h, 0.0, False, reach, parallel_eps):  # fmt: skip
            return True
    if Rb <= 0.0:
        return False
    top = -bod.base_plate_thickness
    for i in range(m):
        # the base plate: the arm rising into it from its shoulder, the forearm whole
        if rises_into(Ax[i], Ay[i], B[i, 0] - Ax[i], B[i, 1] - Ay[i], B[i, 2], Rb, bod.base_plate_thickness):
            return True
        for k in (1, 2):
            bx, by, bz, cx, cy, cz = rod_link_ends(k, i, Ax, Ay, B, C, cphi, sphi, bod.rod_offset)
            if min(bz, cz) > bod.forearm_radius + gap:
                continue  # the whole capsule below the plate's face z = 0
            if capsule_enters_cylinder(bx, by, bz, cx, cy, cz, bod.forearm_radius + gap, 0.0, 0.0, Rb, top, 0.0):
                return True
    return tool_or_plate_meets_base(x, y, z, tip, half, Rb, top, bod)


@jit
def rods_enter_conveyor(m, y, z, Ax, Ay, B, C, cphi, sphi, bod, con):
    """Whether an arm, a forearm (each rod of a parallelogram), the platform disc or the tool enters the conveyor."""
    for i in range(m):
        if near_conveyor(Ay[i], 0.0, B[i, 1], B[i, 2], con, bod.arm_radius):
            return True
        for k in (1, 2):
            _, by, bz, _, cy, cz = rod_link_ends(k, i, Ax, Ay, B, C, cphi, sphi, bod.rod_offset)
            if near_conveyor(by, bz, cy, cz, con, bod.forearm_radius):
                return True
    return platform_enters_conveyor(y, z, bod, con)
