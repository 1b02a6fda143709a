"""The stacked conic programs: solvers reused between stacks of one structure, SDPs stacked."""

import numpy as np
from helpers import random_K, random_poses, starve_clarabel

from sensitivity import _conic, convex, kinematic_sensitivity
from sensitivity._validate import block_scaling

ROT, TRANS = [3], [0, 1, 2]


def _scaled(K):
    return K * block_scaling(K, [np.array(TRANS), np.array(ROT)])[:, None, :]


def test_a_reused_solver_gives_what_a_fresh_one_gives(robot, rng, monkeypatch):
    P = random_poses(rng, 32, robot)
    first, second = _scaled(robot.inverse_jacobian(P[:16])), _scaled(robot.inverse_jacobian(P[16:]))
    monkeypatch.setattr(_conic, "SOLVERS", _conic.Solvers())
    convex._stack_lp_socp(first)
    reused = convex._stack_lp_socp(second)  # the first stacks' solvers, their data replaced
    assert len(_conic.SOLVERS.kept) == 2  # one for the LPs, one for the SOCPs
    monkeypatch.setattr(_conic, "SOLVERS", _conic.Solvers())
    fresh = convex._stack_lp_socp(second)
    assert reused.status == fresh.status == "Solved" and reused.passed.all()
    np.testing.assert_allclose(reused.lp, fresh.lp, rtol=1e-9)
    np.testing.assert_allclose(reused.socp, fresh.socp, rtol=1e-9)


def test_other_settings_get_their_own_solver(robot, rng, monkeypatch):
    Ks = _scaled(robot.inverse_jacobian(random_poses(rng, 4, robot)))
    monkeypatch.setattr(_conic, "SOLVERS", _conic.Solvers())
    convex._stack_lp_socp(Ks)
    real = starve_clarabel(monkeypatch)  # no program can finish: every pose is a solver failure
    assert convex._stack_lp_socp(Ks).status != "Solved"
    monkeypatch.setattr(_conic, "settings", real)
    assert convex._stack_lp_socp(Ks).status == "Solved" and len(_conic.SOLVERS.kept) == 4  # LPs, SOCPs twice


def test_stacked_sdps_equal_the_closed_form_and_one_at_a_time(robot, rng):
    K = robot.inverse_jacobian(random_poses(rng, 40, robot))
    Ks = _scaled(K)
    sol = convex._stack_lp_socp(Ks)
    t, passed, status = convex._sdp_stack(Ks, np.array(TRANS), sol.Y)
    alone = np.array([convex._sdp_one(Ks[k], np.array(TRANS), sol.Y[k]).t for k in range(len(Ks))])
    assert status == "Solved" and passed.all()
    np.testing.assert_allclose(t, alone, rtol=1e-8)
    # and the whole convex path against the closed form of sigma_p_2_2 (the largest singular value)
    s = kinematic_sensitivity(K, ROT, TRANS, method="convex")
    exact = np.linalg.svd(np.linalg.inv(K)[:, :3, :], compute_uv=False)[:, 0]
    np.testing.assert_allclose(s["sigma_p_2_2"], exact, rtol=1e-8)


def test_a_block_the_sdp_stack_does_not_certify_is_solved_alone(robot, rng, monkeypatch):
    K = robot.inverse_jacobian(random_poses(rng, 6, robot))
    real, alone = convex._sdp_stack, []

    def flaky(Ks, idx, Y):
        t, passed, status = real(Ks, idx, Y)
        passed = passed.copy()
        passed[1] = False
        t = t.copy()
        t[1] = 1e9  # a wrong value that must not survive
        return t, passed, status

    real_one = convex._sdp_one

    def counted(*args):
        alone.append(1)
        return real_one(*args)

    monkeypatch.setattr(convex, "_sdp_stack", flaky)
    monkeypatch.setattr(convex, "_sdp_one", counted)
    s = kinematic_sensitivity(K, ROT, TRANS, method="convex")
    ref = kinematic_sensitivity(K, ROT, TRANS)
    assert len(alone) == 1 and (s.status == "ok").all()
    np.testing.assert_allclose(s["sigma_p_2_2"], ref["sigma_p_2_2"], rtol=1e-8)


def test_a_clarabel_panic_is_a_flagged_failure_not_a_crash(robot, rng, monkeypatch):
    # Clarabel's Rust code can panic (seen: "Eigval error" in a PSD cone's step); pyo3 raises
    # a PanicException (a BaseException) that must not end the run
    import clarabel

    class PanicException(BaseException):
        pass

    real = clarabel.DefaultSolver

    class Panicking:
        def __init__(self, *args):
            self.inner = real(*args)

        def update(self, **data):
            self.inner.update(**data)

        def solve(self):
            if any(type(c).__name__ == "PSDTriangleConeT" for c in cones_seen[-1:]):
                raise PanicException("Eigval error: Eigen(1)")
            return self.inner.solve()

    cones_seen = []

    def make(P, q, A, b, cones, settings):
        cones_seen.append(cones[0])
        return Panicking(P, q, A, b, cones, settings)

    monkeypatch.setattr(_conic, "SOLVERS", _conic.Solvers())
    monkeypatch.setattr(clarabel, "DefaultSolver", make)
    K = robot.inverse_jacobian(random_poses(rng, 5, robot))
    s = kinematic_sensitivity(K, ROT, TRANS, method="convex")
    assert all(st.startswith("solver:Panic") for st in s.status)  # every SDP panicked, alone too
    for key in s:  # a pose that is not certified has no values at all, never a partial answer
        assert np.isnan(s[key]).all(), key


def test_the_reduced_sdp_keeps_the_optimum_and_its_maximiser(robot, rng):
    # the other coordinates eliminated (a k x k cone): the same optimum, lambda_max(J_p J_p^T),
    # and x = X w (from the dual matrix) a maximiser: ||x_p||^2 / ||Ks x||^2 equals it
    cases = ((robot.inverse_jacobian(random_poses(rng, 20, robot)), TRANS), (random_K(rng, (20,), 5, 3), [0, 1, 2]))
    for K, idx in cases:
        n = K.shape[-1]
        others = [j for j in range(n) if j not in idx]
        d = block_scaling(K, [np.array(idx)] + ([np.array(others)] if others else []))
        Ks = K * d[:, None, :]
        sol = convex._stack_lp_socp(Ks)
        J = np.linalg.pinv(Ks)[:, idx, :]
        exact = np.linalg.svd(J, compute_uv=False)[:, 0] ** 2
        for k in range(len(Ks)):
            sdp = convex._sdp_one(Ks[k], np.array(idx), sol.Y[k])
            assert sdp.passed
            np.testing.assert_allclose(sdp.t, exact[k], rtol=1e-8)
            x = sdp.x
            np.testing.assert_allclose(np.sum(x[idx] ** 2) / np.sum((Ks[k] @ x) ** 2), exact[k], rtol=1e-7)
