"""A grid sweep: the chunks of a grid through :func:`evaluate_chunk`, assembled into a dataset."""

from __future__ import annotations

import functools
import os
import sys

import numpy as np

from .evaluate import INDEX_NAMES, MASK_NAMES, evaluate_chunk
from .executor import run
from .grid import Grid, default_bounds

#: Bytes per grid point held in memory: the masks (1 byte each) and indices (float32).
BYTES_PER_POINT = len(MASK_NAMES) + 4 * len(INDEX_NAMES)


def available_memory() -> int:
    """Bytes of memory available now (Linux), or a large number if unknown."""
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 1 << 62


def plan(robot, step, alpha, bounds=None) -> Grid:
    """The grid of a sweep, checked before any long work (bounds, step, memory)."""
    if bounds is None:
        bounds = default_bounds(robot, alpha)
    grid = Grid.from_bounds(step, *bounds, alpha)
    need = grid.size * BYTES_PER_POINT
    have = available_memory()
    if need > 0.5 * have:
        raise ValueError(
            f"--step {step:g} mm gives {grid.size:,d} poses ({need / 2**30:.1f} GiB of results), more "
            f"than half the memory available ({have / 2**30:.1f} GiB): use a coarser step or tighter bounds"
        )
    return grid


def _run(robot, grid, collision_method, workers, client, quiet, store, place) -> None:
    """Evaluate the chunks not yet in ``store``; ``place(i, result)`` gets every chunk, saved or new."""
    chunks = grid.chunks()
    saved = store.done() if store is not None else set()
    for i in sorted(saved):
        place(i, None)
    todo = [i for i in range(len(chunks)) if i not in saved]
    if saved and not quiet:
        print(
            f"deltasens: resuming: {len(saved)} of {len(chunks)} chunks were saved by an earlier run", file=sys.stderr
        )

    def sink(k, res):
        if store is not None:
            store.save(todo[k], res)
        place(todo[k], res)

    fn = functools.partial(evaluate_chunk, robot, grid, collision_method=collision_method)
    run(fn, [chunks[i] for i in todo], sink, workers=workers, client=client, quiet=quiet, label="workspace")


def sweep(robot, grid, collision_method="exact", workers=None, client=None, quiet=False, store=None) -> dict:
    """Evaluate every chunk of ``grid``; returns the full arrays in memory, shape (alpha, z, y, x).

    With a :class:`~workspace.checkpoint.ChunkStore`, each finished chunk is saved
    as it comes, and chunks saved by an earlier, interrupted run are loaded
    instead of computed again.
    """
    arrays = {name: np.zeros(grid.shape, dtype=bool) for name in MASK_NAMES}
    arrays.update({name: np.full(grid.shape, np.nan, dtype=np.float32) for name in INDEX_NAMES})
    chunks = grid.chunks()

    def place(i, res):
        ia, z0, z1 = chunks[i]
        for name, value in (store.load(i) if res is None else res).items():
            arrays[name][ia, z0:z1] = value

    _run(robot, grid, collision_method, workers, client, quiet, store, place)
    return arrays


def sweep_to_store(robot, grid, store, collision_method="exact", workers=None, client=None, quiet=False) -> None:
    """Evaluate every chunk into ``store`` only, holding nothing else in memory.

    Memory stays bounded by a chunk, whatever the grid; the outputs are then
    written from the store chunk by chunk (:func:`workspace.dataset.write_netcdf_from_store`).
    """
    _run(robot, grid, collision_method, workers, client, quiet, store, lambda i, res: None)


def _load_one(store, i, name):
    return store.load_one(i, name)


def lazy_arrays(grid, store) -> dict:
    """Dask arrays (alpha, z, y, x) that read each chunk of each variable from ``store`` when needed.

    Selecting one alpha and calling ``.values`` loads that alpha's chunks only,
    so an analysis that works alpha by alpha stays bounded by one alpha's slice.
    """
    import dask
    import dask.array as da

    out = {}
    for name in MASK_NAMES + INDEX_NAMES:
        dtype = bool if name in MASK_NAMES else np.float32
        per_alpha = [[] for _ in grid.alpha]
        for i, (ia, z0, z1) in enumerate(grid.chunks()):
            piece = dask.delayed(_load_one, pure=True)(store, i, name, dask_key_name=f"load-{name}-{i}")
            per_alpha[ia].append(da.from_delayed(piece, (z1 - z0, len(grid.y), len(grid.x)), dtype=dtype))
        out[name] = da.stack([da.concatenate(p, axis=0) for p in per_alpha], axis=0)
    return out
