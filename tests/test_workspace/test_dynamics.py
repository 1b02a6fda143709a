"""The inverse dynamics (docs/model.md, section 19) against formulations that share none of its code:
Lagrange's equations with the mass matrix built from finite differences of the bodies' positions (the inverse
kinematics and the chains' geometry written here), statics through J^T, and a hand-computed vertical motion of a
delta3.  And its robot-file fields, each changing a torque."""

import dataclasses

import numpy as np
import pytest

from workspace import Robot
from workspace.errors import ParameterError, PoseError, RobotFileError
from workspace.robots.drives import Drives
from workspace.robots.dynamics import GRAVITY, inverse_dynamics, path_torques
from workspace.robots.masses import Masses


def _bodies(robot, x, payload):
    """Every mass of the model as (mass [kg], position (3,) [m]) and every inertia as (I [kg m^2], angle [rad]),
    from the pose x (SI: m, rad) by the inverse kinematics and the chains' geometry alone."""
    n = len(robot.dofs)
    pose = np.array(x, dtype=float)
    pose[:3] *= 1000.0
    theta = robot.ik(pose)
    p = np.asarray(x[:3], dtype=float)
    alpha = x[3] if n == 4 else 0.0
    a, R, r = robot.upper_arm / 1000, robot.base_radius / 1000, robot.platform_radius / 1000
    M = robot.masses
    l_c = a / 2 if M.upper_arm_com is None else M.upper_arm_com / 1000
    I_arm = M.upper_arm * a * a / 3 if M.upper_arm_inertia is None else M.upper_arm_inertia
    points, turns = [], []
    for i, (phi, delta) in enumerate(zip(robot.base_angles, robot.platform_offsets)):
        u = np.array([np.cos(phi), np.sin(phi), 0.0])
        ez = np.array([0.0, 0.0, 1.0])
        arm = np.cos(theta[i]) * u + np.sin(theta[i]) * ez
        points.append((M.upper_arm, R * u + l_c * arm, False))  # the arm's centre of mass: gravity only
        points.append((M.forearm / 2, R * u + a * arm, True))  # the forearm's half at the elbow
        ang = phi + delta + alpha
        points.append((M.forearm / 2, p + r * np.array([np.cos(ang), np.sin(ang), 0.0]), True))
        # the arm about its axis (its own inertia holds its centre of mass's), the rotor likewise
        turns.append((I_arm + robot.drives.rotor_inertia[i], theta[i]))
    points.append((M.platform + payload, p, True))
    if n == 4:
        turns.append((M.platform_about_z(robot.platform_radius), alpha))
    return points, turns


def _jacobians(robot, x, payload, h=1e-6):
    """d(position)/dx of every moving point mass and d(angle)/dx of every inertia, by central differences."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    P, T = [], []
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        hi, lo = _bodies(robot, x + e, payload), _bodies(robot, x - e, payload)
        P.append([(b[1] - a[1]) / (2 * h) for a, b in zip(lo[0], hi[0])])
        T.append([(b[1] - a[1]) / (2 * h) for a, b in zip(lo[1], hi[1])])
    return np.array(P).transpose(1, 2, 0), np.array(T).T  # (points, 3, n), (turns, n)


def _mass_matrix(robot, x, payload):
    pts, turns = _bodies(robot, x, payload)
    JP, JT = _jacobians(robot, x, payload)
    M = sum(m * J.T @ J for (m, _, moves), J in zip(pts, JP) if moves)
    return M + sum(inertia * np.outer(j, j) for (inertia, _), j in zip(turns, JT))


def _potential(robot, x, payload):
    return -GRAVITY * sum(m * pos[2] for m, pos, _ in _bodies(robot, x, payload)[0])


def _lagrange(robot, x, v, acc, payload, d=1e-5):
    """Q = M a + Mdot v - 1/2 d(v^T M v)/dx + dV/dx, the generalised force on the platform's coordinates."""
    x, v, acc = (np.asarray(t, dtype=float) for t in (x, v, acc))
    n = len(x)
    M = _mass_matrix(robot, x, payload)
    Mdot = (_mass_matrix(robot, x + d * v, payload) - _mass_matrix(robot, x - d * v, payload)) / (2 * d)
    dT, dV = np.zeros(n), np.zeros(n)
    for j in range(n):
        e = np.zeros(n)
        e[j] = d
        Mp, Mm = _mass_matrix(robot, x + e, payload), _mass_matrix(robot, x - e, payload)
        dT[j] = 0.5 * v @ (Mp - Mm) @ v / (2 * d)
        dV[j] = (_potential(robot, x + e, payload) - _potential(robot, x - e, payload)) / (2 * d)
    return M @ acc + Mdot @ v - dT + dV


def _dtheta_dx(robot, x, h=1e-6):
    """d(theta)/dx by central differences of the inverse kinematics (x in SI)."""
    x = np.asarray(x, dtype=float)
    cols = []
    for j in range(len(x)):
        e = np.zeros(len(x))
        e[j] = h
        hi, lo = x + e, x - e
        hi[:3] *= 1000
        lo[:3] *= 1000
        cols.append((robot.ik(hi) - robot.ik(lo)) / (2 * h))
    return np.array(cols).T


def _heavy(robot):
    """Every mass field away from its default (a counterweighted arm's centre of mass behind its axis too)."""
    masses = Masses(upper_arm=2.2, upper_arm_com=-40.0, upper_arm_inertia=0.31, forearm=0.9, platform=2.7,
                    **({"platform_inertia": 0.05} if robot.turns else {}))  # fmt: skip
    drives = Drives(rotor_inertia=tuple(0.05 + 0.02 * np.arange(robot.m)))
    return dataclasses.replace(robot, masses=masses, drives=drives)


ROBOTS = {
    "paper": Robot.paper,
    "paper-heavy": lambda: _heavy(Robot.paper()),
    "delta3": Robot.delta3,
    "delta3-heavy": lambda: _heavy(Robot.delta3()),
}


@pytest.mark.parametrize("name", ROBOTS)
def test_the_torques_satisfy_lagranges_equations(name, rng):
    """theta_dot^T tau is the power the platform's coordinates take: (dtheta/dx)^T tau = Q of Lagrange's equations,
    at random poses, velocities (to 2 m/s, 4 rad/s) and accelerations (to 30 m/s^2, 60 rad/s^2), with a payload."""
    robot = ROBOTS[name]()
    n = len(robot.dofs)
    centre = np.array([0.0, 0.0, 0.9, 0.0] if n == 4 else [0.0, 0.0, 1.2])
    spread = np.array([0.15, 0.15, 0.08, 0.5] if n == 4 else [0.2, 0.2, 0.1])
    checked = 0
    for _ in range(6):
        x = centre + spread * rng.uniform(-1, 1, n)
        v = rng.uniform(-1, 1, n) * np.array([2, 2, 2, 4][:n])
        acc = rng.uniform(-1, 1, n) * np.array([30, 30, 30, 60][:n])
        pose = x.copy()
        pose[:3] *= 1000
        scale = np.array([1000, 1000, 1000, 1][:n])
        tau = inverse_dynamics(robot, pose, v * scale, acc * scale, payload_kg=0.7).tau
        if not np.isfinite(tau).all():
            continue
        Q = _lagrange(robot, x, v, acc, 0.7)
        D = _dtheta_dx(robot, x)
        assert np.allclose(D.T @ tau, Q, rtol=0, atol=1e-5 * np.abs(Q).max()), (D.T @ tau, Q)
        checked += 1
    assert checked >= 4


@pytest.mark.parametrize("name", ["paper", "delta3"])
def test_a_static_pose_holds_gravity_through_J_transposed(name):
    """At rest, massless links: tau = J^T f with J = K^-1 (xdot = J thetadot) and f the platform's weight held up
    (-m g along z, z down); the arms' own weights add -(m l_c + m_e a) g cos(theta) each."""
    robot = Robot.paper() if name == "paper" else Robot.delta3()
    bare = dataclasses.replace(robot, masses=Masses(upper_arm=0.0, forearm=0.0, platform=3.0),
                               drives=Drives(rotor_inertia=0.0))  # fmt: skip
    n = len(robot.dofs)
    pose = np.array([60.0, -40.0, 880.0, 0.3][:n]) if n == 4 else np.array([60.0, -40.0, 1150.0])
    K = robot.inverse_jacobian(pose)
    J = np.linalg.inv(K * np.array([1000.0, 1000.0, 1000.0, 1.0][:n]))  # K in rad/m: J in m/rad
    weight = np.zeros(n)
    weight[2] = -(3.0 + 0.5) * GRAVITY
    zero = np.zeros(n)
    tau = inverse_dynamics(bare, pose, zero, zero, payload_kg=0.5).tau
    assert np.allclose(tau, J.T @ weight, rtol=1e-12, atol=1e-9)
    # the arms' own weight: 1.5 kg at a/2, the forearms' halves at the elbows
    arms = dataclasses.replace(bare, masses=Masses(upper_arm=1.5, forearm=0.4, platform=3.0))
    theta = robot.ik(pose)
    a = robot.upper_arm / 1000
    tau_arms = inverse_dynamics(arms, pose, zero, zero, payload_kg=0.5).tau
    weight[2] = -(3.0 + 0.5 + robot.m * 0.2) * GRAVITY  # the forearms' lower halves ride on the platform
    expected = J.T @ weight - (1.5 * a / 2 + 0.2 * a) * GRAVITY * np.cos(theta)
    assert np.allclose(tau_arms, expected, rtol=1e-12, atol=1e-9)


def test_a_vertical_line_at_constant_speed_by_hand():
    """A delta3 on its axis moving down at 1.5 m/s: each chain stays in its plane, where
    F(theta, z) = (D + a cos theta)^2 + (z - a sin theta)^2 - b^2 = 0 (D = R - r).  By implicit differentiation
    theta_z = -F_z / F_theta, theta_zz from F's second derivatives; then with the arm's inertia I (no arm mass) and
    the platform's mass M, tau = I theta_zz v^2 + f_z / (3 theta_z), f_z = -M g (no acceleration)."""
    robot = Robot.delta3()
    I_rot, M = 0.12, 1.7
    bare = dataclasses.replace(robot, masses=Masses(upper_arm=0.0, forearm=0.0, platform=M),
                               drives=Drives(rotor_inertia=I_rot))  # fmt: skip
    a, b = robot.upper_arm / 1000, robot.forearm / 1000
    D = (robot.base_radius - robot.platform_radius) / 1000
    v = 1.5
    for z_mm in (1000.0, 1150.0, 1300.0):
        z = z_mm / 1000
        th = robot.ik([0.0, 0.0, z_mm])[0]
        c, s = np.cos(th), np.sin(th)
        assert abs((D + a * c) ** 2 + (z - a * s) ** 2 - b * b) < 1e-12
        F_t = 2 * (D + a * c) * (-a * s) + 2 * (z - a * s) * (-a * c)
        F_z = 2 * (z - a * s)
        F_tt = 2 * a * a * s * s - 2 * (D + a * c) * a * c + 2 * a * a * c * c + 2 * (z - a * s) * a * s
        F_tz = -2 * a * c
        F_zz = 2.0
        th_z = -F_z / F_t
        th_zz = -(F_tt * th_z**2 + 2 * F_tz * th_z + F_zz) / F_t
        tau_hand = I_rot * th_zz * v * v + (-M * GRAVITY) / (3 * th_z)
        tau = inverse_dynamics(bare, [0.0, 0.0, z_mm], [0.0, 0.0, v * 1000], [0.0, 0.0, 0.0]).tau
        assert np.allclose(tau, tau_hand, rtol=1e-10), (tau, tau_hand)


def test_path_form_is_the_inverse_dynamics_along_the_path(rng):
    """tau = a sddot + b sdot^2 + c equals the inverse dynamics at the motion's velocity X_s sdot and acceleration
    X_s sddot + X_ss sdot^2, for random sdot, sddot (the path form's three evaluations are not fitted)."""
    robot = _heavy(Robot.paper())
    X = np.array([[20.0, 30.0, 900.0, 0.2], [-100.0, 50.0, 850.0, -0.4]])
    X_s = rng.normal(size=X.shape)
    X_ss = rng.normal(size=X.shape) * 0.01
    pt = path_torques(robot, X, X_s, X_ss, payload_kg=1.2)
    for sd, sdd in rng.uniform(-1, 1, (5, 2)) * [800, 5000]:
        tau = inverse_dynamics(robot, X, X_s * sd, X_s * sdd + X_ss * sd * sd, payload_kg=1.2).tau
        assert np.allclose(pt.a * sdd + pt.b * sd * sd + pt.c, tau, rtol=1e-10, atol=1e-9)
        assert np.allclose(pt.theta_s * sd, inverse_dynamics(robot, X, X_s * sd, 0 * X, 1.2).theta_dot, rtol=1e-12)


def test_each_field_changes_the_torques():
    """Every mass field, the rotor inertia and the payload change a torque of a moving pose, each by what the
    model says (more mass, more torque against gravity; a rotor inertia adds I thetaddot)."""
    robot = Robot.paper()
    pose, vel, acc = [30.0, 20.0, 900.0, 0.1], [500.0, -300.0, 800.0, 2.0], [4000.0, 2000.0, -6000.0, 30.0]
    base = inverse_dynamics(robot, pose, vel, acc)
    changes = {
        "upper_arm": dict(masses=dataclasses.replace(robot.masses, upper_arm=2.5)),
        "upper_arm_com": dict(masses=dataclasses.replace(robot.masses, upper_arm_com=100.0)),
        "upper_arm_inertia": dict(masses=dataclasses.replace(robot.masses, upper_arm_inertia=0.2)),
        "forearm": dict(masses=dataclasses.replace(robot.masses, forearm=1.0)),
        "platform": dict(masses=dataclasses.replace(robot.masses, platform=3.0)),
        "platform_inertia": dict(masses=dataclasses.replace(robot.masses, platform_inertia=0.2)),
    }
    for name, kw in changes.items():
        tau = inverse_dynamics(dataclasses.replace(robot, **kw), pose, vel, acc).tau
        assert np.abs(tau - base.tau).max() > 1e-3, name
    rotor = inverse_dynamics(dataclasses.replace(robot, drives=Drives(rotor_inertia=0.19)), pose, vel, acc)
    assert np.allclose(rotor.tau - base.tau, 0.1 * base.theta_ddot, rtol=1e-12)
    assert np.abs(inverse_dynamics(robot, pose, vel, acc, payload_kg=2.0).tau - base.tau).max() > 1e-2


def test_the_robot_file_keys_and_their_errors(tmp_path):
    doc = Robot.paper().to_dict()
    doc["masses"] = {"upper_arm_kg": 2.0, "upper_arm_com_mm": 150.0, "upper_arm_inertia_kgm2": 0.1,
                     "forearm_kg": 0.3, "platform_kg": 1.0, "platform_inertia_kgm2": 0.02}  # fmt: skip
    doc["actuators"]["rotor_inertia_kgm2"] = [0.1, 0.1, 0.2, 0.2]
    robot = Robot.from_dict(doc)
    assert robot.masses.upper_arm_com == 150.0 and robot.drives.rotor_inertia == (0.1, 0.1, 0.2, 0.2)
    assert Robot.from_dict(robot.to_dict()) == robot  # written and read back
    bad = [
        ("masses", "upper_arm_kg", -1.0, "masses.upper_arm_kg"),
        ("masses", "forearm_kg", "heavy", "masses.forearm_kg"),
        ("masses", "upper_arm_inertia_kgm2", 0.001, "parallel-axis"),  # below 2 kg at 150 mm
        ("actuators", "rotor_inertia_kgm2", [0.1, 0.1], "rotor_inertia_kgm2"),
        ("masses", "mass_kg", 1.0, "mass_kg"),
    ]
    for section, key, value, words in bad:
        d = Robot.paper().to_dict()
        d.setdefault(section, {})[key] = value
        if words == "parallel-axis":
            d["masses"]["upper_arm_com_mm"] = 150.0
        with pytest.raises(RobotFileError, match=words):
            Robot.from_dict(d)
    d3 = Robot.delta3().to_dict()
    d3["masses"]["platform_inertia_kgm2"] = 0.1
    with pytest.raises(RobotFileError, match="platform_inertia"):
        Robot.from_dict(d3)


def test_bad_arguments_are_named():
    robot = Robot.paper()
    pose, zero = [0, 0, 900, 0], [0] * 4
    for bad in (-1, 1000.5, True, "1", None):
        with pytest.raises(ParameterError) as exc:
            inverse_dynamics(robot, pose, zero, zero, payload_kg=bad)
        assert exc.value.parameter == "payload_kg" and exc.value.detail.startswith(
            "expected a number of kg in [0, 1000]"
        )
    assert np.isfinite(inverse_dynamics(robot, pose, zero, zero, payload_kg=1000).tau).all()  # the range's end
    with pytest.raises(ParameterError) as exc:
        inverse_dynamics(robot, pose, [0] * 3, zero)
    assert exc.value.parameter == "velocities" and "expected shape (4,)" in exc.value.detail
    with pytest.raises(PoseError, match="accelerations"):
        inverse_dynamics(robot, pose, zero, [0, "a", 0, 0])
    redundant = dataclasses.replace(
        robot,
        base_angles=(0.0, 1.2, 2.4, 3.6, 4.8),
        platform_offsets=(0.26, -0.26, 0.26, -0.26, 0.26),
        actuator_error=robot.actuator_error[0],
    )
    with pytest.raises(ParameterError) as exc:
        inverse_dynamics(redundant, [0, 0, 900, 0], [0] * 4, [0] * 4)
    assert exc.value.parameter == "robot" and exc.value.detail == (
        "a redundant robot (5 actuators for 4 platform coordinates) has no unique torques: its actuators can load "
        "each other; the dynamics take one actuator per coordinate"
    )


def test_out_of_reach_and_singular_are_nan_and_theta_is_the_iks():
    robot = Robot.paper()
    poses = [[0, 0, 5000, 0], [30, -20, 900, 0.2]]
    got = inverse_dynamics(robot, poses, [[0] * 4, [300, 0, 0, 1]], [[0] * 4, [0, 2000, 0, 0]])
    assert np.isnan(got.tau[0]).all() and np.isfinite(got.tau[1]).all()
    assert np.allclose(got.theta[1], robot.ik(poses[1]), rtol=0, atol=1e-13)
    # no platform offsets: the rotation is singular at every pose (K loses rank), no unique torques
    flat = dataclasses.replace(robot, platform_offsets=(0.0,) * 4)
    assert np.isnan(inverse_dynamics(flat, [0, 0, 900, 0], [0] * 4, [0] * 4).tau).all()


@pytest.mark.parametrize("length_factor", [1.0, 3.0, 0.2])
def test_singular_where_the_indices_say_it_even_at_their_threshold(length_factor):
    # a real K with its rotation column scaled by t: the indices' verdict (indices_of_K, on K per mm) flips at
    # some t*, found by bisection; the torques exist exactly where the indices find K regular, either side of
    # t*, with a characteristic length L other than the platform's radius too (the indices' test takes both)
    from workspace.robots.dynamics import _solve_transposed
    from workspace.robots.indices import indices_of_K

    paper = Robot.paper()
    robot = dataclasses.replace(paper, characteristic_length=length_factor * paper.platform_radius)
    K_mm = robot.indices([40.0, -30.0, 880.0, 0.4])["K"]
    to_mm = np.array([1e-3, 1e-3, 1e-3, 1.0])  # K in SI has its position columns per metre

    def scaled(t):
        return K_mm * np.array([1.0, 1.0, 1.0, t])

    def singular(t):
        return bool(indices_of_K(robot, scaled(t))["parallel_singular"])

    lo, hi = 0.0, 1.0
    assert singular(lo) and not singular(hi)
    while hi - lo > 1e-9 * hi:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if singular(mid) else (lo, mid)
    ts = [0.0, lo * (1 - 1e-6), lo, hi, hi * (1 + 1e-6), 1.0]
    K_si = np.stack([scaled(t) / to_mm for t in ts])
    f = np.tile([3.0, -2.0, 40.0, 0.5], (len(ts), 1))
    tau = _solve_transposed(robot, K_si, f, to_mm)
    expected = [singular(t) for t in ts]
    assert expected == [True, True, True, False, False, False]
    assert np.isnan(tau).all(axis=-1).tolist() == expected
    # and where K is well conditioned, K^T tau = f (near t* it holds only to K's condition number)
    np.testing.assert_allclose(K_si[-1].T @ tau[-1], f[-1], rtol=1e-12)


@pytest.mark.parametrize("name", ["paper", "delta3"])
def test_a_batch_of_poses_is_each_pose_on_its_own(name, rng):
    """Arrays of poses (N, n) and (2, 3, n) give, pose by pose, what each pose alone gives (a delta3's three
    coordinates are completed to four for the model, along the last axis)."""
    robot = _heavy(Robot.paper() if name == "paper" else Robot.delta3())
    n = len(robot.dofs)
    centre = np.array([0.0, 0.0, 900.0, 0.0] if n == 4 else [0.0, 0.0, 1150.0])
    spread = np.array([120.0, 120.0, 60.0, 0.4] if n == 4 else [150.0, 150.0, 80.0])
    X = centre + spread * rng.uniform(-1, 1, (6, n))
    V = rng.uniform(-1, 1, (6, n)) * np.array([1500, 1500, 1500, 3][:n])
    A = rng.uniform(-1, 1, (6, n)) * np.array([20000, 20000, 20000, 40][:n])
    got = inverse_dynamics(robot, X, V, A, payload_kg=0.4)
    assert got.tau.shape == (6, robot.m) and np.isfinite(got.tau).all()
    for k in range(6):
        one = inverse_dynamics(robot, X[k], V[k], A[k], payload_kg=0.4)
        np.testing.assert_allclose(got.tau[k], one.tau, rtol=1e-12, atol=1e-12)
    square = inverse_dynamics(robot, X.reshape(2, 3, n), V.reshape(2, 3, n), A.reshape(2, 3, n), payload_kg=0.4)
    np.testing.assert_allclose(square.tau.reshape(6, robot.m), got.tau, rtol=1e-12, atol=1e-12)


def test_the_torques_exist_exactly_where_the_indices_find_K_regular():
    """Platform offsets t d shrink the hold on the rotation (t = 0: K loses rank); at the t* where the indices'
    verdict flips (bisection on robot.indices), the torques are NaN exactly where the indices say singular, a
    millionth either side: K's units in the dynamics' own test are the indices' (mm for positions, rad)."""
    paper = Robot.paper()
    pose = [0.0, 0.0, 900.0, 0.0]  # on the axis no offsets leave the rotation no hold

    def robot(t):
        return dataclasses.replace(paper, platform_offsets=tuple(t * d for d in paper.platform_offsets))

    def singular(t):
        return bool(robot(t).indices(pose)["parallel_singular"])

    lo, hi = 0.0, 1.0
    assert singular(lo) and not singular(hi)
    while hi - lo > 1e-9 * hi:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if singular(mid) else (lo, mid)
    zero = np.zeros(4)
    for t in (lo * (1 - 1e-6), lo, hi, hi * (1 + 1e-6)):
        tau = inverse_dynamics(robot(t), pose, zero, zero, payload_kg=0.5).tau
        assert np.isnan(tau).all() == singular(t), t
    assert singular(lo) and not singular(hi)


def test_the_path_forms_payload_is_none_unless_given(rng):
    robot = Robot.paper()
    X = np.array([[20.0, 30.0, 900.0, 0.2]])
    X_s, X_ss = rng.normal(size=X.shape), rng.normal(size=X.shape) * 0.01
    bare = path_torques(robot, X, X_s, X_ss)
    np.testing.assert_allclose(bare.c, inverse_dynamics(robot, X, 0 * X, 0 * X).tau, rtol=1e-12)  # at rest: c
    assert np.abs(path_torques(robot, X, X_s, X_ss, payload_kg=1.0).c - bare.c).max() > 1e-3
