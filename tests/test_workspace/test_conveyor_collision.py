"""The conveyor against the robot's bodies (workspace.filters.collision.conveyor_collision), body by body against
python-fcl: the upper arms, the forearms (a rod, or a parallelogram's two), the platform disc and the tool, on an
off-centre belt raised so that each body is, in some configurations, the only one inside it."""

import dataclasses

import fcl
import numpy as np
import pytest
from fcl_bodies import capsule, conveyor_box, forearm_segments

from workspace import Robot
from workspace.filters.collision import conveyor_collision
from workspace.robots.geometry import chain_axes
from workspace.robots.robot import Conveyor

BELT = Conveyor(y_center=60.0, half_width=150.0, top_z=350.0)


def _bodies_inside(robot, P, A, B, C) -> dict:
    """Which kinds of body enter the belt, each by fcl: {"arm", "forearm", "disc", "tool"} -> bool."""
    bod, box = robot.bodies, conveyor_box(robot.conveyor)

    def inside(body) -> bool:
        return fcl.distance(body, box, fcl.DistanceRequest(), fcl.DistanceResult()) < 0

    tip = P + np.array([0.0, 0.0, bod.tool_length - bod.tool_radius])
    disc = fcl.CollisionObject(fcl.Cylinder(bod.platform_disc_radius, bod.platform_thickness), fcl.Transform(P))
    return {
        "arm": any(inside(capsule(A[i], B[i], bod.arm_radius)) for i in range(robot.m)),
        "forearm": any(
            inside(capsule(p, q, bod.forearm_radius))
            for i in range(robot.m)
            for p, q in forearm_segments(robot, i, B[i], C[i])
        ),
        "disc": inside(disc),
        "tool": inside(capsule(P, tip, bod.tool_radius)),
    }


def _configurations(robot, rng, n):
    """Platform points, elbows and forearm ends of n made-up configurations (the test is of the bodies alone, not
    of closed chains), spread about the raised belt's top and its sides."""
    _, _, A = chain_axes(robot)
    up = rng.normal(size=(n, robot.m, 3))
    up[..., 2] = np.abs(up[..., 2])  # the arms reach down towards the belt
    k = n // 5
    up[-k:, :, 2] *= 0.1  # or stay high, with the platform's disc beside the belt's side, below its top
    B = A + robot.upper_arm * up / np.linalg.norm(up, axis=-1, keepdims=True)
    P = np.column_stack([rng.uniform(-300, 300, n), rng.uniform(-300, 400, n), rng.uniform(150, 400, n)])
    C = P[:, None, :] + rng.normal(scale=60.0, size=(n, robot.m, 3))
    C[::2, :, 2] = P[::2, None, 2] - np.abs(C[::2, :, 2] - P[::2, None, 2])  # half of them with forearms above P
    side = robot.conveyor.y_center + robot.conveyor.half_width + robot.bodies.platform_disc_radius
    P[-k:, 1] = side + rng.uniform(-100, 10, k)
    P[-k:, 2] = robot.conveyor.top_z + rng.uniform(-30, 30, k)
    C[-k:] = P[-k:, None, :] - np.abs(rng.normal(scale=60.0, size=(k, robot.m, 3)))
    return P, B, C


@pytest.mark.parametrize("name", ["paper", "delta3"])
def test_each_body_enters_the_belt_as_fcl_says(name, rng):
    base = Robot.paper() if name == "paper" else Robot.delta3()
    robot = dataclasses.replace(base, conveyor=BELT)
    _, _, A = chain_axes(robot)
    P, B, C = _configurations(robot, rng, 1500)
    alpha = rng.uniform(-1.0, 1.0, len(P))
    poses = np.column_stack([P, alpha]) if robot.turns else P
    got = conveyor_collision(robot, poses, B, C)
    kinds = [_bodies_inside(robot, P[t], A, B[t], C[t]) for t in range(len(P))]
    np.testing.assert_array_equal(got, [any(k.values()) for k in kinds])
    for body in ("arm", "forearm", "disc", "tool"):  # each body alone inside the belt in some configurations
        alone = sum(k[body] and sum(k.values()) == 1 for k in kinds)
        assert alone >= 10, (body, alone)
    assert 0.2 < got.mean() < 0.8
    # a batch of batches: the verdicts keep the poses' shape
    np.testing.assert_array_equal(
        conveyor_collision(
            robot, poses.reshape(50, 30, -1), B.reshape(50, 30, robot.m, 3), C.reshape(50, 30, robot.m, 3)
        ),
        got.reshape(50, 30),
    )


def test_touching_the_belt_is_not_entering_it():
    """Each body exactly at the belt's face is outside; a micrometre further in, inside (the compiled kernels'
    strict reading, docs/model.md filter 4)."""
    robot = dataclasses.replace(Robot.paper(), conveyor=BELT)
    bod, top = robot.bodies, BELT.top_z
    _, _, A = chain_axes(robot)
    high = np.array([0.0, BELT.y_center, 100.0])
    B_far = A + np.array([0.0, 0.0, 50.0])  # arms and forearms well above the belt
    C_far = np.broadcast_to(high, A.shape)

    def verdict(P, B=B_far, C=C_far):
        return bool(conveyor_collision(robot, np.append(P, 0.0), B, C))

    assert not verdict(high)
    # the tool's lowest point on the belt's top, then 1e-3 mm into it
    tool = np.array([0.0, BELT.y_center, top - bod.tool_length])
    assert not verdict(tool) and verdict(tool + [0.0, 0.0, 1e-3])
    # the disc's rim against the belt's side, below its top
    side = BELT.y_center + BELT.half_width + bod.platform_disc_radius
    disc = np.array([0.0, side, top + 10.0])
    assert not verdict(disc) and verdict(disc - [0.0, 1e-3, 0.0])
    # a forearm's lower end at its radius above the top
    low_end = np.broadcast_to([0.0, BELT.y_center, top - bod.forearm_radius], A.shape)
    assert not verdict(high, B_far, low_end) and verdict(high, B_far, low_end + [0, 0, 1e-3])
    # an upper arm reaching down to its radius above the top
    reach = A + np.array([0.0, 0.0, top - bod.arm_radius])
    reach[:, 1] = BELT.y_center
    assert not verdict(high, reach, C_far) and verdict(high, reach + [0, 0, 1e-3], C_far)


def test_the_disc_s_face_on_the_belt_is_not_in_it():
    """The platform disc's lower face exactly on the belt's top, then a micrometre into it (a short tool, so
    that the disc is the lowest body)."""
    bodies = dataclasses.replace(Robot.paper().bodies, platform_thickness=60.0, tool_radius=10.0, tool_length=10.0)
    robot = dataclasses.replace(Robot.paper(), conveyor=BELT, bodies=bodies)
    _, _, A = chain_axes(robot)
    B = A + np.array([0.0, 0.0, 50.0])
    P = np.array([0.0, BELT.y_center, BELT.top_z - 30.0, 0.0])
    C = np.broadcast_to(P[:3], A.shape)
    assert not conveyor_collision(robot, P, B, C)
    assert conveyor_collision(robot, P + [0.0, 0.0, 1e-3, 0.0], B, C + [0.0, 0.0, 1e-3])


@pytest.mark.parametrize("batch", [(5,), (2, 3)])
def test_no_belt_no_collision(batch):
    robot = dataclasses.replace(Robot.paper(), conveyor=Conveyor(enabled=False))
    B = np.full((*batch, robot.m, 3), 2000.0)  # deep inside where the belt would be
    got = conveyor_collision(robot, np.full((*batch, 4), 2000.0), B, B)
    assert got.shape == batch and got.dtype == bool and not got.any()


def test_a_parallelogram_s_rods_lie_half_its_width_either_side():
    """forearm_rods: B C itself without a width; with one, the rods B C moved by +-width/2 along each chain's
    actuated axis w_i = (-sin phi_i, cos phi_i, 0) (docs/model.md 17), here 2 mm wide."""
    from workspace.filters.collision import forearm_rods

    robot = dataclasses.replace(Robot.delta3(), forearm_width=2.0)
    rng = np.random.default_rng(3)
    B, C = rng.normal(size=(2, 5, robot.m, 3))
    w = np.column_stack([-np.sin(robot.base_angles), np.cos(robot.base_angles), np.zeros(robot.m)])
    rods = forearm_rods(robot, B, C)
    assert len(rods) == 2
    for (p, q), side in zip(rods, (1.0, -1.0)):
        np.testing.assert_allclose(p, B + side * w, atol=1e-15)
        np.testing.assert_allclose(q, C + side * w, atol=1e-15)
    B4, C4 = rng.normal(size=(2, 5, 4, 3))
    [(p, q)] = forearm_rods(Robot.paper(), B4, C4)  # the 4-RUU's forearm: one rod
    assert p is B4 and q is C4
