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

import dataclasses

import numpy as np

from ..errors import ParameterError
from ..filters.evaluate import check_method
from ..robots.architecture import ARCHITECTURES
from ..robots.robot import Robot
from ..runs.grid import Grid
from ..runs.sweep import plan, resumable_store, sweep_reduce
from ..units import from_degrees, to_arcsec
from .belt import belt_layer, belt_pick_height, check_anchor, pick_height
from .cylinder_capability import worst_capability
from .cylinder_errors import checked_errors
from .cylinders import answer_mask, best_candidate, largest_cylinders
from .datasheet import UsableCylinder
from .usable_set import UsableSet, check_alphas, check_bound, check_turning


def cylinder_of(
    accumulated: UsableSet,
    robot,
    alpha_deg,
    min_diameter_mm=None,
    min_height_mm=None,
    method="closed",
    cands=None,
    verified=None,
    anchor="none",
    whole_set=True,
) -> UsableCylinder:
    """The largest-volume usable cylinder and the front of an accumulated usable set.

    With ``min_diameter_mm`` / ``min_height_mm``, the largest-volume cylinder
    among those at least that wide / tall (none: diameter 0, as for an empty
    set); the front is that of every cylinder.  ``method`` says where the
    errors came from; ``cands``: :func:`largest_cylinders` of the set, if the
    caller has them already; ``verified``: the spacing [deg] the rotation range
    was verified at (:func:`~workspace.design.rotation_range.verify_rotations`), None
    for a single angle or a set folded at its samples only; ``anchor``: "belt"
    for the cylinders standing on the grid layer at the pick height
    (:func:`~workspace.design.belt.anchor_layer`; the front is theirs), "none" for all;
    ``whole_set``: False when the set is known only where the answer needed (:mod:`workspace.design.seeded`):
    ``cands`` are then the answer alone (none for no cylinder), its errors come from ``accumulated``, and the
    usable points, their volume and the front are not given.
    """
    whole = whole_set
    g, s = accumulated.grid, accumulated.grid.step
    usable = accumulated.usable
    pick = pick_height(robot)
    layer = None
    if check_anchor(anchor) == "belt":
        layer = belt_layer(robot, g)
    common = dict(
        alpha_deg=tuple(float(a) for a in alpha_deg),
        max_position_error_mm=accumulated.max_pos,
        max_orientation_error_deg=accumulated.max_ori,
        min_speed_m_s=accumulated.min_speed,
        min_force_N=accumulated.min_force,
        min_diameter_mm=check_bound(min_diameter_mm, "min_diameter_mm"),
        min_height_mm=check_bound(min_height_mm, "min_height_mm"),
        method=method,
        actuator_error_arcsec=tuple(float(v) for v in to_arcsec(robot.actuator_error)),
        step_mm=s,
        alpha_verified_step_deg=verified,
        usable_points=int(usable.sum()) if whole else None,
        usable_volume_l=float(usable.sum() * s**3 / 1e6) if whole else float("nan"),
        not_certified_poses=accumulated.uncertified,
        points_removed_by_uncertified=int((accumulated.passing & ~usable).sum()) if whole else None,
        anchor=anchor,
        pick_height_mm=pick,
        whole_set=whole,
        turns=robot.turns,
    )
    nan = float("nan")
    if anchor == "belt" and layer is None:
        reason = (
            f"the grid (z {g.z[0]:g}-{g.z[-1]:g} mm) has no layer within a step above the pick height ({pick:g} mm)"
        )
        return UsableCylinder(nan, nan, (nan, nan), nan, nan, nan, nan, nan, [], reason=reason, **common)
    if cands is None:
        cands = largest_cylinders(usable, bottom=layer)
    elif layer is not None:
        cands = [c for c in cands if c.bottom == layer]
    front = {}
    for c in cands:
        h = c.bottom - c.top
        front[h] = max(front.get(h, 0), c.radius2)
    front = [(float(h * s), float(2 * np.sqrt(r2) * s)) for h, r2 in sorted(front.items())] if whole else []
    best = best_candidate(cands, s, min_diameter_mm, min_height_mm)
    if best is None:
        least = [f"{w} >= {v:g} mm" for w, v in (("Ø", min_diameter_mm), ("H", min_height_mm)) if v]
        if not whole:
            reason = "none as large as " + " and ".join(least)
        elif layer is not None and not usable[layer].any():
            reason = f"no usable point on the grid layer at the pick height (z {g.z[layer]:g} mm)"
        else:
            reason = "no usable point" if not usable.any() else "none as large as " + " and ".join(least)
        return UsableCylinder(nan, nan, (nan, nan), nan, nan, nan, nan, nan, front, reason=reason, **common)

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
    anchor="none",
    min_speed_m_s=None,
    min_force_N=None,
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
    workers, client, quiet : where the sweep runs (see :func:`workspace.runs.executor.run`)
    store : a ChunkStore to save finished chunks in and resume from (default: none)
    min_diameter_mm, min_height_mm : the cylinder is the largest among those at
        least this wide and tall [mm] (None: any)
    method : {"closed", "convex"}: where the tool errors come from; a pose whose
        programs are not certified has NaN errors and is not usable
    anchor : {"none", "belt"}: the free search, or the largest cylinder whose deepest layer is the grid
        layer at the pick height (:mod:`workspace.design.belt`; the robot needs a conveyor)
    min_speed_m_s, min_force_N : further conditions of a usable pose: the drives reach at least this tool speed
        [m/s] and hold at least this force [N] in every direction (docs/model.md 18; None: none)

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
        anchor,
        (min_speed_m_s, min_force_N),
    )
    return _answer(
        robot, acc, alpha_deg, (min_diameter_mm, min_height_mm, method, anchor), workers, client, quiet, store
    )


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


def _answer(robot, acc, alpha_deg, question, workers, client, quiet, store):
    """The grid at the samples, the rotations between them, the cylinder and its errors (one pool of processes).

    ``question``: (min_diameter_mm, min_height_mm, method, anchor) of :func:`cylinder_of`.
    """
    min_diameter_mm, min_height_mm, method, anchor = question
    from ..runs.executor import local_pool
    from .rotation_range import fold_rotations, verify_rotations

    nonlinear = nonlinear_for(acc)
    with local_pool(workers, client) as pool:
        options = dict(workers=workers, client=client, quiet=quiet, method=method, pool=pool, nonlinear=nonlinear)
        # the first rotation on the whole grid (resumable), every other only where points are still usable
        sweep_reduce(robot, first_rotation(acc.grid), acc.add, store=store, **options)
        fold_rotations([acc], robot, alpha_deg[1:], store=store, **options)
        bottom = belt_layer(robot, acc.grid) if anchor == "belt" else None

        def answer(s):  # the cylinder asked for: the points the verification must keep
            if anchor == "belt" and bottom is None:
                return np.zeros(s.usable.shape, dtype=bool)
            return answer_mask(s.usable, s.grid.step, min_diameter_mm, min_height_mm, bottom)

        verified, angles = verify_rotations([acc], robot, alpha_deg, store=store, answers=answer, **options)
        cyl = cylinder_of(
            acc, robot, alpha_deg, min_diameter_mm, min_height_mm, method, verified=verified, anchor=anchor
        )
        if nonlinear == "none" and cyl.found and not robot.redundant:
            cyl = checked_errors(cyl, robot, angles, workers, client, pool, quiet)
        if cyl.found:
            cap = worst_capability(cyl, robot, angles, workers, client, pool, quiet)
            cyl = dataclasses.replace(cyl, worst_capability=cap)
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
    anchor,
    drives=(None, None),
):
    """Every argument checked, then the grid planned: (alpha_deg as an array, an empty UsableSet on the grid).

    ``drives``: (min_speed_m_s, min_force_N), the capability a usable pose must have (None: no condition)."""
    Robot.check(robot, supported=ARCHITECTURES)
    alpha_deg = check_alphas(alpha_deg)
    pos = check_bound(max_position_error_mm, "max_position_error_mm")
    ori = check_bound(max_orientation_error_deg, "max_orientation_error_deg")
    check_turning(robot, alpha_deg, ori)
    check_bound(min_diameter_mm, "min_diameter_mm")
    check_bound(min_height_mm, "min_height_mm")
    check_method(method)
    if check_anchor(anchor) == "belt":
        belt_pick_height(robot)  # a robot without a conveyor has no belt to stand on
    speed = check_bound(drives[0], "min_speed_m_s")
    force = check_bound(drives[1], "min_force_N")
    if force is not None and robot.redundant:
        raise ParameterError(
            "min_force_N", f"a redundant robot's forces are not computed (its torques share each force among "
            f"{robot.m} drives); its speeds are"
        )  # fmt: skip
    grid = plan(robot, step, from_degrees(alpha_deg), bounds)
    return alpha_deg, UsableSet(grid, pos, ori, speed, force)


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
    anchor="none",
    min_speed_m_s=None,
    min_force_N=None,
) -> UsableCylinder:
    """:func:`usable_cylinder` into the folder ``out``: ``usable.json`` and ``front.csv``, resumable.

    The folder follows the rules of :class:`~workspace.runs.folder.OutputFolder`; the
    sweep's finished chunks are kept in it until both files are written.
    """
    from ..csv_text import csv_text, number
    from ..json_text import json_text
    from ..runs.executor import check_workers, connected
    from ..runs.folder import OutputFolder, write_file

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
        anchor,
        (min_speed_m_s, min_force_N),
    )
    with connected(scheduler) as client, OutputFolder(out, "usable", identity=robot.to_dict()) as folder:
        folder.refuse_overwriting(names)
        folder.say_followed(quiet)
        grid = first_rotation(acc.grid)
        store = resumable_store(folder.path, robot, grid, method=method, nonlinear=nonlinear_for(acc))
        question = (min_diameter_mm, min_height_mm, method, anchor)
        cyl = _answer(robot, acc, alpha_deg, question, workers, client, quiet, store)
        stage = folder.staging()
        write_file(stage / "usable.json", json_text(cyl.to_dict(), indent=1))
        front = [[number(h), number(d)] for h, d in cyl.front]  # exact: the shortest text that reads back
        write_file(stage / "front.csv", csv_text(["height_mm", "diameter_mm"], front))
        folder.install(stage, names)
        folder.remove_saved_runs(store.folder, quiet)
    return cyl
