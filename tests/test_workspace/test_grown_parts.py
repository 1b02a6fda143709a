"""workspace.design.grown's parts by hand: the box any chain could reach, the grade of an inaccurate design (decades
of its least error over the bound, in [0, 1]) and the shortfall of a design whose cylinders are too small (the mean
of the relative shortfalls of the widest tall-enough and the tallest wide-enough cylinder), each from the formula
of docs/model.md 15 worked out here."""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from helpers import record_run

from workspace import Robot
from workspace.design import grown as grown_module
from workspace.design.cylinders import Candidate
from workspace.design.evaluation import Evaluation
from workspace.design.grown import _grade, _short, box, grown
from workspace.design.seeded import Measured
from workspace.design.usable_set import UsableSet
from workspace.units import from_degrees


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


# --- the paths of grown(): which search answers, and each infeasible verdict's words and violation ---------------


def _design(task, seed):
    from test_seeded import built

    return built(task, tuple(np.random.default_rng(seed).uniform(task.lower, task.upper)))


def _swept(task, robot, x, sizes, step=80.0):
    return grown_module.swept(task, robot, x, step, sizes, box(robot, step, from_degrees(task.alpha_deg)))


def _box_bounds(robot, step=80.0):
    """The bounds ((x0, x1), (y0, y1), (z0, z1)) [mm] of the box a design is swept over."""
    g = box(robot, step, [0.0])
    return (g.x[0], g.x[-1]), (g.y[0], g.y[-1]), (g.z[0], g.z[-1])


def _never_folded(monkeypatch):
    """Make the sweep fail if it folds or verifies the rotations after the first."""

    def never(*args, **kwargs):
        raise AssertionError("folded or verified after the first rotation ruled the design out")

    monkeypatch.setattr(grown_module, "fold_rotations", never)
    monkeypatch.setattr(grown_module, "verify_rotations", never)


def _no_sweep(*args, **kwargs):
    raise AssertionError("the seeded search was sure of its answer: no sweep")


def test_a_sure_search_answers_alone_with_the_sweeps_evaluation(monkeypatch):
    from test_seeded import WHOLE_SET, _task

    task = _task(80.0, (0.0, 45.0), 240.0, 80.0)
    feasible = 0
    for seed in (5, 6, 7):
        x, robot, sizes = _design(task, seed)
        with monkeypatch.context() as m:
            m.setattr(grown_module, "swept", _no_sweep)
            got = grown(task, robot, x, 80.0, sizes)
        full = _swept(task, robot, x, sizes)
        assert (got.design, got.step_mm, got.feasible, got.violation) == (x, 80.0, full.feasible, full.violation)
        assert got.values == full.values
        if full.feasible:
            feasible += 1
            assert (got.reason, got.violation) == ("", 0.0)
            # the values are the cylinder's own, beside the design's sizes
            c = got.cylinder
            assert got.values == sizes | {
                "cylinder_volume_l": c["volume_l"], "diameter_mm": c["diameter_mm"], "height_mm": c["height_mm"],
                "worst_position_error_mm": c["worst_position_error_mm"],
                "mean_position_error_mm": c["mean_position_error_mm"],
            }  # fmt: skip
            assert {k: v for k, v in c.items() if k not in WHOLE_SET} == {
                k: v for k, v in full.cylinder.items() if k not in WHOLE_SET
            }
            # what the search did not look at is not stated
            assert c["whole_set"] is False and c["usable_points"] is None and c["usable_volume_l"] is None
            assert full.cylinder["whole_set"] is True
    assert feasible >= 2


@pytest.mark.parametrize(
    "change",
    [
        {"min_diameter_mm": None},  # no minimum size: no lattice
        {"objectives": (("usable_volume_l", "max"),)},  # the whole set's volume: only the sweep knows it
    ],
)
def test_where_the_search_is_not_sure_the_box_is_swept(change):
    from test_seeded import _task

    task = dataclasses.replace(_task(80.0, (0.0, 45.0), 240.0, 80.0), **change)
    x, robot, sizes = _design(task, 5)
    got = grown(task, robot, x, 80.0, sizes)
    assert got == _swept(task, robot, x, sizes)
    assert got.feasible and got.cylinder["whole_set"] is True and (got.reason, got.violation) == ("", 0.0)
    if "usable_volume_l" in task.reported():  # the whole set's volume, as the cylinder states it
        assert got.values["usable_volume_l"] == got.cylinder["usable_volume_l"] > got.values["cylinder_volume_l"]


def test_a_box_that_stops_short_of_the_belt_has_nothing_to_stand_on_it():
    from test_seeded import _task

    task = _task(80.0, (0.0, 45.0), 160.0, 80.0, anchor="belt")
    x, robot, sizes = _design(task, 5)
    robot_doc = robot.to_dict()
    robot_doc["geometry"]["upper_arm_mm"], robot_doc["geometry"]["forearm_mm"] = 250.0, 600.0  # reach 850 < 930
    short = Robot.from_dict(robot_doc)
    got = grown(task, short, x, 80.0, sizes)
    assert got == _swept(task, short, x, sizes)
    assert (got.design, got.step_mm, got.feasible, got.violation, got.values) == (x, 80.0, False, 2.0, sizes)
    assert got.reason == (  # the box reaches z = a + b = 850 mm, its last layer at 800
        "no usable cylinder: the grid (z 80-800 mm) has no layer within a step above the pick height (930 mm)"
    )
    assert got.cylinder["anchor"] == "belt" and got.cylinder["volume_l"] is None
    assert (got.cylinder["min_diameter_mm"], got.cylinder["min_height_mm"]) == (160.0, 80.0)
    assert got.cylinder["alpha_deg"] == [0.0, 45.0] and got.cylinder["reason"] in got.reason


@pytest.mark.parametrize("anchor, d_min, bound", [("none", 240.0, 0.5), ("belt", 160.0, 0.5), ("none", 240.0, None)])
def test_the_sweep_gives_the_usable_commands_cylinder(anchor, d_min, bound):
    # the sweep of a design against usable's own pipeline on the same box (the search's early stops aside)
    from test_seeded import _task

    from workspace.design.usable import usable_cylinder

    # (no bound: every free point is usable, and the cylinder's errors are checked by forward kinematics after)
    task = dataclasses.replace(_task(80.0, (0.0, 45.0), d_min, 80.0, anchor), max_position_error_mm=bound)
    for seed in (5, 6):
        x, robot, sizes = _design(task, seed)
        got = _swept(task, robot, x, sizes)
        assert (got.design, got.step_mm) == (x, 80.0)
        bounds = _box_bounds(robot)
        cyl = usable_cylinder(robot, (0.0, 45.0), 80.0, bound, bounds=bounds, workers=1, min_diameter_mm=d_min,
                              min_height_mm=80.0, anchor=anchor)  # fmt: skip
        assert got.feasible and cyl.found
        # (usable states the drives' guarantee over its cylinder too, which a search measures only when asked)
        skip = {"front", "worst_capability"}
        assert {k: v for k, v in got.cylinder.items() if k not in skip} == {
            k: v for k, v in cyl.to_dict().items() if k not in skip
        }
        assert got.values["worst_position_error_mm"] == cyl.worst_position_error_mm


def test_a_box_with_no_free_point_reaches_nothing():
    from test_seeded import _task

    from workspace.runs.grid import Grid

    task = _task(80.0, (0.0, 45.0), 240.0, 80.0)
    x, robot, sizes = _design(task, 5)
    far = Grid.from_bounds(80.0, (5000.0, 5160.0), (0.0, 80.0), (80.0, 160.0), from_degrees(task.alpha_deg))
    got = grown_module.swept(task, robot, x, 80.0, sizes, far)  # out of every chain's reach
    assert got == Evaluation(x, 80.0, False, "no collision-free, non-singular point", 4.0, sizes, None)


def test_an_inaccurate_design_is_graded_by_its_least_error_at_the_first_rotation(monkeypatch):
    # the least first-order error over the box's free, regular poses at the first rotation, measured here pose by
    # pose; a bound half a decade under it grades the design 0.5 over VIOLATION_INACCURATE
    from test_seeded import _task

    from workspace.filters.evaluate import evaluate_poses

    task = _task(80.0, (0.0, 45.0), 240.0, 80.0)
    x, robot, sizes = _design(task, 5)
    g = box(robot, 80.0, [0.0])
    res = evaluate_poses(robot, g.poses(g.chunks()[0]), capability=False, nonlinear="none")
    free = res["collision_free"] & ~res["singular"]
    least = float(np.min(res["position_error_mm"][free]))
    for bound, grade in ((least / 10**0.5, 0.5), (least / 1e3, 1.0)):
        t = dataclasses.replace(task, max_position_error_mm=bound)
        got = _swept(t, robot, x, sizes)
        assert (got.design, got.step_mm, got.feasible, got.values) == (x, 80.0, False, sizes)
        assert got.reason == "no point is usable at every rotation" and got.cylinder is None
        assert got.violation == pytest.approx(2.0 + grade, rel=1e-6)


def test_the_sweep_asks_what_its_answer_needs_of_one_process_quietly(monkeypatch):
    from test_seeded import _task

    told = record_run(monkeypatch, grown_module, functions=True)
    task = _task(80.0, (0.0, 45.0), 240.0, 80.0)
    x, robot, sizes = _design(task, 5)
    _swept(task, robot, x, sizes)
    assert [(fn.keywords, kw) for fn, kw in told] == [
        ({"nonlinear": (0.5, None), "capability": False}, {"workers": 1, "quiet": True})
    ]


def _measured(robot, task, **kw):
    grid = box(robot, 80.0, from_degrees(task.alpha_deg))
    acc = UsableSet(grid, task.max_position_error_mm, task.max_orientation_error_deg)
    base = dict(acc=acc, best=None, verified=None, angles=np.asarray(task.alpha_deg), any_free=True)
    return Measured(**(base | dict(least_error=1.0, candidates=[]) | kw))


@pytest.mark.parametrize(
    "kw, reason, violation",
    [
        ({"any_free": False}, "no collision-free, non-singular point", 4.0),
        # the least error 10^0.25 times the bound: a quarter of a decade over it
        ({"least_error": 0.5 * 10**0.25}, "no point is usable at every rotation", 2.25),
        ({"least_error": 50.0}, "no point is usable at every rotation", 3.0),  # two decades: clipped to one
        # of 1200 x 400 mm asked (80 mm steps): the widest tall enough is r2 25 over 5 steps, 800 mm wide (1/3
        # short), the tallest wide enough r2 64 over layers 3 to 5, 160 mm tall (60% short): their mean
        (
            {"candidates": [Candidate(0, 5, 25, 0, 0), Candidate(3, 5, 64, 0, 0)]},
            "no usable cylinder as large as the task asks",
            1.0 + (1 / 3 + 0.6) / 2,
        ),
    ],
)
def test_each_verdict_of_the_seeded_search_in_words_and_violation(kw, reason, violation, monkeypatch):
    from test_seeded import _task

    task = _task(80.0, (0.0, 45.0), 1200.0, 400.0)
    x, robot, sizes = _design(task, 5)
    monkeypatch.setattr(grown_module, "seeded_cylinder", lambda *a, **k: _measured(robot, task, **kw))
    monkeypatch.setattr(grown_module, "swept", _no_sweep)
    got = grown(task, robot, x, 80.0, sizes)
    assert (got.design, got.step_mm, got.feasible, got.reason) == (x, 80.0, False, reason)
    assert got.violation == pytest.approx(violation, rel=1e-12) and got.values == sizes
    if kw.get("candidates"):  # the cylinder not found, as usable states it
        assert got.cylinder["reason"] and got.cylinder["volume_l"] is None
    else:
        assert got.cylinder is None


def test_the_sweep_by_layers_gives_the_sweep_in_one_piece(monkeypatch):
    # the first rotation in one chunk per layer (its top layers out of reach, the last one too): the same evaluation
    from test_seeded import _task

    from workspace.runs.grid import Grid

    task = _task(80.0, (0.0, 45.0), 240.0, 80.0)
    x, robot, sizes = _design(task, 5)
    whole = _swept(task, robot, x, sizes)
    chunks = Grid.chunks
    monkeypatch.setattr(Grid, "chunks", lambda self, points=None: chunks(self, len(self.x) * len(self.y)))
    g = box(robot, 80.0, from_degrees(task.alpha_deg))
    assert len(g.chunks()) == 2 * len(g.z) > 2
    assert _swept(task, robot, x, sizes) == whole and whole.feasible


def test_the_sweep_folds_and_verifies_in_one_process_for_the_tasks_answer(monkeypatch):
    # the rotations after the first are folded, then the range verified, in this process, with forward kinematics
    # within the bound; the verification keeps the answer the task asks for (answer_mask of its sizes)
    from test_seeded import _task

    from workspace.design import rotation_range
    from workspace.design.cylinders import answer_mask

    told = []

    def spy(name):
        real = getattr(rotation_range, name)

        def recorded(sets, robot, alpha_deg, **kw):
            told.append((name, [float(a) for a in alpha_deg], kw))
            return real(sets, robot, alpha_deg, **kw)

        return recorded

    for name in ("fold_rotations", "verify_rotations"):
        monkeypatch.setattr(grown_module, name, spy(name))
    task = _task(80.0, (0.0, 45.0), 240.0, 80.0)
    x, robot, sizes = _design(task, 5)
    assert _swept(task, robot, x, sizes).feasible
    (fold, a1, k1), (verify, a2, k2) = told
    assert (fold, a1, k1) == ("fold_rotations", [45.0], {"workers": 1, "nonlinear": (0.5, None)})
    answers = k2.pop("answers")
    assert (verify, a2, k2) == ("verify_rotations", [0.0, 45.0], {"workers": 1, "nonlinear": (0.5, None)})
    # a tall column too narrow (3 x 3 on 9 layers: r2 2, 226 mm) and a wide block too short to beat its volume
    # (6 x 6 on 2 layers: r2 8, 452 mm, one step): the task's answer is the block, not the larger column
    usable = np.zeros((9, 9, 9), dtype=bool)
    usable[:, 0:3, 0:3] = True
    usable[0:2, 3:9, 3:9] = True
    got = answers(SimpleNamespace(usable=usable))
    np.testing.assert_array_equal(got, answer_mask(usable, 80.0, 240.0, 80.0, None))
    assert got[0:2, 3:9, 3:9].any() and not got[2:].any() and not got[:, 0:3, 0:3].any()
    assert not answers(SimpleNamespace(usable=usable[:1])).any()  # one layer: too short


def test_a_first_rotation_with_no_cylinder_as_large_as_asked_ends_the_sweep(monkeypatch):
    # the set only shrinks with more rotations: when the first leaves no cylinder as large as asked, the others
    # are neither folded nor verified, and the shortfall is the first rotation's
    from test_seeded import _task

    _never_folded(monkeypatch)
    task = _task(80.0, (0.0, 45.0), 4000.0, 80.0)  # 4 m wide: no design of the ranges has that
    x, robot, sizes = _design(task, 5)
    got = _swept(task, robot, x, sizes)
    assert (got.design, got.step_mm, got.feasible, got.values) == (x, 80.0, False, sizes)
    assert got.reason == "no usable cylinder as large as the task asks" and 1.0 < got.violation <= 2.0
    assert got.cylinder["min_diameter_mm"] == 4000.0 and got.cylinder["volume_l"] is None


def test_with_no_bound_the_cylinders_errors_are_checked_in_one_process_quietly(monkeypatch):
    from test_seeded import _task

    from workspace.design.cylinder_errors import checked_errors

    told = []

    def recording(cyl, robot, angles, **kw):
        told.append(([float(a) for a in angles], kw))
        return checked_errors(cyl, robot, angles, **kw)

    monkeypatch.setattr(grown_module, "checked_errors", recording)
    task = dataclasses.replace(_task(80.0, (0.0, 45.0), 240.0, 80.0), max_position_error_mm=None)
    x, robot, sizes = _design(task, 5)
    assert _swept(task, robot, x, sizes).feasible
    ((angles, kw),) = told
    assert kw == {"workers": 1, "quiet": True} and angles[0] == 0.0 and angles[-1] == 45.0


def test_on_the_belt_a_first_rotation_with_only_free_cylinders_as_wide_as_asked_ends_the_sweep(monkeypatch):
    # a belt design whose first rotation has a free cylinder 905 mm wide but none standing on the belt's layer as
    # wide as 800 mm: the sweep stops there (its question is about anchored cylinders), and its shortfall is the
    # anchored cylinders' (a free one as large as asked would make it 0)
    from test_seeded import _task

    from workspace.design.usable import usable_cylinder

    _never_folded(monkeypatch)
    task = _task(80.0, (0.0, 45.0), 800.0, 80.0, anchor="belt")
    x, robot, sizes = _design(task, 6)
    bounds = _box_bounds(robot)

    def first(anchor, d_min):  # usable's own answer at the first rotation alone
        return usable_cylinder(robot, (0.0,), 80.0, 0.5, bounds=bounds, workers=1, min_diameter_mm=d_min,
                               min_height_mm=80.0, anchor=anchor)  # fmt: skip

    assert first("none", 800.0).diameter_mm >= 800.0 and not first("belt", 800.0).found  # the premise
    anchored = first("belt", None).diameter_mm  # the largest anchored one: 715 mm, as wide as any is or less
    assert 700.0 < anchored < 800.0
    got = _swept(task, robot, x, sizes)
    assert (got.feasible, got.reason) == (False, "no usable cylinder as large as the task asks")
    assert got.cylinder["anchor"] == "belt" and got.cylinder["volume_l"] is None
    # no anchored cylinder 800 mm wide (the tallest one's part: 1), the widest one in [715, 800) mm: the mean of
    # the two relative shortfalls is in (0.5, (1 + 1 - 715 / 800) / 2]
    assert 1.5 < got.violation <= 1.0 + (2.0 - anchored / 800.0) / 2.0 + 1e-12


def test_on_the_belt_the_verification_keeps_the_cylinder_standing_on_the_belt(monkeypatch):
    # the answer a belt design's verification must keep is the largest cylinder standing on the belt's layer, not
    # a larger one floating above it
    from test_seeded import _task

    from workspace.design import rotation_range
    from workspace.design.belt import belt_layer

    told = []

    def recorded(sets, robot, alpha_deg, **kw):
        told.append(kw["answers"])
        return rotation_range.verify_rotations(sets, robot, alpha_deg, **kw)

    monkeypatch.setattr(grown_module, "verify_rotations", recorded)
    task = _task(80.0, (0.0, 45.0), 160.0, 80.0, anchor="belt")
    x, robot, sizes = _design(task, 5)
    assert _swept(task, robot, x, sizes).feasible
    (answers,) = told
    layer = belt_layer(robot, box(robot, 80.0, [0.0]))
    assert layer is not None and layer >= 6
    # a 6 x 6 block on layers 1-4 (r2 8, 452 mm wide, 4 steps) and a 3 x 3 column on the belt's layer and the one
    # above it (r2 2, 226 mm, 1 step): both as large as asked (160 x 80 mm); only the column stands on the belt
    usable = np.zeros((layer + 2, 9, 9), dtype=bool)
    usable[1:5, 3:9, 3:9] = True
    usable[layer - 1 : layer + 1, 0:3, 0:3] = True
    got = answers(SimpleNamespace(usable=usable))
    assert got[layer - 1 : layer + 1, 0:3, 0:3].all() and got.sum() == 2 * 9
