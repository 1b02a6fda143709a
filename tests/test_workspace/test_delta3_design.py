"""A delta3's designer answers: its usable set, cylinder and fit check against the closed forms of
``workspace.robots.delta3`` (inverse and forward kinematics, K, the corners of the error box enumerated here),
and a synthesis of its geometry whose designs the check command reproduces."""

import itertools

import numpy as np
import pytest
from helpers import cylinder_points as grid_points

from workspace import Robot
from workspace.design.fit import fit_cylinder
from workspace.design.task_cylinder import TaskCylinder, cylinder_points
from workspace.design.usable import usable_cylinder
from workspace.errors import ParameterError, TaskFileError
from workspace.filters.classify import classify
from workspace.robots import delta3
from workspace.runs.grid import Grid

STEP = 80.0
BOUND_MM = 0.06


def _geometry(robot):
    return delta3.Delta3Geometry(
        robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm, robot.base_angles
    )


def errors_by_closed_forms(robot, pts):
    """The worst position error [mm] at each point (n, 3): the larger of the first order (the eight corners of
    the actuator-error box through J = K^-1, enumerated) and the closed-form forward kinematics at those corners;
    inf where a corner has no pose in the working assembly, NaN off the reachable, regular points."""
    g = _geometry(robot)
    e = np.asarray(robot.actuator_error)
    K = delta3.inverse_jacobian(g, pts)
    ok = ~np.isnan(K).any(axis=(-2, -1))
    J = np.linalg.inv(np.where(ok[:, None, None], K, np.eye(3)))
    first = np.max([np.linalg.norm(J @ (e * np.array(s)), axis=-1) for s in itertools.product((-1, 1), repeat=3)], 0)
    exact = delta3.corner_errors(g, pts, e)
    err = np.where(exact.solved, np.maximum(first, exact.position_error_mm), np.inf)
    return np.where(ok, err, np.nan)


def usable_by_closed_forms(robot, pts, bound):
    """docs/model.md 13 for a platform that does not turn: collision-free, regular, within the bound."""
    masks = classify(robot, np.column_stack([pts, np.zeros(len(pts))]))
    err = errors_by_closed_forms(robot, pts)
    with np.errstate(invalid="ignore"):
        within = np.ones(len(pts), dtype=bool) if bound is None else err <= bound
    return masks["collision_free"] & ~np.isnan(err) & within, err  # NaN: out of reach or singular


@pytest.fixture(scope="module")
def answer():
    return usable_cylinder(Robot.delta3(), alpha_deg=(0,), step=STEP, max_position_error_mm=BOUND_MM, workers=1)


def test_the_usable_cylinder_of_a_delta3_against_the_closed_forms(answer):
    robot, cyl = Robot.delta3(), answer
    assert cyl.found and cyl.alpha_deg == (0.0,) and cyl.alpha_verified_step_deg is None
    # every point of the grid, usable or not by the closed forms: the same count as the answer's set
    g = Grid.from_bounds(STEP, *_bounds(robot))
    Z, Y, X = np.meshgrid(g.z, g.y, g.x, indexing="ij")
    ok, err = usable_by_closed_forms(robot, np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]), BOUND_MM)
    assert cyl.usable_points == int(ok.sum()) > 100
    # the cylinder: all of its points usable, its worst error theirs; one step wider or taller is not usable
    pts = grid_points(cyl, robot)
    inside, inside_err = usable_by_closed_forms(robot, pts, BOUND_MM)
    assert inside.all()
    # the sweep keeps its errors in float32, as its datasets do: equal to that rounding
    assert cyl.worst_position_error_mm == pytest.approx(float(inside_err.max()), rel=1e-6)
    for grow in (dict(grow_r=STEP), dict(grow_h=STEP)):
        bigger = grid_points(cyl, robot, **grow)
        on_grid = (bigger[:, 2] <= g.z[-1]) & (np.abs(bigger[:, :2]) <= [g.x[-1], g.y[-1]]).all(axis=1)
        assert not (on_grid.all() and usable_by_closed_forms(robot, bigger, BOUND_MM)[0].all())


def _bounds(robot):
    from workspace.runs.grid import default_bounds

    return (*default_bounds(robot, [0.0]), [0.0])


def test_a_delta3_has_one_rotation_and_no_orientation_bound():
    robot = Robot.delta3()
    with pytest.raises(ParameterError, match="`alpha_deg`: a delta3 platform does not turn"):
        usable_cylinder(robot, alpha_deg=(0, 30), step=STEP)
    with pytest.raises(ParameterError, match="`max_orientation_error_deg`: a delta3 platform does not turn"):
        usable_cylinder(robot, alpha_deg=(0,), step=STEP, max_orientation_error_deg=0.1)
    cyl = TaskCylinder(800.0, 160.0, None, None, "belt")
    with pytest.raises(ParameterError, match="`alpha_deg`: a delta3 platform does not turn"):
        fit_cylinder(robot, cyl, (0, 45), step=STEP)


@pytest.mark.parametrize("bound, fits", [(0.2, True), (0.045, False)])
def test_the_fit_of_a_task_cylinder_on_a_delta3(bound, fits):
    robot = Robot.delta3()
    task = TaskCylinder(800.0, 160.0, None, None, "belt")
    fit = fit_cylinder(robot, task, (0,), step=STEP, max_position_error_mm=bound)
    placed = task.placed(robot)
    pts = cylinder_points(placed, 800.0, STEP)
    ok, err = usable_by_closed_forms(robot, pts, bound)
    assert fit.fits is fits and fit.fits == bool(ok.all()) and fit.points == len(pts)
    assert fit.worst_position_error_mm == pytest.approx(float(err.max()), rel=1e-9)
    assert fit.margin_mm == pytest.approx(bound - float(err.max()), rel=1e-9)
    assert fit.z_bottom_mm == robot.conveyor.top_z - robot.bodies.tool_length  # on the belt: the pick height
    doc = fit.to_dict()
    assert not [k for k in doc if "orientation" in k or k.startswith("alpha")]
    if not fits:  # the limiting pose is named without a rotation, and it is where the error is largest
        assert fit.limiting.startswith("accuracy at (") and " deg" not in fit.limiting
        assert fit.failures == {"accuracy": int((err > bound).sum())}
    else:
        k = int(np.argmax(err))
        x, y, z = pts[k]
        assert (
            fit.limiting == f"accuracy: position error {err[k]:.3g} of {bound:g} mm at ({x:.0f}, {y:.0f}, {z:.0f} mm)"
        )


# -- the synthesis of a delta3 ------------------------------------------------------------------------------
TASK = """
robot = "delta3"

[vary]
base_radius_mm = [120.0, 220.0]
upper_arm_mm = [350.0, 600.0]
forearm_mm = [900.0, 1300.0]
forearm_width_mm = [60.0, 140.0]

[task]
max_position_error_mm = 0.1
step_mm = 100.0
cylinder = { diameter_mm = 800.0, height_mm = 200.0, anchor = "belt" }

[objectives]
minimize = ["task_position_error_mm", "footprint_mm"]

[search]
population = 4
generations = 1
"""


def _task(text):
    import tomllib

    from workspace.design.task_file import parse_task

    return parse_task(tomllib.loads(text))


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("forearm_width_mm = [60.0, 140.0]", "platform_offset_deg = [0.0, 20.0]",
         "`vary.platform_offset_deg`: expected a variable of a delta3 robot"),
        ("step_mm = 100.0", "step_mm = 100.0\nalpha_deg = [0.0, 30.0]", "`task.alpha_deg`: expected [0] or nothing"),
        ("step_mm = 100.0", "step_mm = 100.0\nmax_orientation_error_deg = 0.1", "`task.max_orientation_error_deg`"),
        ('"footprint_mm"]', '"task_orientation_error_deg"]', "`objectives.minimize`: expected an objective of a "
         "platform that turns"),
        ('robot = "delta3"', 'robot = "paper"', "`vary.forearm_width_mm`: expected a variable of a 4ruu-3t1r robot"),
        ('robot = "delta3"', 'robot = "delta4"', '`robot`: expected "paper", "delta3" or the path of a robot file'),
        ('"footprint_mm"]', '"worst_orientation_error_deg"]', "did you mean 'worst_position_error_mm'"),
    ],
)  # fmt: skip
def test_a_delta3_task_names_its_own_variables(old, new, words):
    assert old in TASK
    with pytest.raises(TaskFileError, match=words.replace("[", r"\[").replace("]", r"\]")):
        _task(TASK.replace(old, new))


def test_an_empty_vary_of_a_delta3_lists_its_own_variables():
    text = TASK.split("[vary]")[0] + "[vary]\n\n[task]" + TASK.split("[task]")[1]
    with pytest.raises(TaskFileError, match="one of .*forearm_width_mm") as err:
        _task(text)
    assert "platform_offset_deg" not in str(err.value)


def test_a_delta3_task_has_one_rotation_and_no_rotation_values():
    task = _task(TASK)
    assert task.alpha_deg == (0.0,) and not task.turns
    assert "task_orientation_error_deg" not in task.reported()
    assert not [k for k in task.to_dict() if "alpha" in k or "orientation" in k]  # summary.json's task
    assert _task(TASK.replace("step_mm = 100.0", "step_mm = 100.0\nalpha_deg = [0]")).alpha_deg == (0.0,)
    text = TASK.replace('robot = "delta3"', 'robot = "paper"').replace("forearm_width_mm", "platform_offset_deg")
    paper = _task(
        text.replace("[60.0, 140.0]", "[0.0, 20.0]").replace("step_mm = 100.0", "step_mm = 100.0\nalpha_deg = [0.0]")
    )
    assert paper.turns and "task_orientation_error_deg" in paper.reported()


def test_a_delta3_synthesis_whose_designs_the_check_reproduces():
    from workspace.design.candidate import evaluate_design, robot_document
    from workspace.design.synthesis import Runner, search

    task = _task(TASK)
    result = search(task, 3, Runner(task, workers=1))
    feasible = [ev for _, ev in result.history if ev.feasible]
    assert feasible
    for ev in feasible[:2]:
        robot = Robot.from_dict(robot_document(task, ev.design))
        assert robot.architecture == "delta3" and robot.forearm_width == pytest.approx(ev.design[3])
        assert "task_orientation_error_deg" not in ev.values
        fit = fit_cylinder(robot, task.cylinder, (0,), step=task.step_mm, max_position_error_mm=0.1)
        assert fit.fits and fit.worst_position_error_mm == ev.values["task_position_error_mm"]
        # and by the closed forms, independently of the pipeline
        pts = cylinder_points(task.cylinder.placed(robot), 800.0, task.step_mm)
        assert ev.values["task_position_error_mm"] == pytest.approx(
            float(errors_by_closed_forms(robot, pts).max()), rel=1e-9
        )
        assert evaluate_design(task, ev.design, task.step_mm).values == ev.values  # a pure function
