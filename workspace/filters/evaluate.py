"""Poses through the whole pipeline: reach, limit, collide, K, indices.

The only place that knows the order of the filters (:func:`evaluate_poses`).
Every grid goes through it: the 3-D sweeps and the z-slices of the maps (a grid
with the slice heights as its z) chunk by chunk (:func:`evaluate_chunk`), the
candidate designs of a synthesis point set by point set (the points of its grid
that are still usable).  Both are pure functions of their arguments, so any
executor can run them anywhere.
"""

from __future__ import annotations

import numpy as np

from sensitivity import SIGMA_KEYS

from ..errors import ParameterError
from ..robots.architecture import ARCHITECTURES
from ..robots.capability import POSE_KEYS as CAPABILITY_NAMES
from ..robots.capability import ROTATION_KEYS as CAPABILITY_ROTATION_NAMES
from ..robots.capability import capability_of_K
from ..robots.forward import nonlinear_errors
from ..robots.indices import ERROR_NAMES, indices_of_K, surely_not_singular
from ..robots.robot import Robot
from ..robots.symmetry import canonical, has_half_turn
from .classify import classify

#: The tool's worst errors over the corners of the actuator-error box by forward kinematics (docs/model.md,
#: section 12), beside the first-order ERROR_NAMES.
NONLINEAR_NAMES = ("nonlinear_position_error_mm", "nonlinear_orientation_error_deg")
#: Every index stored per pose; NaN off the poses they are kept on.  The drives' capability last (docs/model.md 18).
INDEX_NAMES = (
    *SIGMA_KEYS, "manipulability", "dexterity", "kappa", "kappa_unscaled", *ERROR_NAMES, *NONLINEAR_NAMES,
    *CAPABILITY_NAMES,
)  # fmt: skip
#: The masks stored per pose.
MASK_NAMES = (
    "reachable",
    "singular",
    "theoretical",
    "within_limits",
    "link_collision",
    "conveyor_collision",
    "collision_free",
)
#: Why a pose leaves the workspace, in the order of the filters (the first that applies is its reason).
FILTER_REASONS = ("out of reach", "singular", "joint limit", "link collision", "collision with the conveyor")


def filter_failures(res: dict) -> tuple:
    """The masks of :data:`FILTER_REASONS` (each (...) bool) from :func:`evaluate_poses`' result, in order."""
    return (
        ~res["reachable"], res["singular"], ~res["within_limits"], res["link_collision"], res["conveyor_collision"],
    )  # fmt: skip


#: The masks the indices may be kept on.
KEEP_ON = ("collision_free", "theoretical")
#: How the sensitivities are computed (the other indices are closed forms either way).
METHODS = ("closed", "convex")
#: The solver outcome at each pose (int8), and its codes: the indices of a pose whose
#: programs were not certified are NaN, never filled in.
SOLVER_STATUS = "solver_status"
SOLVER_CODES = {"no indices kept": -1, "ok": 0, "not certified": 1, "solver failed": 2}
#: Whether the first-order tool errors hold at each pose (int8): checked by forward kinematics at the corners
#: of the actuator-error box (a redundant robot's corners are over-determined: not checked).
LINEAR_MODEL = "linear_model"
LINEAR_CODES = {"not checked": -1, "no pose at a corner": 0, "off by more than 10%": 1, "valid": 2}
#: The integer codes stored per pose.
CODE_NAMES = (SOLVER_STATUS, LINEAR_MODEL)
#: Every variable of a chunk's results, in the order the datasets hold them.
VARIABLES = MASK_NAMES + CODE_NAMES + INDEX_NAMES
#: The variables of the platform's rotation: a robot whose platform does not turn (a delta3) has none of them.
ROTATION_NAMES = tuple(
    n for n in INDEX_NAMES if n.startswith("sigma_r_") or "orientation" in n or n in CAPABILITY_ROTATION_NAMES
)


def variables(robot) -> tuple:
    """The variables of ``robot``'s results, in VARIABLES order (no rotation ones for a platform that does not
    turn: absent, not NaN)."""
    return VARIABLES if robot.turns else tuple(n for n in VARIABLES if n not in ROTATION_NAMES)


def own_names(robot, names) -> tuple:
    """The names among ``names`` that ``robot``'s results have (a delta3's have no rotation ones), in order."""
    return tuple(n for n in names if not (n in ROTATION_NAMES and not robot.turns))


def check_method(method) -> None:
    """``method`` must be one of METHODS (before any work)."""
    if method not in METHODS:
        raise ParameterError("method", f"expected one of {METHODS}, got {method!r}")


def empty_variable(name: str, shape, dtype=np.float32) -> np.ndarray:
    """An array for variable ``name`` where nothing was evaluated: False, code -1 or NaN."""
    if name in MASK_NAMES:
        return np.zeros(shape, dtype=bool)
    if name in CODE_NAMES:
        return np.full(shape, -1, dtype=np.int8)
    return np.full(shape, np.nan, dtype=dtype)


def _solver_codes(status) -> np.ndarray:
    """SOLVER_CODES of the status strings of :func:`robot_indices` (kept poses only: no singular ones)."""
    status = np.asarray(status).astype(str)
    failed = np.char.startswith(status, "solver:")
    return np.where(status == "ok", 0, np.where(failed, 2, 1)).astype(np.int8)


def evaluate_chunk(
    robot,
    grid,
    chunk,
    collision_method: str = "exact",
    indices_on: str = "collision_free",
    dtype=np.float32,
    method: str = "closed",
    nonlinear="all",
    capability: bool = True,
) -> dict:
    """Masks and indices of one chunk of the grid: :func:`evaluate_poses` of ``grid.poses(chunk)``.

    Parameters
    ----------
    robot : Robot
    grid : workspace.runs.grid.Grid
    chunk : (alpha index, z start, z stop), one of ``grid.chunks()``
    collision_method, indices_on, dtype, method, nonlinear, capability : see :func:`evaluate_poses`

    Returns
    -------
    dict name -> ndarray, shape (nz, ny, nx)
    """
    return evaluate_poses(robot, grid.poses(chunk), collision_method, indices_on, dtype, method, nonlinear, capability)


def check_nonlinear(nonlinear):
    """``nonlinear`` is "all", "none" or (max position error [mm] or None, max orientation error [deg] or None)."""
    if isinstance(nonlinear, str) and nonlinear in ("all", "none"):
        return nonlinear
    if isinstance(nonlinear, tuple) and len(nonlinear) == 2:
        return tuple(None if v is None else float(v) for v in nonlinear)
    raise ParameterError("nonlinear", f'expected "all", "none" or (max mm, max deg), got {nonlinear!r}')


def evaluate_poses(
    robot,
    poses,
    collision_method: str = "exact",
    indices_on: str = "collision_free",
    dtype=np.float32,
    method: str = "closed",
    nonlinear="all",
    capability: bool = True,
    names=None,
) -> dict:
    """Masks and indices of any array of poses (a grid's chunk, or the points of a grid still in question).

    A robot with the half-turn symmetry (:mod:`workspace.robots.symmetry`) has each pose with x < 0 evaluated at
    its image (-x, -y): a pose and its half turn get the same numbers on every path (to the last bit with the
    closed forms; the convex programs, stacked per batch, to their tolerance).

    Parameters
    ----------
    robot : Robot
    poses : ndarray (..., 4): x, y, z [mm], alpha [rad]
    collision_method : {"exact", "paper"}
    indices_on : {"collision_free", "theoretical"}
        Where the indices are kept: the dataset keeps them on the collision-free
        poses, the z-slice maps on the whole theoretical workspace.
    dtype : float dtype of the indices (float32 in the dataset, float64 for maps)
    method : {"closed", "convex"}
        Where the sensitivities (and the tool errors) of the kept poses come
        from: the closed forms, or the LP / SOCP / SDP solved with Clarabel
        (vertex enumeration for (inf, 2)).  The masks, manipulability and
        dexterity are closed forms either way.
    nonlinear : "all", "none" or (max_position_error_mm, max_orientation_error_deg)
        Where the first-order tool errors are checked by forward kinematics at the
        corners of the actuator-error box (about 3 us a pose): every kept pose,
        none, or only those within first-order bounds (either may be None): the
        usable set needs no more, since the larger of the two errors is at least
        the first-order one.  ``linear_model`` is "not checked" elsewhere.
    capability : bool
        Whether the drives' capability (tool speed and force, docs/model.md section 18) is computed where the
        indices are kept (closed forms, or the convex programs with ``method="convex"``); NaN otherwise (the
        design answers, which do not use it, ask for none).
    names : sequence of str or None
        The variables to return, each one of :func:`variables` (None: all of them): a search that reads a few
        is not handed the rest (their scatter is a tenth of a small batch's time).

    Returns
    -------
    dict name -> ndarray, shape (...), for the names of :func:`variables` (no rotation ones for a delta3), or
    those of ``names`` in their order
        The masks of MASK_NAMES (bool): ``theoretical`` = reachable and not
        singular (serial or parallel), ``within_limits`` and the rest are
        restricted to the theoretical workspace, ``collision_free`` = within
        limits and no link or conveyor collision.  The indices of INDEX_NAMES
        on the poses of ``indices_on``, NaN elsewhere (and NaN where the convex
        programs were not certified).  ``solver_status`` (int8): SOLVER_CODES.
    """
    Robot.check(robot, supported=ARCHITECTURES)
    nonlinear = check_nonlinear(nonlinear)
    if indices_on not in KEEP_ON:
        raise ParameterError("indices_on", f"expected one of {KEEP_ON}, got {indices_on!r}")
    check_method(method)
    if not isinstance(capability, bool):
        raise ParameterError("capability", f"expected True or False, got {capability!r}")
    names = _check_names(robot, names)
    if has_half_turn(robot):
        # a pose and its half turn about the axis are one pose of this robot: both get the numbers of one, to the
        # last bit, so that every path (a sweep, a search that evaluates one of each pair) gives the same answer
        poses = canonical(robot, poses)
    # filters 1-4 of docs/model.md in one compiled pass: reach, joint limits, links, conveyor,
    # and K where the chains reach (one IK per pose)
    st = classify(robot, poses, collision_method=collision_method, with_K=True)
    reach = st["reachable"]
    K = st["K"][reach]
    # a parallel singularity (K loses rank) completes filter 1: it leaves the theoretical workspace.  Every index
    # where they may be kept; elsewhere (a collision) only whether K is singular, known at most poses without them
    maybe_kept = st["collision_free"][reach] if indices_on == "collision_free" else np.ones(len(K), dtype=bool)
    full = maybe_kept | ~surely_not_singular(robot, K)
    ind = indices_of_K(robot, K[full])
    parallel = np.zeros_like(reach)
    parallel.ravel()[np.flatnonzero(reach.ravel())[full]] = ind["parallel_singular"]
    theoretical = reach & ~parallel
    out = {
        "reachable": reach,
        "singular": parallel,
        "theoretical": theoretical,
        "within_limits": st["within_limits"] & theoretical,
        "link_collision": st["link_collision"] & theoretical,
        "conveyor_collision": st["conveyor_collision"] & theoretical,
        "collision_free": st["collision_free"] & theoretical,
    }
    keep_in_reach = out[indices_on][reach]
    kept = keep_in_reach[full]  # the same poses among those of ``ind`` (every kept pose is one of them)
    codes = np.zeros(int(keep_in_reach.sum()), dtype=np.int8)
    if method == "convex" and keep_in_reach.any():
        # the programs only where the indices are kept; the masks above need the closed forms
        conv = indices_of_K(robot, K[keep_in_reach], method="convex")
        for name in (*SIGMA_KEYS, *ERROR_NAMES):
            if name in ind:
                ind[name] = ind[name].copy()
                ind[name][kept] = conv[name]
        codes = _solver_codes(conv["status"])
    linear = np.full(int(keep_in_reach.sum()), LINEAR_CODES["not checked"], dtype=np.int8)
    for name in NONLINEAR_NAMES:
        ind[name] = np.full(int(full.sum()), np.nan)
    check = kept.copy()
    if isinstance(nonlinear, tuple):  # only where the first-order errors are within the bounds
        with np.errstate(invalid="ignore"):
            for bound, name in zip(nonlinear, ERROR_NAMES):
                if bound is not None and name in ind:
                    check &= ind[name] <= bound
    # a redundant robot's corners are over-determined: its first-order errors stay unchecked
    if not robot.redundant and nonlinear != "none" and check.any():
        # the first-order errors checked by forward kinematics, where the indices are kept
        nl = nonlinear_errors(robot, np.asarray(poses, dtype=float)[reach][full][check])
        ind["nonlinear_position_error_mm"][check] = nl.position_error_mm
        ind["nonlinear_orientation_error_deg"][check] = nl.orientation_error_deg
        codes_checked = np.where(
            ~nl.solved,
            LINEAR_CODES["no pose at a corner"],
            np.where(nl.linear_model_valid, LINEAR_CODES["valid"], LINEAR_CODES["off by more than 10%"]),
        )
        linear[check[kept]] = codes_checked
    own = [n for n in CAPABILITY_NAMES if n in names]
    for name in own:
        ind[name] = np.full(int(full.sum()), np.nan)
    if capability and kept.any():
        cap = capability_of_K(robot, K[full][kept], method)
        for name in own:
            ind[name][kept] = cap[name]
        # a pose whose capability programs were not certified counts as one whose sensitivities were not
        codes[(codes == SOLVER_CODES["ok"]) & ~cap["certified"]] = SOLVER_CODES["not certified"]
    # the kept poses' flat positions, once: each index is scattered there (NaN elsewhere)
    where = np.flatnonzero(reach.ravel())[keep_in_reach]
    for name in (n for n in INDEX_NAMES if n in names):
        arr = np.full(reach.shape, np.nan, dtype=dtype)
        arr.ravel()[where] = ind[name][kept]
        out[name] = arr
    for name, codes_kept in ((SOLVER_STATUS, codes), (LINEAR_MODEL, linear)):
        if name in names:
            arr = np.full(reach.shape, -1, dtype=np.int8)
            arr.ravel()[where] = codes_kept
            out[name] = arr
    return {name: out[name] for name in names}


def _check_names(robot, names) -> tuple:
    """The variables asked of :func:`evaluate_poses` (all of the robot's for None), each one of its own."""
    own = variables(robot)
    if names is None:
        return own
    if isinstance(names, (list, tuple)):
        asked = tuple(names)
        if all(isinstance(n, str) and n in own for n in asked) and len(set(asked)) == len(asked):
            return asked
    raise ParameterError("names", f"expected a list of distinct variable names among {own}, got {names!r}")
