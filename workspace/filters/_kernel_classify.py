"""Compiled workspace filters (numba): IK, joint limits, link collisions and the conveyor in one pass per pose.

The same filters as :func:`workspace.filters.classify.classify_numpy` (the reference),
in the order of docs/model.md.  The robot's limits, bodies and conveyor come in
as named tuples (numba reads their fields by name); tolerances as arguments.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sensitivity._jit import HAVE_NUMBA, jit  # noqa: F401  (callers test HAVE_NUMBA here)

from ..robots._kernel_ik import chain_geometry, chain_row, chain_trig, solve_chain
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
from ._kernel_rods import rod_bodies_collide, rods_collide, rods_enter_conveyor

#: The mask columns :func:`classify_kernel` writes, in order.
MASK_COLUMNS = ("reachable", "within_limits", "link_collision", "conveyor_collision", "collision_free")


class LimitParams(NamedTuple):
    """Joint limits in the form the kernel tests them."""

    theta_min: float  # rad
    theta_max: float  # rad
    cos_elbow_min: float  # elbow angle >= elbow_min  <=>  cos(angle) <= cos(elbow_min)
    sin_tilt_max: float  # |asin(b_hat . w)| <= tilt_max  <=>  |b_hat . w| <= sin(tilt_max)


class BodyParams(NamedTuple):
    """Radii and sizes of the bodies [mm]."""

    arm_radius: float
    forearm_radius: float
    clearance: float
    disc_radius: float
    disc_thickness: float
    tool_radius: float
    tool_length: float
    base_plate_radius: float  # 0: no base plate
    base_plate_thickness: float
    rod_offset: float  # a parallelogram's rods lie this far either side of its centre line, along w_i (0: one rod)


class ConveyorParams(NamedTuple):
    """The conveyor box seen along x: y_lo <= y <= y_hi, z >= z_top [mm]."""

    enabled: bool
    y_lo: float
    y_hi: float
    z_top: float


def kernel_params(robot) -> tuple[LimitParams, BodyParams, ConveyorParams]:
    """The robot's limits, bodies and conveyor as the kernel takes them."""
    L, Bd, Cv = robot.limits, robot.bodies, robot.conveyor
    lim = LimitParams(float(L.theta_min), float(L.theta_max), float(np.cos(L.elbow_min)), float(np.sin(L.tilt_max)))
    bod = BodyParams(
        float(Bd.arm_radius),
        float(Bd.forearm_radius),
        float(Bd.clearance),
        float(Bd.platform_disc_radius),
        float(Bd.platform_thickness),
        float(Bd.tool_radius),
        float(Bd.tool_length),
        float(robot.base_plate),
        float(Bd.base_plate_thickness),
        0.5 * float(robot.forearm_width),
    )
    con = ConveyorParams(
        bool(Cv.enabled), float(Cv.y_center - Cv.half_width), float(Cv.y_center + Cv.half_width), float(Cv.top_z)
    )
    return lim, bod, con


@jit
def _link_ends(link, i, Ax, Ay, B, C):
    """End points (p, q) of link 0 (upper arm A_i B_i) or 1 (forearm B_i C_i) of chain i."""
    if link == 0:
        return Ax[i], Ay[i], 0.0, B[i, 0], B[i, 1], B[i, 2]
    return B[i, 0], B[i, 1], B[i, 2], C[i, 0], C[i, 1], C[i, 2]


@jit
def _links_collide(m, Ax, Ay, B, C, bod, paper, parallel_eps):
    """Whether any two links of different chains come closer than their radii plus the clearance."""
    for i in range(m):
        for j in range(i + 1, m):
            for k in range(2):
                p1x, p1y, p1z, q1x, q1y, q1z = _link_ends(k, i, Ax, Ay, B, C)
                r1 = bod.arm_radius if k == 0 else bod.forearm_radius
                for n in range(2):
                    p2x, p2y, p2z, q2x, q2y, q2z = _link_ends(n, j, Ax, Ay, B, C)
                    rsum = r1 + (bod.arm_radius if n == 0 else bod.forearm_radius) + bod.clearance
                    if paper:
                        # mode 2: each segment longer by its own radius at both ends
                        e1 = r1 if paper == 2 else 0.0
                        e2 = (bod.arm_radius if n == 0 else bod.forearm_radius) if paper == 2 else 0.0
                        args = (rsum, parallel_eps, e1, e2)
                        if paper_hit(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, *args):
                            return True
                    elif seg_dist(p1x, p1y, p1z, q1x, q1y, q1z, p2x, p2y, p2z, q2x, q2y, q2z, parallel_eps) < rsum:
                        return True
    return False


@jit
def _bodies_collide(m, x, y, z, Ax, Ay, B, C, bod, parallel_eps):
    """Whether a link or the tool enters a plate, the tool touches a link, or the plates touch.

    The tests of :func:`workspace.filters.plates.body_collision`, in the same order.
    """
    gap = bod.clearance
    half = 0.5 * bod.disc_thickness
    tip = z + bod.tool_length - bod.tool_radius
    Rb = bod.base_plate_radius
    for i in range(m):
        # the platform plate: the forearm beyond its joint, the arm whole
        sx, sy, sz = beyond_point(C[i, 0], C[i, 1], C[i, 2], B[i, 0], B[i, 1], B[i, 2], bod.forearm_radius)
        reach = bod.forearm_radius + gap
        if capsule_enters_cylinder(
            sx, sy, sz, B[i, 0], B[i, 1], B[i, 2], reach, x, y, bod.disc_radius, z - half, z + half
        ):
            return True
        if arm_meets_plate_or_tool(Ax[i], Ay[i], B[i, 0], B[i, 1], B[i, 2], x, y, z, tip, half, bod, parallel_eps):
            return True
        # the tool against the forearm
        if (
            seg_dist(x, y, z, x, y, tip, B[i, 0], B[i, 1], B[i, 2], C[i, 0], C[i, 1], C[i, 2], parallel_eps)
            < bod.tool_radius + bod.forearm_radius + gap
        ):
            return True
    if Rb <= 0.0:
        return False
    top = -bod.base_plate_thickness
    for i in range(m):
        # the base plate: the arm rising into it from its shoulder, the forearm whole
        if rises_into(Ax[i], Ay[i], B[i, 0] - Ax[i], B[i, 1] - Ay[i], B[i, 2], Rb, bod.base_plate_thickness):
            return True
        if capsule_enters_cylinder(
            B[i, 0], B[i, 1], B[i, 2], C[i, 0], C[i, 1], C[i, 2], bod.forearm_radius + gap, 0.0, 0.0, Rb, top, 0.0
        ):
            return True
    return tool_or_plate_meets_base(x, y, z, tip, half, Rb, top, bod)


@jit
def _enters_conveyor(m, y, z, Ay, B, C, bod, con):
    """Whether an arm, a forearm, the platform disc or the tool enters the conveyor box."""
    for i in range(m):
        if near_conveyor(Ay[i], 0.0, B[i, 1], B[i, 2], con, bod.arm_radius):
            return True
        if near_conveyor(B[i, 1], B[i, 2], C[i, 1], C[i, 2], con, bod.forearm_radius):
            return True
    return platform_enters_conveyor(y, z, bod, con)


@jit
def classify_kernel(X, phi, psi, R, r, a, b, branch, serial_tol, lim, bod, con, paper, parallel_eps, out, want_K, K):
    """The workspace masks of poses X (N, 4), written to ``out`` (N, 5) bool in MASK_COLUMNS order.

    ``reachable`` means every chain reaches and none is serially singular.
    With ``want_K``, ``K`` (N, m, 4) gets the inverse Jacobian of the reachable
    poses, by the same operations as :func:`workspace.robots._kernel_ik.ik_kernel`
    (NaN elsewhere), so that the indices need no second IK.
    """
    N = X.shape[0]
    m = phi.shape[0]
    cphi, sphi, cpsi, spsi = chain_trig(phi, psi)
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
            ok, ct, sn, Dx, Dy, Dz, cx, cy = solve_chain(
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
            if want_K:  # K's row as the IK kernel computes it
                _, K[t, i, 0], K[t, i, 1], K[t, i, 2], K[t, i, 3] = chain_row(
                    Dx, Dy, Dz, ct, sn, cx, cy, cphi[i], sphi[i], a
                )
            th = np.arctan2(sn, ct)
            if th < lim.theta_min or th > lim.theta_max:
                limits = False
            cos_elbow = ((Ax[i] - B[i, 0]) * bx + (Ay[i] - B[i, 1]) * by + (0.0 - B[i, 2]) * bz) / (a * b)
            if cos_elbow > lim.cos_elbow_min:
                limits = False
            if abs(-sphi[i] * bx + cphi[i] * by) / b > lim.sin_tilt_max:
                limits = False
        out[t, 0] = reach
        if not reach:
            if want_K:
                K[t, :, :] = np.nan
            out[t, 1] = False
            out[t, 2] = False
            out[t, 3] = False
            out[t, 4] = False
            continue
        out[t, 1] = limits
        if bod.rod_offset == 0.0:  # one rod a forearm (the 4-RUU robot)
            link = _links_collide(m, Ax, Ay, B, C, bod, paper, parallel_eps) or _bodies_collide(
                m, x, y, z, Ax, Ay, B, C, bod, parallel_eps
            )
            conv = con.enabled and _enters_conveyor(m, y, z, Ay, B, C, bod, con)
        else:  # a parallelogram's two rods (a delta3)
            link = rods_collide(m, Ax, Ay, B, C, cphi, sphi, bod, paper, parallel_eps) or rod_bodies_collide(
                m, x, y, z, Ax, Ay, B, C, cphi, sphi, bod, parallel_eps
            )
            conv = con.enabled and rods_enter_conveyor(m, y, z, Ax, Ay, B, C, cphi, sphi, bod, con)
        out[t, 2] = link
        out[t, 3] = conv
        out[t, 4] = limits and not link and not conv


class ClassifyResult(NamedTuple):
    """What :func:`run_classify` returns, with the poses' batch shape (...)."""

    masks: np.ndarray  # (..., 5) bool, in MASK_COLUMNS order
    K: np.ndarray | None  # (..., m, 4), NaN unless reachable; None unless asked for


def run_classify(
    robot, X, serial_tol: float, parallel_eps: float, paper: int = 0, want_K: bool = False
) -> ClassifyResult:
    """Run :func:`classify_kernel` on validated poses (..., 4)."""
    batch = X.shape[:-1]
    Xf = np.ascontiguousarray(X.reshape((-1, 4)), dtype=np.float64)
    N = Xf.shape[0]
    out = np.empty((N, 5), dtype=np.bool_)
    K = np.empty((N if want_K else 0, robot.m, 4))
    lim, bod, con = kernel_params(robot)
    args = (serial_tol, lim, bod, con, int(paper), parallel_eps, out, bool(want_K), K)
    classify_kernel(Xf, *chain_geometry(robot), *args)
    return ClassifyResult(out.reshape(batch + (5,)), K.reshape(batch + (robot.m, 4)) if want_K else None)
