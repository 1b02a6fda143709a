"""The block kernel (4x4, one rotation column) against the scalar kernel and numpy, the rare poses included."""

import numpy as np
import pytest
from helpers import random_K, random_poses

from sensitivity import _kernel_block, _kernel_square
from sensitivity.indices import kappa_numpy

pytestmark = pytest.mark.skipif(not _kernel_square.HAVE_NUMBA, reason="the compiled kernels are switched off")


def _scalar(K, rot, trans, colscale, colscale2):
    """The scalar kernel alone, on every pose (what run_square did before the block path)."""
    N = len(K)
    out = (np.empty((N, 8)), np.empty(N), np.full(N, np.nan), np.full(N, np.nan), np.empty(N, dtype=np.int8))
    _kernel_square.square_kernel(
        np.ascontiguousarray(K), np.array(rot), np.array(trans), colscale, colscale2, True, True, True, *out
    )
    return out


def _special(K):
    """The robot's K with the rare poses: far scales, NaN, singular, ill-conditioned, a column of noise."""
    special = [K[0] * 1e100, K[1] * 1e-100, K[2] * 2.0**61, np.full((4, 4), np.nan)]
    sing = K[3].copy()
    sing[2] = sing[1]  # two equal rows: rank 3
    near = K[4].copy()
    near[2] = near[1] + 1e-6 * near[2]  # reciprocal condition about 1e-6 (below ADJUGATE_RCOND)
    noise = K[5].copy()
    noise[:, 1] *= 1e-15  # a column of rounding noise next to the others
    return np.concatenate([K[6:], np.array(special + [sing, near, noise])])


@pytest.mark.parametrize("rot", [3, 0])
def test_block_path_equals_the_scalar_kernel(robot, rng, rot):
    P = random_poses(rng, 3000, robot)
    K = _special(robot.inverse_jacobian(P))
    if rot == 0:  # the rotation column first: the block path reorders the columns
        K = K[..., [3, 0, 1, 2]]
    trans = [j for j in range(4) if j != rot]
    cs = np.ones(4)
    cs[rot] = 1.0 / robot.characteristic_length
    cs2 = np.ones(4)
    fast = _kernel_square.run_square(K, [rot], trans, cs, True, True, cs2)
    sig, manip, kappa, kappa2, status = _scalar(K, [rot], trans, cs, cs2)
    np.testing.assert_array_equal(fast.status, status)
    assert (status[-7:] != 0).sum() == 3  # NaN, singular and the noise column; the scaled ones are fine
    # two inverses of K agree to about kappa eps: the tolerance grows with the condition
    tol = np.maximum(1e-11, 4e-15 * kappa2)
    for a, b in ((fast.sigma, sig), (fast.manipulability, manip), (fast.kappa, kappa), (fast.kappa2, kappa2)):
        np.testing.assert_array_equal(np.isfinite(a), np.isfinite(b))
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        ok = np.isfinite(b)
        bound = np.broadcast_to(tol[:, None] if a.ndim == 2 else tol, b.shape)
        assert (np.abs(a[ok] - b[ok]) <= bound[ok] * np.abs(b[ok])).all()
    # without kappa (kinematic_sensitivity's call), the rest is the same
    alone = _kernel_square.run_square(K, [rot], trans, cs, True, False)
    np.testing.assert_array_equal(alone.sigma, fast.sigma)
    np.testing.assert_array_equal(alone.manipulability, fast.manipulability)


def test_block_kappa_equals_svd(robot, rng):
    K = robot.inverse_jacobian(random_poses(rng, 4000, robot))
    cs = np.array([1.0, 1.0, 1.0, 1.0 / robot.characteristic_length])
    res = _kernel_square.run_square(K, [3], [0, 1, 2], cs, True, True, np.ones(4))
    np.testing.assert_allclose(res.kappa, kappa_numpy(K, cs), rtol=1e-10)
    np.testing.assert_allclose(res.kappa2, kappa_numpy(K, np.ones(4)), rtol=1e-10)


@pytest.mark.parametrize("gap", [0.0, 1e-12, 1e-7])
def test_nearly_double_largest_eigenvalue(rng, gap):
    # singular values 2, 2 (1 + gap), 1, 0.5: Newton from above converges only linearly
    # towards a (nearly) double root, and the scalar iteration finishes it
    Q = np.linalg.qr(rng.normal(size=(4, 4)))[0]
    V = np.linalg.qr(rng.normal(size=(4, 4)))[0]
    K = (Q * np.array([2.0 * (1 + gap), 2.0, 1.0, 0.5])) @ V.T
    # the block's own iteration is still moving after NEWTON_STEPS: the case takes the finishing path
    G = K.T @ K
    lower = [G[1, 0], G[2, 0], G[3, 0], G[2, 1], G[3, 1], G[3, 2]]
    r = _kernel_block._scaled_tridiagonal((*np.diag(G), *lower), 1.0, 1.0, 1.0, 1.0)
    T, lam, step = np.array(r[:7])[:, None], np.array([r[7]]), np.zeros(1)
    _kernel_block._newton_max(T, lam, step, 1)
    assert step[0] > _kernel_block.NEWTON_TOL * lam[0]
    K = np.repeat(K[None], 3, axis=0)
    res = _kernel_square.run_square(K, [3], [0, 1, 2], np.ones(4), True, True)
    np.testing.assert_allclose(res.kappa, 4.0 * (1 + gap), rtol=1e-12)
    np.testing.assert_allclose(res.manipulability, 1.0 / (2.0 * 2.0 * (1 + gap) * 0.5), rtol=1e-12)


def test_blocks_of_any_length(rng):
    # a stack longer than a block and not a multiple of it, and a single pose
    K = random_K(rng, (_kernel_block.BLOCK * 2 + 7,), 4, 4)
    cs = np.array([1.0, 1.0, 1.0, 10.0])
    whole = _kernel_square.run_square(K, [3], [0, 1, 2], cs)
    for i in (0, _kernel_block.BLOCK - 1, _kernel_block.BLOCK, len(K) - 1):
        one = _kernel_square.run_square(K[i : i + 1], [3], [0, 1, 2], cs)
        np.testing.assert_array_equal(one.sigma[0], whole.sigma[i])
        np.testing.assert_array_equal(one.kappa[0], whole.kappa[i])
    np.testing.assert_allclose(whole.kappa, kappa_numpy(K, cs), rtol=1e-10)
