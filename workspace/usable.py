"""The usable workspace and its datasheet cylinder: where the robot works at an accuracy, through a rotation range.

A grid point (x, y, z) is **usable** over a set of rotations when, at every one
of them, the pose is collision-free, not singular, and its worst tool errors
(from the robot's actuator errors) are within the bounds asked for.  The
**usable cylinder** is the largest-volume cylinder with a vertical axis, its
centre free in x and y, all of whose grid points are usable; the **front**
gives, for each height, the largest diameter.  See docs/model.md, section 13,
for how the grid's cylinder relates to the continuous one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .cylinder_errors import checked_errors
from .cylinders import fits, largest_cylinders
from .errors import ParameterError
from .evaluate import check_method
from .grid import Grid, check_distinct
from .sweep import plan, resumable_store, sweep_reduce
from .units import arcsec_words, from_arcsec, from_degrees, to_arcsec
from .usable_set import UsableSet, rotation_words


@dataclass(frozen=True)
class UsableCylinder:
    """The datasheet answer: a cylinder "Ø D x H mm" and the rotation range it holds for.

    Lengths in mm (z down: ``z_top_mm`` < ``z_bottom_mm``), volume in litres.
    With no cylinder (no usable point, or none as large as asked) every size is
    NaN (null in JSON; a real single column has diameter 0) and ``reason`` says why.
    """

    diameter_mm: float
    height_mm: float
    center_mm: tuple  # (x, y) of the axis
    z_top_mm: float
    z_bottom_mm: float
    volume_l: float
    worst_position_error_mm: float  # the largest inside the cylinder, over every rotation
    mean_position_error_mm: float  # the mean inside the cylinder, over its grid points and every rotation
    front: list = field(default_factory=list)  # [(height_mm, diameter_mm)], heights increasing
    alpha_deg: tuple = ()
    max_position_error_mm: float | None = None
    max_orientation_error_deg: float | None = None
    min_diameter_mm: float | None = None  # the cylinder was chosen among those at least this wide
    min_height_mm: float | None = None  # ... and at least this tall
    actuator_error_arcsec: tuple = ()
    step_mm: float = float("nan")
    usable_points: int = 0  # grid points usable over every rotation
    usable_volume_l: float = 0.0  # their count times step^3
    method: str = "closed"  # where the tool errors came from: closed forms or convex programs
    reason: str = ""  # why there is no cylinder ("" when there is one)
    alpha_verified_step_deg: float | None = None  # the rotation range was verified at this spacing (None: one angle)
    not_certified_poses: int = 0  # method "convex": collision-free poses whose programs were not certified
    points_removed_by_uncertified: int = 0  # grid points that passed every other test, hence not usable

    @property
    def found(self) -> bool:
        """Whether there is a cylinder (else every size is NaN and :attr:`reason` says why)."""
        return bool(np.isfinite(self.height_mm))

    def to_dict(self) -> dict:
        """The cylinder as a JSON-ready dict (NaN as None)."""

        def num(v):
            return float(v) if v is not None and np.isfinite(v) else None

        doc = {k: getattr(self, k) for k in self.__dataclass_fields__}
        for k, v in doc.items():
            if isinstance(v, float):
                doc[k] = num(v)
        doc["center_mm"] = [num(v) for v in self.center_mm]
        doc["front"] = [[num(h), num(d)] for h, d in self.front]
        doc["alpha_deg"] = list(self.alpha_deg)
        doc["actuator_error_arcsec"] = [round(v, 9) for v in self.actuator_error_arcsec]
        # a worst error beyond the linear model (some point's error box reaches no pose) is no number
        doc["beyond_linear_model"] = bool(self.found and np.isinf(self.worst_position_error_mm))
        return doc

    @classmethod
    def from_dict(cls, doc: dict) -> UsableCylinder:
        """The cylinder of :meth:`to_dict` (None read back as NaN where a number is due)."""

        def num(v):
            return float("nan") if v is None else float(v)

        kw = dict(doc)
        beyond = kw.pop("beyond_linear_model", False)
        for k in (
            "diameter_mm",
            "height_mm",
            "z_top_mm",
            "z_bottom_mm",
            "volume_l",
            "worst_position_error_mm",
            "mean_position_error_mm",
            "step_mm",
            "usable_volume_l",
        ):
            kw[k] = num(kw[k])
        kw["center_mm"] = tuple(num(v) for v in kw["center_mm"])
        kw["front"] = [(num(h), num(d)) for h, d in kw["front"]]
        kw["alpha_deg"] = tuple(kw["alpha_deg"])
        kw["actuator_error_arcsec"] = tuple(kw["actuator_error_arcsec"])
        if beyond:
            kw["worst_position_error_mm"] = kw["mean_position_error_mm"] = float("inf")
        return cls(**kw)

    def datasheet(self) -> str:
        """One line, as a robot's datasheet prints it."""
        rot = rotation_words(self.alpha_deg, self.alpha_verified_step_deg)
        words = arcsec_words(from_arcsec(np.asarray(self.actuator_error_arcsec)))
        act = f"actuator error{'s' if 'joints' in words else ''} {words}"
        if not self.found:
            return f"usable cylinder: none ({self.reason}; {rot}, {act})"
        cx, cy = self.center_mm
        shape = _DEGENERATE[(self.height_mm == 0, self.diameter_mm == 0)]
        return (
            f"usable cylinder: Ø {self.diameter_mm:.0f} x {self.height_mm:.0f} mm{shape}, "
            f"z {self.z_top_mm:.0f}-{self.z_bottom_mm:.0f} mm, centre ({cx:.0f}, {cy:.0f}), {rot}, "
            f"worst position error {_error_words(self.worst_position_error_mm)} ({act}"
            + (", convex programs)" if self.method == "convex" else ")")
        )


#: What a datasheet adds to a cylinder with no height or no width: (no height, no width) -> words.
_DEGENERATE = {
    (True, True): " (a single grid point)",
    (True, False): " (a single grid layer: no height)",
    (False, True): " (a single column of grid points)",
    (False, False): "",
}


def _error_words(mm) -> str:
    """A worst error for the datasheet: a number where the linear model holds, else what it is."""
    return f"{mm:.3g} mm" if np.isfinite(mm) else "beyond the linear model"


def cylinder_of(
    accumulated: UsableSet,
    robot,
    alpha_deg,
    min_diameter_mm=None,
    min_height_mm=None,
    method="closed",
    cands=None,
    verified=None,
) -> UsableCylinder:
    """The largest-volume usable cylinder and the front of an accumulated usable set.

    With ``min_diameter_mm`` / ``min_height_mm``, the largest-volume cylinder
    among those at least that wide / tall (none: diameter 0, as for an empty
    set); the front is that of every cylinder.  ``method`` says where the
    errors came from; ``cands``: :func:`largest_cylinders` of the set, if the
    caller has them already; ``verified``: the spacing [deg] the rotation range
    was verified at (:func:`~workspace.rotation_range.verify_rotations`), None
    for a single angle or a set folded at its samples only.
    """
    g, s = accumulated.grid, accumulated.grid.step
    usable = accumulated.usable
    common = dict(
        alpha_deg=tuple(float(a) for a in alpha_deg),
        max_position_error_mm=accumulated.max_pos,
        max_orientation_error_deg=accumulated.max_ori,
        min_diameter_mm=_check_bound(min_diameter_mm, "min_diameter_mm"),
        min_height_mm=_check_bound(min_height_mm, "min_height_mm"),
        method=method,
        actuator_error_arcsec=tuple(float(v) for v in to_arcsec(robot.actuator_error)),
        step_mm=s,
        alpha_verified_step_deg=verified,
        usable_points=int(usable.sum()),
        usable_volume_l=float(usable.sum() * s**3 / 1e6),
        not_certified_poses=accumulated.uncertified,
        points_removed_by_uncertified=int((accumulated.passing & ~usable).sum()),
    )
    cands = largest_cylinders(usable) if cands is None else cands
    front = {}
    for c in cands:
        h = c.bottom - c.top
        front[h] = max(front.get(h, 0), c.radius2)
    front = [(float(h * s), float(2 * np.sqrt(r2) * s)) for h, r2 in sorted(front.items())]
    cands = [c for c in cands if fits(c, s, min_diameter_mm, min_height_mm)]
    if not cands:
        nan = float("nan")
        least = [f"{w} >= {v:g} mm" for w, v in (("Ø", min_diameter_mm), ("H", min_height_mm)) if v]
        reason = "no usable point" if not usable.any() else "none as large as " + " and ".join(least)
        return UsableCylinder(nan, nan, (nan, nan), nan, nan, nan, nan, nan, front, reason=reason, **common)

    def volume(c):  # ties: the larger diameter, then the taller (columns of diameter 0), then the first found
        return (c.radius2 * (c.bottom - c.top), c.radius2, c.bottom - c.top)

    best = max(cands, key=volume)
    R = np.sqrt(best.radius2) * s
    H = (best.bottom - best.top) * s
    iz, iy, ix = np.meshgrid(
        np.arange(best.top, best.bottom + 1), np.arange(len(g.y)), np.arange(len(g.x)), indexing="ij"
    )
    inside = (iy - best.iy) ** 2 + (ix - best.ix) ** 2 <= best.radius2
    cells = (iz[inside], iy[inside], ix[inside])
    worst = float(np.nanmax(accumulated.worst[cells]))
    mean = float(accumulated.total[cells].sum() / accumulated.count[cells].sum())
    return UsableCylinder(
        diameter_mm=float(2 * R),
        height_mm=float(H),
        center_mm=(float(g.x[best.ix]), float(g.y[best.iy])),
        z_top_mm=float(g.z[best.top]),
        z_bottom_mm=float(g.z[best.bottom]),
        volume_l=float(np.pi * R**2 * H / 1e6),
        worst_position_error_mm=worst,
        mean_position_error_mm=mean,
        front=front,
        **common,
    )


def _check_bound(value, name):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(name, f"expected a positive number or None, got {value!r}")
    if not (np.isfinite(value) and value > 0):
        raise ParameterError(name, f"expected a positive number, got {value!r}")
    return float(value)


def usable_cylinder(
    robot,
    alpha_deg=(0, 15, 30, 45, 60, 75, 90),
    step=20.0,
    max_position_error_mm=None,
    max_orientation_error_deg=None,
    bounds=None,
    workers=None,
    client=None,
    quiet=True,
    store=None,
    min_diameter_mm=None,
    min_height_mm=None,
    method="closed",
) -> UsableCylinder:
    """The largest usable cylinder of the robot over the rotations ``alpha_deg``.

    Parameters
    ----------
    robot : Robot (its ``actuator_error`` sets the tool errors)
    alpha_deg : rotations [deg] the task needs at every point (distinct, in [-180, 180])
    step : grid step [mm]
    max_position_error_mm, max_orientation_error_deg : bounds on the tool's worst
        errors (either may be None: no bound)
    bounds : grid bounds ((x0, x1), (y0, y1), (z0, z1)) [mm] (default: from the geometry)
    workers, client, quiet : where the sweep runs (see :func:`workspace.executor.run`)
    store : a ChunkStore to save finished chunks in and resume from (default: none)
    min_diameter_mm, min_height_mm : the cylinder is the largest among those at
        least this wide and tall [mm] (None: any)
    method : {"closed", "convex"}: where the tool errors come from; a pose whose
        programs are not certified has NaN errors and is not usable

    Returns
    -------
    UsableCylinder
    """
    alpha_deg, acc = _prepare(
        robot,
        alpha_deg,
        step,
        max_position_error_mm,
        max_orientation_error_deg,
        bounds,
        min_diameter_mm,
        min_height_mm,
        method,
    )
    return _answer(robot, acc, alpha_deg, min_diameter_mm, min_height_mm, method, workers, client, quiet, store)


def first_rotation(grid):
    """The grid at its first rotation alone (the sweep of the whole grid; the others go by points)."""
    return Grid(grid.step, grid.x, grid.y, grid.z, grid.alpha[:1])


def nonlinear_for(acc: UsableSet):
    """Where the sweep of a usable set needs forward kinematics: within its bounds; nowhere without bounds.

    The larger of the two errors is at least the first-order one, so a pose beyond
    a bound to first order is out either way; without bounds no error decides
    usability, and the cylinder's own errors are checked afterwards.
    """
    return (acc.max_pos, acc.max_ori) if (acc.max_pos is not None or acc.max_ori is not None) else "none"


def _answer(robot, acc, alpha_deg, min_diameter_mm, min_height_mm, method, workers, client, quiet, store):
    """The grid at the samples, the rotations between them, the cylinder and its errors (one pool of processes)."""
    from .executor import local_pool
    from .rotation_range import fold_rotations, verify_rotations

    nonlinear = nonlinear_for(acc)
    with local_pool(workers, client) as pool:
        options = dict(workers=workers, client=client, quiet=quiet, method=method, pool=pool, nonlinear=nonlinear)
        # the first rotation on the whole grid (resumable), every other only where points are still usable
        sweep_reduce(robot, first_rotation(acc.grid), acc.add, store=store, **options)
        fold_rotations([acc], robot, alpha_deg[1:], store=store, **options)
        verified, angles = verify_rotations([acc], robot, alpha_deg, store=store, **options)
        cyl = cylinder_of(acc, robot, alpha_deg, min_diameter_mm, min_height_mm, method, verified=verified)
        if nonlinear == "none" and cyl.found and robot.m == 4:
            cyl = checked_errors(cyl, robot, angles, workers, client, pool)
    return cyl


def _prepare(
    robot,
    alpha_deg,
    step,
    max_position_error_mm,
    max_orientation_error_deg,
    bounds,
    min_diameter_mm,
    min_height_mm,
    method,
):
    """Every argument checked, then the grid planned: (alpha_deg as an array, an empty UsableSet on the grid)."""
    alpha_deg = np.atleast_1d(np.asarray(alpha_deg, dtype=float))
    if alpha_deg.ndim != 1 or not alpha_deg.size or not (np.isfinite(alpha_deg) & (np.abs(alpha_deg) <= 180)).all():
        raise ParameterError("alpha_deg", f"expected angles in [-180, 180] degrees, got {alpha_deg.tolist()}")
    check_distinct(alpha_deg, "alpha_deg")
    pos = _check_bound(max_position_error_mm, "max_position_error_mm")
    ori = _check_bound(max_orientation_error_deg, "max_orientation_error_deg")
    _check_bound(min_diameter_mm, "min_diameter_mm")
    _check_bound(min_height_mm, "min_height_mm")
    check_method(method)
    grid = plan(robot, step, from_degrees(alpha_deg), bounds)
    return alpha_deg, UsableSet(grid, pos, ori)


def write_usable(
    robot,
    out,
    alpha_deg=(0, 15, 30, 45, 60, 75, 90),
    step=20.0,
    max_position_error_mm=None,
    max_orientation_error_deg=None,
    bounds=None,
    workers=None,
    scheduler=None,
    quiet=False,
    min_diameter_mm=None,
    min_height_mm=None,
    method="closed",
) -> UsableCylinder:
    """:func:`usable_cylinder` into the folder ``out``: ``usable.json`` and ``front.csv``, resumable.

    The folder follows the rules of :class:`~workspace.folder.OutputFolder`; the
    sweep's finished chunks are kept in it until both files are written.
    """
    from .csv_text import csv_text, number
    from .executor import check_workers, connected
    from .folder import OutputFolder, write_file
    from .json_text import json_text

    check_workers(workers)
    names = ["usable.json", "front.csv"]
    alpha_deg, acc = _prepare(
        robot,
        alpha_deg,
        step,
        max_position_error_mm,
        max_orientation_error_deg,
        bounds,
        min_diameter_mm,
        min_height_mm,
        method,
    )
    with connected(scheduler) as client, OutputFolder(out, "usable", identity=robot.to_dict()) as folder:
        folder.refuse_overwriting(names)
        folder.say_followed(quiet)
        grid = first_rotation(acc.grid)
        store = resumable_store(folder.path, robot, grid, method=method, nonlinear=nonlinear_for(acc))
        cyl = _answer(robot, acc, alpha_deg, min_diameter_mm, min_height_mm, method, workers, client, quiet, store)
        stage = folder.staging()
        write_file(stage / "usable.json", json_text(cyl.to_dict(), indent=1))
        front = [[number(h), number(d)] for h, d in cyl.front]  # exact: the shortest text that reads back
        write_file(stage / "front.csv", csv_text(["height_mm", "diameter_mm"], front))
        folder.install(stage, names)
        folder.remove_saved_runs(store.folder, quiet)
    return cyl
