"""workspace.design.usable_set by hand: the words of a rotation range, the errors a point is judged by, and the
folding of results into the usable mask (the cylinders built on it are checked in test_design_oracles.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workspace.design.usable_set import UsableSet, check_turning, rotation_words, true_errors
from workspace.errors import ParameterError
from workspace.filters.evaluate import LINEAR_CODES, LINEAR_MODEL, SOLVER_CODES, SOLVER_STATUS
from workspace.runs.grid import Grid


@pytest.mark.parametrize(
    "alpha, verified, words",
    [
        ([45.0], None, "rotation 45 deg"),
        ([45.0], 2.0, "rotation 45 deg"),  # one angle is one angle, verified or not
        ([90.0, 0.0], 1.875, "rotation 0 to 90 deg (verified every 1.88 deg)"),
        ([90.0, 0.0], None, "rotations 0, 90 deg (checked at those only)"),
        (list(range(0, 91, 15)), None, "rotations 0, 15, ..., 90 deg (7 angles, checked at those only)"),
        ([0, 18, 36, 54, 72, 90], None, "rotations 0, 18, 36, 54, 72, 90 deg (checked at those only)"),
        ([0, 1, 2, 4, 8, 16, 90], None, "7 rotations from 0 to 90 deg (checked at those only)"),
    ],
)
def test_rotation_words(alpha, verified, words):
    assert rotation_words(alpha, verified) == words


V, OFF, NONE, UNCHECKED = (
    LINEAR_CODES[k] for k in ("valid", "off by more than 10%", "no pose at a corner", "not checked")
)


def _res(**kw):
    n = len(next(iter(kw.values())))
    res = {
        "collision_free": np.ones(n, bool),
        "singular": np.zeros(n, bool),
        "position_error_mm": np.zeros(n, np.float32),
        "orientation_error_deg": np.zeros(n, np.float32),
        "nonlinear_position_error_mm": np.zeros(n, np.float32),
        "nonlinear_orientation_error_deg": np.zeros(n, np.float32),
        SOLVER_STATUS: np.full(n, SOLVER_CODES["ok"], np.int8),
        LINEAR_MODEL: np.full(n, V, np.int8),
    }
    res.update({k: np.asarray(v) for k, v in kw.items()})
    return res


def test_true_errors_by_hand():
    res = _res(
        position_error_mm=np.array([1.0, 1.0, 1.0, 1.0, np.nan], np.float32),
        nonlinear_position_error_mm=np.array([1.5, 0.5, 9.0, 9.0, 2.0], np.float32),
        orientation_error_deg=np.array([0.1, 0.2, 0.3, 0.4, 0.5], np.float32),
        nonlinear_orientation_error_deg=np.array([0.2, 0.1, 0.3, 5.0, 0.1], np.float32),
        **{LINEAR_MODEL: np.array([V, OFF, NONE, UNCHECKED, V], np.int8)},
    )
    pos, ori = true_errors(res)
    assert pos.dtype == np.float64 and ori.dtype == np.float64
    # valid or off: the larger; no pose at a corner: unbounded; not checked: the first-order one;
    # an uncertified first-order error (NaN) stays NaN
    np.testing.assert_allclose(pos[:4], [1.5, 1.0, np.inf, 1.0])
    assert np.isnan(pos[4])
    np.testing.assert_allclose(ori, np.array([0.2, 0.2, np.inf, 0.4, 0.5], np.float32), rtol=1e-7)


def _set(max_pos=None, max_ori=None, n=5):
    grid = Grid(20.0, np.arange(n) * 20.0, np.zeros(1), np.full(1, 500.0), np.zeros(1))
    return UsableSet(grid, max_pos, max_ori)


def _fold(acc, res):
    n = len(res["collision_free"])
    acc.add_points((np.zeros(n, int), np.zeros(n, int), np.arange(n)), res)


def test_a_bound_is_inclusive_and_every_condition_counts():
    acc = _set(max_pos=0.5, max_ori=0.125)  # bounds a float32 error can equal exactly
    res = _res(
        position_error_mm=np.array([0.5, 0.5001, 0.2, 0.2, 0.2], np.float32),
        orientation_error_deg=np.array([0.125, 0.0, 0.1251, 0.05, 0.05], np.float32),
        collision_free=np.array([True, True, True, False, True]),
        singular=np.array([False, False, False, False, True]),
    )
    res["nonlinear_position_error_mm"] = res["position_error_mm"]
    res["nonlinear_orientation_error_deg"] = res["orientation_error_deg"]
    _fold(acc, res)
    np.testing.assert_array_equal(acc.usable[0, 0], [True, False, False, False, False])
    # the worst error counts usable poses only (the others keep 0: they are out of the set anyway)
    np.testing.assert_array_equal(acc.worst[0, 0], [0.5, 0, 0, 0, 0])
    np.testing.assert_allclose(acc.total[0, 0], [0.5, 0, 0, 0, 0], rtol=1e-6)
    np.testing.assert_array_equal(acc.count[0, 0], [1, 1, 1, 1, 1])


def test_folding_rotations_keeps_the_worst_sums_the_errors_and_counts_them():
    acc = _set(max_pos=1.0, n=2)
    for errors in ([0.2, 0.9], [0.6, 0.1], [0.4, 1.5]):
        e = np.array(errors, np.float32)
        _fold(acc, _res(position_error_mm=e, nonlinear_position_error_mm=e))
    np.testing.assert_array_equal(acc.usable[0, 0], [True, False])  # the second failed at the last rotation
    np.testing.assert_allclose(acc.worst[0, 0], [0.6, 0.9], rtol=1e-6)  # the worst while still usable
    np.testing.assert_allclose(acc.total[0, 0], [1.2, 1.0], rtol=1e-6)
    np.testing.assert_array_equal(acc.count[0, 0], [3, 3])


def test_uncertified_poses_are_never_usable_and_are_counted():
    acc = _set(max_pos=1.0, n=3)
    res = _res(
        position_error_mm=np.array([np.nan, 0.2, np.nan], np.float32),
        nonlinear_position_error_mm=np.array([np.nan, 0.2, np.nan], np.float32),
        collision_free=np.array([True, True, False]),
        **{SOLVER_STATUS: np.array([SOLVER_CODES["not certified"], SOLVER_CODES["ok"], SOLVER_CODES["not certified"]])},
    )
    _fold(acc, res)
    np.testing.assert_array_equal(acc.usable[0, 0], [False, True, False])
    # passing: what would have been usable had the uncertified passed (the collision one would not)
    np.testing.assert_array_equal(acc.passing[0, 0], [True, True, False])
    assert acc.uncertified == 1


def test_no_bound_only_the_filters_decide():
    acc = _set(n=3)
    e = np.array([1e3, np.inf, 0.1], np.float32)
    res = _res(position_error_mm=e, nonlinear_position_error_mm=e, singular=np.array([False, False, True]))
    _fold(acc, res)
    np.testing.assert_array_equal(acc.usable[0, 0], [True, True, False])
    assert acc.worst[0, 0, 1] == np.inf


def test_a_verified_range_is_said_by_its_ends():
    assert rotation_words([45.0, 0.0, 90.0], 1.875) == "rotation 0 to 90 deg (verified every 1.88 deg)"


def test_a_chunk_folds_into_its_own_layers_only():
    grid = Grid(20.0, np.arange(2) * 20.0, np.zeros(1), np.array([400.0, 420.0, 440.0, 460.0]), np.zeros(1))
    acc = UsableSet(grid, 0.5)
    e = np.full((2, 1, 2), 0.9, np.float32)  # layers 1 and 2 fail the bound
    res = _res(position_error_mm=e.ravel(), nonlinear_position_error_mm=e.ravel())
    res = {k: v.reshape(2, 1, 2) for k, v in res.items()}
    acc.add((0, 1, 3), res)  # (alpha, z0, z1): layers 1..2
    np.testing.assert_array_equal(acc.usable[:, 0, 0], [True, False, False, True])
    np.testing.assert_array_equal(acc.count[:, 0, 0], [0, 1, 1, 0])
    assert acc.count.dtype == np.int64


def test_what_was_uncertified_adds_up_over_rotations():
    acc = _set(max_pos=1.0, n=2)
    nan = np.array([np.nan, np.nan], np.float32)
    uncertified = {SOLVER_STATUS: np.array([SOLVER_CODES["not certified"], SOLVER_CODES["ok"]])}
    _fold(acc, _res(position_error_mm=nan, nonlinear_position_error_mm=nan, **uncertified))
    # the second rotation: the first point certified but in a collision, the second uncertified
    _fold(
        acc,
        _res(
            position_error_mm=np.array([0.1, np.nan], np.float32),
            nonlinear_position_error_mm=np.array([0.1, np.nan], np.float32),
            collision_free=np.array([False, True]),
            **{SOLVER_STATUS: np.array([SOLVER_CODES["ok"], SOLVER_CODES["not certified"]])},
        ),
    )
    assert acc.uncertified == 2
    # the first point would not have passed (its collision), whatever its first rotation said
    np.testing.assert_array_equal(acc.passing[0, 0], [False, False])


@given(seed=st.integers(0, 2**32 - 1), rotations=st.integers(1, 6))
@settings(max_examples=40, deadline=None)
def test_folding_rotations_at_once_is_folding_them_in_turn_to_the_last_bit(seed, rotations):
    # add_points_each (every fold's) against the fold written out per result, on random results with every
    # kind of pose: in a collision, singular, uncertified (NaN), off the linear model, no pose at a corner
    rng = np.random.default_rng(seed)
    grid = Grid(20.0, np.arange(4) * 20.0, np.arange(3) * 20.0, np.array([400.0, 420.0]), np.zeros(1))
    flat = rng.choice(24, size=rng.integers(1, 25), replace=False)  # distinct points, in any order
    where = np.unravel_index(flat, (2, 3, 4))
    n = len(flat)

    def result():
        pos = rng.uniform(0, 1.2, n).astype(np.float32)
        pos[rng.random(n) < 0.15] = np.nan
        return _res(
            collision_free=rng.random(n) < 0.8,
            singular=rng.random(n) < 0.1,
            position_error_mm=pos,
            nonlinear_position_error_mm=(pos * rng.uniform(0.9, 1.4, n)).astype(np.float32),
            orientation_error_deg=rng.uniform(0, 0.2, n).astype(np.float32),
            nonlinear_orientation_error_deg=rng.uniform(0, 0.2, n).astype(np.float32),
            **{
                SOLVER_STATUS: np.where(np.isnan(pos), SOLVER_CODES["not certified"], SOLVER_CODES["ok"]),
                LINEAR_MODEL: rng.choice([V, OFF, NONE, UNCHECKED], n).astype(np.int8),
            },
        )

    before = result()  # both sets start from the same earlier fold, so the sums do not start at zero
    results = [result() for _ in range(rotations)]
    one, each = UsableSet(grid, 1.0, 0.15), UsableSet(grid, 1.0, 0.15)
    for acc in (one, each):
        acc.add_points(where, before)
    for res in results:  # the fold written here, one result at a time (add_points is add_points_each now)
        ok, pos, unknown = one.usable_here(res)
        one.usable[where] &= ok
        one.passing[where] &= ok | unknown
        one.uncertified += int(unknown.sum())
        one.worst[where] = np.fmax(one.worst[where], np.where(ok, pos, np.nan))
        one.total[where] += np.where(ok, pos, 0.0)
        one.count[where] += 1
    each.add_points_each(where, results)
    for name in ("usable", "passing", "worst", "total", "count"):
        np.testing.assert_array_equal(getattr(each, name), getattr(one, name), err_msg=name)
        assert getattr(each, name).dtype == getattr(one, name).dtype
    assert each.uncertified == one.uncertified
    assert (one.count[where] == rotations + 1).all() and one.count.sum() == n * (rotations + 1)
    # the mask alone (a search's superset): the same mask and counts of the uncertified, no accumulators
    mask = UsableSet(grid, 1.0, 0.15, errors=False)
    mask.add_points(where, before)
    mask.add_points_each(where, results)
    for name in ("usable", "passing"):
        np.testing.assert_array_equal(getattr(mask, name), getattr(one, name), err_msg=name)
    assert mask.uncertified == one.uncertified and mask.worst is mask.total is mask.count is None
    with pytest.raises(ParameterError, match=r"^`errors`: expected True or False, got 1$"):
        UsableSet(grid, errors=1)


# -- the checks of a task's bounds and rotations ------------------------------------------------------
@pytest.mark.parametrize(
    "value, match",
    [
        (True, r"^`max_position_error_mm`: expected a positive number or None, got True$"),
        ("0.5", r"^`max_position_error_mm`: expected a positive number or None, got '0.5'$"),
        (-0.5, r"^`max_position_error_mm`: expected a positive number, got -0.5$"),
        (0.0, r"^`max_position_error_mm`: expected a positive number, got 0.0$"),
        (float("nan"), r"^`max_position_error_mm`: expected a positive number, got nan$"),
    ],
)
def test_a_bad_bound_is_named(value, match):
    from workspace.design.usable_set import check_bound
    from workspace.errors import ParameterError

    with pytest.raises(ParameterError, match=match):
        check_bound(value, "max_position_error_mm")


def test_a_good_bound_is_a_float():
    from workspace.design.usable_set import check_bound

    assert check_bound(None, "x") is None
    assert check_bound(np.int64(2), "x") == 2.0 and type(check_bound(np.int64(2), "x")) is float


@pytest.mark.parametrize(
    "alpha",
    [[180.5], [-181.0], [[0.0, 30.0]], [], [True, False], ["30"], [float("nan")], [0.0, 0.0], [0.0, np.inf]],
)
def test_bad_rotations_are_named(alpha):
    from workspace.design.usable_set import check_alphas
    from workspace.errors import ParameterError

    with pytest.raises(ParameterError, match=r"^`alpha_deg`: (expected angles|lists a value twice)"):
        check_alphas(alpha)


def test_rotations_at_the_ends_and_of_any_number_type_pass():
    from workspace.design.usable_set import check_alphas

    got = check_alphas([np.int64(-180), 180, 45.5])
    assert got.dtype == np.float64 and got.tolist() == [-180.0, 180.0, 45.5]  # the given order
    with pytest.raises(ValueError, match=r"expected angles in \[-180, 180\] degrees, got \[0.0, 200.0\]"):
        check_alphas([0, 200])


def test_a_platform_that_does_not_turn_has_one_rotation_and_no_rotation_bound():
    from workspace import Robot
    from workspace.errors import ParameterError

    d3, paper = Robot.delta3(), Robot.paper()
    check_turning(d3, [0.0], None)
    check_turning(d3, np.array([0]), None)  # any number type
    with pytest.raises(ParameterError, match=r"^`alpha_deg`: a delta3 platform does not turn: expected the one "
                       r"rotation 0, got \[0.0, 90.0\]$"):  # fmt: skip
        check_turning(d3, [0.0, 90.0], None)
    with pytest.raises(ParameterError, match=r"^`alpha_deg`: a delta3 platform does not turn: .*got \[30.0\]$"):
        check_turning(d3, [30.0], None)
    with pytest.raises(ParameterError, match=r"^`max_orientation_error_deg`: a delta3 platform does not turn: it "
                       r"has no orientation error to bound \(leave it out\)$"):  # fmt: skip
        check_turning(d3, [0.0], 0.1)
    check_turning(paper, [0.0, 90.0], 0.1)  # a platform that turns: anything goes here


def test_the_drives_bounds_are_inclusive_and_each_counts():
    # speed and force: at least each bound (a figure equal to it passes), NaN (no K) never; with both, either
    # failing fails the point
    speed = np.array([1.0, 2.0, np.nan, 0.5, 3.0])
    force = np.array([50.0, 10.0, 80.0, 90.0, 60.0])
    grid = Grid(20.0, np.arange(5) * 20.0, np.zeros(1), np.full(1, 500.0), np.zeros(1))
    res = _res(position_error_mm=np.zeros(5, np.float32), tool_speed_m_s=speed, tool_force_N=force)
    for kwargs, want in (
        (dict(min_speed_m_s=1.0), [True, True, False, False, True]),
        (dict(min_force_N=50.0), [True, False, True, True, True]),
        (dict(min_speed_m_s=1.0, min_force_N=50.0), [True, False, False, False, True]),
        (dict(), [True] * 5),
    ):
        acc = UsableSet(grid, 1.0, **kwargs)
        assert acc.needs_capability == bool(kwargs)
        assert (acc.min_speed, acc.min_force) == (kwargs.get("min_speed_m_s"), kwargs.get("min_force_N"))
        _fold(acc, res)
        assert acc.usable[0, 0].tolist() == want, kwargs


def test_a_platform_that_does_not_turn_has_no_rotation_error():
    res = _res(position_error_mm=np.array([0.2, 0.4], np.float32))
    for name in ("orientation_error_deg", "nonlinear_orientation_error_deg"):
        del res[name]
    pos, ori = true_errors(res)
    assert ori is None and pos.tolist() == pytest.approx([0.2, 0.4])
    acc = _set(max_pos=0.3, n=2)
    _fold(acc, res)
    assert acc.usable[0, 0].tolist() == [True, False]


def test_the_variables_a_usable_set_reads_are_the_robots():
    from workspace import Robot
    from workspace.design.usable_set import needed

    assert needed(Robot.paper()) == UsableSet.NEEDED
    # a platform that does not turn has no rotation errors to read
    assert needed(Robot.delta3()) == tuple(n for n in UsableSet.NEEDED if "orientation" not in n)
