"""The seeded search of a synthesis gives the full sweep's answer, bit for bit (docs/model.md, section 14).

* on many designs, the cylinder, its errors, its verified spacing and the feasibility equal those of the
  full sweep of the whole box (``workspace.design.grown.swept``, the path ``usable`` takes);
* the choice among equal cylinders is kept by subsets (what lets a superset's best stand for the set's);
* the lattice is hit by every cylinder as large as asked, checked by brute force on small grids.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_design_oracles import usable_masks

from workspace.design.candidate import _sizes, robot_document, rounded
from workspace.design.cylinders import best_candidate, candidate_mask, fits, largest_cylinders
from workspace.design.grown import box, grown, swept
from workspace.design.seeded import lattice
from workspace.design.task_file import parse_task
from workspace.robots.robot import Robot
from workspace.units import from_degrees

#: What only the full sweep gives (the seeded search knows the set where its answer needed, and says so).
WHOLE_SET = {"usable_points", "usable_volume_l", "front", "points_removed_by_uncertified", "whole_set"}


def _task(step, alpha=(0.0, 30.0, 60.0, 90.0), d_min=200.0, h_min=80.0, anchor="none"):
    return parse_task(
        {
            "robot": "paper",
            "vary": {
                "base_radius_mm": [200.0, 400.0],
                "upper_arm_mm": [250.0, 500.0],
                "forearm_mm": [600.0, 1000.0],
                "platform_offset_deg": [0.0, 30.0],
            },
            "task": {
                "alpha_deg": list(alpha),
                "max_position_error_mm": 0.5,
                "step_mm": step,
                "min_diameter_mm": d_min,
                "min_height_mm": h_min,
                "anchor": anchor,
            },
            "objectives": {"maximize": ["cylinder_volume_l"], "minimize": ["worst_position_error_mm"]},
        }
    )


def built(task, design):
    """The rounded design, its robot and the sizes an evaluation starts from (NaN for every value not yet had)."""
    x = rounded(task, design)
    doc = robot_document(task, x)
    sizes = {n: float("nan") for n in task.reported()} | _sizes(doc["geometry"])
    return x, Robot.from_dict(doc), sizes


def _both(task, design, step):
    x, robot, sizes = built(task, design)
    seeded = grown(task, robot, x, step, sizes)
    full = swept(task, robot, x, step, sizes, box(robot, step, from_degrees(task.alpha_deg)))
    return seeded, full


@pytest.mark.parametrize(
    "step, alpha, d_min, h_min, n, seed, anchor",
    [
        (40.0, (0.0, 30.0, 60.0, 90.0), 200.0, 80.0, 16, 0, "none"),  # the example task
        (40.0, (0.0, 45.0), 120.0, 40.0, 12, 1, "none"),  # a sparser lattice: smaller minimum
        (40.0, (-30.0, 0.0, 30.0), 300.0, 120.0, 12, 2, "none"),
        (60.0, (0.0,), 180.0, 60.0, 16, 3, "none"),  # one angle: no range to verify
        (40.0, (-30.0, 0.0, 30.0), 160.0, 80.0, 12, 4, "belt"),  # standing on the belt
    ],
)
def test_the_seeded_search_gives_the_full_sweeps_answer(step, alpha, d_min, h_min, n, seed, anchor):
    task = _task(step, alpha, d_min, h_min, anchor)
    rng = np.random.default_rng(seed)
    feasible = 0
    for _ in range(n):
        seeded, full = _both(task, tuple(rng.uniform(task.lower, task.upper)), step)
        assert seeded.feasible == full.feasible, (seeded.reason, full.reason)
        if not full.feasible:
            continue
        feasible += 1
        assert seeded.values == full.values  # exactly: the errors folded in the full sweep's order
        a = {k: v for k, v in seeded.cylinder.items() if k not in WHOLE_SET}
        b = {k: v for k, v in full.cylinder.items() if k not in WHOLE_SET}
        assert a == b
        assert seeded.cylinder["whole_set"] is False and seeded.cylinder["usable_points"] is None
        if anchor == "belt":
            assert seeded.cylinder["anchor"] == "belt" and seeded.cylinder["z_bottom_mm"] == 920.0
    assert feasible >= 3  # the comparison met real cylinders


@pytest.mark.slow
def test_the_seeded_search_at_the_fine_step_of_the_example():
    task = _task(20.0)
    rng = np.random.default_rng(11)
    for _ in range(4):
        seeded, full = _both(task, tuple(rng.uniform(task.lower, task.upper)), 20.0)
        assert seeded.feasible == full.feasible and seeded.values == full.values or not full.feasible


@settings(max_examples=200, deadline=None)
@given(usable_masks(), st.integers(0, 2**32 - 1))
def test_a_subset_that_keeps_the_best_cylinder_keeps_the_choice(mask, seed):
    # the best of a set, if all of it survives in a subset, is the subset's best: same disc, same centre
    step = 10.0
    best = best_candidate(largest_cylinders(mask), step)
    if best is None:
        return
    rng = np.random.default_rng(seed)
    keep = candidate_mask(mask.shape, best)
    subset = mask & (keep | (rng.random(mask.shape) < 0.7))
    assert best_candidate(largest_cylinders(subset), step) == best


def _holds_lattice_point(c, lxy, lz) -> bool:
    iy, ix = np.ogrid[-20:21, -20:21]
    disc = iy**2 + ix**2 <= c.radius2
    for dz in range(c.bottom - c.top + 1):
        for y, x in zip(*np.nonzero(disc)):
            if (c.top + dz) % lz == 0 and (c.iy + y - 20) % lxy == 0 and (c.ix + x - 20) % lxy == 0:
                return True
    return False


@pytest.mark.parametrize("step, d_min, h_min", [(40.0, 200.0, 80.0), (20.0, 200.0, 80.0), (10.0, 95.0, 33.0)])
def test_every_cylinder_as_large_as_asked_holds_a_lattice_point(step, d_min, h_min):
    from workspace.design.cylinders import Candidate

    lxy, lz = lattice(step, d_min, h_min)
    assert lxy >= 3 and lz >= 2
    sums = {i * i + j * j for i in range(9) for j in range(9)}  # a candidate's r2 is a sum of two squares
    for r2 in sorted(v for v in sums if v < 60):
        for h in range(0, 12):
            c = Candidate(5, 5 + h, r2, 7, 3)
            if not fits(c, step, d_min, h_min):
                continue
            for oy, ox, oz in ((0, 0, 0), (1, 2, 1), (3, 4, 2), (6, 5, 4)):  # wherever it stands
                moved = Candidate(c.top + oz, c.bottom + oz, r2, c.iy + oy, c.ix + ox)
                assert _holds_lattice_point(moved, lxy, lz), (r2, h, oy, ox, oz)
    assert lattice(step, None, h_min) is None and lattice(step, d_min, None) is None
    assert math.isclose(lattice(40.0, 200.0, 80.0)[0], 5)  # r2 >= 6.25 steps^2: discs of r2 8, the 5 x 5 block


def test_the_check_command_gives_back_a_belt_anchored_design_exactly():
    from reports.cli import usable_command
    from workspace import usable_cylinder
    from workspace.design.candidate import evaluate_design
    from workspace.errors import TaskFileError

    task = _task(40.0, (-30.0, 0.0, 30.0), 160.0, 80.0, "belt")
    words = usable_command(task, "designs/1.toml", 40.0)
    assert "--anchor belt" in words and "--min-diameter 160" in words
    rng = np.random.default_rng(4)
    checked = 0
    while checked < 2:
        x = rounded(task, tuple(rng.uniform(task.lower, task.upper)))
        ev = evaluate_design(task, x)
        if not ev.feasible:
            continue
        robot = Robot.from_dict(robot_document(task, x))
        cyl = usable_cylinder(
            robot, task.alpha_deg, 40.0, 0.5, min_diameter_mm=160.0, min_height_mm=80.0, anchor="belt"
        )
        assert (cyl.volume_l, cyl.worst_position_error_mm, cyl.mean_position_error_mm) == (
            ev.values["cylinder_volume_l"],
            ev.values["worst_position_error_mm"],
            ev.values["mean_position_error_mm"],
        )
        checked += 1
    with pytest.raises(TaskFileError, match='`task.anchor`: expected "none" or "belt"'):
        _task(40.0, anchor="floor")
