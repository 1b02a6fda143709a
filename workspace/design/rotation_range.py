"""The usable set over a rotation range: its later rotations, and the rotations between them (docs/model.md 13).

A point must be usable at every rotation of a task, so once it fails one it
stays out: after the first rotation (a sweep of the whole grid) every other
rotation is evaluated only at the points still usable (:func:`fold_rotations`).

A rotation range is a range: a task that turns the tool through 0-90 deg needs
every rotation of it, not only the samples it names.  The sensitivities change
with alpha, and parallel singularities sweep through the workspace as it turns,
so a point usable at every sample can fail between them (a singular curve may
pass through the interior of the set between two samples, not only at its
edge, so every usable point is checked, not only those near the edge).
:func:`verify_rotations` halves every interval of the samples, evaluates the
usable points at the new rotations, and goes on until the spacing is at most
ROTATION_STEP_MAX and one more halving removed no point of the answer (the
cylinder: the points of the set outside it may still be shrinking): the answer
is then stable under refinement, and the spacing is the one it was verified at.
"""

from __future__ import annotations

import functools

import numpy as np

from ..filters.evaluate import evaluate_poses
from ..runs.executor import run
from ..runs.grid import CHUNK_POINTS
from ..units import from_degrees

#: The widest spacing between the rotations a range is verified at [deg].
ROTATION_STEP_MAX = 2.0
#: Halvings of every interval at most (0-180 deg in steps of 180 / 2^12 = 0.04 deg).
MAX_HALVINGS = 12


def fold_rotations(
    sets,
    robot,
    alpha_deg,
    workers=1,
    client=None,
    pool=None,
    quiet=True,
    method="closed",
    nonlinear="all",
    store=None,
) -> None:
    """Evaluate the points usable in any of ``sets`` (one grid) now at each rotation of ``alpha_deg``, and fold.

    Parameters
    ----------
    sets : list of UsableSet on one grid (their bounds may differ: the points usable in any are evaluated)
    robot : Robot
    alpha_deg : rotations [deg], each evaluated once at every point still usable
    workers, client, pool, quiet : where the poses are evaluated (:func:`workspace.runs.executor.run`)
    method, nonlinear : how their errors come (see :func:`~workspace.filters.evaluate.evaluate_poses`)
    store : the ChunkStore of the run's first rotation: the pieces are saved beside it, and a rerun after a
        kill reads back those already done (keyed by the rotations and the points, so another question
        recomputes)
    """
    grid = sets[0].grid
    where = np.nonzero(np.logical_or.reduce([s.usable for s in sets]))
    if not len(where[0]):
        return
    pts = np.stack([grid.x[where[2]], grid.y[where[1]], grid.z[where[0]]], axis=-1)
    # every rotation at the points usable now, in one run: the pieces spread over the workers
    jobs = [
        (a, slice(i, min(i + CHUNK_POINTS, len(pts))))
        for a in from_degrees(np.atleast_1d(np.asarray(alpha_deg, dtype=float)))
        for i in range(0, len(pts), CHUNK_POINTS)
    ]
    poses = [np.column_stack([pts[p], np.full(p.stop - p.start, a)]) for a, p in jobs]

    saved = _saved_pieces(store, alpha_deg, where)
    done = saved.done() if saved is not None else set()

    def fold(k, res):
        at = tuple(w[jobs[k][1]] for w in where)
        for s in sets:
            s.add_points(at, res)

    for k in sorted(done):
        res = _read_piece(saved, k, len(poses[k]))
        if res is None:
            done.discard(k)
        else:
            fold(k, res)
    todo = [k for k in range(len(jobs)) if k not in done]

    def sink(j, res):
        if saved is not None:
            saved.save(todo[j], res)
        fold(todo[j], res)

    # the drives' capability only where a set's usable poses need it (a tool speed or force bound)
    capability = any(s.needs_capability for s in sets)
    fn = functools.partial(evaluate_poses, robot, method=method, nonlinear=nonlinear, capability=capability)
    run(fn, [poses[k] for k in todo], sink, workers=workers, client=client, pool=pool, quiet=quiet, label="rotations")


def _saved_pieces(store, alpha_deg, where):
    """The ChunkStore of one fold inside the run's store, named by its rotations and points (None: no store)."""
    if store is None:
        return None
    import hashlib

    from ..runs.checkpoint import ChunkStore

    key = hashlib.sha256(np.asarray(alpha_deg, dtype=float).tobytes())
    for w in where:
        key.update(np.asarray(w, dtype=np.int64).tobytes())
    return ChunkStore(store.folder / f"rotations-{key.hexdigest()[:16]}")


def _read_piece(saved, k, n):
    """Saved piece ``k`` of ``n`` poses, or None when it does not read back whole (it is then recomputed)."""
    try:
        res = saved.load(k)
    except Exception:  # noqa: BLE001 - a damaged file of any kind is recomputed
        res = None
    if res is None or not res or any(np.shape(v)[:1] != (n,) for v in res.values()):
        saved.discard(k)
        return None
    return res


def verify_rotations(
    sets,
    robot,
    alpha_deg,
    workers=1,
    client=None,
    pool=None,
    quiet=True,
    method="closed",
    nonlinear="all",
    store=None,
    answers=None,
) -> tuple:
    """Refine the rotations of the usable sets ``sets`` (one grid) between the samples ``alpha_deg``.

    Parameters
    ----------
    sets : list of UsableSet on one grid, already folded over every sample (their bounds may differ: they
        are refined together, at the points usable in any of them)
    robot : Robot
    alpha_deg : the samples [deg]; two or more ask for the range [min, max]
    workers, client, pool, quiet, method, nonlinear, store : as for :func:`fold_rotations`
    answers : callable(UsableSet) -> bool mask of the grid points of its answer (its cylinder: see
        :func:`~workspace.design.cylinders.answer_mask`): a halving that removes none of them ends the refinement.
        None: every usable point is the answer.

    Returns
    -------
    spacing : float or None
        The spacing [deg] the answer was verified at (at most ROTATION_STEP_MAX); None for a single angle,
        and when MAX_HALVINGS halvings still removed points (the answer is then not verified, and says so).
    angles : ndarray [deg], every rotation the sets were folded at (the samples and the new ones)
    """
    angles = np.unique(np.asarray(alpha_deg, dtype=float))
    if len(angles) < 2:
        return None, angles
    for _ in range(MAX_HALVINGS):
        new = (angles[:-1] + angles[1:]) / 2
        finer = np.sort(np.concatenate([angles, new]))
        spacing = float(np.diff(finer).max())
        # the answer before the halving: only its own points need survive it (the whole set, without answers;
        # nothing to keep while the spacing is still too wide to end on)
        closing = spacing <= ROTATION_STEP_MAX
        before = [s.usable.copy() if answers is None else answers(s) for s in sets] if closing else []
        fold_rotations(sets, robot, new, workers, client, pool, quiet, method, nonlinear, store)
        angles = finer
        if closing and not any((b & ~s.usable).any() for b, s in zip(before, sets)):
            return spacing, angles
    # still removing points after MAX_HALVINGS: not verified, and said so (None: checked at the samples)
    return None, angles
