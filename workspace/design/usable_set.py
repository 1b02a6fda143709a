"""The usable set of a grid: the points that are usable at every rotation, accumulated chunk by chunk.

A grid point (x, y, z) is **usable** over a set of rotations when, at every one
of them, the pose is collision-free, not singular, and its worst tool errors
(from the robot's actuator errors) are within the bounds asked for; see
docs/model.md, section 13.  The errors are the larger of the first-order ones
and those of forward kinematics at the corners of the actuator-error box
(section 12); where some corner has no pose in the robot's assembly mode the
error is unbounded (inf): such a pose is never within a bound.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..filters.evaluate import LINEAR_CODES, LINEAR_MODEL, SOLVER_STATUS, variables
from ..runs.grid import Grid, check_distinct


def check_bound(value, name):
    """An error bound or a minimum size: None, or a positive finite number (ParameterError naming ``name``)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(name, f"expected a positive number or None, got {value!r}")
    if not (np.isfinite(value) and value > 0):
        raise ParameterError(name, f"expected a positive number, got {value!r}")
    return float(value)


def check_alphas(alpha_deg) -> np.ndarray:
    """The rotations of a task [deg]: distinct angles in [-180, 180], as a 1-D float array in the given order."""
    values = np.atleast_1d(np.asarray(alpha_deg, dtype=object))
    if any(
        isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)) for v in values.flat
    ):
        raise ParameterError("alpha_deg", f"expected angles in degrees (numbers), got {alpha_deg!r:.80}")
    alpha = values.astype(float)
    if alpha.ndim != 1 or not alpha.size or not (np.isfinite(alpha) & (np.abs(alpha) <= 180)).all():
        raise ParameterError("alpha_deg", f"expected angles in [-180, 180] degrees, got {alpha.tolist()}")
    check_distinct(alpha, "alpha_deg")
    return alpha


def check_turning(robot, alpha_deg, max_orientation_error_deg) -> None:
    """A platform that does not turn (a delta3) has the one rotation 0 and no orientation error to bound."""
    if robot.turns:
        return
    what = f"a {robot.architecture} platform does not turn"
    if [float(a) for a in alpha_deg] != [0.0]:
        raise ParameterError("alpha_deg", f"{what}: expected the one rotation 0, got {[float(a) for a in alpha_deg]}")
    if max_orientation_error_deg is not None:
        raise ParameterError(
            "max_orientation_error_deg", f"{what}: it has no orientation error to bound (leave it out)"
        )


def rotation_words(alpha_deg, verified=None) -> str:
    """The rotations an answer holds for: one angle; a range and the spacing it was verified at; or, if it
    was not verified between them, the samples it was checked at (never a range it was not checked over)."""
    a = sorted(float(v) for v in alpha_deg)
    if len(a) == 1:
        return f"rotation {a[0]:g} deg"
    if verified is not None:
        return f"rotation {a[0]:g} to {a[-1]:g} deg (verified every {verified:.3g} deg)"
    steps = np.diff(a)
    if len(a) > 6 and np.allclose(steps, steps[0]):
        return f"rotations {a[0]:g}, {a[1]:g}, ..., {a[-1]:g} deg ({len(a)} angles, checked at those only)"
    if len(a) > 6:
        return f"{len(a)} rotations from {a[0]:g} to {a[-1]:g} deg (checked at those only)"
    return "rotations " + ", ".join(f"{v:g}" for v in a) + " deg (checked at those only)"


def true_errors(res: dict):
    """The tool's worst position [mm] and orientation [deg] errors of evaluated poses, as the usable set counts them.

    The larger of the first-order error and that of forward kinematics at the
    corners of the actuator-error box; inf where some corner has no pose in the
    robot's assembly mode (the linear model does not hold and no bound can);
    the first-order error alone where forward kinematics was not run (a
    redundant robot). float64, shape of the results; the orientation error is None for a platform that does
    not turn (its results have none).
    """
    code = res[LINEAR_MODEL]
    out = []
    for first, exact in (
        ("position_error_mm", "nonlinear_position_error_mm"),
        ("orientation_error_deg", "nonlinear_orientation_error_deg"),
    ):
        if first not in res:
            out.append(None)
            continue
        lin, nl = res[first].astype(np.float64), res[exact].astype(np.float64)
        # np.maximum, not fmax: an uncertified first-order error (NaN) stays NaN, whatever the corners say
        err = np.where(code >= LINEAR_CODES["off by more than 10%"], np.maximum(lin, nl), lin)
        out.append(np.where(code == LINEAR_CODES["no pose at a corner"], np.inf, err))
    return out


def needed(robot) -> tuple:
    """The variables of ``robot``'s results that :meth:`UsableSet.add` reads (no rotation ones for a delta3)."""
    names = variables(robot)
    return tuple(n for n in UsableSet.NEEDED if n in names)


class UsableSet:
    """The usable mask of a grid, accumulated chunk by chunk over its rotations.

    Attributes
    ----------
    min_speed, min_force : the least tool speed [m/s] and force [N] in every direction of a usable pose (None:
        no condition)
    usable : bool (nz, ny, nx), usable at every alpha seen
    worst : float (nz, ny, nx), the largest position error over the alphas [mm]
    total : float (nz, ny, nx), the sum of the position errors over the alphas [mm]
    count : int (nz, ny, nx), the rotations folded in at each point (the samples, and those a range was
        verified at)
    uncertified : int, collision-free, regular poses whose convex programs were not certified
    passing : bool (nz, ny, nx), usable at every alpha if the uncertified poses had passed: with
        ``usable``, what the uncertified poses removed (they are never usable themselves)
    errors : whether worst, total and count are kept (False: the mask alone, and they are None)
    """

    #: The variables of a chunk's results that :meth:`add` reads (those of a robot: :func:`needed`).
    NEEDED = (
        "collision_free",
        "singular",
        "position_error_mm",
        "orientation_error_deg",
        "nonlinear_position_error_mm",
        "nonlinear_orientation_error_deg",
        SOLVER_STATUS,
        LINEAR_MODEL,
    )

    def __init__(
        self, grid: Grid, max_position_error_mm=None, max_orientation_error_deg=None, min_speed_m_s=None,
        min_force_N=None, errors: bool = True,
    ):  # fmt: skip
        self.grid = grid
        self.max_pos = max_position_error_mm
        self.max_ori = max_orientation_error_deg
        # the drives' capability as further conditions (docs/model.md 18): the least tool speed and force in
        # every direction a usable pose must have
        self.min_speed = min_speed_m_s
        self.min_force = min_force_N
        shape = (len(grid.z), len(grid.y), len(grid.x))
        self.usable = np.ones(shape, dtype=bool)
        self.passing = np.ones(shape, dtype=bool)
        if not isinstance(errors, bool):
            raise ParameterError("errors", f"expected True or False, got {errors!r}")
        # ``errors`` False: the mask alone (a search's superset, whose errors nothing reads), no accumulators
        self.errors = errors
        self.worst = np.zeros(shape) if errors else None
        self.total = np.zeros(shape) if errors else None
        self.count = np.zeros(shape, dtype=np.int64) if errors else None
        self.uncertified = 0

    def usable_here(self, res: dict):
        """(usable, position error [mm], not certified) of evaluated poses, from :func:`evaluate_poses`."""
        pos, ori = true_errors(res)
        free = res["collision_free"] & ~res["singular"]
        # a pose whose programs were not certified (method "convex") has NaN errors: not usable
        unknown = free & (res[SOLVER_STATUS] > 0)
        ok = free & ~np.isnan(pos)
        if self.max_pos is not None:
            ok &= pos <= self.max_pos  # NaN compares False, quietly
        if self.max_ori is not None:
            ok &= ori <= self.max_ori
        for bound, name in ((self.min_speed, "tool_speed_m_s"), (self.min_force, "tool_force_N")):
            if bound is not None:
                ok &= res[name] >= bound  # NaN (no K, or not certified) compares False: not usable
        return ok, pos, unknown

    @property
    def needs_capability(self) -> bool:
        """Whether the usable poses must have a tool speed or force (the evaluations then compute them)."""
        return self.min_speed is not None or self.min_force is not None

    def add(self, chunk, res: dict) -> None:
        """Fold in one chunk's results (the masks and errors of :func:`evaluate_chunk`)."""
        _, z0, z1 = chunk
        self._fold((slice(z0, z1),), res)

    def add_points(self, where, res: dict) -> None:
        """Fold in the results at some grid points: ``where`` = (iz, iy, ix) index arrays of the poses of ``res``."""
        self._fold(tuple(where), res)

    def add_points_each(self, where, results) -> None:
        """Fold in several results at the same distinct grid points (each rotation's, say), as one
        :meth:`add_points` per result in their order would, to the last bit: the points' accumulators are
        read once, updated per result in order, and written back once.  ``where``: index arrays, or a chunk's
        slices (:meth:`add`)."""
        where = tuple(where)
        usable, passing = self.usable[where], self.passing[where]
        if self.errors:
            worst, total = self.worst[where], self.total[where]
        n = 0
        for res in results:
            ok, pos, unknown = self.usable_here(res)
            usable &= ok
            passing &= ok | unknown
            self.uncertified += int(unknown.sum())
            if self.errors:
                worst = np.fmax(worst, np.where(ok, pos, np.nan))
                total += np.where(ok, pos, 0.0)
            n += 1
        self.usable[where], self.passing[where] = usable, passing
        if self.errors:
            self.count[where] += n
            self.worst[where], self.total[where] = worst, total

    def _fold(self, where, res: dict) -> None:
        self.add_points_each(where, [res])
