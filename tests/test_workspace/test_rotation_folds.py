"""workspace.design.rotation_range.fold_rotations on small grids: each point folded at each new rotation as a
direct evaluation of that pose says, in pieces, with or without forward kinematics, and resumed from its
saved pieces (a piece that does not read back whole is recomputed)."""

import numpy as np
import pytest

import workspace.design.rotation_range as rr
from workspace import Robot
from workspace.design.usable_set import UsableSet
from workspace.filters.evaluate import evaluate_poses
from workspace.runs.checkpoint import ChunkStore
from workspace.runs.grid import Grid
from workspace.units import from_degrees


def _grid():
    return Grid(
        100.0, np.array([-200.0, -100.0, 0.0, 100.0]), np.array([-100.0, 0.0, 100.0]), np.array([700.0, 850.0]), [0.0]
    )


def _direct(robot, grid, alpha_deg, bound, nonlinear="all"):
    """The usable mask by evaluating every grid pose at every rotation of ``alpha_deg`` directly."""
    acc = UsableSet(grid, bound)
    iz, iy, ix = (a.ravel() for a in np.meshgrid(*(np.arange(len(c)) for c in (grid.z, grid.y, grid.x)), indexing="ij"))
    for a in alpha_deg:
        poses = np.column_stack([grid.x[ix], grid.y[iy], grid.z[iz], np.full(len(ix), float(from_degrees(a)))])
        acc.add_points((iz, iy, ix), evaluate_poses(Robot.paper(), poses, nonlinear=nonlinear))
    return acc


def test_a_fold_is_each_pose_evaluated_where_it_stands():
    robot, grid = Robot.paper(), _grid()
    acc = UsableSet(grid, 0.2)
    rr.fold_rotations([acc], robot, [30.0, 75.0])  # the defaults: closed forms, forward kinematics, here
    ref = _direct(robot, grid, [30.0, 75.0], 0.2)
    np.testing.assert_array_equal(acc.usable, ref.usable)
    np.testing.assert_allclose(acc.worst, ref.worst)
    np.testing.assert_array_equal(acc.count, ref.count)
    assert acc.usable.any() and not acc.usable.all()  # the case decides something


def test_pieces_cover_every_point_once(monkeypatch):
    monkeypatch.setattr(rr, "CHUNK_POINTS", 5)  # 24 points in pieces of 5 (the last one short)
    robot, grid = Robot.paper(), _grid()
    acc = UsableSet(grid, 0.2)
    rr.fold_rotations([acc], robot, [30.0, 75.0])
    ref = _direct(robot, grid, [30.0, 75.0], 0.2)
    np.testing.assert_array_equal(acc.usable, ref.usable)
    np.testing.assert_array_equal(acc.count, ref.count)


def test_the_fold_uses_forward_kinematics_as_asked():
    # at (0, 0, 850) and 90 deg the error box folds over a singularity: within no bound by forward
    # kinematics, within 5 mm to first order (3.59 mm)
    robot = Robot.paper()
    grid = Grid(100.0, np.array([0.0]), np.array([0.0]), np.array([850.0]), [0.0])
    exact, first = UsableSet(grid, 5.0), UsableSet(grid, 5.0)
    rr.fold_rotations([exact], robot, [90.0])
    rr.fold_rotations([first], robot, [90.0], nonlinear="none")
    assert not exact.usable.any() and first.usable.all()


def test_a_piece_that_does_not_read_back_whole_is_recomputed(tmp_path, monkeypatch):
    monkeypatch.setattr(rr, "CHUNK_POINTS", 7)
    robot, grid = Robot.paper(), _grid()
    store = ChunkStore(tmp_path / "run")
    first = UsableSet(grid, 0.2)
    rr.fold_rotations([first], robot, [30.0, 75.0], store=store)
    saved = rr._saved_pieces(store, [30.0, 75.0], np.nonzero(np.ones(first.usable.shape, bool)))
    assert len(saved.done()) == 8  # 24 points in 4 pieces, at 2 rotations
    good = saved.load(1)
    saved.save(1, {k: v[:-1] for k, v in good.items()})  # one pose short
    saved.save(2, {})  # empty
    again = UsableSet(grid, 0.2)
    rr.fold_rotations([again], robot, [30.0, 75.0], store=store)
    np.testing.assert_array_equal(again.usable, first.usable)
    np.testing.assert_array_equal(again.count, first.count)
    for k in (1, 2):  # rewritten whole
        assert len(saved.load(k)["collision_free"]) == 7


@pytest.mark.parametrize("bad", [None, "shape"])
def test_read_piece_refuses_what_is_not_whole(tmp_path, bad):
    store = ChunkStore(tmp_path / "p")
    store.save(0, {"a": np.zeros(3), "b": np.zeros(3 if bad is None else 2)})
    got = rr._read_piece(store, 0, 3)
    assert (got is not None) is (bad is None)
    assert (0 in store.done()) is (bad is None)  # a refused piece is discarded


def test_a_single_angle_needs_no_verification():
    acc = UsableSet(_grid(), 0.2)
    spacing, angles = rr.verify_rotations([acc], Robot.paper(), [30.0])
    assert spacing is None and angles.tolist() == [30.0] and acc.count.sum() == 0


def test_a_verified_range_holds_at_every_angle_it_was_folded_at_and_at_their_midpoints():
    # 70-110 deg passes a parallel singularity (near 89 deg at the centre): usable at both ends, not between
    robot, grid = Robot.paper(), _grid()
    acc, other = UsableSet(grid, 1.0), UsableSet(grid, None)
    rr.fold_rotations([acc, other], robot, [70.0, 110.0])
    assert acc.usable.all()
    spacing, angles = rr.verify_rotations([acc, other], robot, [110.0, 70.0])
    assert angles[0] == 70 and angles[-1] == 110 and np.all(np.diff(angles) > 0)
    assert spacing == pytest.approx(np.diff(angles).max()) and spacing <= rr.ROTATION_STEP_MAX
    np.testing.assert_array_equal(acc.usable, _direct(robot, grid, angles, 1.0).usable)
    free = _direct(robot, grid, angles, None).usable
    np.testing.assert_array_equal(other.usable, free)
    assert not acc.usable.any() and free.any()
    # one more halving would remove nothing
    mid = (angles[:-1] + angles[1:]) / 2
    np.testing.assert_array_equal(_direct(robot, grid, np.concatenate([angles, mid]), None).usable, free)


def test_a_range_still_shrinking_after_the_last_halving_is_not_said_verified(monkeypatch):
    monkeypatch.setattr(rr, "MAX_HALVINGS", 1)
    robot, grid = Robot.paper(), _grid()
    acc = UsableSet(grid, 1.0)
    rr.fold_rotations([acc], robot, [70.0, 110.0])
    spacing, angles = rr.verify_rotations([acc], robot, [70.0, 110.0])
    assert 0 < acc.usable.sum() < acc.usable.size  # the one halving (90 deg) removed points
    assert spacing is None and angles.tolist() == [70.0, 90.0, 110.0]


def test_a_spacing_of_exactly_two_degrees_is_enough(tmp_path):
    robot = Robot.paper()
    grid = Grid(100.0, np.array([0.0]), np.array([0.0]), np.array([850.0]), [0.0])
    acc = UsableSet(grid, None)
    rr.fold_rotations([acc], robot, [0.0, 16.0])
    store = ChunkStore(tmp_path / "run")
    spacing, angles = rr.verify_rotations([acc], robot, [0.0, 16.0], store=store)
    assert spacing == 2.0 and len(angles) == 9 and acc.usable.all()  # 8, 4, 2 deg: stops at 2
    # the verification's folds are saved beside the run, for a rerun after a kill
    assert len(list((tmp_path / "run").glob("rotations-*"))) == 3


def test_a_rerun_reads_its_saved_pieces_and_evaluates_nothing(tmp_path, monkeypatch):
    # what a rerun after a kill does: every piece of the first run read back, no pose evaluated again
    monkeypatch.setattr(rr, "CHUNK_POINTS", 7)
    robot, grid = Robot.paper(), _grid()
    store = ChunkStore(tmp_path / "run")
    first = UsableSet(grid, 0.2)
    rr.fold_rotations([first], robot, [30.0, 75.0], store=store)

    def no_pose(*a, **k):
        raise AssertionError("a saved piece was evaluated again")

    monkeypatch.setattr(rr, "evaluate_poses", no_pose)
    again = UsableSet(grid, 0.2)
    rr.fold_rotations([again], robot, [30.0, 75.0], store=store)
    np.testing.assert_array_equal(again.usable, first.usable)
    np.testing.assert_array_equal(again.count, first.count)
    np.testing.assert_allclose(again.worst, first.worst)


def test_another_question_is_saved_apart():
    # the pieces of other rotations or other points are never read as these
    store = ChunkStore("/nonexistent/run")
    pts = np.nonzero(np.ones((2, 3, 4), bool))
    fewer = np.nonzero(np.eye(4, dtype=bool)[None, :3, :].repeat(2, axis=0))
    names = {
        rr._saved_pieces(store, [30.0, 75.0], pts).folder,
        rr._saved_pieces(store, [30.0, 60.0], pts).folder,
        rr._saved_pieces(store, [30.0, 75.0], fewer).folder,
    }
    assert len(names) == 3 and all(n.parent == store.folder and n.name.startswith("rotations-") for n in names)
    assert rr._saved_pieces(store, [30.0, 75.0], pts).folder in names  # the same question: the same folder
    assert rr._saved_pieces(None, [30.0], pts) is None


def test_the_folds_run_where_and_how_they_are_told(monkeypatch, tmp_path):
    # --workers, --scheduler, a caller's pool, the progress bar and the method reach every fold (a dropped
    # argument would run the range serially, or on the wrong cluster, with the same numbers)
    calls, real_run = [], rr.run

    def spy(fn, chunks, sink, **kw):
        calls.append((fn.keywords, kw))
        real_run(fn, chunks, sink, workers=1, quiet=True)

    monkeypatch.setattr(rr, "run", spy)
    robot, grid, client, pool = Robot.paper(), _grid(), object(), object()
    acc = UsableSet(grid, 1.0)
    rr.fold_rotations([acc], robot, [70.0])
    assert calls[-1] == (
        {"method": "closed", "nonlinear": "all", "capability": False},
        {"workers": 1, "client": None, "pool": None, "quiet": True, "label": "rotations"},
    )
    told = dict(workers=2, client=client, pool=pool, quiet=False, method="convex", nonlinear="none")
    store = ChunkStore(tmp_path / "run")
    rr.verify_rotations([acc], robot, [70.0, 78.0], store=store, **told)
    want = (
        {"method": "convex", "nonlinear": "none", "capability": False},
        {"workers": 2, "client": client, "pool": pool, "quiet": False, "label": "rotations"},
    )
    assert len(calls) == 3 and all(c == want for c in calls[1:])  # 4 deg, then 2 deg
    assert len(list((tmp_path / "run").glob("rotations-*"))) == 2  # each fold saved beside the run


class _Set:
    """A stand-in usable set: a mask, and the rotations it was folded at."""

    def __init__(self, n):
        self.usable = np.ones(n, dtype=bool)
        self.folded = []


def _stub_folds(monkeypatch, removals):
    """fold_rotations replaced: the fold of a halving to the spacing ``s`` removes the points ``removals[s]`` of
    every set (its new angles lie 2 s apart)."""

    def fold(sets, robot, new, *args):
        new = np.asarray(new)
        for s in sets:
            s.folded.append(new)
            step = float((new[1] - new[0]) / 2) if len(new) > 1 else None
            for point in removals.get(step, ()):
                s.usable[point] = False

    monkeypatch.setattr(rr, "fold_rotations", fold)


@pytest.mark.parametrize(
    "removals, answer, expected",
    [
        ({}, None, 2.0),  # 0-32 deg: halvings at 16, 8, 4, 2; the first at most 2 deg removes nothing: it ends
        ({8.0: [1], 4.0: [2]}, None, 2.0),  # removals while the spacing is still too wide change nothing
        ({2.0: [3]}, None, 1.0),  # the closing halving removed a point: one more, which removes none
        ({2.0: [3], 1.0: [4]}, None, 0.5),
        ({2.0: [3]}, [0, 1], 2.0),  # ... a point outside the answer: the answer survived it, the range is verified
        ({2.0: [1]}, [0, 1], 1.0),  # ... a point of the answer: not yet
    ],
)
def test_the_refinement_ends_at_the_first_halving_that_removes_nothing_of_the_answer(
    monkeypatch, removals, answer, expected
):
    _stub_folds(monkeypatch, removals)
    s = _Set(6)
    answers = None if answer is None else (lambda st: np.isin(np.arange(6), answer) & st.usable)
    spacing, angles = rr.verify_rotations([s], Robot.paper(), [0.0, 32.0], answers=answers)
    assert spacing == expected
    assert np.diff(angles).max() == expected and angles[0] == 0.0 and angles[-1] == 32.0
    assert len(s.folded) == {2.0: 4, 1.0: 5, 0.5: 6}[expected]


def test_saved_pieces_are_found_again_whatever_the_angles_number_type(tmp_path):
    store = ChunkStore(tmp_path / "run")
    where = np.nonzero(np.ones((2, 3, 4), dtype=bool))
    ints = rr._saved_pieces(store, [30, 75], where)
    floats = rr._saved_pieces(store, np.array([30.0, 75.0]), where)
    assert ints.folder == floats.folder
    assert rr._saved_pieces(store, [30.0, 76.0], where).folder != floats.folder  # other angles: other pieces
