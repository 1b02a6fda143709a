"""The robot's half-turn symmetry: when a pose and its image under a half turn about the axis are one pose.

A robot whose chains come in pairs half a turn apart about the z axis, each pair alike (the same platform
offset, actuator error and drives; every other part of a robot is the same for every chain), maps onto itself
under the half turn R_z(pi), its chains relabelled.  The conveyor (infinite along x) does when it lies on the
axis (``y_center`` 0) or is off.  Then the platform at (x, y, z, alpha) and at (-x, -y, z, alpha) is the same
robot in the same state, turned: every mask and every scalar index (reach, limits, collisions, singularity,
sensitivities, errors, capability) is the same at both (docs/model.md, section 14).  The paper's robot has it
(chains at 0, 90, 180, 270 deg, offsets +d, -d, +d, -d); a delta3's three chains do not.

:func:`canonical` gives each pose the representative of its pair, so that :func:`workspace.filters.evaluate.
evaluate_poses` computes both from one pose and gives them the same numbers (to the last bit with the closed
forms, whose numbers are the pose's alone; the convex programs, stacked per batch, agree to their tolerance); the
searches that evaluate both of a pair (the grown cylinder's, :mod:`workspace.design.seeded`) evaluate one.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .architecture import full_poses

#: How far [rad] two chains' angles may be from half a turn apart, or their offsets from equal, and still count
#: as a pair: far below any tolerance of the model (the indices agree with a reference to 1e-10), far above the
#: rounding of angles given in degrees (from_degrees(270) - from_degrees(90) is pi to 1 ulp).
ANGLE_TOL = 1e-12


def _turned(a: float, b: float) -> bool:
    """Whether angle b is a + pi, to ANGLE_TOL (modulo a whole turn)."""
    d = math.remainder(b - a - math.pi, 2.0 * math.pi)
    return abs(d) <= ANGLE_TOL


def half_turn_pairs(robot) -> tuple | None:
    """The chain each chain's half-turn image is (a permutation, tuple of m ints), or None: no such symmetry.

    Parameters
    ----------
    robot : Robot (any architecture; a robot of an odd number of chains has none)
    """
    drives = tuple(tuple(getattr(robot.drives, n)) for n in ("max_speed", "max_torque", "rotor_inertia"))
    conveyor = robot.conveyor
    off_axis = bool(conveyor.enabled) and conveyor.y_center != 0.0
    chains = (tuple(robot.base_angles), tuple(robot.platform_offsets), tuple(robot.actuator_error), drives)
    return None if off_axis else _pairs(*chains)


@functools.lru_cache(maxsize=1024)
def _pairs(phi, delta, err, drives) -> tuple | None:
    """:func:`half_turn_pairs` of the chains' own values (once per robot: the pipeline asks at every call)."""
    pairs, taken = [], set()
    for i in range(len(phi)):
        # a chain's image is one chain, no other chain's: two alike chains at one angle need two at its half turn
        match = [
            j
            for j in range(len(phi))
            if j not in taken
            and _turned(phi[i], phi[j])
            and abs(math.remainder(delta[j] - delta[i], 2.0 * math.pi)) <= ANGLE_TOL
            and err[j] == err[i]
            and all(v[j] == v[i] for v in drives)
        ]
        if not match:
            return None
        pairs.append(match[0])
        taken.add(match[0])
    return tuple(pairs)


def has_half_turn(robot) -> bool:
    """Whether the robot maps onto itself under a half turn about the z axis (:func:`half_turn_pairs`)."""
    return half_turn_pairs(robot) is not None


def canonical(robot, poses) -> np.ndarray:
    """The poses as general poses (..., 4), each one with x < 0 (or x = 0 and y < 0) replaced by its half-turn
    image (-x, -y) when the robot has the symmetry: the representative of its pair.

    Parameters
    ----------
    robot : Robot
    poses : array_like (..., 4): x, y, z [mm], alpha [rad] (a delta3's (..., 3); see
        :func:`workspace.robots.architecture.full_poses`)

    Returns
    -------
    ndarray (..., 4), float: with the symmetry, x >= 0 everywhere and y >= 0 where x = 0 (NaN stays NaN)
    """
    X = full_poses(robot, poses)
    if not has_half_turn(robot):
        return X
    X = np.array(X, dtype=float)  # a copy: the caller's poses stay as they are
    x, y = X[..., 0], X[..., 1]
    flip = (x < 0) | ((x == 0) & (y < 0))
    # + 0.0: a flipped 0 is +0, never -0 (the two representatives of the axis would differ in a sign bit)
    X[..., 0] = np.where(flip, -x, x) + 0.0
    X[..., 1] = np.where(flip, -y, y) + 0.0
    return X


def symmetric_axis(values: np.ndarray) -> bool:
    """Whether the axis's values are symmetric about 0, exactly (v[k] = -v[n - 1 - k]): a grid's x or y."""
    v = np.asarray(values, dtype=float)
    return bool(np.array_equal(v, -v[::-1]))
