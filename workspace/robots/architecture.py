"""The architectures deltasens knows: what a robot's chains are and which platform motions they control.

A robot is its chains (docs/model.md 2 and 17).  Both architectures here have
the same chain closure: an actuated arm A_i -> B_i and a forearm of length b to
C_i on the platform (an RUU rod, or the centre line of a parallelogram, whose
two rods keep the platform's orientation).  They differ in what the platform
does: the paper's 4-RUU robot translates and turns about z (x, y, z, alpha:
K is m x 4), the Clavel delta only translates (x, y, z: K is 3 x 3, its
columns the first three of the general K at alpha = 0, every platform offset
0).  :func:`full_poses` takes a robot's own poses to the general (x, y, z,
alpha) that the kernels compute with, and :func:`own_columns` brings K back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sensitivity._validate import real_array

from ..errors import PoseError, RobotFileError
from .geometry import as_poses


@dataclass(frozen=True)
class Architecture:
    """One kind of robot.

    Attributes
    ----------
    name : its name in a robot file (``architecture = "..."``)
    title : what it is, for a reader
    dofs : the platform coordinates it controls, in the order of K's columns
    columns : those coordinates' places in the general pose (x, y, z, alpha)
    translation, rotation : K's translational (mm) and rotational (rad) columns
    chains : the least and the most number of chains
    forearm : "rod" (one link, two U-joints) or "parallelogram" (two rods, four ball or U-joints)
    """

    name: str
    title: str
    dofs: tuple
    columns: tuple
    translation: tuple
    rotation: tuple
    chains: tuple
    forearm: str

    @property
    def turns(self) -> bool:
        """Whether the platform rotates (has an alpha)."""
        return bool(self.rotation)


RUU4 = Architecture(
    "4ruu-3t1r", "4-DOF (3T1R) delta with m >= 4 RUU chains", ("x", "y", "z", "alpha"), (0, 1, 2, 3),
    (0, 1, 2), (3,), (4, 24), "rod",
)  # fmt: skip
DELTA3 = Architecture(
    "delta3", "3-DOF (3T) Clavel delta with three parallelogram forearms", ("x", "y", "z"), (0, 1, 2),
    (0, 1, 2), (), (3, 3), "parallelogram",
)  # fmt: skip
#: Every architecture, by its robot-file name; the first is the default (a file without the key).
ARCHITECTURES = {a.name: a for a in (RUU4, DELTA3)}
DEFAULT = RUU4.name


def architecture(name) -> Architecture:
    """The architecture called ``name``, or the robot file's one-line error."""
    if not isinstance(name, str) or name not in ARCHITECTURES:
        raise RobotFileError(
            f"robot file: `architecture`: expected one of {', '.join(map(repr, ARCHITECTURES))}, got {name!r}"
        )
    return ARCHITECTURES[name]


def full_poses(robot, poses, name: str = "poses") -> np.ndarray:
    """A robot's poses as general poses (..., 4): x, y, z [mm], alpha [rad].

    A 4-RUU robot's poses are (..., 4).  A platform that does not turn (a delta3) takes its own points
    (..., 3), or general poses (..., 4) whose alpha is 0 (the grids' form): any other alpha is refused.
    """
    arch = architecture(getattr(robot, "architecture", DEFAULT))
    if arch.turns:
        return as_poses(poses, name)
    arr = real_array(poses, name, error=PoseError)
    if arr.ndim >= 1 and arr.shape[-1] == len(arch.dofs):
        arr = np.concatenate([arr, np.zeros(arr.shape[:-1] + (1,))], axis=-1)
    elif not (arr.ndim >= 1 and arr.shape[-1] == 4):
        raise PoseError(
            f"`{name}` must have shape (..., 3): x, y, z [mm] (or (..., 4) with alpha 0: a {arch.name} platform "
            f"does not turn); got shape {arr.shape}"
        )
    X = as_poses(arr, name)
    if (np.nan_to_num(X[..., 3]) != 0).any():
        raise PoseError(f"`{name}`: a {arch.name} platform does not turn: alpha must be 0")
    return X


def own_columns(robot, K):
    """The general K (..., m, 4) cut to the robot's own coordinates (..., m, n)."""
    cols = architecture(robot.architecture).columns
    if len(cols) == 4:
        return K
    # a run of columns is a view (no copy: the caller picks the poses it needs from it)
    run = cols == tuple(range(cols[0], cols[0] + len(cols)))
    return K[..., cols[0] : cols[0] + len(cols)] if run else K[..., list(cols)]
