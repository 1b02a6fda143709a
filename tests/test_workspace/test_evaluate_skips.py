"""The pipeline keeps the indices only where they are kept, and asks of the other reachable poses only whether
K is singular (a cheap certificate, the closed forms where it is silent): its masks and indices against those of
every index at every reachable pose, built in the test from the filters and the indices of K, on robots with
parallel singularities in and out of collisions."""

import dataclasses

import numpy as np
import pytest

from workspace import Robot
from workspace.filters.classify import classify
from workspace.filters.evaluate import INDEX_NAMES, MASK_NAMES, NONLINEAR_NAMES, evaluate_poses, variables
from workspace.robots.capability import capability_of_K
from workspace.robots.indices import indices_of_K, surely_not_singular


def _reference(robot, P, indices_on):
    """Masks and first-order indices with every index computed at every reachable pose."""
    st = classify(robot, P, with_K=True)
    reach = st["reachable"]
    ind = indices_of_K(robot, st["K"][reach])
    cap = capability_of_K(robot, st["K"][reach])  # the drives' figures, at every reachable pose too
    assert cap.pop("certified").all()
    ind.update(cap)
    parallel = np.zeros_like(reach)
    parallel[reach] = ind["parallel_singular"]
    theo = reach & ~parallel
    out = {"reachable": reach, "singular": parallel, "theoretical": theo}
    for name in ("within_limits", "link_collision", "conveyor_collision", "collision_free"):
        out[name] = st[name] & theo
    keep = out[indices_on]
    for name in (n for n in INDEX_NAMES if n in variables(robot) and n not in NONLINEAR_NAMES):
        arr = np.full(reach.shape, np.nan, dtype=np.float32)
        arr[keep] = ind[name][keep[reach]]
        out[name] = arr
    return out


def _robots():
    delta3 = Robot.delta3()
    return {
        "coinciding chains (every pose singular, every pose in a collision)": Robot(base_angles=(0.0,) * 4),
        "no platform offsets (the axis singular)": Robot(platform_offsets=(0.0,) * 4),
        "the paper's": Robot.paper(),
        "a delta3 of coinciding chains": dataclasses.replace(delta3, base_angles=(0.0,) * 3),
        "the delta3": delta3,
    }


@pytest.mark.parametrize("name", list(_robots()))
@pytest.mark.parametrize("indices_on", ["collision_free", "theoretical"])
def test_the_skipped_indices_change_no_answer(rng, name, indices_on):
    robot = _robots()[name]
    n = 6000
    P = np.column_stack([rng.uniform(-900, 900, (n, 2)), rng.uniform(100, 1500, n), rng.uniform(-3.2, 3.2, n)])
    P[: n // 3, :2] = 0.0  # on the axis, where a robot without offsets is singular
    P[: n // 3, 3] = 0.0
    if not robot.turns:
        P[:, 3] = 0.0
    got = evaluate_poses(robot, P, indices_on=indices_on, nonlinear="none")
    ref = _reference(robot, P, indices_on)
    for key in ref:
        np.testing.assert_array_equal(got[key], ref[key], err_msg=key)
    # what the test is about: singular poses the indices are not kept at, and poses the certificate left open
    st = classify(robot, P, with_K=True)
    reach = st["reachable"]
    silent = ~surely_not_singular(robot, st["K"][reach])
    assert reach.sum() > 1000 and (silent.mean() < 0.01 or ref["singular"].any())
    if "singular" in name:
        assert (ref["singular"] & ~st["collision_free"]).sum() > 100
        assert set(MASK_NAMES) <= set(got)


def test_the_pipeline_keeps_the_drives_figures_where_it_keeps_the_indices(rng):
    """evaluate_poses's capability is robot_capability's at the kept poses, NaN elsewhere and when not asked for;
    a delta3's has no rotation figures; the flag is checked before work."""
    from workspace.errors import ParameterError
    from workspace.robots.capability import robot_capability

    robot = Robot.paper()
    P = np.column_stack([rng.uniform(-600, 600, (3000, 2)), rng.uniform(400, 1200, 3000), rng.uniform(-1, 1, 3000)])
    got = evaluate_poses(robot, P, dtype=np.float64, nonlinear="none")
    ref = robot_capability(robot, P)
    keep = got["collision_free"]
    assert 300 < keep.sum() < 2700
    for name in ("tool_speed_m_s", "tool_force_N", "tool_rotation_speed_deg_s", "tool_torque_Nm"):
        np.testing.assert_allclose(got[name][keep], getattr(ref, name)[keep], rtol=1e-12, err_msg=name)
        assert np.isnan(got[name][~keep]).all()
    none = evaluate_poses(robot, P, nonlinear="none", capability=False)
    assert np.isnan(none["tool_speed_m_s"]).all() and (none["sigma_p_2_2"][keep] > 0).all()
    three = evaluate_poses(Robot.delta3(), np.array([[0.0, 0.0, 1000.0, 0.0]]))
    assert "tool_force_N" in three and "tool_torque_Nm" not in three and three["tool_force_N"][0] > 0
    with pytest.raises(ParameterError, match="capability"):
        evaluate_poses(robot, P, capability="yes")


def test_an_uncertified_capability_is_counted_as_not_certified(rng, monkeypatch):
    """With --method convex a pose whose capability programs fail their certificate has NaN figures and the
    solver code "not certified", so that the sweeps' counts and messages cover the capability too."""
    from sensitivity import capability as cap_module
    from workspace.filters.evaluate import SOLVER_CODES, SOLVER_STATUS

    robot = Robot.paper()
    P = np.array([[0.0, 0.0, 900.0, 0.0], [0.0, 0.0, 850.0, 0.3]])
    good = evaluate_poses(robot, P, method="convex", nonlinear="none")
    assert (good[SOLVER_STATUS] == SOLVER_CODES["ok"]).all() and np.isfinite(good["tool_force_N"]).all()
    real = cap_module._statics_lps
    monkeypatch.setattr(cap_module, "_statics_lps", lambda *a: (real(*a)[0], np.zeros(len(a[0]), dtype=bool)))
    bad = evaluate_poses(robot, P, method="convex", nonlinear="none")
    assert (bad[SOLVER_STATUS] == SOLVER_CODES["not certified"]).all()
    assert np.isnan(bad["tool_force_N"]).all() and np.isnan(bad["tool_speed_m_s"]).all()
    np.testing.assert_array_equal(bad["sigma_p_2_2"], good["sigma_p_2_2"])  # the sensitivities are as they were


@pytest.mark.parametrize("robot", [Robot.paper(), Robot.delta3()], ids=["paper", "delta3"])
def test_the_variables_asked_for_are_those_of_the_whole_answer(rng, robot):
    """``names`` gives those variables of the full answer, bit for bit and in the order asked, and no others;
    a name the robot's results lack, or a string, is refused before work."""
    from workspace.design.usable_set import needed
    from workspace.errors import ParameterError

    P = np.column_stack([rng.uniform(-500, 500, (2000, 2)), rng.uniform(500, 1100, 2000), rng.uniform(-1, 1, 2000)])
    if not robot.turns:
        P[:, 3] = 0.0
    for nonlinear in ("none", (0.5, 1.0)):
        full = evaluate_poses(robot, P, nonlinear=nonlinear, capability=False)
        assert full["collision_free"].sum() > 100
        for names in (needed(robot), ("linear_model", "reachable"), variables(robot)[::-1]):
            got = evaluate_poses(robot, P, nonlinear=nonlinear, capability=False, names=names)
            assert list(got) == list(names)
            for name in names:
                np.testing.assert_array_equal(got[name], full[name], err_msg=name)
                assert got[name].dtype == full[name].dtype
    bad_names = ("collision_free", ("tool_torque_Nm",) if not robot.turns else ("no such name",), [3])
    for bad in (*bad_names, iter(["reachable"]), ("reachable", "reachable")):  # a generator, a name twice
        with pytest.raises(ParameterError, match="^`names`: expected a list of distinct variable names among"):
            evaluate_poses(robot, P, names=bad)
