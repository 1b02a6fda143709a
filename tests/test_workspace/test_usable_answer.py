"""workspace.design.usable: the cylinder of a usable set field by field, the rotation range verified where its
answer is, and every argument checked before any pose is evaluated.

The references are written here: the verified cylinder against the usable set pose by pose at every rotation of
the verified spacing (``usable_pose_by_pose``: the robot's per-pose API and forward kinematics) and the
brute-force search of every axis and radius (``brute_force``); the empty answers' fields against NaN one by one;
the cylinder's errors against a loop over its grid points.
"""

import dataclasses
import math

import numpy as np
import pytest
from helpers import cylinder_points, record_bars, usable_pose_by_pose, usable_set
from test_design_oracles import brute_force

from workspace import Robot
from workspace.design import usable as usable_module
from workspace.design.cylinders import largest_cylinders
from workspace.design.usable import cylinder_of, usable_cylinder, write_usable
from workspace.errors import ParameterError
from workspace.runs.sweep import plan
from workspace.units import from_degrees

STEP = 40.0
#: the deep layers of the paper's robot, where the range between 0 and 88 deg cuts the set the samples leave
BOUNDS = ((-320.0, 320.0), (-320.0, 320.0), (840.0, 960.0))
ALPHA = (0.0, 88.0)
BOUND_MM = 2.0
SIZES = dict(min_diameter_mm=40.0, min_height_mm=40.0)
NUMBERS = ("diameter_mm", "height_mm", "z_top_mm", "z_bottom_mm", "volume_l")
NUMBERS += ("worst_position_error_mm", "mean_position_error_mm")


def _with(robot, **conveyor):
    return dataclasses.replace(robot, conveyor=dataclasses.replace(robot.conveyor, **conveyor))


def _grid_points(grid):
    Z, Y, X = np.meshgrid(grid.z, grid.y, grid.x, indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]), Z.shape


def _best_volume(mask, bottom=None):
    """The largest volume (steps^3) of a brute-force cylinder at least SIZES, standing on ``bottom`` if given."""
    sizes = [
        r2 * (b - t)
        for (t, b), r2 in brute_force(mask).items()
        if (bottom is None or b == bottom)
        and 2 * math.sqrt(r2) * STEP >= SIZES["min_diameter_mm"]
        and (b - t) * STEP >= SIZES["min_height_mm"]
    ]
    return max(sizes, default=None)


@pytest.fixture(scope="module")
def deep():
    """The grid's points and the usable masks pose by pose at the samples and at 2.75 and 1.375 deg spacings."""
    robot = Robot.paper()
    pts, shape = _grid_points(plan(robot, STEP, from_degrees([0.0]), BOUNDS))
    masks = {
        spacing: usable_pose_by_pose(robot, pts, np.arange(0.0, 88.0 + 1e-9, spacing), BOUND_MM).reshape(shape)
        for spacing in (88.0, 2.75, 1.375)
    }
    return robot, masks


@pytest.mark.parametrize("anchor", ["none", "belt"])
def test_the_verified_cylinder_against_every_rotation_pose_by_pose(deep, anchor):
    robot, masks = deep
    bottom = 2 if anchor == "belt" else None  # z 920 mm, the layer at the pick height (930 mm)
    cyl = usable_cylinder(robot, ALPHA, STEP, BOUND_MM, bounds=BOUNDS, workers=1, anchor=anchor, **SIZES)
    # the case is one where the range matters: the samples alone leave a larger cylinder, and the halving to
    # 1.375 deg removes points of the set, though none of the answer at 2.75 deg (the refinement ends there)
    assert _best_volume(masks[88.0], bottom) > _best_volume(masks[1.375], bottom)
    assert (masks[2.75] & ~masks[1.375]).any()  # (so the whole set, not the answer, would be refined further)
    assert _best_volume(masks[2.75], bottom) == _best_volume(masks[1.375], bottom)
    assert cyl.found and cyl.alpha_verified_step_deg == 1.375
    assert (cyl.diameter_mm / 2 / STEP) ** 2 * cyl.height_mm / STEP == pytest.approx(_best_volume(masks[1.375], bottom))
    pts = cylinder_points(cyl, robot)
    assert usable_pose_by_pose(robot, pts, np.arange(0.0, 88.0 + 1e-9, 1.375), BOUND_MM).all()
    if anchor == "belt":
        assert cyl.z_bottom_mm == 920.0 and cyl.anchor == "belt" and cyl.pick_height_mm == 930.0


def _acc(mask, rng):
    """A usable set of ``mask`` (z from 500 mm down by STEP) with errors of its own at every point."""
    acc = usable_set(mask, STEP)
    acc.worst[:] = np.where(mask, rng.uniform(0.01, 0.4, mask.shape), np.nan)
    acc.total[:] = np.where(mask, rng.uniform(0.01, 0.3, mask.shape), 0.0)
    acc.count[:] = rng.integers(1, 4, mask.shape)
    return acc


def _assert_empty(cyl, front, reason):
    for name in NUMBERS:
        value = getattr(cyl, name)
        assert isinstance(value, float) and math.isnan(value), name
    assert isinstance(cyl.center_mm, tuple) and len(cyl.center_mm) == 2 and all(math.isnan(v) for v in cyl.center_mm)
    assert cyl.front == front and not cyl.found and cyl.reason == reason


def test_no_layer_at_the_pick_height_is_an_empty_answer_field_by_field():
    acc = usable_set(np.ones((3, 5, 5), dtype=bool), STEP)  # z 500-580
    acc.min_speed, acc.min_force = 0.5, 20.0
    robot = _with(Robot.paper(), top_z=700.0 + Robot.paper().bodies.tool_length)  # picks at 700 mm
    cyl = cylinder_of(acc, robot, [0.0], anchor="belt")
    reason = "the grid (z 500-580 mm) has no layer within a step above the pick height (700 mm)"
    _assert_empty(cyl, [], reason)
    assert (cyl.min_speed_m_s, cyl.min_force_N, cyl.turns) == (0.5, 20.0, robot.turns)
    assert cyl.to_dict()["min_speed_m_s"] == 0.5 and cyl.to_dict()["min_force_N"] == 20.0


def test_none_as_large_as_asked_keeps_the_front_of_every_cylinder():
    mask = np.zeros((3, 7, 7), dtype=bool)
    mask[:, 2:5, 2:5] = True  # a 3 x 3 column: its discs of r2 = 2 (the square) are 113 mm wide
    cyl = cylinder_of(usable_set(mask, STEP), Robot.paper(), [0.0], min_diameter_mm=120.0, min_height_mm=40.0)
    front = [(h, 2 * math.sqrt(2) * STEP) for h in (0.0, 40.0, 80.0)]
    _assert_empty(cyl, front, "none as large as Ø >= 120 mm and H >= 40 mm")
    # known only where the answer needed (the seeded search): the reason names both sizes, and no front
    part = cylinder_of(
        usable_set(mask, STEP), Robot.paper(), [0.0], 120.0, 40.0, cands=[], whole_set=False
    )  # fmt: skip
    _assert_empty(part, [], "none as large as Ø >= 120 mm and H >= 40 mm")


def test_candidates_given_are_kept_to_the_pick_layer():
    mask = np.zeros((4, 9, 9), dtype=bool)
    mask[0:2] = True  # wide at the top two layers ...
    mask[2:, 3:6, 3:6] = True  # ... a narrow column down to the bottom one
    robot = _with(Robot.paper(), top_z=620.0 + Robot.paper().bodies.tool_length)  # picks at 620: layer 3 (z 620)
    acc = usable_set(mask, STEP)
    every = largest_cylinders(mask)  # the free search's candidates, any bottom
    assert any(c.bottom != 3 for c in every) and any(c.bottom == 3 for c in every)
    given = cylinder_of(acc, robot, [0.0], cands=every, anchor="belt")
    found = cylinder_of(acc, robot, [0.0], anchor="belt")
    assert given.found and given.z_bottom_mm == 620.0
    assert given.to_dict() == found.to_dict()
    best = max(r2 * (b - t) for (t, b), r2 in brute_force(mask).items() if b == 3)
    assert (given.diameter_mm / 2 / STEP) ** 2 * given.height_mm / STEP == pytest.approx(best)


def test_the_cylinders_errors_are_those_of_its_grid_points():
    rng = np.random.default_rng(4)
    mask = np.zeros((3, 6, 9), dtype=bool)  # not square in x and y, so that an index mixed up is seen
    mask[:, 1:6, 2:9] = True
    acc = _acc(mask, rng)
    cyl = cylinder_of(acc, Robot.paper(), [0.0])
    assert cyl.found
    g = acc.grid
    worst, total, count = -np.inf, 0.0, 0
    r = cyl.diameter_mm / 2
    for iz in range(len(g.z)):
        for iy in range(len(g.y)):
            for ix in range(len(g.x)):
                inside = (g.x[ix] - cyl.center_mm[0]) ** 2 + (g.y[iy] - cyl.center_mm[1]) ** 2 <= r * r + 1e-6
                if inside and cyl.z_top_mm <= g.z[iz] <= cyl.z_bottom_mm:
                    worst = max(worst, acc.worst[iz, iy, ix])
                    total += acc.total[iz, iy, ix]
                    count += acc.count[iz, iy, ix]
    assert cyl.worst_position_error_mm == worst
    assert cyl.mean_position_error_mm == pytest.approx(total / count, rel=1e-14)


@pytest.fixture
def no_work(monkeypatch):
    """Any sweep or fold fails the test: the arguments must be refused before."""

    def refuse(*args, **kwargs):
        raise AssertionError("a pose was evaluated before the arguments were checked")

    import workspace.design.rotation_range as rotation_range

    monkeypatch.setattr(usable_module, "sweep_reduce", refuse)
    monkeypatch.setattr(rotation_range, "fold_rotations", refuse)


@pytest.mark.parametrize(
    "change, field",
    [
        ({"max_orientation_error_deg": -1.0}, "max_orientation_error_deg"),
        ({"min_diameter_mm": -5.0}, "min_diameter_mm"),
        ({"min_height_mm": 0.0}, "min_height_mm"),
        ({"min_speed_m_s": float("nan")}, "min_speed_m_s"),
        ({"min_force_N": -2.0}, "min_force_N"),
        ({"anchor": "Belt"}, "anchor"),
    ],
)
def test_every_bad_argument_is_refused_before_work_naming_it(no_work, tmp_path, change, field):
    for call in (
        lambda: usable_cylinder(Robot.paper(), (0.0,), 80.0, workers=1, **change),
        lambda: write_usable(Robot.paper(), tmp_path / "u", (0.0,), 80.0, workers=1, quiet=True, **change),
    ):
        with pytest.raises(ParameterError) as exc:
            call()
        assert exc.value.parameter == field
    assert not (tmp_path / "u").exists()


def test_the_belt_is_asked_for_only_by_the_belt_anchor(no_work):
    no_belt = _with(Robot.paper(), enabled=False)
    with pytest.raises(ParameterError) as exc:
        usable_cylinder(no_belt, (0.0,), 80.0, workers=1, anchor="belt")
    assert exc.value.parameter == "anchor" and "needs a conveyor" in exc.value.detail
    with pytest.raises(AssertionError, match="evaluated before"):  # the free search needs no belt: it starts
        usable_cylinder(no_belt, (0.0,), 80.0, workers=1, anchor="none")


def test_a_redundant_robots_forces_are_refused_naming_the_force(no_work):
    doc = Robot.paper().to_dict()  # five chains for four freedoms
    doc["geometry"]["base_angles_deg"] = [0.0, 72.0, 144.0, 216.0, 288.0]
    doc["geometry"]["platform_offsets_deg"] = [15.0, -15.0, 15.0, -15.0, 15.0]
    redundant = Robot.from_dict(doc)
    assert redundant.redundant
    with pytest.raises(ParameterError) as exc:
        usable_cylinder(redundant, (0.0,), 80.0, workers=1, min_force_N=10.0)
    assert exc.value.parameter == "min_force_N" and "redundant" in exc.value.detail


# -- what _answer hands the sweep, the folds and the verification ------------------------------------------
WIRE_BOUNDS = ((-160.0, 160.0), (-160.0, 160.0), (760.0, 960.0))  # 9 x 9 points, z 760-960 by 40: 920 is layer 4


def _wired_mask():
    """Layers 0-2 whole (the free cylinder: r2 = 20, the largest disc inside 9 x 9, two steps tall), a 3 x 3
    column down to layer 4, the pick layer (the cylinder on the belt: r2 = 2, four steps tall); each answer the
    only one of its volume."""
    mask = np.zeros((6, 9, 9), dtype=bool)
    mask[0:3] = True
    mask[3:5, 3:6, 3:6] = True
    return mask


def _cylinder_mask(top, bottom, r2):
    iz, iy, ix = np.meshgrid(np.arange(6), np.arange(9), np.arange(9), indexing="ij")
    return (iz >= top) & (iz <= bottom) & ((iy - 4) ** 2 + (ix - 4) ** 2 <= r2)


@pytest.mark.parametrize(
    "anchor, sizes, expected",
    [
        ("none", {}, (0, 2, 20)),
        ("belt", {}, (0, 4, 2)),
        ("none", {"min_height_mm": 120.0}, (0, 4, 2)),  # three steps at least: only the column is that tall
        ("none", {"min_diameter_mm": 200.0}, (0, 2, 20)),
        ("belt", {"min_diameter_mm": 200.0}, None),  # nothing that wide stands on the pick layer
    ],
)
def test_the_answer_the_verification_keeps_and_what_each_step_is_handed(monkeypatch, anchor, sizes, expected):
    import workspace.design.rotation_range as rotation_range

    mask, calls = _wired_mask(), {}

    def sweep(robot, grid, add, store=None, **options):  # the first rotation: the set above, by hand
        calls["sweep"] = (len(grid.alpha), store, options)
        acc = add.__self__
        acc.usable[:] = mask
        acc.passing[:] = mask
        acc.worst[:] = np.where(mask, 0.01, np.nan)
        acc.total[:] = np.where(mask, 0.01, 0.0)
        acc.count[:] = mask

    def fold(sets, robot, alpha_deg, store=None, **options):
        calls["fold"] = (list(alpha_deg), store, options)

    def verify(sets, robot, alpha_deg, store=None, answers=None, **options):
        calls["verify"] = (list(alpha_deg), store, options, answers(sets[0]))
        return 1.875, np.arange(0.0, 30.0 + 1e-9, 1.875)

    monkeypatch.setattr(usable_module, "sweep_reduce", sweep)
    monkeypatch.setattr(rotation_range, "fold_rotations", fold)
    monkeypatch.setattr(rotation_range, "verify_rotations", verify)
    robot = Robot.paper()
    cyl = usable_cylinder(
        robot, (0.0, 15.0, 30.0), STEP, 0.5, bounds=WIRE_BOUNDS, workers=1, anchor=anchor, method="convex", **sizes
    )
    options = dict(workers=1, client=None, quiet=True, method="convex", pool=None, nonlinear=(0.5, None))
    assert calls["sweep"] == (1, None, options)
    assert calls["fold"] == ([15.0, 30.0], None, options)
    angles, store, verify_options, answer = calls["verify"]
    assert angles == [0.0, 15.0, 30.0] and store is None and verify_options == options
    if expected is not None:  # the brute force agrees: the layer range's largest disc
        assert brute_force(mask)[expected[:2]] == expected[2]
    want = np.zeros(mask.shape, dtype=bool) if expected is None else _cylinder_mask(*expected)
    np.testing.assert_array_equal(answer, want)
    assert cyl.method == "convex" and cyl.alpha_verified_step_deg == 1.875 and cyl.anchor == anchor
    if expected is None:
        assert not cyl.found
        return
    top, bottom, r2 = expected
    assert cyl.found and (cyl.z_top_mm, cyl.z_bottom_mm) == (760.0 + STEP * top, 760.0 + STEP * bottom)
    assert cyl.diameter_mm == 2 * math.sqrt(r2) * STEP and cyl.center_mm == (0.0, 0.0)


def test_no_pick_layer_leaves_the_verification_nothing_to_keep(monkeypatch):
    import workspace.design.rotation_range as rotation_range

    kept = {}

    def sweep(robot, grid, add, store=None, **options):
        add.__self__.usable[:] = True

    def verify(sets, robot, alpha_deg, store=None, answers=None, **options):
        kept["answer"] = answers(sets[0])
        return 1.875, np.asarray(alpha_deg, dtype=float)

    monkeypatch.setattr(usable_module, "sweep_reduce", sweep)
    monkeypatch.setattr(rotation_range, "fold_rotations", lambda *a, **k: None)
    monkeypatch.setattr(rotation_range, "verify_rotations", verify)
    low = _with(Robot.paper(), top_z=1200.0 + Robot.paper().bodies.tool_length)  # picks at 1200 mm, under the grid
    cyl = usable_cylinder(low, (0.0, 30.0), STEP, 0.5, bounds=WIRE_BOUNDS, workers=1, anchor="belt")
    assert kept["answer"].shape == (6, 9, 9) and kept["answer"].dtype == bool and not kept["answer"].any()
    assert not cyl.found and "no layer within a step above the pick height (1200 mm)" in cyl.reason


def test_a_finished_run_removes_its_chunks_without_a_note_about_other_runs(tmp_path, capsys):
    out = tmp_path / "u"
    write_usable(Robot.paper(), out, (0.0,), 80.0, workers=1, quiet=False)
    err = capsys.readouterr().err
    assert "interrupted run" not in err
    assert not [p for p in out.iterdir() if p.name.startswith("chunks")]


@pytest.mark.parametrize("bound", [1.0, None])
@pytest.mark.parametrize("quiet", [True, False])
def test_quiet_reaches_every_progress_bar_of_the_answer(monkeypatch, quiet, bound):
    """Every phase of the answer (the sweep, the rotation range, the errors by forward kinematics, the drives'
    guarantee) opens its progress bar as quiet as asked: a bar left at the executor's default would show on a
    terminal under ``--quiet``.  Without a bound the sweep is first-order and the cylinder's errors are checked
    by forward kinematics after, a phase of its own."""
    asked = record_bars(monkeypatch)
    cyl = usable_cylinder(Robot.paper(), (0.0, 10.0), 80.0, bound, workers=1, quiet=quiet)
    assert cyl.found and cyl.worst_capability
    assert len(asked) >= (4 if bound is None else 3) and asked == [quiet] * len(asked)
