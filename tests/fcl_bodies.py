"""python-fcl models of the robot's bodies, the oracle of the collision tests (capsules, cylinders).

Written from docs/model.md's list of body pairs, apart from workspace.filters.collision and workspace.filters.plates.
"""

import fcl
import numpy as np


def frame_along(p, q):
    """A rotation taking local z onto q - p."""
    d = q - p
    z = d / np.linalg.norm(d)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def capsule(p, q, radius):
    return fcl.CollisionObject(
        fcl.Capsule(radius, np.linalg.norm(q - p)), fcl.Transform(frame_along(p, q), (p + q) / 2)
    )


def conveyor_box(conveyor, size=1e5):
    """The conveyor as an fcl box: |y - y_center| <= half_width, z >= top_z, ``size`` mm along x and down (the
    belt is infinite along both; the bodies tested lie well inside)."""
    centre = np.array([0.0, conveyor.y_center, conveyor.top_z + size / 2])
    return fcl.CollisionObject(fcl.Box(size, 2 * conveyor.half_width, size), fcl.Transform(np.eye(3), centre))


def collide(a, b) -> bool:
    return fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()) > 0


def _beyond(p, q, length):
    """The segment pq from ``length`` past p (None when it is shorter)."""
    d = q - p
    n = np.linalg.norm(d)
    return None if n <= length else (p + d * length / n, q)


def _plate(radius, thickness, centre_z, xy=(0.0, 0.0)):
    return fcl.CollisionObject(fcl.Cylinder(radius, thickness), fcl.Transform([xy[0], xy[1], centre_z]))


def forearm_segments(robot, i, Bi, Ci) -> list:
    """Chain i's forearm as segments: B_i C_i, or a parallelogram's two rods, B_i C_i moved by +-(width / 2) w_i
    along the actuated axis w_i = (-sin phi_i, cos phi_i, 0) (docs/model.md 17)."""
    h = robot.forearm_width / 2
    if h == 0:
        return [(Bi, Ci)]
    phi = robot.base_angles[i]
    w = np.array([-np.sin(phi), np.cos(phi), 0.0])
    return [(Bi + h * w, Ci + h * w), (Bi - h * w, Ci - h * w)]


def self_collision_by_fcl(robot, pose, A, B, C) -> bool:
    """Does the robot touch itself: two links of different chains, a link or the tool and a plate, the tool
    and a link, or the plates?  fcl capsules and cylinders, from docs/model.md's list of pairs."""
    bod, m, g = robot.bodies, robot.m, robot.bodies.clearance
    P = np.asarray(pose[:3], dtype=float)
    links = [[(A[i], B[i]), *forearm_segments(robot, i, B[i], C[i])] for i in range(m)]
    nl = len(links[0])
    radius = (bod.arm_radius,) + (bod.forearm_radius,) * (nl - 1)
    for i in range(m):
        for j in range(i + 1, m):
            for u in range(nl):
                for v in range(nl):
                    (p1, q1), (p2, q2) = links[i][u], links[j][v]
                    # capsules grown by half the clearance each collide iff the links are closer than it
                    if collide(capsule(p1, q1, radius[u] + g / 2), capsule(p2, q2, radius[v] + g / 2)):
                        return True
    tip = P + [0.0, 0.0, bod.tool_length - bod.tool_radius]
    platform = _plate(bod.platform_disc_radius, bod.platform_thickness, P[2], P[:2])
    base = (
        _plate(robot.base_plate, bod.base_plate_thickness, -bod.base_plate_thickness / 2) if robot.base_plate else None
    )
    for i in range(m):
        for b, c in links[i][1:]:
            forearm = _beyond(c, b, bod.forearm_radius)  # attached to the platform at its lower end
            if forearm and collide(capsule(*forearm, bod.forearm_radius + g), platform):
                return True
        if collide(capsule(A[i], B[i], bod.arm_radius + g), platform):
            return True
        for u in range(nl):
            if collide(capsule(*links[i][u], radius[u] + g / 2), capsule(P, tip, bod.tool_radius + g / 2)):
                return True
        if base is not None:
            # mounted under the base plate at A_i: its axis must not rise into it (a hair-thin capsule
            # from a micrometre past A_i)
            arm = _beyond(A[i], B[i], 1e-3)
            if arm and collide(capsule(*arm, 1e-9), base):
                return True
            for b, c in links[i][1:]:
                if collide(capsule(b, c, bod.forearm_radius + g), base):
                    return True
    return base is not None and collide(capsule(P, tip, bod.tool_radius + g), base)
