"""The compiled closed forms of a 3x3 K without a rotation column (a delta3's): kappa from the two largest
eigenvalues (of K^T K and of J J^T) against numpy's SVD, from well conditioned to near singular, and the
second kappa of the same column factors equal to the first."""

import numpy as np
import pytest
from helpers import random_K

from sensitivity import _kernel_square
from sensitivity.indices import kappa_numpy

pytestmark = pytest.mark.skipif(not _kernel_square.HAVE_NUMBA, reason="the compiled kernels need numba")


@pytest.mark.parametrize("cond", [1.0 + 1e-9, 3.0, 1e3, 1e7, 1e11])
def test_kappa_of_a_3x3_against_the_svd(rng, cond):
    K = random_K(rng, (300,), 3, 3, cond=cond) / np.array([1e-3, 1e-3, 0.1])  # every column a translation
    res = _kernel_square.run_square(K, [], [0, 1, 2], np.ones(3), True, True)
    s = np.linalg.svd(K, compute_uv=False)
    ok = res.status == 0
    assert ok.mean() > 0.9
    # the smallest singular value, by any method, is known to about eps kappa of itself: so is kappa
    svd = (s[:, 0] / s[:, -1])[ok]
    assert (np.abs(res.kappa[ok] / svd - 1) <= 1e-13 + 4e-15 * svd).all()
    numpy_kappa = kappa_numpy(K[ok], np.ones(3))
    assert (np.abs(res.kappa[ok] / numpy_kappa - 1) <= np.maximum(1e-11, 4e-15 * numpy_kappa)).all()
    # sigma_p_2_2 is the largest singular value of J: 1 / the smallest of K
    assert (np.abs(res.sigma[ok, 0] * s[ok, -1] - 1) <= 1e-13 + 4e-15 * svd).all()


def test_a_second_kappa_of_the_same_factors_is_the_first(rng):
    K = random_K(rng, (50,), 3, 3) / np.array([1e-3, 1e-3, 0.1])
    cs = np.array([1.0, 1.0, 0.5])
    same = _kernel_square.run_square(K, [2], [0, 1], cs, True, True, cs.copy())
    np.testing.assert_array_equal(same.kappa2, same.kappa)
    other = _kernel_square.run_square(K, [2], [0, 1], cs, True, True, np.ones(3))
    np.testing.assert_allclose(other.kappa2, kappa_numpy(K, np.ones(3)), rtol=1e-10)
    np.testing.assert_allclose(other.kappa, kappa_numpy(K, cs), rtol=1e-10)
    assert not np.allclose(other.kappa2, other.kappa)
    # without a second set of factors the second kappa is not computed
    assert np.isnan(_kernel_square.run_square(K, [2], [0, 1], cs, True, True).kappa2).all()


def _general(K):
    """The general scalar kernel's answers for a 3x3 translation-only K (what run_square dispatched to before)."""
    N = len(K)
    sig, manip = np.empty((N, 8)), np.empty(N)
    kappa, kappa2, status = np.full(N, np.nan), np.full(N, np.nan), np.empty(N, dtype=np.int8)
    rot, trans = np.zeros(0, dtype=np.int64), np.arange(3)
    _kernel_square.square_kernel(K, rot, trans, np.ones(3), np.ones(3), True, True, False, sig, manip, kappa, kappa2,
                                 status)  # fmt: skip
    return sig, manip, kappa, status


def test_the_3x3_kernel_equals_the_general_one(rng):
    """The straight-line 3x3 kernel against the general scalar one (loops on arrays, the eigenvalues of J J^T
    computed twice): every output, on K well and badly conditioned, scaled far beyond 2^+-60, with NaN, of rank 2
    or with a zero column."""
    K = random_K(rng, (6000,), 3, 3, cond=30.0)
    K[:1000] = random_K(rng, (1000,), 3, 3, cond=1e9)
    K[1000:1200] *= 1e70
    K[1200:1400] *= 1e-75
    K[1400:1500, :, 2] = K[1400:1500, :, 1] * (1 + 1e-14)
    K[1500:1550, 1, 0] = np.nan
    K[1550:1600, :, 0] = 0.0
    res = _kernel_square.run_square(K, [], [0, 1, 2], np.ones(3), True, True, np.ones(3))
    sig, manip, kappa, status = _general(K)
    np.testing.assert_array_equal(res.status, status)
    assert {0, 1, 2} <= set(status.tolist())  # ok, NaN input and singular all met
    for got, ref in ((res.sigma, sig), (res.manipulability, manip), (res.kappa, kappa), (res.kappa2, kappa)):
        np.testing.assert_array_equal(np.isfinite(got), np.isfinite(ref))
        np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
        fin = np.isfinite(ref)
        np.testing.assert_allclose(got[fin], ref[fin], rtol=1e-12)
    ok = status == 0
    assert np.isnan(res.sigma[ok, 4:]).all() and np.isfinite(res.sigma[ok, :4]).all()
