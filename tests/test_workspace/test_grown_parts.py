"""workspace.design.grown's parts by hand: the box any chain could reach, the grade of an inaccurate design (decades
of its least error over the bound, in [0, 1]) and the shortfall of a design whose cylinders are too small (the mean
of the relative shortfalls of the widest tall-enough and the tallest wide-enough cylinder), each from the formula
of docs/model.md 15 worked out here."""

import math
from types import SimpleNamespace

import pytest

from workspace import Robot
from workspace.design.cylinders import Candidate
from workspace.design.grown import _grade, _short, box


def test_the_box_is_every_point_a_chain_could_reach():
    robot = Robot.paper()
    big = robot.base_radius + robot.upper_arm + robot.forearm + robot.platform_radius
    grid = box(robot, 40.0, [0.0, 0.5])
    assert grid.x.min() >= -big and grid.x.max() <= big and big - grid.x.max() < 40.0
    assert grid.y.min() >= -big and grid.y.max() <= big and big - grid.y.max() < 40.0
    assert grid.z.min() == 40.0 and grid.z.max() <= robot.upper_arm + robot.forearm
    assert robot.upper_arm + robot.forearm - grid.z.max() < 40.0
    assert grid.alpha.tolist() == [0.0, 0.5] and grid.step == 40.0
    # arms shorter than a step: one layer, at the step
    tiny = box(robot, 2000.0, [0.0])
    assert tiny.z.tolist() == [2000.0]


@pytest.mark.parametrize(
    "least, bound, grade",
    [
        (0.5, 0.5, 0.0),  # at the bound: no decade over it
        (0.2, 0.5, 0.0),  # under it (then the point failed otherwise): clipped to 0
        (5.0, 0.5, 1.0),  # a decade over
        (500.0, 0.5, 1.0),  # three: clipped to 1
        (0.5 * math.sqrt(10.0), 0.5, 0.5),  # half a decade
        (math.inf, 0.5, 0.0),  # no error at all (nothing free)
        (2.0, None, 0.0),  # no bound: nothing to grade against
    ],
)
def test_the_grade_is_the_decades_of_the_least_error_over_the_bound(least, bound, grade):
    assert _grade(least, bound) == pytest.approx(grade, abs=1e-15)
    assert isinstance(_grade(least, bound), float)


def _task(d_min, h_min):
    return SimpleNamespace(min_diameter_mm=d_min, min_height_mm=h_min)


def _c(r2, height_steps):
    return Candidate(top=0, bottom=height_steps, radius2=r2, iy=0, ix=0)


STEP = 10.0  # a cylinder of r2 is 2 sqrt(r2) 10 mm wide; of h steps, 10 h mm tall


def test_a_cylinder_as_large_as_asked_falls_short_by_nothing():
    assert _short([_c(100, 3), _c(400, 10)], STEP, _task(200.0, 100.0)) == 0.0  # r2 400: 400 mm, 100 mm tall


def test_the_shortfall_is_the_mean_of_the_two_relative_shortfalls():
    # asked: 200 mm x 100 mm.  Tall enough (>= 10 steps): r2 25 (100 mm) and r2 64 (160 mm): the widest is 160 mm,
    # 20% short.  Wide enough (>= 200 mm: r2 >= 100): r2 100, 5 steps (50 mm), 50% short.  Mean: 35%.
    cands = [_c(25, 12), _c(64, 10), _c(100, 5), _c(9, 20)]
    assert _short(cands, STEP, _task(200.0, 100.0)) == pytest.approx((0.2 + 0.5) / 2, rel=1e-12)
    # none tall enough and none wide enough: each part whole
    assert _short([_c(4, 1)], STEP, _task(200.0, 100.0)) == pytest.approx(1.0)


def test_with_one_size_asked_the_shortfall_is_that_sizes():
    cands = [_c(25, 12), _c(64, 2)]  # 100 mm and 160 mm wide
    assert _short(cands, STEP, _task(200.0, None)) == pytest.approx(1 - 160.0 / 200.0)
    assert _short(cands, STEP, _task(None, 150.0)) == pytest.approx(1 - 120.0 / 150.0)  # tallest: 12 steps


def test_a_shortfall_is_never_zero_when_nothing_fits():
    # a hair over 200 mm asked, 200 mm had: short by 5e-12 of the size, counted as 1e-9 (never 0, "feasible")
    just = 2 * math.sqrt(100) * STEP * (1 + 1e-11)
    assert _short([_c(100, 10)], STEP, _task(just, None)) == 1e-9
    # with a height asked too, nothing wide enough has any height: that part is whole
    assert _short([_c(100, 10)], STEP, _task(just, 100.0)) == pytest.approx((1e-11 + 1.0) / 2, rel=1e-9)
