"""Compiled link, body and conveyor tests of a robot whose forearms are parallelograms (a delta3): two rods each.

The twins of :func:`workspace.filters._kernel_classify`'s single-rod tests for forearms made of two rods, B_i C_i
moved by +h w_i and -h w_i (h half the parallelogram's width, w_i the actuated axis; docs/model.md 17).  Apart
from them so that the 4-RUU robot's kernels stay as they were (their loops over two links a chain, unrolled).
"""

from __future__ import annotations

import numpy as np

from sensitivity._jit import jit

from ._kernel_collision import (
    arm_meets_plate_or_tool,
    beyond_point,
    capsule_enters_cylinder,
    conveyor_dist,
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
def _apart(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, reach):
    """Whether two segments' bounding spheres (about their midpoints, of half their lengths) are at least
    ``reach`` apart: then the segments are too (their distance is at least that of the spheres)."""
    gx = 0.5 * (p1x + q1x - p2x - q2x)
    gy = 0.5 * (p1y + q1y - p2y - q2y)
    gz = 0.5 * (p1z + q1z - p2z - q2z)
    h1 = 0.5 * np.sqrt((q1x - p1x) ** 2 + (q1y - p1y) ** 2 + (q1z - p1z) ** 2)
    h2 = 0.5 * np.sqrt((q2x - p2x) ** 2 + (q2y - p2y) ** 2 + (q2z - p2z) ** 2)
    r = reach + h1 + h2
    return gx * gx + gy * gy + gz * gz >= r * r


@jit
def _near(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, reach, parallel_eps):
    """Whether two segments come closer than ``reach``: their bounding spheres first, then the distance."""
    if _apart(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, reach):
        return False
    return seg_dist(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, parallel_eps) < reach


@jit
def rods_collide(m, Ax, Ay, B, C, cphi, sphi, bod, paper, parallel_eps):
    """Whether any two links of different chains (arms and rods) come closer than their radii plus the clearance.

    In the exact test, two links whose bounding spheres are that far apart are not measured (:func:`_apart`),
    and a link farther than its reach plus h from a parallelogram's centre line B_j C_j is apart from both its
    rods (each lies within h of that line: moving a segment by h moves its distance to anything by h at most).
    """
    if paper:
        return _rods_collide_paper(m, Ax, Ay, B, C, cphi, sphi, bod, paper, parallel_eps)
    h = bod.rod_offset
    gap = bod.clearance
    ra, rf = bod.arm_radius, bod.forearm_radius
    for i in range(m):
        for j in range(i + 1, m):
            if _near(Ax[i], Ay[i], 0.0, B[i, 0], B[i, 1], B[i, 2], Ax[j], Ay[j], 0.0, B[j, 0], B[j, 1], B[j, 2],
                     2.0 * ra + gap, parallel_eps):  # fmt: skip
                return True
            for p, q in ((i, j), (j, i)):  # the arm of one against the other's rods
                reach = ra + rf + gap
                if not _near(Ax[p], Ay[p], 0.0, B[p, 0], B[p, 1], B[p, 2], B[q, 0], B[q, 1], B[q, 2],
                             C[q, 0], C[q, 1], C[q, 2], reach + h, parallel_eps):  # fmt: skip
                    continue
                for k in (1, 2):
                    p2x, p2y, p2z, q2x, q2y, q2z = rod_link_ends(k, q, Ax, Ay, B, C, cphi, sphi, h)
                    if seg_dist(Ax[p], Ay[p], 0.0, B[p, 0], B[p, 1], B[p, 2], p2x, p2y, p2z, q2x, q2y, q2z,
                                parallel_eps) < reach:  # fmt: skip
                        return True
            reach = 2.0 * rf + gap
            for n in (1, 2):  # rod against rod: each rod of j against chain i's centre line first
                p2x, p2y, p2z, q2x, q2y, q2z = rod_link_ends(n, j, Ax, Ay, B, C, cphi, sphi, h)
                if not _near(B[i, 0], B[i, 1], B[i, 2], C[i, 0], C[i, 1], C[i, 2], p2x, p2y, p2z, q2x, q2y, q2z,
                             reach + h, parallel_eps):  # fmt: skip
                    continue
                for k in (1, 2):
                    p1x, p1y, p1z, q1x, q1y, q1z = rod_link_ends(k, i, Ax, Ay, B, C, cphi, sphi, h)
                    if seg_dist(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, parallel_eps) < reach:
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
        # the tool against the forearm
        for k in (1, 2):
            bx, by, bz, cx, cy, cz = rod_link_ends(k, i, Ax, Ay, B, C, cphi, sphi, bod.rod_offset)
            reach = bod.tool_radius + bod.forearm_radius + gap
            if _apart(x, y, z, x, y, tip, bx, by, bz, cx, cy, cz, reach):
                continue  # bounding spheres apart: no need of the distance
            if seg_dist(x, y, z, x, y, tip, bx, by, bz, cx, cy, cz, parallel_eps) < reach:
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
        if conveyor_dist(Ay[i], 0.0, B[i, 1], B[i, 2], con.y_lo, con.y_hi, con.z_top) < bod.arm_radius:
            return True
        for k in (1, 2):
            _, by, bz, _, cy, cz = rod_link_ends(k, i, Ax, Ay, B, C, cphi, sphi, bod.rod_offset)
            if conveyor_dist(by, bz, cy, cz, con.y_lo, con.y_hi, con.z_top) < bod.forearm_radius:
                return True
    return platform_enters_conveyor(y, z, bod, con)
