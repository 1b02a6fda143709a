"""The standard cycle's time over the belt: where the robot is fastest (docs/model.md, section 19).

Each position is a whole cycle centred there (:func:`~workspace.motion.pick_place.standard_cycle`), run by the one
executor (:func:`workspace.runs.executor.run`) a row of positions per chunk.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import ParameterError
from ..runs.executor import check_workers, run
from ..sizes import check_count
from .cycle import CycleError
from .path import WAY_MM
from .pick_place import DEFAULT_PAYLOAD_KG, check_cycle, standard_cycle

#: The most positions a map may ask for (each a cycle of about 0.1 s).
MAX_POSITIONS = 10_000


class CycleMap(NamedTuple):
    """The cycle time at each centre (x, y) of the way; NaN where no cycle exists (``reason`` says why)."""

    x_mm: np.ndarray  # (nx,)
    y_mm: np.ndarray  # (ny,)
    cycle_time_s: np.ndarray  # (ny, nx)
    limiting: np.ndarray  # (ny, nx) object: "joint 3's speed" or "" where no cycle
    reason: np.ndarray  # (ny, nx) object: "" where a cycle exists, else why not
    height_mm: float | None  # the pick's z (None: each robot's pick height)
    payload_kg: float


def cycle_row(job) -> list:
    """One row of a map's positions (a job of :func:`map_jobs`): (time [s] or NaN, limiting, reason) each."""
    robot, xs, y, height, payload = job
    out = []
    for x in xs:
        try:
            c = standard_cycle(robot, at=(float(x), float(y)), height=height, payload_kg=payload)
        except CycleError as exc:
            out.append((float("nan"), "", exc.detail))
            continue
        lim = c.limiting
        out.append((c.cycle_time_s, f"joint {lim.joint}'s {lim.limit}" if lim else "", ""))
    return out


def _axis(name, values) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1 or arr.size < 1 or not np.isfinite(arr).all():
        raise ParameterError(name, f"expected a list of finite positions in mm, got {values!r}")
    return arr


def map_jobs(robot, xs, ys, height=None, payload_kg: float = DEFAULT_PAYLOAD_KG) -> tuple:
    """The checked rows of a map, and the map they fill (NaN until :func:`fill` puts each row in).

    Returns
    -------
    (jobs, CycleMap): a job per y, for :func:`cycle_row` on any executor
    """
    xs, ys = _axis("xs", xs), _axis("ys", ys)
    check_count("xs", "cycle positions", xs.size * ys.size, MAX_POSITIONS, "each is a whole cycle")
    # a bad robot, payload or height is a one-line error before any worker starts (a position without a cycle
    # is an answer, NaN, not an error)
    check_cycle(robot, (float(xs[0]), float(ys[0])), height, payload_kg)
    shape = (ys.size, xs.size)
    empty = CycleMap(
        xs, ys, np.full(shape, np.nan), np.full(shape, "", dtype=object), np.full(shape, "", dtype=object),
        None if height is None else float(height), float(payload_kg),
    )  # fmt: skip
    return [(robot, xs, float(y), height, float(payload_kg)) for y in ys], empty


def fill(cmap: CycleMap, i: int, row: list) -> None:
    """Put row ``i`` (a :func:`cycle_row` result) into the map."""
    for j, (t, lim, why) in enumerate(row):
        cmap.cycle_time_s[i, j], cmap.limiting[i, j], cmap.reason[i, j] = t, lim, why


def cycle_map(
    robot, xs, ys, height=None, payload_kg: float = DEFAULT_PAYLOAD_KG, workers=None, client=None, quiet=True,
    pool=None,
) -> CycleMap:  # fmt: skip
    """The standard cycle's time with its way centred at each (x, y) of the grid xs x ys.

    Parameters
    ----------
    robot : Robot, not redundant
    xs, ys : array_like (nx,), (ny,) [mm]: the centres of the 305 mm way
    height : float [mm] or None (the pick height), as :func:`standard_cycle`
    payload_kg : float
    workers, client, quiet, pool : where the rows run (:func:`workspace.runs.executor.run`)

    Returns
    -------
    CycleMap
    """
    check_workers(workers)
    jobs, cmap = map_jobs(robot, xs, ys, height, payload_kg)
    run(cycle_row, jobs, lambda i, row: fill(cmap, i, row), workers=workers, client=client, quiet=quiet,
        label="cycles", pool=pool, unit="row")  # fmt: skip
    return cmap


def belt_positions(robot, count: int = 10, height=None) -> tuple:
    """``count`` x ``count`` centres over the belt (x, y) [mm]: x where the 305 mm way may stay within the reach
    at the pick height (the reachable poses of a 5 mm row there, at alpha 0), y across the belt (or the reach,
    without a belt)."""
    from ..robots.pick import pick_height
    from ..runs.grid import default_bounds

    (x0, x1), (y0, y1), _ = default_bounds(robot, [0.0])
    z = pick_height(robot) if height is None else float(height)
    if z is not None and z > 0:
        y_mid = robot.conveyor.y_center if robot.conveyor.enabled else 0.0
        row = np.arange(x0, x1 + 5.0, 5.0)
        poses = np.stack([row, np.full_like(row, y_mid), np.full_like(row, z)], axis=1)
        reach = np.isfinite(robot.ik(poses if not robot.turns else np.c_[poses, np.zeros_like(row)])).all(axis=1)
        if reach.any():
            x0, x1 = row[reach].min(), row[reach].max()
    half = WAY_MM / 2.0
    xs = np.linspace(x0 + half, x1 - half, count) if x1 - x0 > 2 * half else np.array([(x0 + x1) / 2])
    if robot.conveyor.enabled:
        c, h = robot.conveyor.y_center, robot.conveyor.half_width
        y0, y1 = max(y0, c - h), min(y1, c + h)
    return np.round(xs, 6), np.round(np.linspace(y0, y1, count), 6)
