"""The kinetostatic capability (docs/model.md, section 18): hand cases drawn on paper, the closed forms against
the convex programs and against a brute-force search over directions, the definitions checked by the joint rates
and torques at the answers, the singular and redundant cases."""

import numpy as np
import pytest
from helpers import random_K

from sensitivity import SensitivityError
from sensitivity.capability import capability


def _unit(rng, n, d):
    u = rng.normal(size=(n, d))
    return u / np.linalg.norm(u, axis=-1, keepdims=True)


@pytest.mark.parametrize("method", ["closed", "convex"])
def test_a_coupled_2x2_drawn_on_paper(method):
    """thetadot = K v with K = [[1, 1], [0, 1]] and |thetadot_i| <= 1: the velocity set is the parallelogram
    |vx + vy| <= 1, |vy| <= 1, whose inscribed circle has the radius 1/sqrt(2) (the line vx + vy = 1), whose
    x axis it leaves at 1 and y axis at 1.  J = K^-1 = [[1, -1], [0, 1]]: a force f needs tau = J^T f =
    (fx, fy - fx), so |tau_i| <= 1 holds f within the rhombus |fx| <= 1, |fy - fx| <= 1: radius 1/sqrt(2)
    (the line fy - fx = 1), 1 along x, 1 along y."""
    K = np.array([[1.0, 1.0], [0.0, 1.0]])
    cap = capability(K, [], [0, 1], 1.0, 1.0, method=method)
    assert cap.speed == pytest.approx(1 / np.sqrt(2), rel=1e-9)
    np.testing.assert_allclose(cap.speed_axes, [1.0, 1.0], rtol=1e-9)
    assert cap.force == pytest.approx(1 / np.sqrt(2), rel=1e-9)
    np.testing.assert_allclose(cap.force_axes, [1.0, 1.0], rtol=1e-9)
    assert cap.rotation_speed.shape == (0,) and cap.torque.shape == (0,) and bool(cap.certified)
    # the bounds scale the answers: twice the rates, twice the speeds; three times the torques, three the forces
    more = capability(K, [], [0, 1], [2.0, 2.0], 3.0, method=method)
    assert more.speed == pytest.approx(2 * cap.speed) and more.force == pytest.approx(3 * cap.force)
    # a slower second joint binds the y axis alone: row 2 = (0, 1) needs |vy| <= 0.5
    np.testing.assert_allclose(capability(K, [], [0, 1], [1.0, 0.5], 1.0, method=method).speed_axes, [1.0, 0.5])


def test_a_diagonal_3t1r_by_hand():
    """K = diag(2, 4, 5, 0.5) (x, y, z in rad/mm, alpha in rad/rad), rates 10 rad/s, torques 100: along x
    10/2 = 5, y 2.5, z 2 (every direction: the slowest, 2), about alpha 10/0.5 = 20; J = diag(1/2, ...): a force
    along x needs tau_1 = f/2, so 200, y 400, z 500 (every direction: 200), torque 100/(1/0.5) = 50."""
    K = np.diag([2.0, 4.0, 5.0, 0.5])
    cap = capability(K, [3], [0, 1, 2], 10.0, 100.0)
    assert cap.speed == pytest.approx(2.0) and cap.force == pytest.approx(200.0)
    np.testing.assert_allclose(cap.speed_axes, [5.0, 2.5, 2.0])
    np.testing.assert_allclose(cap.force_axes, [200.0, 400.0, 500.0])
    np.testing.assert_allclose(cap.rotation_speed, [20.0])
    np.testing.assert_allclose(cap.torque, [50.0])


@pytest.mark.parametrize("n, nrot", [(3, 0), (4, 1), (5, 2)])
def test_closed_forms_equal_the_convex_programs(rng, n, nrot):
    K = random_K(rng, (40,), n, n, cond=50.0)
    rot, trans = list(range(n - nrot, n)), list(range(n - nrot))
    rate, effort = rng.uniform(1, 5, n), rng.uniform(50, 200, n)
    a = capability(K, rot, trans, rate, effort)
    b = capability(K, rot, trans, rate, effort, method="convex")
    assert b.certified.all() and a.certified.all()
    for name in ("speed", "speed_axes", "rotation_speed", "force", "force_axes", "torque"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-7, err_msg=name)


def test_every_direction_is_the_worst_of_the_directions(rng):
    """The definitions themselves, by brute force: over 40,000 unit directions the smallest reachable speed
    (force) is never below the closed form and comes within 0.5% of it; at the closed form's value along its
    worst direction a joint is exactly at its bound, and none is beyond it in any direction."""
    K = random_K(rng, (1,), 4, 4, cond=20.0)[0]
    rate, effort = np.array([3.0, 2.0, 4.0, 3.5]), np.array([80.0, 120.0, 90.0, 100.0])
    cap = capability(K, [3], [0, 1, 2], rate, effort)
    U = _unit(rng, 40000, 3)
    need = np.abs(U @ K[:, :3].T / rate).max(-1)  # the largest joint rate per unit speed, as a share of its bound
    speeds = 1.0 / need
    assert speeds.min() >= cap.speed * (1 - 1e-12) and speeds.min() <= cap.speed * 1.005
    assert (np.abs(U * cap.speed @ K[:, :3].T) <= rate * (1 + 1e-12)).all()
    J = np.linalg.inv(K)
    torques = np.abs(U @ J[:3, :] / effort).max(-1)  # tau = J^T (f, 0) per unit force, as a share of its bound
    forces = 1.0 / torques
    assert forces.min() >= cap.force * (1 - 1e-12) and forces.min() <= cap.force * 1.005
    # along an axis: at the value a joint binds, beyond it one is exceeded
    for j in range(3):
        rates = np.abs(K[:, j] * cap.speed_axes[j])
        assert rates.max() / rate[np.argmax(rates / rate)] == pytest.approx(1.0)
        taus = np.abs(J[j, :] * cap.force_axes[j] * 1.000001)
        assert (taus > effort).any()


def test_a_singular_K_holds_no_force_and_a_redundant_K_no_closed_force(rng):
    K = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]])  # rank 2: x + 2y is held by no torque
    for method in ("closed", "convex"):
        cap = capability(K, [], [0, 1, 2], 1.0, 1.0, method=method)
        assert cap.force == 0.0 and np.isfinite(cap.speed) and cap.speed > 0
    R = random_K(rng, (5,), 5, 4)
    a, b = capability(R, [3], [0, 1, 2], 2.0, 9.0), capability(R, [3], [0, 1, 2], 2.0, 9.0, method="convex")
    np.testing.assert_allclose(b.speed, a.speed, rtol=1e-7)
    assert np.isnan(a.force).all() and np.isnan(b.force).all() and np.isfinite(a.speed).all()
    nan = capability(np.full((2, 3, 3), np.nan), [], [0, 1, 2], 1.0, 1.0)
    assert np.isnan(nan.speed).all() and np.isnan(nan.force).all() and not nan.certified.any()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"max_rate": -1.0}, "`max_rate` must be one positive number or one per row of K (3); got -1.0"),
        ({"max_rate": 0.0}, "`max_rate` must be one positive number or one per row of K (3); got 0.0"),
        ({"max_rate": [1.0, 2.0]}, "`max_rate` must be one positive number or one per row of K (3); got [1.0, 2.0]"),
        ({"max_rate": "fast"}, "`max_rate` must be an array of numbers"),
        ({"max_effort": np.inf}, "`max_effort` must be one positive number or one per row of K (3); got inf"),
        ({"max_effort": [1j, 1, 1]}, "`max_effort` must be real numbers; got complex values"),
        ({"method": "lp"}, "`method` must be one of"),
        (
            {"translation": [], "rotation": [0, 1, 2]},
            "`translation` must name at least one column of K (the tool's speed is along it)",
        ),
    ],
)
def test_bad_arguments_are_refused_by_name(kwargs, message):
    args = {"K": np.eye(3), "rotation": [], "translation": [0, 1, 2], "max_rate": 1.0, "max_effort": 1.0}
    with pytest.raises(SensitivityError) as err:
        capability(**(args | kwargs))
    assert str(err.value).startswith(message)


@pytest.mark.parametrize("n, nrot", [(3, 0), (4, 1)])
def test_the_compiled_closed_forms_equal_numpy(rng, n, nrot):
    """The pipeline's kernel (minors where trusted, else pivoted elimination and the engine's rank test) against
    the batched numpy reference, on K well and badly conditioned, of rank n - 1 and n - 2, scaled, and NaN."""
    from sensitivity.capability import _compiled, _held_at_singularities, closed_numpy

    K = random_K(rng, (3000,), n, n, cond=30.0)
    K[:500] = random_K(rng, (500,), n, n, cond=1e8)
    K[500:600, :, 0] = K[500:600, :, 1] * 2.0  # rank n - 1
    K[600:650, :, :2] = K[600:650, :, 2:3]  # rank n - 2
    K[650:700] *= 1e6
    K[700:720, 1, 1] = np.nan
    rot, trans = np.arange(n - nrot, n), np.arange(n - nrot)
    rate, effort = rng.uniform(1, 5, n), rng.uniform(50, 200, n)
    raw, ref = _compiled(K, rot, trans, rate, effort), closed_numpy(K, rot, trans, rate, effort)
    got = capability(K, rot, trans, rate, effort)
    # the kernel's own figures (0 forces at the singular poses), and the answer, both with the singular poses' axis
    # forces from the statics' LPs, where neither has a closed form
    held = _held_at_singularities(K, rot, trans, effort, closed_numpy(K, rot, trans, rate, effort))  # (in place)
    for a_side, b_side in ((raw, ref), (got, held)):
        for name, a, b in zip(got._fields, a_side, b_side):
            np.testing.assert_array_equal(np.isnan(a), np.isnan(b), err_msg=name)
            ok = np.isfinite(b)
            np.testing.assert_allclose(a[ok], b[ok], rtol=1e-6, err_msg=name)  # 1e-8 cond: inverses differ there
            np.testing.assert_allclose(a[500:][ok[500:]], b[500:][ok[500:]], rtol=1e-12, atol=0, err_msg=name)
    assert (got.force[500:650] == 0).all() and (got.speed[500:650] > 0).all()
    assert (raw[4][500:650] == 0).all()  # (the kernel's force_axes there, before the LPs)


@pytest.mark.parametrize("method", ["closed", "convex"])
def test_the_certified_poses_are_a_mask(rng, method):
    # `certified` is a boolean mask of the poses (a NaN pose is not certified): it selects the poses with numbers
    K = random_K(rng, (5,), 4, 4, cond=20.0)
    K[2] = np.nan
    cap = capability(K, [3], [0, 1, 2], 2.0, 100.0, method=method)
    assert cap.certified.dtype == bool
    np.testing.assert_array_equal(cap.certified, [True, True, False, True, True])
    assert np.isfinite(cap.speed[cap.certified]).all() and np.isfinite(cap.force_axes[cap.certified]).all()


@pytest.mark.parametrize(
    "program, call", [("_ball_maxima", 0), ("_ball_maxima", 1), ("_axis_lps", 0), ("_statics_lps", 0)]
)
def test_a_pose_whose_certificate_fails_gets_no_number(rng, monkeypatch, program, call):
    # each of the convex programs in turn (the SOCPs of the speed, then of the force) reports pose 1's certificate
    # failed: that pose's every figure is NaN and it is not certified; the other poses keep their numbers
    from sensitivity import capability as module

    K = random_K(rng, (4,), 4, 4, cond=20.0)
    args = (K, [3], [0, 1, 2], 2.0, 100.0)
    good = capability(*args, method="convex")
    real = getattr(module, program)
    calls = []

    def failing(*args):
        values, ok = real(*args)
        ok = ok.copy()
        ok[1] &= len(calls) != call
        calls.append(1)
        return values, ok

    monkeypatch.setattr(module, program, failing)
    got = capability(*args, method="convex")
    np.testing.assert_array_equal(got.certified, [True, False, True, True])
    for name in ("speed", "speed_axes", "rotation_speed", "force", "force_axes", "torque"):
        a, b = getattr(got, name), getattr(good, name)
        assert np.isnan(a[1]).all(), name
        np.testing.assert_array_equal(np.delete(a, 1, axis=0), np.delete(b, 1, axis=0))


def test_a_joint_that_no_translation_moves_is_certified():
    # a fourth joint that drives only the rotation (K's row (0, 0, 0, 2)): its ball SOCP has the maximum 0 anywhere
    # inside the ball, which is feasible; the convex programs are certified and equal the closed forms (they were
    # NaN while the certificate asked the maximiser to lie on the ball's surface)
    K = np.array([[1.0, 0.5, 0.0, 0.2], [0.0, 1.0, 0.3, 0.0], [0.2, 0.0, 1.0, 0.1], [0.0, 0.0, 0.0, 2.0]])
    closed = capability(K, [3], [0, 1, 2], 1.0, 1.0)
    convex = capability(K, [3], [0, 1, 2], 1.0, 1.0, method="convex")
    assert bool(convex.certified) and bool(closed.certified)
    for name in ("speed", "speed_axes", "rotation_speed", "force", "force_axes", "torque"):
        np.testing.assert_allclose(getattr(convex, name), getattr(closed, name), rtol=1e-7)
    assert closed.torque == pytest.approx(2.0)  # the rotation's joint alone: tau / (1 / 2)


@pytest.mark.parametrize("effort", [1e-6, 1e7, [1.0, 10.0, 100.0, 1000.0]])
def test_torque_bounds_across_their_range_in_the_convex_programs(rng, effort):
    # a robot file may bound the torques anywhere in [1e-6, 1e7] N m: at either end, and joints bounded 1e3 apart,
    # the statics' LPs and the SOCPs give the closed forms' forces, each block at its own scale (joints 1e6 or
    # more apart leave the programs uncertified: no number)
    K = random_K(rng, (6,), 4, 4, cond=20.0)
    effort = np.broadcast_to(np.asarray(effort, dtype=float), (4,))
    closed = capability(K, [3], [0, 1, 2], 2.0, effort)
    convex = capability(K, [3], [0, 1, 2], 2.0, effort, method="convex")
    assert convex.certified.all()
    for name in ("force", "force_axes", "torque"):
        np.testing.assert_allclose(getattr(convex, name), getattr(closed, name), rtol=1e-7)


def test_a_redundant_robots_speeds_by_hand(rng):
    # five joints on 3T1R (m > n): no J, so no forces (NaN); the speeds from K's rows, in numpy's closed forms and
    # the convex programs: along an axis 1 / max_i |K_ij| / rate_i, about the rotation the same of its column
    K = rng.normal(size=(5, 4))
    rate = np.array([1.0, 2.0, 0.5, 1.5, 3.0])
    Kd = K / rate[:, None]
    for method in ("closed", "convex"):
        cap = capability(K, [3], [0, 1, 2], rate, 10.0, method=method)
        np.testing.assert_allclose(cap.speed_axes, 1.0 / np.abs(Kd[:, :3]).max(0), rtol=1e-7)
        np.testing.assert_allclose(cap.rotation_speed, [1.0 / np.abs(Kd[:, 3]).max()], rtol=1e-7)
        assert cap.speed == pytest.approx(1.0 / np.linalg.norm(Kd[:, :3], axis=1).max(), rel=1e-7)
        assert np.isnan(cap.force) and np.isnan(cap.force_axes).all() and np.isnan(cap.torque).all()


@pytest.mark.parametrize("method", ["closed", "convex"])
def test_an_exactly_singular_K_holds_no_force_in_some_direction(method):
    # two equal rows: K has rank 3, J does not exist; the forces are 0 (some direction is held by no torque), the
    # speeds are still K's rows'
    K = np.array([[1.0, 0.0, 0.0, 0.1], [1.0, 0.0, 0.0, 0.1], [0.0, 1.0, 0.5, 0.0], [0.0, 0.0, 1.0, 0.2]])
    cap = capability(K, [3], [0, 1, 2], 1.0, 1.0, method=method)
    assert cap.force == 0.0
    np.testing.assert_allclose(cap.speed_axes, 1.0 / np.abs(K[:, :3]).max(0), rtol=1e-7)
