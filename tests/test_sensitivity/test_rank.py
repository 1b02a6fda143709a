"""Singularity is decided the same way on every path: compiled (block and scalar), numpy and convex.

The measure is scale-free (docs/model.md, section 4): the reciprocal condition
of K with its rows, then its columns, scaled to unit length.  A K that has lost
rank is singular however its rows and columns repeat, change sign or scale;
one of full rank is not, however badly its rows and columns are scaled.
"""

import numpy as np
import pytest
from helpers import random_K

from sensitivity import SensitivityError, kinematic_sensitivity, kinetostatic_indices
from sensitivity.closed import closed_numpy
from sensitivity.result import SINGULAR

#: How the dependent rows (or columns) repeat the independent ones.
FACTORS = {"repeated": 1.0, "negated": -1.0, "scaled": 2.5, "tiny": 1e-7, "huge": 1e7, "zero": 0.0}


def _dependent(rng, m, n, rank, factor, axis):
    """An m x n matrix of rank ``rank`` whose extra rows (axis 0) or columns (axis 1) copy others times ``factor``."""
    K = rng.normal(size=(m, n))
    if axis == 0:
        src = rng.integers(0, rank, size=m - rank)
        K[rank:] = factor * K[src]
    else:
        src = rng.integers(0, rank, size=n - rank)
        K[:, rank:] = factor * K[:, src]
    return K


def _cases(rng):
    """(label, K, rotation columns) at every rank from 1 to n - 1, for square and tall K."""
    out = []
    for n in (2, 3, 4, 5, 6):
        for m in (n, n + 2):
            for rank in range(1, n):
                for name, f in FACTORS.items():
                    for axis in (0, 1) if m == n else (1,):  # a tall K with dependent rows may keep its rank
                        out.append(
                            (
                                f"{m}x{n} rank {rank} {name} {'rows' if axis == 0 else 'cols'}",
                                _dependent(rng, m, n, rank, f, axis),
                            )
                        )
                U, V = rng.normal(size=(m, rank)), rng.normal(size=(rank, n))
                out.append((f"{m}x{n} rank {rank} product", U @ V))
    return out


def _rotations(n):
    """Rotation column sets to try: the 3T1R shape (the block kernel) and others (the scalar kernel)."""
    return [[n - 1], list(range(n // 2, n))] if n > 1 else [[0]]


def _paths(K, rot):
    trans = [j for j in range(K.shape[-1]) if j not in rot]
    out = {
        "compiled": kinematic_sensitivity(K, rot, trans, on_singular="inf").status,
        "numpy": np.where(closed_numpy(K, np.array(rot), np.array(trans))[2], SINGULAR, "ok"),
        "indices": kinetostatic_indices(K, rot, trans, 1.0)["status"],
    }
    return {k: np.atleast_1d(np.asarray(v)).tolist() for k, v in out.items()}


@pytest.mark.parametrize("scale", [1.0, 2.0**-300, 2.0**300])
def test_rank_deficient_K_is_singular_on_every_path(rng, scale):
    cases = _cases(rng)
    for label, K in cases:
        Ks = K * scale * np.where(np.arange(K.shape[1]) == K.shape[1] - 1, 0.1, 1e-3)  # a robot's column units
        for rot in _rotations(K.shape[1]):
            for path, status in _paths(Ks, rot).items():
                assert status == [SINGULAR], f"{label}, rotation {rot}, {path}: {status}"
    assert len(cases) > 150


def test_rank_deficient_K_is_singular_for_the_convex_programs(rng):
    cases = [c for i, c in enumerate(_cases(rng)) if i % 7 == 0]
    for label, K in cases:
        rot = [K.shape[1] - 1]
        trans = list(range(K.shape[1] - 1))
        res = kinematic_sensitivity(K, rot, trans, method="convex", on_singular="inf")
        assert res.status.tolist() == SINGULAR, label
        assert all(np.isinf(v) for v in res.values()), label


def test_stacks_mixing_singular_and_regular_K(rng):
    # a batch decides each pose on its own: the 3T1R block kernel sees singular K among regular ones
    good = random_K(rng, (40,), 4, 4, cond=1e3)
    bad = np.stack([_dependent(rng, 4, 4, r, f, a) * 1e-3 for r in (1, 2, 3) for f in FACTORS.values() for a in (0, 1)])
    K = np.concatenate([good, bad])
    order = rng.permutation(len(K))
    status = kinematic_sensitivity(K[order], [3], [0, 1, 2], on_singular="inf").status
    expected = np.where(order >= len(good), SINGULAR, "ok")
    np.testing.assert_array_equal(status, expected)


@pytest.mark.parametrize("n", [3, 4, 5])
def test_full_rank_K_with_badly_scaled_rows_and_columns_is_not_singular(rng, n):
    # rows scaled as a chain near a serial singularity scales its row, columns as units do (within
    # the 1e13 that ZERO_COLUMN allows between them)
    K = random_K(rng, (200,), n, n, cond=1e4)
    K = K * np.exp(rng.uniform(-10, 10, size=(200, n, 1))) * np.exp(rng.uniform(-10, 10, size=(200, 1, n)))
    for rot in _rotations(n):
        for path, status in _paths(K, rot).items():
            assert set(status) == {"ok"}, f"{path}, rotation {rot}"


def test_the_robot_with_coinciding_chains_is_singular(robot):
    from dataclasses import replace

    from workspace.robots.indices import robot_indices

    same = replace(robot, base_angles=(0.0, 0.0, 0.0, 0.0))
    pose = np.array([0.0, 0.0, 850.0, 0.0])
    out = robot_indices(same, pose)
    assert out["status"] == SINGULAR and out["parallel_singular"] and out["singular"]
    assert np.isinf(out["position_error_mm"]) and out["dexterity"] == 0.0


@pytest.mark.parametrize("n", [3, 4, 5])
def test_what_is_surely_regular_is_regular(rng, n):
    """The certificate of a regular K (no eigenvalues) never certifies a K the closed forms find singular, or one
    whose kappa (numpy's SVD, homogenised by L) is above its bound; it certifies the well-conditioned ones, and is
    silent on NaN, on K beyond 2^+-60 and on a K that is not square."""
    from sensitivity import surely_regular
    from sensitivity.indices import REGULAR_KAPPA, kappa_numpy

    U, _, Vt = np.linalg.svd(rng.normal(size=(3000, n, n)))
    s = np.sort(10.0 ** rng.uniform(-13, 0, (3000, n)), axis=-1)[:, ::-1]
    s[:1000, 1:] = s[:1000, :1] * 10.0 ** rng.uniform(-3, 0, (1000, n - 1))  # a third well conditioned
    K = (U * s[:, None, :]) @ Vt
    K[5] = np.nan
    K[6] *= 1e80
    rot, length = [n - 1], 50.0
    cert = surely_regular(K, rot, length)
    kappa = kappa_numpy(K, np.r_[np.ones(n - 1), 1.0 / length])
    status = kinetostatic_indices(K, rot, list(range(n - 1)), length)["status"]
    assert cert.dtype == bool and cert.shape == (3000,)
    assert not cert[5] and not cert[6]
    assert (status[cert] == "ok").all(), np.flatnonzero(cert & (status != "ok"))
    assert (kappa[cert] <= REGULAR_KAPPA * (1 + 1e-6)).all()
    assert cert[kappa < 1e4].mean() > 0.99 and 0.2 < cert.mean() < 0.8
    assert not surely_regular(rng.normal(size=(4, 5, 4)), [3], 1.0).any()  # a redundant K: not known
    with pytest.raises(SensitivityError):
        surely_regular(K, rot, -1.0)
