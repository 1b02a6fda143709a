"""A fixed task cylinder (workspace.design.task_cylinder) against references written here: the points it is
checked at cover it (every point of the solid within one step of one of them, by a nearest-point search over
random points of it), lie in it, once each, layer by layer from the top; where it stands for robots with and
without a belt; its checks name the field."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from workspace import Robot
from workspace.design.task_cylinder import Placed, TaskCylinder, cylinder_points, task_cylinder
from workspace.errors import ParameterError, TaskFileError


@settings(max_examples=60, deadline=None)
@given(
    st.floats(5.0, 400.0),  # diameter
    st.floats(0.0, 150.0),  # height
    st.sampled_from([10.0, 20.0, 37.5, 40.0]),  # step
    st.tuples(st.floats(-200, 200), st.floats(-200, 200)),  # centre
    st.integers(0, 2**32 - 1),
)
def test_the_points_cover_the_cylinder_and_lie_in_it(d, h, step, center, seed):
    placed = Placed(center, 800.0, 800.0 + h)
    pts = cylinder_points(placed, d, step)
    R = d / 2
    rho = np.hypot(pts[:, 0] - center[0], pts[:, 1] - center[1])
    assert (rho <= R * (1 + 1e-9) + 1e-9).all()
    assert pts[:, 2].min() == 800.0 and pts[:, 2].max() == 800.0 + h  # its top and its bottom, exactly
    for z in np.unique(pts[:, 2]):  # each point once on each layer
        xy = pts[pts[:, 2] == z][:, :2]
        assert len(np.unique(np.round(xy, 6), axis=0)) == len(xy)
    zs = pts[:, 2]
    assert (np.diff(zs) >= 0).all()  # layer by layer from the top (z down)
    layers = np.unique(zs)
    assert len(layers) == 1 or np.diff(layers).max() <= step * (1 + 1e-9)
    # every point of the solid within one step of a checked point
    rng = np.random.default_rng(seed)
    r = R * np.sqrt(rng.random(4000))
    t = 2 * np.pi * rng.random(4000)
    solid = np.column_stack([center[0] + r * np.cos(t), center[1] + r * np.sin(t), 800.0 + h * rng.random(4000)])
    far, _ = cKDTree(pts).query(solid)
    assert far.max() <= step * (1 + 1e-9)
    # the rim of each layer at arcs of at most one step (and at least 8 points round)
    top = pts[pts[:, 2] == 800.0]
    on_rim = np.isclose(np.hypot(top[:, 0] - center[0], top[:, 1] - center[1]), R, rtol=0, atol=1e-9)
    t = np.sort(np.arctan2(top[on_rim, 1] - center[1], top[on_rim, 0] - center[0]))
    gaps = np.diff(np.concatenate([t, t[:1] + 2 * np.pi]))
    assert len(t) >= 8 and gaps.max() * R <= max(step, 2 * np.pi * R / 8) * (1 + 1e-9)


def test_the_points_of_a_small_cylinder_by_hand():
    # Ø 40 at 20 mm: the grid points (0, 0), (+-20, 0), (0, +-20) inside, and 8 rim points, 4 of them on the grid
    pts = cylinder_points(Placed((0.0, 0.0), 900.0, 940.0), 40.0, 20.0)
    layer = pts[pts[:, 2] == 900.0][:, :2]
    assert len(layer) == 9 and sorted(np.unique(pts[:, 2])) == [900.0, 920.0, 940.0]
    r45 = 20 / math.sqrt(2)
    want = {(0, 0), (20, 0), (-20, 0), (0, 20), (0, -20), (r45, r45), (-r45, r45), (-r45, -r45), (r45, -r45)}
    assert {tuple(np.round(p, 9)) for p in layer} == {tuple(np.round(p, 9)) for p in want}
    # in a fixed order: the grid row by row (x, then y), then the rim from angle 0 round
    assert [tuple(np.round(p, 9)) for p in layer] == [
        tuple(np.round(p, 9))
        for p in [(-20, 0), (0, -20), (0, 0), (0, 20), (20, 0), (r45, r45), (-r45, r45), (-r45, -r45), (r45, -r45)]
    ]
    disc = cylinder_points(Placed((5.0, 5.0), 900.0, 900.0), 40.0, 20.0)  # a height of 0: one disc
    # Ø 80 at 20 mm: the 13 grid points of the disc (those at 40 mm on the rim too) and the 12 other rim points of
    # 13 (arcs of 19.3 mm); and the bottom exactly as placed, whatever the sum of top and height gives
    wide = cylinder_points(Placed((0.0, 0.0), 0.1, 0.3), 80.0, 20.0)
    assert sorted(np.unique(wide[:, 2])) == [0.1, 0.3] and len(wide) == 2 * 25
    first = {tuple(np.round(p, 9)) for p in wide[wide[:, 2] == 0.1][:, :2]}
    assert {(40.0, 0.0), (-40.0, 0.0), (0.0, 40.0), (0.0, -40.0), (20.0, 20.0)} <= first
    # 11 layers from 141.247 to 342.266 mm: the top plus 11 elevenths of the height is 342.26599999999996
    assert cylinder_points(Placed((0.0, 0.0), 141.247, 342.266), 10.0, 20.0)[:, 2].max() == 342.266
    assert len(disc) == 9 and (disc[:, 2] == 900.0).all()


def _with(robot, **conveyor):
    return dataclasses.replace(robot, conveyor=dataclasses.replace(robot.conveyor, **conveyor))


def test_where_it_stands():
    paper = Robot.paper()  # its pick height: the belt's top 1050 less the tool's 120 mm
    assert TaskCylinder(300.0, 80.0).placed(paper) == Placed((0.0, 0.0), 850.0, 930.0)
    aside = _with(paper, y_center=150.0)
    assert TaskCylinder(300.0, 80.0).placed(aside) == Placed((0.0, 150.0), 850.0, 930.0)  # over the belt's line
    told = TaskCylinder(300.0, 80.0, center_mm=(10, -20), z_top_mm=500.0, anchor="none")
    assert told.placed(aside) == Placed((10.0, -20.0), 500.0, 580.0)
    no_belt = _with(paper, enabled=False, y_center=150.0)  # its belt's line means nothing: off
    assert TaskCylinder(300.0, 80.0, z_top_mm=500.0, anchor="none").placed(no_belt).center_mm == (0.0, 0.0)
    with pytest.raises(ParameterError, match="anchor|belt|conveyor"):
        TaskCylinder(300.0, 80.0).placed(no_belt)  # on the belt of a robot without one
    with pytest.raises(ParameterError, match=r"height_mm.*930 mm on the belt reaches z 0 mm"):
        TaskCylinder(300.0, 930.0).placed(paper)  # its top at the base itself


@pytest.mark.parametrize(
    "kw, field, words",
    [
        ({"diameter_mm": 0.0}, "diameter_mm", "expected a positive number of mm, got 0.0"),
        ({"diameter_mm": True}, "diameter_mm", "expected a number of mm, got True"),
        ({"height_mm": -1.0}, "height_mm", "expected a non-negative number of mm, got -1.0"),
        ({"height_mm": math.inf}, "height_mm", "expected a non-negative number of mm, got inf"),
        ({"center_mm": (1.0,)}, "center_mm", "expected (x, y) in mm, got (1.0,)"),
        ({"center_mm": "00"}, "center_mm", "expected (x, y) in mm, got '00'"),
        ({"center_mm": (1.0, "a")}, "center_mm", "expected two numbers of mm, got (1.0, 'a')"),
        ({"center_mm": (1.0, math.nan)}, "center_mm", "expected finite numbers of mm, got (1.0, nan)"),
        ({"z_top_mm": 500.0}, "z_top_mm", 'a cylinder standing on the belt (anchor "belt") has no z_top of its own'),
        ({"anchor": "none"}, "z_top_mm", "expected the z of the top [mm] of a cylinder not on the belt"),
        ({"anchor": "none", "z_top_mm": -5.0}, "z_top_mm", "expected a positive number of mm, got -5.0"),
    ],
)
def test_a_bad_cylinder_names_its_field(kw, field, words):
    with pytest.raises(ParameterError) as exc:
        TaskCylinder(**({"diameter_mm": 300.0, "height_mm": 80.0} | kw))
    assert exc.value.parameter == field and exc.value.detail == words


def test_a_task_files_cylinder_and_back():
    cyl = task_cylinder({"diameter_mm": 300, "height_mm": 80, "center_mm": [0, -50], "z_top_mm": 600.0})
    assert cyl == TaskCylinder(300.0, 80.0, (0.0, -50.0), 600.0, "none")  # anchor none: implied by z_top_mm
    assert cyl.to_dict() == {"diameter_mm": 300.0, "height_mm": 80.0, "anchor": "none", "center_mm": [0.0, -50.0],
                             "z_top_mm": 600.0}  # fmt: skip
    assert task_cylinder(cyl.to_dict()) == cyl and task_cylinder(None) is None
    assert task_cylinder({"diameter_mm": 300, "height_mm": 80}).anchor == "belt"
    with pytest.raises(TaskFileError, match=r"^task file: `task.cylinder.height_mm`: expected a non-negative"):
        task_cylinder({"diameter_mm": 300, "height_mm": -80})
    assert (cylinder_points(Placed((0.0, 0.0), 1.0, 1.0), 10.0, 20.0)[:, :2] ** 2).sum(axis=1).max() <= 25 + 1e-9


def test_a_rim_point_on_a_grid_point_is_one_point_to_a_nanometre():
    # Ø 40 + 1e-8 mm at 20 mm: the rim points at 0, 90, 180, 270 deg are 5e-9 mm from the grid's: kept as points
    # of their own; Ø 40 - 1e-9 mm: those grid points lie outside the disc (by 5e-10 mm), so the rim points near
    # them are kept: none lost
    wide = cylinder_points(Placed((0.0, 0.0), 900.0, 900.0), 40.0 + 1e-8, 20.0)
    assert len(wide) == 5 + 8
    narrow = cylinder_points(Placed((0.0, 0.0), 900.0, 900.0), 40.0 - 1e-9, 20.0)
    assert len(narrow) == 1 + 8
    near = narrow[np.isclose(np.abs(narrow[:, :2]).max(axis=1), 20.0, atol=1e-6)]
    assert len(near) == 4  # (+-20, 0) and (0, +-20), each once, from the rim


def test_the_poses_are_counted_before_any_array_is_built(monkeypatch):
    import workspace.design.task_cylinder as tc

    # Ø 20 at 10 mm, 10 mm high: a 3 x 3 block of grid candidates and 8 rim points on each of 2 layers: 34;
    # Ø 40: a 5 x 5 block and 13 rim points (2 pi 20 / 10 = 12.6): 76
    for d, count in ((20.0, 34), (40.0, 76)):
        placed = Placed((0.0, 0.0), 900.0, 910.0)
        monkeypatch.setattr(tc, "MAX_POSES", count)
        assert len(cylinder_points(placed, d, 10.0)) > 0
        monkeypatch.setattr(tc, "MAX_POSES", count - 1)
        with monkeypatch.context() as m, pytest.raises(ParameterError) as exc:
            m.setattr(tc.np, "meshgrid", lambda *a, **k: pytest.fail("an array was built before the count"))
            cylinder_points(placed, d, 10.0)
        assert exc.value.parameter == "step"
        assert exc.value.detail == f"a 10 mm spacing over the cylinder: {count}, more than the limit of {count - 1}"


def test_the_numbers_of_a_cylinder_are_floats_and_its_centre_never_minus_zero():
    cyl = TaskCylinder(300, 80, center_mm=(-0.0, 20), z_top_mm=600, anchor="none")
    for v in (cyl.diameter_mm, cyl.height_mm, cyl.z_top_mm, *cyl.center_mm):
        assert type(v) is float
    assert math.copysign(1.0, cyl.center_mm[0]) == 1.0  # -0.0 would print as "-0.0" in every file
    assert repr(cyl.to_dict()) == (
        "{'diameter_mm': 300.0, 'height_mm': 80.0, 'anchor': 'none', 'center_mm': [0.0, 20.0], 'z_top_mm': 600.0}"
    )


def test_a_cylinder_on_the_belt_may_reach_up_to_just_below_the_base():
    paper = Robot.paper()  # pick height 930 mm
    assert TaskCylinder(300.0, 929.5).placed(paper) == Placed((0.0, 0.0), 0.5, 930.0)
    with pytest.raises(ParameterError) as exc:
        TaskCylinder(300.0, 930.0).placed(paper)
    assert exc.value.parameter == "height_mm"


@pytest.mark.parametrize(
    "value, line",
    [
        ("big", 'task file: `task.cylinder`: expected { diameter_mm = ..., height_mm = ..., anchor = "belt" } (or '
         "z_top_mm = ...), got 'big'"),
        ({"diameter_mm": 300, "height_mm": 80, "diameter": 3},
         "task file: unknown key `task.cylinder.diameter` (did you mean `task.cylinder.diameter_mm`?)"),
        ({"diameter_mm": 300, "height_mm": 80, "anchor": "floor"},
         'task file: `task.cylinder.anchor`: expected "belt" or "none", got \'floor\''),
        ({"diameter_mm": 300, "height_mm": 80, "anchor": "belt", "z_top_mm": 500.0},
         'task file: `task.cylinder.z_top_mm`: expected no z_top_mm for a cylinder on the belt (anchor = "belt"), '
         "got 500.0"),
        ({"diameter_mm": 300, "height_mm": 80, "center_mm": [1.0]},
         "task file: `task.cylinder.center_mm`: expected [x, y] in mm, got [1.0]"),
        ({"height_mm": 80}, "task file: missing key `task.cylinder.diameter_mm`"),
        ({"diameter_mm": 300, "height_mm": 80, "anchor": "none"},
         'task file: `task.cylinder`: anchor = "none" needs z_top_mm (the z of its top, mm)'),
    ],
)  # fmt: skip
def test_a_task_files_bad_cylinder_in_one_whole_line(value, line):
    with pytest.raises(TaskFileError) as exc:
        task_cylinder(value)
    assert str(exc.value) == line
