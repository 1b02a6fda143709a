"""The seeded search's parts on fields written in the test (docs/model.md, section 14), in milliseconds.

``test_seeded.py`` holds the search against the full sweep on real designs (a minute and a half); here the
poses' results come from a field of errors the test draws, so the search's own logic (the lattice, the
first-order superset and its flood, the candidates checked with the true errors, the halvings of the range
and when they stop) is held against an answer written out in the test: the best cylinder of the points truly
usable at every rotation up to the level the range's rule ends on.
"""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from helpers import record_run
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from workspace.design import seeded
from workspace.design.cylinders import Candidate, best_candidate, candidate_mask, fits, largest_cylinders
from workspace.design.rotation_range import MAX_HALVINGS
from workspace.design.usable_set import needed
from workspace.filters.evaluate import LINEAR_CODES, LINEAR_MODEL, SOLVER_STATUS
from workspace.runs.grid import Grid
from workspace.units import from_degrees

STEP = 10.0  # mm
BOUND = 0.5  # mm
#: the first-order error is this share of the true one: the superset it screens is larger than the true set
FIRST_ORDER = 0.9


def test_a_sum_of_two_squares_by_brute_force():
    sums = {i * i + j * j for i in range(20) for j in range(20)}
    assert [n for n in range(300) if seeded._square_sum(n)] == [n for n in range(300) if n in sums]


@pytest.mark.parametrize(
    "step, d, h, spacing",
    [
        # r = 2.5 steps: r2 >= 6.25, 7 is no sum of two squares, 8 is: the 5 x 5 block (m = 2); 2 steps: 3 layers
        (40.0, 200.0, 80.0, (5, 3)),
        (10.0, 60.0, 20.0, (5, 3)),  # r2 = 9: m = 2; 2 steps
        (10.0, 20.0, 10.0, (1, 2)),  # r2 = 1: m = 0, every point; 1 step: 2 layers
        (10.0, 40.0, 30.0, (3, 4)),  # r2 = 4: m = isqrt(2) = 1, the 3 x 3 block; 3 steps: 4 layers
        (10.0, 84.8, 20.0, (7, 3)),  # r2 >= 17.98: 18 = 9 + 9, m = 3 (one less, 17 = 16 + 1, gives m = 2)
        (10.0, 138.5, 20.0, (9, 3)),  # r2 >= 47.96: 48 is no sum, 49 is: m = 4 (50 = 49 + 1 would give 5)
        # r = 41 steps: r2 = 1681 = 2 * 29^2 - 1, m = 28; 1682 would give 29 (a tolerance relative to r2 would
        # reach it: 2e-12 of 1681 is past the absolute 1e-9)
        (10.0, 820.0, 20.0, (57, 3)),
        (1.0, 6.0, 2000.0, (5, 2001)),  # 2000 steps exactly: 2001 layers, not 2002 (the same, for the height)
    ],
)
def test_the_lattice_by_hand(step, d, h, spacing):
    assert seeded.lattice(step, d, h) == spacing


def test_no_lattice_without_both_sizes():
    assert seeded.lattice(10.0, 0.0, 20.0) is None and seeded.lattice(10.0, 60.0, None) is None


def test_the_levels_are_the_samples_then_each_halvings_midpoints():
    levels = seeded._levels([90.0, 0.0, 45.0])
    assert len(levels) == MAX_HALVINGS + 1
    assert levels[0].tolist() == [0.0, 45.0, 90.0]
    assert levels[1].tolist() == [22.5, 67.5]
    assert levels[2].tolist() == [11.25, 33.75, 56.25, 78.75]
    every = np.concatenate(levels[:3])
    assert len(np.unique(every)) == len(every)  # no rotation twice
    assert seeded._levels([5.0])[1].tolist() == []  # one angle: nothing between


def _field(rng, shape, samples):
    """A field of true position errors [mm] err(point, alpha) = base + amp * w(alpha), w 0 at the samples and 1 at
    half the largest gap from the nearest sample, with colliding points; the search sees it through _evaluate."""
    nz, ny, nx = shape
    iz, iy, ix = np.indices(shape)
    cy, cx = rng.uniform(2, ny - 3), rng.uniform(2, nx - 3)
    r = rng.uniform(4, 8)
    base = BOUND * (0.2 + 0.9 * ((iy - cy) ** 2 + (ix - cx) ** 2) / r**2) + 0.05 * iz * rng.uniform(
        0, 1
    )  # errors are >= 0
    base = np.where(rng.random(shape) < rng.uniform(0, 0.01), 2 * BOUND, base)  # scattered bad points
    # between the samples: none, a failure at the first halving's midpoints only, or before it
    amp = rng.choice([0.0, 0.7, 2.5], p=[0.98, 0.01, 0.01], size=shape) * BOUND
    free = rng.random(shape) > rng.uniform(0, 0.01)
    samples = np.unique(samples)
    gap = np.diff(samples).max() if len(samples) > 1 else 1.0

    def true(pts, a_deg):
        w = np.min(np.abs(a_deg - samples)) / (gap / 2)
        return base[pts] + amp[pts] * w

    return true, free


class _FieldSearch(seeded._Search):
    """The search with the poses' results drawn from the test's field (no robot, no kernels)."""

    true = free = None
    ori = None  # the true orientation errors [deg] of (points, alpha [deg]), or None: the poses report none
    calls = []

    def _evaluate(self, where, angles_rad, nonlinear):
        self.calls.append((tuple(np.asarray(w).copy() for w in where), nonlinear, np.degrees(angles_rad).tolist()))
        out = []
        for a in np.degrees(angles_rad):
            err = type(self).true(where, a)
            n = len(err)
            first = nonlinear == "none"  # the screen asks no forward kinematics: the first-order errors only
            out.append(
                {
                    "collision_free": type(self).free[where],
                    "singular": np.zeros(n, dtype=bool),
                    "position_error_mm": FIRST_ORDER * err,
                    "nonlinear_position_error_mm": np.full(n, np.nan) if first else err,
                    SOLVER_STATUS: np.zeros(n, dtype=np.int8),
                    LINEAR_MODEL: np.full(
                        n, LINEAR_CODES["not checked" if first else "off by more than 10%"], dtype=np.int8
                    ),
                }
            )
            if type(self).ori is not None:
                o = type(self).ori(where, a)
                out[-1]["orientation_error_deg"] = FIRST_ORDER * o
                out[-1]["nonlinear_orientation_error_deg"] = np.full(n, np.nan) if first else o
        return out


def _grid(shape):
    nz, ny, nx = shape
    return Grid(STEP, np.arange(nx) * STEP, np.arange(ny) * STEP, 100 + np.arange(nz) * STEP, np.zeros(1))


def _as_seen(a_deg):
    """An angle [deg] as the field sees it: through radians and back, as the search hands it over."""
    return np.degrees(from_degrees(np.asarray([a_deg], dtype=float)))[0]


def _on_field(mp, true, free, shape, samples, d, h, bottom=None, ori=None, max_ori=None):
    """seeded_cylinder on the field ``true`` (errors of (points, alpha [deg])) with the points ``free``, its
    evaluations recorded in _FieldSearch.calls; ``mp`` a MonkeyPatch; ``ori`` the orientation errors' field,
    bounded by ``max_ori``."""
    mp.setattr(_FieldSearch, "true", staticmethod(true))
    mp.setattr(_FieldSearch, "ori", None if ori is None else staticmethod(ori))
    mp.setattr(_FieldSearch, "free", free)
    mp.setattr(_FieldSearch, "calls", [])
    mp.setattr(seeded, "_Search", _FieldSearch)
    robot = SimpleNamespace(redundant=False)
    return seeded.seeded_cylinder(robot, _grid(shape), list(samples), BOUND, max_ori, d, h, bottom)


def _truly_usable(true, free, shape, angles):
    pts = tuple(w.ravel() for w in np.indices(shape))
    ok = free[pts].copy()
    for a in angles:
        ok &= true(pts, _as_seen(a)) <= BOUND
    return ok.reshape(shape)


def _expected(true, free, shape, samples, d, h, bottom):
    """The answer written out: (cylinder, verified spacing, angles) by the range's rule on the true sets."""
    levels = [np.unique(samples)]
    for _ in range(MAX_HALVINGS):
        a = np.sort(np.concatenate(levels))
        levels.append((a[:-1] + a[1:]) / 2)

    def best(k):
        usable = _truly_usable(true, free, shape, np.concatenate(levels[: k + 1]))
        return best_candidate(largest_cylinders(usable, bottom=bottom), STEP, d, h), usable

    if len(levels[0]) < 2:
        return best(0)[0], None, levels[0]
    k0 = next(k for k in range(1, MAX_HALVINGS + 1) if np.diff(np.sort(np.concatenate(levels[: k + 1]))).max() <= 2)
    c, _ = best(k0 - 1)
    for k in range(k0, MAX_HALVINGS + 1):
        angles = np.sort(np.concatenate(levels[: k + 1]))
        spacing = float(np.diff(angles).max())
        if c is None:
            return None, spacing, angles
        _, usable_k = best(k)
        if usable_k[candidate_mask(shape, c)].all():
            return c, spacing, angles
        c, _ = best(k)
    return c, None, angles


@settings(max_examples=120, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from([(0.0, 8.0), (0.0, 4.0, 8.0), (-6.0, 0.0, 9.0), (0.0, 2.0), (0.0,), (0.0, 30.0)]),
    st.sampled_from([(60.0, 20.0), (40.0, 30.0), (80.0, 10.0), (20.0, 10.0)]),
    st.sampled_from([(4, 12, 11), (6, 10, 13)]),
    st.booleans(),
)
def test_the_seeded_search_gives_the_best_cylinder_of_the_true_set_by_the_ranges_rule(
    seed, samples, size, shape, on_bottom
):
    rng = np.random.default_rng(seed)
    true, free = _field(rng, shape, samples)
    d, h = size
    bottom = shape[0] - 1 if on_bottom else None
    with pytest.MonkeyPatch.context() as mp:  # (hypothesis: no function-scoped fixture)
        got = _on_field(mp, true, free, shape, samples, d, h, bottom)
        calls = _FieldSearch.calls
    cyl, verified, angles = _expected(true, free, shape, samples, d, h, bottom)
    assert got.best == cyl
    assert got.verified == verified
    assert got.angles.tolist() == angles.tolist()
    # the screen asked first-order errors only, every check the true ones with the bound
    assert {n for _, n, _ in calls} <= {"none", (BOUND, None)}
    if cyl is not None:
        pts = np.nonzero(candidate_mask(shape, cyl))
        # its points carry the true errors of every rotation folded, as the full sweep folds them
        assert got.acc.usable[pts].all()
        assert (got.acc.count[pts] == len(angles)).all()
        worst = np.max([true(pts, _as_seen(a)) for a in angles], axis=0)
        np.testing.assert_array_equal(got.acc.worst[pts], worst)
        assert got.candidates == []
    else:
        # what was left of the set not known to fail is measured for the shortfall: none of it as large as asked
        assert best_candidate(got.candidates, STEP, d, h) is None
    assert got.any_free == bool(free.any())


def _search(monkeypatch, shape, base, free=None, samples=(0.0, 8.0)):
    """The search on a field whose errors do not change with the rotation, a cylinder of at least 60 x 20 mm."""
    free = np.ones(shape, dtype=bool) if free is None else free
    return _on_field(monkeypatch, lambda pts, a: base[pts], free, shape, samples, 60, 20)


def test_a_field_all_usable_gives_the_grids_largest_cylinder(monkeypatch):
    shape = (4, 9, 9)
    got = _search(monkeypatch, shape, np.full(shape, 0.1))
    # the grid's edge counts as outside: from the centre (4, 4) it is 5 steps away, r2 < 25: 20 = 4^2 + 2^2,
    # through all four layers
    assert got.best == Candidate(0, 3, 20, 4, 4)
    assert got.any_free and got.least_error == pytest.approx(FIRST_ORDER * 0.1)
    assert got.verified == pytest.approx(2.0)


def test_nothing_free_reaches_nothing(monkeypatch):
    shape = (4, 9, 9)
    got = _search(monkeypatch, shape, np.full(shape, 0.1), free=np.zeros(shape, dtype=bool))
    assert got.best is None and got.any_free is False and got.least_error == math.inf


def test_the_least_error_is_the_least_first_order_error_screened(monkeypatch):
    shape = (4, 9, 9)
    base = np.full(shape, 0.3)
    base[0, 0, 0] = 0.05  # a lattice point (every 5 steps across, 3 layers down): screened first
    got = _search(monkeypatch, shape, base)
    assert got.least_error == pytest.approx(FIRST_ORDER * 0.05)


def test_the_flood_grows_only_the_parts_that_hold_a_seed(monkeypatch):
    # two usable blocks, only one of which holds a lattice point: the flood never looks inside the other
    shape = (3, 14, 14)
    base = np.full(shape, 2.0)
    base[:, 0:7, 0:7] = 0.1  # holds the seed (0, 0, 0): every 5 steps across, 3 layers down
    base[:, 9:13, 11:14] = 0.1  # holds no point (iy, ix) with both multiples of 5
    got = _search(monkeypatch, shape, base)
    evaluated = np.zeros(shape, dtype=bool)
    for where, *_ in _FieldSearch.calls:
        evaluated[where] = True
    assert not evaluated[:, 9:13, 11:14].any()
    assert evaluated[:, 0:7, 0:7].all()  # the seed's part, all of it
    # the seed's block, 7 x 7 at the grid's corner: from (3, 3) the edge is 4 steps away, r2 < 16: 13
    assert got.best == Candidate(0, 2, 13, 3, 3)


def _points(where) -> set:
    return set(zip(*(np.asarray(w).tolist() for w in where)))


def test_the_screen_starts_at_the_lattice_and_goes_on_at_its_survivors():
    # 60 x 20 mm at 10 mm: every such cylinder holds a point of the lattice of 5 steps across and 3 layers down
    # (lattice()); the screen evaluates those at the range's last sample, then only those still usable at the
    # first, first-order errors only
    shape = (4, 14, 14)
    base = np.full(shape, 0.1)
    base[3, 5, 10] = 2.0  # a lattice point that fails: not evaluated again
    with pytest.MonkeyPatch.context() as mp:
        _search(mp, shape, base)
        calls = list(_FieldSearch.calls)
    lattice_points = {(z, y, x) for z in (0, 3) for y in (0, 5, 10) for x in (0, 5, 10)}
    assert seeded.lattice(STEP, 60, 20) == (5, 3)
    (first, n1, a1), (second, n2, a2) = calls[:2]
    assert _points(first) == lattice_points and len(first[0]) == len(lattice_points)
    assert a1 == [pytest.approx(8.0)] and n1 == "none"
    assert _points(second) == lattice_points - {(3, 5, 10)} and a2 == [pytest.approx(0.0)] and n2 == "none"
    # then the flood: the neighbours of the usable points, at both ends at once, each point once
    flood = [c for c in calls[2:] if c[1] == "none"]
    assert flood and all(a == [pytest.approx(8.0), pytest.approx(0.0)] for _, _, a in flood)
    seen = [p for where, _, _ in flood for p in _points(where)]
    assert len(seen) == len(set(seen)) and not set(seen) & lattice_points


def test_the_least_error_is_over_the_poses_the_screen_evaluates(monkeypatch):
    # errors that change with the rotation: a lattice point and a flood neighbour that fail at the last sample
    # (8 deg) and are nearly exact at the first (0 deg). The lattice is screened in turn: its point is never
    # evaluated at 0 deg; the flood's neighbours are screened at both ends at once: its point's error at 0 deg
    # is the least (docs: the smallest first-order error of the evaluated poses that are free and regular)
    shape = (4, 9, 9)
    lattice_point, neighbour = (0, 0, 0), (1, 4, 4)

    def true(pts, a):
        err = np.full(len(pts[0]), 0.1)
        for p, at_zero in ((lattice_point, 0.005), (neighbour, 0.01)):
            at = (pts[0] == p[0]) & (pts[1] == p[1]) & (pts[2] == p[2])
            err[at] = at_zero if abs(a) < 1e-9 else 2.0
        return err

    got = _on_field(monkeypatch, true, np.ones(shape, dtype=bool), shape, (0.0, 8.0), 60, 20)
    assert got.least_error == pytest.approx(FIRST_ORDER * 0.01, rel=1e-12)


def test_with_no_cylinder_as_large_as_asked_the_shortfall_measures_what_is_left(monkeypatch):
    # a usable corner block of 5 x 5 points on all 4 layers, holding the seed (0, 0, 0): its widest disc, from
    # (2, 2), is 3 steps from the edge (the grid's, or the failing points'), r2 < 9: 8 (56.6 mm, under the 60
    # asked). The shortfall's candidates are the set's discs, this one among them
    shape = (4, 9, 9)
    base = np.full(shape, 2.0)
    base[:, 0:5, 0:5] = 0.1
    got = _search(monkeypatch, shape, base)
    assert got.best is None
    assert Candidate(0, 3, 8, 2, 2) in got.candidates
    assert max(c.radius2 for c in got.candidates) == 8


def test_a_layer_that_fails_between_the_samples_leaves_no_cylinder_through_it(monkeypatch):
    # three layers usable at the samples 0 and 8 deg, the middle one only on the disc the cylinder would have,
    # and there it fails at 4 deg (the first halving): the one range three layers tall loses every column
    shape = (3, 9, 9)
    iy, ix = np.indices(shape[1:])
    disc20 = (iy - 4) ** 2 + (ix - 4) ** 2 <= 20  # the grid's largest disc: from (4, 4), 5 steps to the edge

    def true(pts, a):
        err = np.full(len(pts[0]), 0.1)
        middle = pts[0] == 1
        sample = min(abs(a), abs(a - 8.0)) < 1e-9
        err[middle & ~disc20[pts[1], pts[2]]] = 2.0
        err[middle & disc20[pts[1], pts[2]]] = 0.1 if sample else 2.0
        return err

    free = np.ones(shape, dtype=bool)
    got = _on_field(monkeypatch, true, free, shape, (0.0, 8.0), 60, 20)
    cyl, verified, angles = _expected(true, free, shape, (0.0, 8.0), 60, 20, None)
    assert cyl is None and got.best is None
    assert got.verified == verified and got.angles.tolist() == angles.tolist()
    assert best_candidate(got.candidates, STEP, 60, 20) is None and max(c.radius2 for c in got.candidates) == 20


def test_a_cylinder_that_shrinks_at_every_halving_to_the_last(monkeypatch):
    # samples -128 and 128 deg: 2 deg after 7 halvings, the last (MAX_HALVINGS = 12) 5 later. The points at
    # r2 20, 18, 17, 16, 13, 10 steps^2 from the grid's centre fail at the rotations of halvings 7, 8, ..., 12:
    # the cylinder shrinks at each, and the one left after the last was never checked by a further halving
    assert MAX_HALVINGS == 12
    shape = (4, 9, 9)
    iy, ix = np.indices(shape[1:])
    r2 = (iy - 4) ** 2 + (ix - 4) ** 2
    fails_at = {20: 7, 18: 8, 17: 9, 16: 10, 13: 11, 10: 12}
    level_of_point = np.vectorize(lambda v: fails_at.get(int(v), -1))(r2)

    def true(pts, a):
        j = int(round((a + 128.0) / 256.0 * 4096))  # a's place on the finest level's spacing
        level = 0 if j in (0, 4096) else 12 - (j & -j).bit_length() + 1  # halving k adds the odd multiples
        return np.where(level_of_point[pts[1], pts[2]] == level, 2.0, 0.1)

    free = np.ones(shape, dtype=bool)
    samples = (-128.0, 128.0)
    got = _on_field(monkeypatch, true, free, shape, samples, 60, 20)
    cyl, verified, angles = _expected(true, free, shape, samples, 60, 20, None)
    assert cyl is not None and cyl.radius2 == 9 and verified is None  # the premise: down to the last halving
    assert got.best == cyl and got.verified is None and got.angles.tolist() == angles.tolist()
    assert len(angles) == 4097


def test_the_flood_stops_where_an_orientation_bound_fails(monkeypatch):
    # two usable blocks joined by a bridge whose positions are accurate but whose orientations are not: the
    # screen bounds both, so the flood never crosses to the block that holds no seed
    shape = (3, 14, 14)
    base = np.full(shape, 2.0)
    base[:, 0:7, 0:7] = 0.1  # holds the seed (0, 0, 0)
    base[:, 0:7, 7:11] = 0.1  # the bridge (its lattice points fail too)
    base[:, 0:7, 11:14] = 0.1  # holds no point (iy, ix) with both multiples of 5
    ori = np.zeros(shape)
    ori[:, 0:7, 7:11] = 1.0  # the bridge turns the tool by 1 deg (first order: 0.9), over the 0.5 asked

    got = _on_field(
        monkeypatch, lambda pts, a: base[pts], np.ones(shape, bool), shape, (0.0, 8.0), 60, 20,
        ori=lambda pts, a: ori[pts], max_ori=0.5,
    )  # fmt: skip
    evaluated = np.zeros(shape, dtype=bool)
    for where, *_ in _FieldSearch.calls:
        evaluated[where] = True
    assert evaluated[:, 0:7, 7].all() and not evaluated[:, :, 11:].any()
    assert got.best == Candidate(0, 2, 13, 3, 3)  # the seed's block alone, as without the bridge


def test_no_search_where_it_is_not_sure():
    grid = _grid((3, 5, 5))
    robot = SimpleNamespace(redundant=False)
    assert seeded.seeded_cylinder(robot, grid, [0.0], BOUND, None, 0.0, 20.0) is None  # no minimum: no lattice
    assert seeded.seeded_cylinder(robot, grid, [0.0], None, None, 60.0, 20.0) is None  # no bound at all
    redundant = SimpleNamespace(redundant=True)  # no forward kinematics to check its errors by
    assert seeded.seeded_cylinder(redundant, grid, [0.0], BOUND, None, 60.0, 20.0) is None


def test_the_range_is_screened_at_its_two_ends_last_first():
    search = seeded._Search(SimpleNamespace(), _grid((2, 3, 3)), [30.0, -10.0, 5.0], BOUND, None)
    assert search.screened.tolist() == [30.0, -10.0]
    assert seeded._Search(SimpleNamespace(), _grid((2, 3, 3)), [7.0], BOUND, None).screened.tolist() == [7.0]


@pytest.mark.parametrize(
    "alpha, d_min, h_min, anchor, seed, piece, max_ori",
    [
        ((0.0, 45.0), 240.0, 80.0, "none", 5, None, None),
        # an orientation bound that decides: of these four designs, two cylinders are smaller, one is gone
        ((0.0, 45.0), 240.0, 80.0, "none", 5, None, 0.05),
        ((30.0, -30.0, 0.0), 160.0, 80.0, "belt", 6, 97, None),
        ((20.0,), 240.0, 80.0, "none", 7, None, None),  # one rotation: no range to verify
    ],
)
def test_on_real_designs_at_a_coarse_step_the_search_gives_the_full_sweeps_answer(
    alpha, d_min, h_min, anchor, seed, piece, max_ori, monkeypatch
):
    # test_seeded.py's comparison on a few designs at 80 mm (a few seconds): the real poses through
    # _Search._evaluate, which the fields above stand in for; in pieces of 97 poses, the results of many pieces
    # run on two worker processes and gathered in the order of the points and angles; the belt's samples out of
    # order, as a task may give them. One pool serves every
    # evaluation: a pool started per evaluation (as run does for a caller with none) cost 30 s a design here
    import functools

    from test_seeded import WHOLE_SET, _both, _task

    from workspace.runs.executor import local_pool, run
    from workspace.runs.grid import pose_pieces

    task = dataclasses.replace(_task(80.0, alpha, d_min, h_min, anchor), max_orientation_error_deg=max_ori)
    rng = np.random.default_rng(seed)
    feasible = 0
    with local_pool(2) as pool:
        if piece is not None:
            monkeypatch.setattr(seeded, "pose_pieces", functools.partial(pose_pieces, size=piece))
            monkeypatch.setattr(seeded, "run", functools.partial(run, pool=pool))
        for _ in range(4):
            got, full = _both(task, tuple(rng.uniform(task.lower, task.upper)), 80.0)
            assert got.feasible == full.feasible and got.values == full.values, (got.reason, full.reason)
            if full.feasible:
                feasible += 1
                a = {k: v for k, v in got.cylinder.items() if k not in WHOLE_SET}
                assert a == {k: v for k, v in full.cylinder.items() if k not in WHOLE_SET}
        if piece is not None:
            assert pool._executor is not None  # the pieces did start the pool's processes
    assert feasible >= 2


def test_an_evaluation_runs_in_its_own_process_quietly_and_asks_only_what_the_answer_needs(monkeypatch):
    # inside a synthesis each design is evaluated in one worker: its poses start no processes and no bar; the
    # screen asks the first-order errors only, the checks forward kinematics only within the bound, and nothing
    # asks the drives' capability (no answer of the search uses it)
    from test_seeded import _both, _task

    calls = record_run(monkeypatch, seeded, functions=True)
    task = dataclasses.replace(_task(80.0, (0.0, 45.0), 240.0, 80.0), max_orientation_error_deg=1.0)
    _both(task, tuple(np.random.default_rng(5).uniform(task.lower, task.upper)), 80.0)
    told = [(fn.func, fn.args[1:], fn.keywords, kw) for fn, kw in calls]
    assert told and all(kw == {"workers": 1, "quiet": True} for *_, kw in told)
    assert all(f is seeded.evaluate_poses and args == () for f, args, *_ in told)
    asked = [k for _, _, k, _ in told]
    assert {k["nonlinear"] for k in asked} == {"none", (0.5, 1.0)} and all(k["capability"] is False for k in asked)
    assert all(set(k) == {"nonlinear", "capability", "names"} for k in asked)
    # only what the usable sets read (their scatter costs a small batch a tenth of its time)
    assert all(fn.keywords["names"] == needed(fn.args[0]) for fn, _ in calls)


def test_the_candidates_keep_a_range_exactly_as_tall_as_asked():
    # 1200 steps of 1 mm asked: the range of all 1201 layers is exactly as tall (a tolerance relative to the
    # height, 1e-12 of 1200 steps, would pass the absolute 1e-9 and ask for 1201 steps)
    known = np.ones((1201, 3, 3), dtype=bool)
    search = SimpleNamespace(first=SimpleNamespace(usable=known), seen=known, grid=SimpleNamespace(step=1.0))
    cands = seeded._Candidates(search, (2.0, 1200.0))
    # the 3 x 3 layer's widest disc, from its centre: 2 steps from the edge, r2 < 4: 2 (2.83 mm wide)
    assert cands.by_range == {(0, 1200): Candidate(0, 1200, 2, 1, 1)}
    assert cands.best() == Candidate(0, 1200, 2, 1, 1)


@settings(max_examples=40, deadline=None)
@given(
    arrays(bool, st.tuples(st.integers(2, 5), st.integers(3, 9), st.integers(3, 9)), elements=st.just(True))
    | arrays(bool, st.tuples(st.integers(2, 5), st.integers(3, 9), st.integers(3, 9))),
    st.integers(0, 2**32 - 1),
    st.booleans(),
)
def test_the_candidates_kept_through_removals_are_those_found_afresh(known, seed, anchored):
    # each removal updates only the ranges whose disc lost a point, from the layers' distances kept (found again
    # for the layers that lost points): the ranges and discs are those of the set found afresh, after every one
    rng = np.random.default_rng(seed)
    usable = known.copy()
    search = SimpleNamespace(
        first=SimpleNamespace(usable=usable), seen=np.ones_like(usable), grid=SimpleNamespace(step=10.0)
    )
    question, bottom = (20.0, 10.0), (usable.shape[0] - 1 if anchored else None)
    cands = seeded._Candidates(search, question, bottom)
    for _ in range(8):
        points = np.argwhere(usable)
        if not len(points):
            break
        gone = tuple(points[rng.choice(len(points), size=min(len(points), int(rng.integers(1, 5))), replace=False)].T)
        usable[gone] = False
        cands.remove(gone)
        fresh = largest_cylinders(usable, bottom=bottom, least_height=1)
        want = {(c.top, c.bottom): c for c in fresh if fits(c, 10.0, *question)}
        assert cands.by_range == want
        assert cands.best() == best_candidate(fresh, 10.0, *question)
