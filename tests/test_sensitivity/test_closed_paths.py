"""The closed forms' numpy path (``closed_numpy``: any m >= n, the reference of the compiled kernel) on what the
kernel's comparisons never give it: NaN and singular poses in a batch, K far from 1 (the power-of-two scaling),
redundant K, nested batches, and a K with no translation column, against hand values and against each pose alone."""

import numpy as np
import pytest
from helpers import random_K

from sensitivity.closed import closed_kernel, closed_numpy

ROT, TRANS = np.array([3]), np.array([0, 1, 2])


def _alone(K, rot, trans):
    """closed_numpy pose by pose, stacked: the reference for a batch."""
    flat = K.reshape((-1,) + K.shape[-2:])
    each = [closed_numpy(k, rot, trans)[0] for k in flat]
    return {key: np.array([e[key] for e in each]).reshape(K.shape[:-2]) for key in each[0]}


@pytest.mark.parametrize("m", [4, 6])
def test_nan_and_singular_poses_among_regular_ones(rng, m):
    K = random_K(rng, (5,), m, 4)
    K[1, 2, 0] = np.nan
    K[3, :, 2] = 0.0  # a column of zeros: rank 3
    values, nan, singular = closed_numpy(K, ROT, TRANS)
    assert nan.tolist() == [False, True, False, False, False]
    assert singular.tolist() == [False, False, False, True, False]
    regular = [0, 2, 4]
    alone = _alone(K[regular], ROT, TRANS)
    assert len(values) == 8
    for key, v in values.items():
        assert np.isnan(v[1]) and v[3] == np.inf, key
        np.testing.assert_allclose(v[regular], alone[key], rtol=1e-12, err_msg=key)
        assert np.isfinite(v[regular]).all() and (v[regular] > 0).all()


@pytest.mark.parametrize("m", [4, 6])
@pytest.mark.parametrize("power", [600, -600, 40])
def test_k_far_from_one_scales_every_sigma_exactly(rng, m, power):
    """sigma(2^p K) = 2^-p sigma(K) for every sigma: the power-of-two scaling is exact, and 2^+-600 would
    overflow or underflow H without it."""
    K = random_K(rng, (6,), m, 4)
    base, _, _ = closed_numpy(K, ROT, TRANS)
    scaled, nan, singular = closed_numpy(np.ldexp(K, power), ROT, TRANS)
    assert not nan.any() and not singular.any()
    for key in base:
        np.testing.assert_allclose(scaled[key], np.ldexp(base[key], -power), rtol=1e-12, err_msg=key)


def test_nested_batches_are_each_pose_alone(rng):
    K = random_K(rng, (2, 3), 4, 4)
    for fn in (closed_numpy, closed_kernel):
        values, nan, singular = fn(K, ROT, TRANS)
        assert nan.shape == singular.shape == (2, 3)
        alone = _alone(K, ROT, TRANS)
        for key in alone:
            assert values[key].shape == (2, 3)
            np.testing.assert_allclose(values[key], alone[key], rtol=1e-10, err_msg=(fn.__name__, key))


def test_a_k_of_rotations_only_by_hand():
    """K = diag(2, 4), both coordinates rotations: J = diag(1/2, 1/4); (2, 2) and (2, inf) and (inf, inf) are
    1/2, and (inf, 2) is |J (1, 1)| = sqrt(1/4 + 1/16) = sqrt(5)/4. No translation: no sigma_p."""
    K = np.diag([2.0, 4.0])
    values, nan, singular = closed_numpy(K, np.array([0, 1]), np.array([], dtype=int))
    assert sorted(values) == sorted(f"sigma_r_{c}" for c in ("2_2", "2_inf", "inf_2", "inf_inf"))
    for c in ("2_2", "2_inf", "inf_inf"):
        assert values[f"sigma_r_{c}"] == pytest.approx(0.5, rel=1e-14)
    assert values["sigma_r_inf_2"] == pytest.approx(np.sqrt(5.0) / 4.0, rel=1e-14)
    assert not nan and not singular


def test_a_redundant_k_by_hand():
    """Three rows on one translation: K = (1, 2, 4)^T. {x : |k_i x| <= 1} is |x| <= 1/4 (the stiffest row),
    so (inf, inf) = (inf, 2) = 1/4; H = 1/(1 + 4 + 16) gives (2, 2) = (2, inf) = 1/sqrt(21)."""
    K = np.array([[1.0], [2.0], [4.0]])
    values, _, _ = closed_numpy(K, np.array([], dtype=int), np.array([0]))
    assert values["sigma_p_inf_inf"] == pytest.approx(0.25, rel=1e-14)
    assert values["sigma_p_inf_2"] == pytest.approx(0.25, rel=1e-14)
    assert values["sigma_p_2_2"] == pytest.approx(1.0 / np.sqrt(21.0), rel=1e-14)
    assert values["sigma_p_2_inf"] == pytest.approx(1.0 / np.sqrt(21.0), rel=1e-14)
