"""The input checks' helpers by hand (sensitivity/_validate.py): the power-of-two scaling at its edges (2^+-60) and on
zero, NaN and far K; the block scaling's factors pose by pose; the actuator errors' refusals naming their field."""

import numpy as np
import pytest

from sensitivity import kinematic_sensitivity
from sensitivity._validate import (
    RCOND_MIN,
    actuator_weights,
    as_jacobians,
    block_scaling,
    column_list,
    index_sets,
    nan_and_rank,
    power_scaled,
    real_array,
)
from sensitivity.errors import SensitivityError


def _K(big):
    """A 2x2 K whose largest entry (in magnitude) is ``big``."""
    return np.array([[big, 0.25 * big], [0.0, -0.5 * big]])


@pytest.mark.parametrize("big", [1.0, 1e3, 1e-3, 2.0**60 * (1 - 2.0**-53), 2.0**-60, 0.0])
def test_a_k_within_two_to_the_sixty_is_returned_as_it_is(big):
    K = _K(big)
    scaled, p = power_scaled(K)
    assert scaled is K and p == 0


@pytest.mark.parametrize(
    "big, p",
    [
        (2.0**60, 61),  # 2^60 = 0.5 * 2^61: the largest entry brought to [0.5, 1)
        (1e200, np.frexp(1e200)[1]),
        (2.0**-60 * (1 - 2.0**-53), -60),  # just under 2^-60
        (1e-200, np.frexp(1e-200)[1]),
    ],
)
def test_a_far_k_is_divided_by_the_power_of_two_of_its_largest_entry(big, p):
    scaled, got = power_scaled(_K(big))
    assert got == p
    np.testing.assert_array_equal(scaled, np.ldexp(_K(big), -p))  # exact: only the exponents change
    assert 0.5 <= np.abs(scaled).max() < 1.0


def test_each_pose_has_its_own_power_and_nan_entries_are_not_counted():
    K = np.stack([_K(1e100), _K(1.0), _K(1e-100), _K(1e-100)])
    K[3, 1, 0] = np.nan  # the other entries decide
    scaled, p = power_scaled(K)
    assert p.tolist() == [np.frexp(1e100)[1], 0, np.frexp(1e-100)[1], np.frexp(1e-100)[1]]
    assert np.isnan(scaled[3, 1, 0]) and np.abs(np.nan_to_num(scaled[3])).max() < 1.0


def test_block_scaling_makes_each_blocks_longest_column_unit_pose_by_pose():
    # two poses, columns (0, 1) one block and (2,) another; the second pose's rotation column is all zero
    K = np.zeros((2, 3, 3))
    K[0, :, 0], K[0, :, 1], K[0, :, 2] = [3.0, 4.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.5]  # norms 5, 1, 0.5
    K[1, :, 0], K[1, :, 1] = [0.0, 2.0, 0.0], [0.0, 0.0, 8.0]  # norms 2, 8, 0
    d = block_scaling(K, [np.array([0, 1]), np.array([2])])
    assert d.tolist() == [[0.2, 0.2, 2.0], [0.125, 0.125, 1.0]]  # a zero block keeps factor 1
    assert block_scaling(K, [np.array([0, 1, 2]), np.array([], dtype=int)]).tolist() == [[0.2] * 3, [0.125] * 3]


@pytest.mark.parametrize(
    "error, words",
    [
        (1j, "`actuator_error` must be real numbers"),
        (True, "`actuator_error` must be numbers; got booleans"),
        ("x", "`actuator_error` must be an array of numbers"),
        ([1e-4, 1e-4], "`actuator_error` must be a number or one per actuator (3); got shape (2,)"),
        ([1e-4, 0.0, 1e-4], "`actuator_error` must be finite numbers > 0 [rad]; got [0.0001, 0.0, 0.0001]"),
    ],
)
def test_bad_actuator_errors_are_named(error, words):
    with pytest.raises(SensitivityError) as err:
        actuator_weights(error, 3)
    assert words in str(err.value)
    with pytest.raises(SensitivityError, match="actuator_error"):
        kinematic_sensitivity(np.eye(3), [2], [0, 1], actuator_error=error)
    assert actuator_weights(None, 3) is None and actuator_weights(2e-4, 3).tolist() == [2e-4] * 3


def _rcond_by_hand(K):
    """Rows, then columns, to unit 2-norm, then 1 / (||Ke||_1 ||Ke^-1||_1): the rank test's number, by hand."""
    Kr = K / np.linalg.norm(K, axis=1, keepdims=True)
    Ke = Kr / np.linalg.norm(Kr, axis=0, keepdims=True)
    return 1.0 / (np.abs(Ke).sum(0).max() * np.abs(np.linalg.inv(Ke)).sum(0).max())


def _nearly_singular(eps):
    """Two nearly equal rows, with the rows then scaled apart (which the test must not see)."""
    K = np.eye(4)
    K[:2, :2] = [[1.0, 1.0], [1.0, 1.0 + eps]]
    return K * np.array([1.0, 1e-3, 1.0, 1e2])[:, None]


def _at(rcond, make=_nearly_singular, by_hand=_rcond_by_hand):
    """The K ``make(eps)`` whose rcond by hand is ``rcond`` (bisection on log eps over 1e-14..1e-4: it grows with
    eps)."""
    lo, hi = -14.0, -4.0
    for _ in range(80):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if by_hand(make(10.0**mid)) < rcond else (lo, mid)
    return make(10.0**hi)


def test_the_rank_test_at_rcond_min_pose_by_pose():
    """Just above RCOND_MIN is of full rank and just below is not, whatever the rows' scales and whatever else the
    batch holds (here a Hadamard pose, whose equilibrated columns sum to 2 against sqrt(2))."""
    above, below = _at(1.15 * RCOND_MIN), _at(0.85 * RCOND_MIN)
    dense = np.array([[1, 1, 1, 1], [1, -1, 1, -1], [1, 1, -1, -1], [1, -1, -1, 1]]) * np.array([1.0, 1e3, 1e-3, 1.0])
    _, singular, _ = nan_and_rank(np.stack([above, below, dense]))
    assert singular.tolist() == [False, True, False]
    assert not nan_and_rank(above)[1] and nan_and_rank(below)[1]


def test_a_zero_column_or_row_is_its_own_poses():
    """A column no longer than ZERO_COLUMN times its pose's longest counts as zero (after the rows are made unit:
    the longest is then sqrt(2)); a pose beside it with longer columns does not move that bar."""
    assert nan_and_rank(np.array([[1.0, 1.0e-13], [1.0, 0.0]]))[1]  # 1e-13 / sqrt(2): zero
    assert not nan_and_rank(np.array([[1.0, 1.7e-13], [1.0, 0.0]]))[1]  # 1.2e-13: a column
    small = np.array([[1.0, 0.0, 1.5e-13], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]])  # its longest column sqrt(1.5)
    wide = np.array([[1.0, 0.0, 0.0], [1.0, 1e-3, 0.0], [1.0, 0.0, 1e-3]])  # its longest column sqrt(3)
    _, singular, _ = nan_and_rank(np.stack([small, wide]))
    assert singular.tolist() == [False, False]
    # a row no longer than ZERO_COLUMN times the longest (square K): that pose only
    _, singular, _ = nan_and_rank(np.stack([np.diag([1.0, 1e-13]), np.diag([1.0, 1e-12])]))
    assert singular.tolist() == [True, False]


def _rcond2_by_hand(K):
    """The 2-norm rcond of the equilibrated K (rows, then columns, unit): s_min / s_max, by hand."""
    Kr = K / np.linalg.norm(K, axis=1, keepdims=True)
    s = np.linalg.svd(Kr / np.linalg.norm(Kr, axis=0, keepdims=True), compute_uv=False)
    return s[-1] / s[0]


def test_the_rank_test_of_a_redundant_k_at_rcond_min():
    """Five rows, four columns, two of them nearly parallel: just above RCOND_MIN (2-norm, equilibrated) is of full
    rank and just below is not; a zero row (an actuator that moves nothing) does not make a redundant K singular."""

    def redundant(eps):
        K = np.random.default_rng(3).normal(size=(5, 4))
        K[:, 1] = K[:, 0] + eps * K[:, 1]
        return K * np.array([1.0, 1e-3, 1.0, 1e2, 1.0])[:, None]

    pair = [_at(f * RCOND_MIN, redundant, _rcond2_by_hand) for f in (1.15, 0.85)]
    _, singular, _ = nan_and_rank(np.stack(pair))
    assert singular.tolist() == [False, True]
    idle = np.vstack([np.eye(3), np.zeros((1, 3))])
    assert not nan_and_rank(idle)[1] and nan_and_rank(idle[:3] * [[1.0], [1.0], [0.0]])[1]


@pytest.mark.parametrize(
    "rotation, translation, words",
    [
        ([5], [0, 1, 2], "`rotation` indices must be in 0..3; got [5]"),
        ([3], [0, 1, 7], "`translation` indices must be in 0..3; got [0, 1, 7]"),
        ([3, 3], [0, 1, 2], "`rotation` has repeated indices: [3, 3]"),
        ([2, 3], [0, 1, 2], "`rotation` and `translation` must not share an index"),
        ([3], [0, 1], "`rotation` and `translation` together must list every one of the 4 columns of K"),
        (3, [0, 1, 2], "`rotation` must be a list of integer column indices; got 3"),
        ("3", [0, 1, 2], "`rotation` must be a list of integer column indices; got '3'"),
        ([3], [0, True, 2], "`translation` must be a list of integer column indices; got True in it"),
        ([3], np.array([[0, 1, 2]]), "`translation` must be a flat list of column indices; got shape (1, 3)"),
    ],
)
def test_bad_index_lists_are_named(rotation, translation, words):
    with pytest.raises(SensitivityError) as err:
        index_sets(4, rotation, translation)
    assert str(err.value) == words


def test_index_lists_in_every_form_given():
    rot, trans = index_sets(4, np.array(3), range(3))  # a 0-d array is one index; a range is a list
    assert rot.tolist() == [3] and trans.tolist() == [0, 1, 2]
    rot, trans = index_sets(3, None, (2, np.int64(0), 1))  # no rotation: a translational robot
    assert rot.tolist() == [] and trans.tolist() == [2, 0, 1]
    assert column_list(None, "rotation", 2).tolist() == []


def test_a_k_that_is_not_a_stack_of_matrices_is_named():
    with pytest.raises(SensitivityError) as err:
        as_jacobians(np.ones(3))
    assert str(err.value) == "`K` must have shape (..., m, n); got an array of 1 dimension(s)"
    with pytest.raises(SensitivityError) as err:
        as_jacobians(np.ones((5, 2, 3)))
    assert str(err.value) == (
        "`K` must have at least as many rows (actuators) as columns (platform coordinates); got shape (2, 3)"
    )
    with pytest.raises(SensitivityError) as err:
        as_jacobians(np.eye(2) * 1j)
    assert str(err.value).startswith("`K` must be real numbers")


def test_numbers_in_any_form_become_float64():
    for value in ([[1, 2], [3, 4]], np.array([[1, 2], [3, 4]], dtype=np.int32), np.array([[1.0, 2]], dtype=object)):
        got = real_array(value, "K")
        assert got.dtype == np.float64 and got.tolist() == np.asarray(value, dtype=float).tolist()
    with pytest.raises(SensitivityError, match="^`K` must be an array of numbers$"):
        real_array([["a", 1.0]], "K")
