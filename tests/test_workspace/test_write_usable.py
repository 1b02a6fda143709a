"""workspace.design.usable.write_usable: usable_cylinder into its folder, every argument passed on, and the
sweep's saved chunks under a key of what they depend on, removed once the answer is written."""

import json

import pytest

from workspace import Robot
from workspace.design.usable import usable_cylinder, write_usable
from workspace.runs.folder import OutputFolder
from workspace.runs.sweep import CHUNKS

QUESTION = dict(
    max_position_error_mm=0.7,
    max_orientation_error_deg=0.05,
    min_diameter_mm=150.0,
    min_height_mm=80.0,
    min_speed_m_s=0.5,
    min_force_N=20.0,
)


@pytest.fixture(scope="module")
def paper():
    return Robot.paper()


def _saved(out):
    return sorted(p.name for p in out.iterdir() if p.name.startswith(CHUNKS))


def test_every_argument_reaches_the_answer(tmp_path, paper):
    out = tmp_path / "u"
    cyl = write_usable(paper, out, (0.0, 30.0), 80.0, workers=1, quiet=True, **QUESTION)
    want = usable_cylinder(paper, (0.0, 30.0), 80.0, workers=1, **QUESTION)
    assert cyl.to_dict() == want.to_dict() and cyl.found
    doc = json.loads((out / "usable.json").read_text())
    assert doc == json.loads(json.dumps(want.to_dict()))
    for name, value in QUESTION.items():  # the file states the question it answers
        assert doc[name] == value, name
    assert (out / "front.csv").read_text().startswith("height_mm,diameter_mm\n")
    assert not _saved(out)  # the sweep's chunks are gone once both files are written
    # the size asked for changes the answer (so passing it on is seen): a cylinder at least 900 mm wide
    for change in ({"min_diameter_mm": 900.0}, {"min_height_mm": 320.0}):
        other = write_usable(paper, tmp_path / "o", (0.0, 30.0), 80.0, workers=1, quiet=True, **(QUESTION | change))
        assert other.to_dict() == usable_cylinder(paper, (0.0, 30.0), 80.0, workers=1, **(QUESTION | change)).to_dict()
        size = (other.diameter_mm, other.height_mm)
        assert size != (cyl.diameter_mm, cyl.height_mm)
        assert other.found and other.diameter_mm >= change.get("min_diameter_mm", 0) - 1e-9  # what was asked
        assert other.height_mm >= change.get("min_height_mm", 0) - 1e-9
    belt = write_usable(paper, tmp_path / "b", (0.0,), 80.0, workers=1, quiet=True, anchor="belt")
    assert belt.anchor == "belt" and belt.to_dict() == usable_cylinder(paper, (0.0,), 80.0, anchor="belt").to_dict()


def test_the_saved_chunks_are_keyed_by_the_method(tmp_path, paper, monkeypatch):
    # kept (as by a run killed before its answer): a convex run's chunks are never a closed run's
    monkeypatch.setattr(OutputFolder, "remove_saved_runs", lambda self, *args: None)
    names = {}
    for method in ("closed", "convex"):
        out = tmp_path / method
        write_usable(paper, out, (0.0,), 100.0, 0.7, workers=1, quiet=True, method=method,
                     bounds=((-200, 200), (-200, 200), (700, 900)))  # fmt: skip
        names[method] = _saved(out)
        assert len(names[method]) == 1
    assert names["closed"] != names["convex"]
    # the bounds reach the grid: every point of the answer inside them
    from helpers import cylinder_points

    box = ((-200, 200), (-200, 200), (700, 900))
    cyl = json.loads((tmp_path / "closed" / "usable.json").read_text())
    from workspace.design.usable import UsableCylinder

    pts = cylinder_points(UsableCylinder.from_dict(cyl), paper)
    assert len(pts) and (pts >= [lo for lo, _ in box]).all() and (pts <= [hi for _, hi in box]).all()
    # and by the bound (where forward kinematics checked the poses)
    write_usable(paper, tmp_path / "other-bound", (0.0,), 100.0, 0.5, workers=1, quiet=True,
                 bounds=((-200, 200), (-200, 200), (700, 900)))  # fmt: skip
    assert _saved(tmp_path / "other-bound") != names["closed"]
    # and the default method is the closed forms
    write_usable(paper, tmp_path / "default", (0.0,), 100.0, 0.7, workers=1, quiet=True,
                 bounds=((-200, 200), (-200, 200), (700, 900)))  # fmt: skip
    assert _saved(tmp_path / "default") == names["closed"]


def test_the_first_rotation_and_where_forward_kinematics_checks():
    import numpy as np

    from workspace.design.usable import first_rotation, nonlinear_for
    from workspace.design.usable_set import UsableSet
    from workspace.runs.grid import Grid

    grid = Grid(40.0, np.arange(3) * 40.0, np.arange(2) * 40.0, np.array([600.0, 640.0]), np.radians([30.0, 60.0]))
    first = first_rotation(grid)
    assert first.step == 40.0 and first.alpha.tolist() == [np.radians(30.0)]
    for axis in ("x", "y", "z"):
        assert getattr(first, axis).tolist() == getattr(grid, axis).tolist()
    # no bound: no pose needs its corners solved (none is judged by its errors); a bound: the poses within it
    assert nonlinear_for(UsableSet(grid)) == "none"
    assert nonlinear_for(UsableSet(grid, 0.5)) == (0.5, None)
    assert nonlinear_for(UsableSet(grid, None, 0.02)) == (None, 0.02)


def test_without_bounds_the_cylinders_errors_are_checked_by_forward_kinematics(paper):
    # no bound: no pose needed its corners to be usable, so the datasheet's errors are checked at the
    # cylinder's points and every rotation verified: the larger of the first-order and the exact errors,
    # computed here pose by pose (the first-order errors alone are smaller)
    import numpy as np
    from helpers import cylinder_points

    from workspace.robots.forward import nonlinear_errors

    cyl = usable_cylinder(paper, (0.0, 30.0), 80.0, workers=1)
    assert cyl.found and cyl.alpha_verified_step_deg == 1.875
    pts = cylinder_points(cyl, paper)
    first, true = [], []
    for a in np.radians(np.arange(0.0, 30.0 + 1.0, 1.875)):
        P = np.column_stack([pts, np.full(len(pts), a)])
        lin = paper.indices(P)["position_error_mm"]
        nl = nonlinear_errors(paper, P)
        first.append(lin)
        true.append(np.where(nl.solved, np.maximum(lin, nl.position_error_mm), np.inf))
    first, true = np.concatenate(first), np.concatenate(true)
    assert cyl.worst_position_error_mm == pytest.approx(true.max(), rel=1e-12) and true.max() > first.max()
    assert cyl.mean_position_error_mm == pytest.approx(true.mean(), rel=1e-9)


def test_usable_cylinder_checks_its_sizes_and_keeps_to_its_bounds(paper):
    from workspace.errors import ParameterError

    for kwargs, name in ((dict(min_diameter_mm=-1.0), "min_diameter_mm"), (dict(min_height_mm="80"), "min_height_mm")):
        with pytest.raises(ParameterError, match=f"^`{name}`: "):
            usable_cylinder(paper, (0.0,), 80.0, **kwargs)
    box = ((-200.0, 200.0), (-160.0, 240.0), (640.0, 800.0))
    cyl = usable_cylinder(paper, (0.0,), 40.0, 0.7, bounds=box)
    free = usable_cylinder(paper, (0.0,), 40.0, 0.7)
    assert cyl.found and cyl.volume_l < free.volume_l
    from helpers import cylinder_points

    # its grid points are the box's (the disc's stated radius reaches to below the next ring, outside the box)
    pts = cylinder_points(cyl, paper)
    assert (pts >= [lo for lo, _ in box]).all() and (pts <= [hi for _, hi in box]).all()
    assert not (cylinder_points(free, paper) <= [hi for _, hi in box]).all()


def test_a_cylinder_not_found_states_no_size(paper):
    import math

    for kwargs, reason in (
        (dict(min_diameter_mm=5000.0), "none as large as Ø >= 5000 mm"),
        (dict(min_diameter_mm=5000.0, min_height_mm=4000.0), "none as large as Ø >= 5000 mm and H >= 4000 mm"),
    ):
        cyl = usable_cylinder(paper, (0.0,), 80.0, 0.7, **kwargs)
        assert not cyl.found and cyl.reason == reason and cyl.front  # the front of every cylinder is still given
        sizes = (cyl.diameter_mm, cyl.height_mm, *cyl.center_mm, cyl.z_top_mm, cyl.z_bottom_mm, cyl.volume_l)
        assert all(isinstance(v, float) and math.isnan(v) for v in sizes)
        assert math.isnan(cyl.worst_position_error_mm) and math.isnan(cyl.mean_position_error_mm)
    # the belt too far below the grid: no layer to stand on, no front
    high = usable_cylinder(paper, (0.0,), 80.0, 0.7, anchor="belt", bounds=((-200, 200), (-200, 200), (500, 700)))
    assert not high.found and high.reason.startswith("the grid (z ")
    assert high.reason.endswith("mm) has no layer within a step above the pick height (930 mm)")
    assert high.front == [] and math.isnan(high.diameter_mm) and isinstance(high.center_mm[0], float)


def test_a_usable_folder_is_the_usable_commands_and_its_robots(tmp_path, paper):
    import dataclasses

    from workspace.design.fit import write_fit
    from workspace.design.task_cylinder import TaskCylinder
    from workspace.errors import ParameterError

    out = tmp_path / "u"
    write_usable(paper, out, (0.0,), 100.0, 0.7, workers=1, quiet=True)
    middle = TaskCylinder(200.0, 80.0, z_top_mm=560.0, anchor="none")
    write_fit(paper, out, middle, (0.0,), 40.0, 0.7, workers=1, quiet=True)
    with pytest.raises(ParameterError, match="different robot"):
        write_usable(dataclasses.replace(paper, name="other"), out, (0.0,), 100.0, 0.7, workers=1, quiet=True)
    # a delta3's file has no rotation keys
    d3 = tmp_path / "d3"
    write_usable(Robot.delta3(), d3, (0.0,), 150.0, 0.2, workers=1, quiet=True)
    doc = json.loads((d3 / "usable.json").read_text())
    assert doc["diameter_mm"] > 0 and not [k for k in doc if "orientation" in k or "alpha" in k]


def test_a_cylinder_says_its_errors_came_from_the_closed_forms_unless_told(paper):
    import numpy as np
    from helpers import usable_set

    from workspace.design.usable import cylinder_of

    acc = usable_set(np.ones((3, 5, 5), dtype=bool), 40.0)
    assert cylinder_of(acc, paper, (0.0,)).method == "closed"
    assert cylinder_of(acc, paper, (0.0,), method="convex").method == "convex"
