"""A lean batched-numpy implementation of the robot's indices: the baseline of bench_fused.py.

Written for speed with plain numpy (np.linalg inv, svd, det; the vertex
enumeration by einsum), not for robustness: no rank tests, no rescaling, no
statuses.  It computes the same numbers as ``robot.indices`` at regular poses
(bench_fused.py checks that it does).
"""

import itertools

import numpy as np


def ik_and_K(robot, P):
    """theta (N, m) and K (N, m, 4) of poses P (N, 4), NaN where a chain cannot reach."""
    phi = np.asarray(robot.base_angles)
    psi = phi + np.asarray(robot.platform_offsets)
    R, r, a, b = robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm
    x, y, z, al = (P[:, k, None] for k in range(4))
    cx, cy = r * np.cos(psi + al), r * np.sin(psi + al)
    cphi, sphi = np.cos(phi), np.sin(phi)
    Dx, Dy, Dz = x + cx - R * cphi, y + cy - R * sphi, np.broadcast_to(z, cx.shape)
    dx = Dx * cphi + Dy * sphi
    k = (Dx**2 + Dy**2 + Dz**2 + a * a - b * b) / (2 * a)
    rho = np.hypot(dx, Dz)
    sign = 1.0 if robot.elbow == "out" else -1.0
    with np.errstate(invalid="ignore"):
        theta = np.arctan2(Dz, dx) - sign * np.arccos(k / rho)
    ct, st = np.cos(theta), np.sin(theta)
    bx, by, bz = Dx - a * ct * cphi, Dy - a * ct * sphi, Dz - a * st
    jt = a * (-st * (bx * cphi + by * sphi) + ct * bz)
    K = np.stack([bx, by, bz, bx * -cy + by * cx], axis=-1) / jt[..., None]
    return theta, K


SIGNS = np.array(list(itertools.product([-1.0, 1.0], repeat=4)))  # the 16 vertices of the inf-ball


def indices(robot, P) -> dict:
    """IK, K, the eight sigma, manipulability and kappa (homogenised with L) at poses P (N, 4)."""
    theta, K = ik_and_K(robot, P)
    J = np.linalg.inv(K)  # (N, 4, m): platform error per joint error
    out = {"theta": theta, "manipulability": 1.0 / np.abs(np.linalg.det(K))}
    for kind, rows in (("p", slice(0, 3)), ("r", slice(3, 4))):
        Jk = J[:, rows, :]
        V = np.einsum("nij,kj->nki", Jk, SIGNS)  # platform errors at the vertices of the inf-ball
        out[f"sigma_{kind}_inf_inf"] = np.abs(V).max(axis=(1, 2))
        out[f"sigma_{kind}_inf_2"] = np.linalg.norm(V, axis=2).max(axis=1)
        out[f"sigma_{kind}_2_inf"] = np.linalg.norm(Jk, axis=2).max(axis=1)
        out[f"sigma_{kind}_2_2"] = np.linalg.svd(Jk, compute_uv=False)[:, 0]
    s = np.linalg.svd(K * np.array([1.0, 1.0, 1.0, 1.0 / robot.characteristic_length]), compute_uv=False)
    out["kappa"] = s[:, 0] / s[:, -1]
    return out
