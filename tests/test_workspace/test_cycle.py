"""The standard cycle's time (docs/model.md, section 19): its path, its bounds held between toppra's grid points,
its torques those of the inverse dynamics, and the laws a time-optimal motion obeys (never faster than the speed
bounds allow, that time approached as the torques grow, slower with a payload, the same back as there)."""

import dataclasses

import numpy as np
import pytest

from workspace import Robot
from workspace.errors import ParameterError
from workspace.motion.cycle import CycleError, time_leg
from workspace.motion.path import GatePath
from workspace.motion.pick_place import standard_cycle
from workspace.robots.drives import Drives
from workspace.robots.dynamics import inverse_dynamics
from workspace.units import from_degrees


@pytest.fixture(scope="module")
def paper_cycle():
    return standard_cycle(Robot.paper())


def test_the_gate_path():
    """Up 25 mm, 305 mm along x, down 25 mm; unit tangent; X_s and X_ss the derivatives of X (central
    differences); alpha linear in s; the way back the same points in reverse."""
    p = GatePath(start=(-152.5, 10.0, 930.0), blend=10.0, alpha=(-0.5, 0.7))
    assert p.length == pytest.approx(2 * 15 + 285 + np.pi * 10)
    s = np.linspace(0, p.length, 2001)
    X, X_s, X_ss = p.at(s)
    assert np.allclose(X[0], [-152.5, 10, 930, -0.5]) and np.allclose(X[-1], [152.5, 10, 930, 0.7])
    assert X[:, 2].min() == pytest.approx(905.0) and np.allclose(X[:, 1], 10.0)
    assert np.allclose(np.linalg.norm(X_s[:, :3], axis=1), 1.0)
    h = 1e-4
    inner = s[(s > 1) & (s < p.length - 1)]
    inner = inner[np.min(np.abs(inner[:, None] - p.corners()[None]), axis=1) > 1e-2]
    Xp, Xm = p.at(inner + h)[0], p.at(inner - h)[0]
    assert np.allclose((Xp - Xm) / (2 * h), p.at(inner)[1], atol=1e-6)
    Sp, Sm = p.at(inner + h)[1], p.at(inner - h)[1]
    assert np.allclose((Sp - Sm) / (2 * h), p.at(inner)[2], atol=1e-5)
    back = dataclasses.replace(p, backwards=True)
    assert np.allclose(back.at(s)[0], X[::-1]) and np.allclose(back.at(s)[1], -X_s[::-1])
    with pytest.raises(ParameterError, match="blend"):
        GatePath(start=(0, 0, 900), blend=30.0)


def _speed_only(robot, path, n=4001):
    """The least time of the way under the joint speed bounds alone: the integral of max_i |dtheta_i/ds| / omega_i,
    dtheta/ds by central differences of the inverse kinematics."""
    s = np.linspace(0, path.length, n)
    cols = len(robot.dofs)
    h = 1e-4
    th_s = (robot.ik(path.at(s + h)[0][:, :cols]) - robot.ik(path.at(s - h)[0][:, :cols])) / (2 * h)
    rate = np.max(np.abs(th_s) / np.asarray(robot.drives.max_speed), axis=1)  # s/mm
    return float(np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(s)))


def _way(robot, cyc, backwards=False):
    half = float(from_degrees(cyc.turn_deg / 2))
    return GatePath(start=cyc.pick_mm, blend=cyc.blend_mm, alpha=(-half, half), backwards=backwards)


def test_never_faster_than_the_speed_bounds_and_near_them_with_huge_torques(paper_cycle):
    robot = Robot.paper()
    bound = _speed_only(robot, _way(robot, paper_cycle)) + _speed_only(robot, _way(robot, paper_cycle, True))
    assert paper_cycle.speed_only_s == pytest.approx(bound, rel=1e-3)
    assert paper_cycle.cycle_time_s >= bound * (1 - 1e-3)
    assert paper_cycle.cycle_time_s > 1.05 * bound  # the torques bind at 150 N m: the bound is not the answer
    strong = dataclasses.replace(robot, drives=Drives(max_torque=1e5))
    fast = standard_cycle(strong)
    assert bound * (1 - 1e-3) <= fast.cycle_time_s <= bound * 1.02
    assert fast.limiting.limit == "speed"


def test_slower_with_a_payload_and_with_a_dwell():
    robot = Robot.paper()
    times = [standard_cycle(robot, payload_kg=p).cycle_time_s for p in (0.0, 1.0, 3.0)]
    assert times[0] < times[1] < times[2]
    dwell = standard_cycle(robot, dwell_s=0.1).cycle_time_s
    assert dwell == pytest.approx(standard_cycle(robot).cycle_time_s + 0.2, rel=1e-12)


def test_the_way_back_takes_the_way_theres_time(paper_cycle):
    """The torques are even in the velocity: the way back is the way there's motion reversed in time, and toppra
    run on the way back itself finds the same time (to 1e-3: its grid is refined where each run needs it)."""
    robot = Robot.paper()
    there, back = paper_cycle.ways
    own = time_leg(robot, _way(robot, paper_cycle, backwards=True), 0.1)
    assert own.time_s == pytest.approx(there.time_s, rel=1e-3)  # each within REFINE_ABOVE of the optimum
    back_path = _way(robot, paper_cycle, backwards=True)
    assert back.time_s == there.time_s and np.allclose(back.X, back_path.at(back.s_mm)[0], atol=1e-9)
    assert back.X[0][0] == there.X[-1][0] and np.all(np.diff(back.t) >= 0)


def test_the_bounds_hold_and_the_torques_are_the_inverse_dynamics(paper_cycle):
    """At every checked point of both ways: |thetadot| and |tau| within their bounds; the torques those of the
    inverse dynamics at the motion's own velocity and acceleration (sddot from sdot^2's slope in s, constant on
    each step), and thetadot the inverse kinematics' rate along the path times sdot."""
    robot = Robot.paper()
    omega, tmax = np.asarray(robot.drives.max_speed), np.asarray(robot.drives.max_torque)
    for leg, back in zip(paper_cycle.ways, (False, True)):
        assert (np.abs(leg.theta_dot) <= omega * (1 + 1e-9)).all() and (np.abs(leg.tau) <= tmax * (1 + 1e-9)).all()
        path = _way(robot, paper_cycle, back)
        ds = np.diff(leg.s_mm)
        k = np.flatnonzero(ds > 1e-9)[1:-1:7]  # points with a next point on their own step
        sdd = (leg.sdot[k + 1] ** 2 - leg.sdot[k] ** 2) / (2 * ds[k])
        X, X_s, X_ss = path.at(leg.s_mm[k])
        sd = leg.sdot[k][:, None]
        tau = inverse_dynamics(robot, X, X_s * sd, X_s * sdd[:, None] + X_ss * sd**2, payload_kg=0.1).tau
        assert np.allclose(tau, leg.tau[k], rtol=0, atol=1e-6 * tmax.max())
        # thetadot = dtheta/ds sdot, dtheta/ds by central differences of the inverse kinematics along the path
        h = 1e-4
        th_s = (robot.ik(path.at(leg.s_mm[k] + h)[0]) - robot.ik(path.at(leg.s_mm[k] - h)[0])) / (2 * h)
        assert np.allclose(th_s * sd, leg.theta_dot[k], rtol=0, atol=1e-6 * omega.max())
        # and the clock: each interval at constant sddot takes ds / (the mean of its end speeds)
        q = np.flatnonzero(ds > 1e-9)[1:]
        dt = 2 * ds[q] / (leg.sdot[q] + leg.sdot[q + 1])
        assert np.allclose(np.diff(leg.t)[q], dt, rtol=1e-9)


def test_time_optimal_motions_run_at_a_bound(paper_cycle):
    """Bang-bang: nearly all the time some joint is at (95% of) its speed or torque bound; not quite all, since
    the path's curvature jumps at the blends' ends and the torques with it, and each of toppra's steps keeps one
    acceleration.  The binding list's shares cover most of it."""
    for leg in paper_cycle.ways:
        use = np.maximum(leg.speed_use.max(axis=1), leg.torque_use.max(axis=1))
        dt = np.diff(leg.t)
        assert dt[0.5 * (use[1:] + use[:-1]) >= 0.95].sum() >= 0.95 * leg.time_s
    assert sum(b.share_of_time for b in paper_cycle.binding) >= 0.85
    assert paper_cycle.limiting.share_of_time == max(b.share_of_time for b in paper_cycle.binding)
    assert np.all(paper_cycle.peak_torque_Nm <= paper_cycle.max_torque_Nm * (1 + 1e-9))


def test_a_delta3_cycle_does_not_turn():
    robot = Robot.delta3()
    cyc = standard_cycle(robot)
    assert cyc.turn_deg == 0 and cyc.ways[0].X.shape[1] == 3
    assert 0.1 < cyc.cycle_time_s < 2.0
    with pytest.raises(ParameterError, match="turn_deg"):
        standard_cycle(robot, turn_deg=90)


def test_where_no_cycle_exists_says_why():
    robot = Robot.paper()
    with pytest.raises(CycleError, match="`path`.*out of reach"):
        standard_cycle(robot, at=(2000.0, 0.0))
    with pytest.raises(CycleError, match="conveyor"):
        standard_cycle(robot, height=960.0)  # the tool 30 mm into the belt
    weak = dataclasses.replace(robot, drives=Drives(max_torque=5.0))
    with pytest.raises(CycleError, match="path.*cannot hold.*joint"):
        standard_cycle(weak, payload_kg=20.0)
    bad = [
        (dict(payload_kg=-1), "payload_kg"), (dict(dwell_s=-1), "dwell_s"), (dict(at=(1,)), "at"),
        (dict(height=-5), "height"), (dict(turn_deg=400), "turn_deg"), (dict(blend_mm=0), "blend"),
    ]  # fmt: skip
    for kw, name in bad:
        with pytest.raises(ParameterError, match=name):
            standard_cycle(robot, **kw)


def test_the_map_over_the_belt_is_each_positions_cycle():
    """The map through the executor (two processes) holds each position's own cycle time, NaN with the reason
    where the way leaves the workspace; one process gives the same map."""
    from workspace.motion.cycle_map import belt_positions, cycle_map

    robot = Robot.paper()
    xs, ys = np.array([-2000.0, 0.0, 60.0]), np.array([-50.0, 40.0])
    two = cycle_map(robot, xs, ys, workers=2)
    one = cycle_map(robot, xs, ys, workers=1)
    assert np.array_equal(two.cycle_time_s, one.cycle_time_s, equal_nan=True)
    assert np.isnan(two.cycle_time_s[:, 0]).all() and all("out of reach" in r for r in two.reason[:, 0])
    for i, y in enumerate(ys):
        for j, x in enumerate(xs[1:], start=1):
            want = standard_cycle(robot, at=(x, y))
            assert two.cycle_time_s[i, j] == pytest.approx(want.cycle_time_s, rel=1e-12)
            assert two.limiting[i, j] == f"joint {want.limiting.joint}'s {want.limiting.limit}"
    bx, by = belt_positions(robot, 4)
    assert len(bx) == len(by) == 4 and by[0] == -250 and by[-1] == 250  # across the 500 mm belt
    reach = robot.ik(np.c_[bx - 152.5, np.zeros(4), np.full(4, 930.0), np.zeros(4)])
    assert np.isfinite(reach).all()  # each way's start within reach at the pick height
    with pytest.raises(ParameterError, match="xs"):
        cycle_map(robot, [np.nan], [0.0])


def test_a_sharper_corner_is_never_faster():
    """The blend's arcs are resolved by toppra's grid (at least ARC_POINTS steps each), so a smaller blend, whose
    corners are sharper, takes longer: the time falls with the blend, and every bound holds on each."""
    robot = Robot.paper()
    times = [standard_cycle(robot, blend_mm=b, turn_deg=0).cycle_time_s for b in (1.0, 3.0, 10.0, 25.0)]
    assert all(a > b for a, b in zip(times, times[1:])), times
    with pytest.raises(ParameterError, match="blend"):
        standard_cycle(robot, blend_mm=0.5)
