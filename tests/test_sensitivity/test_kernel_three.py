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
