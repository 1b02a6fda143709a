"""A fit check's answer (workspace.design.fit_record.CylinderFit) in JSON and in words, on answers written here:
every state of its errors (numbers, none, beyond the linear model), a platform that does not turn, the drives'
conditions and guarantee, the pick height; the lines as the command line prints them."""

import dataclasses
import math

from workspace.design.fit_record import CylinderFit

FIT = CylinderFit(
    fits=True,
    worst_position_error_mm=0.1234,
    worst_orientation_error_deg=0.01876,
    margin_mm=0.3766,
    limiting="accuracy at (0, 0, 930 mm, 45 deg)",
    failures={},
    center_mm=(0.0, 0.0),
    z_top_mm=850.0,
    z_bottom_mm=930.0,
    diameter_mm=300.0,
    height_mm=80.0,
    anchor="belt",
    pick_height_mm=930.0,
    alpha_deg=(0.0, 45.0),
    alpha_verified_step_deg=1.40625,
    step_mm=40.0,
    points=21,
    poses=1029,
    max_position_error_mm=0.5,
    max_orientation_error_deg=None,
    actuator_error_arcsec=(36.0000000001, 7.2000000000004, 36.0, 36.0),
)


def test_a_fit_in_words():
    assert FIT.words().splitlines() == [
        "task cylinder Ø 300 x 80 mm, z 850-930 mm (on the belt), centre (0, 0), rotation 0 to 45 deg (verified "
        "every 1.41 deg): fits",
        "worst position error 0.123 mm, rotation error 0.0188 deg (margin +0.377 mm to 0.5 mm)",
        "limiting: accuracy at (0, 0, 930 mm, 45 deg)",
        "pick height (tool tip on the belt): z 930 mm",
        "checked at 21 points (40 mm apart), 1,029 poses",
    ]


def test_a_fit_in_json():
    doc = FIT.to_dict()
    assert "turns" not in doc and doc["beyond_linear_model"] is False
    assert doc["center_mm"] == [0.0, 0.0] and doc["alpha_deg"] == [0.0, 45.0] and doc["failures"] == {}
    assert doc["actuator_error_arcsec"] == [36.0, 7.2, 36.0, 36.0]  # to a billionth of an arcsecond
    assert doc["worst_position_error_mm"] == 0.1234 and doc["margin_mm"] == 0.3766
    assert doc["worst_capability"] is None and doc["min_speed_m_s"] is None
    fields = {f.name for f in dataclasses.fields(CylinderFit)} - {"turns"}
    assert set(doc) == fields | {"beyond_linear_model"}


def test_a_cylinder_out_of_reach_has_no_errors():
    out = dataclasses.replace(
        FIT,
        fits=False,
        worst_position_error_mm=math.nan,
        worst_orientation_error_deg=math.nan,
        margin_mm=math.nan,
        limiting="out of reach at (-320, 320, 930 mm, 0 deg)",
        failures={"out of reach": 1240, "collision with the conveyor": 3},
        anchor="none",
        center_mm=(50.0, -20.0),
        alpha_verified_step_deg=None,
    )
    lines = out.words().splitlines()
    assert lines[0] == (
        "task cylinder Ø 300 x 80 mm, z 850-930 mm, centre (50, -20), rotations 0, 45 deg (checked at those only): "
        "does not fit"
    )
    assert lines[1:4] == [
        "worst errors: none (some pose of the cylinder is out of reach or singular)",
        "fails first: out of reach at (-320, 320, 930 mm, 0 deg)",
        "failing poses: 1,240 out of reach, 3 collision with the conveyor",
    ]
    doc = out.to_dict()
    assert doc["worst_position_error_mm"] is None and doc["worst_orientation_error_deg"] is None
    assert doc["margin_mm"] is None and doc["beyond_linear_model"] is False and doc["fits"] is False


def test_an_error_beyond_the_linear_model_is_no_number():
    beyond = dataclasses.replace(FIT, fits=False, worst_position_error_mm=math.inf, margin_mm=-math.inf)
    assert beyond.words().splitlines()[1] == (
        "worst errors: beyond the linear model (some corner of the actuator-error box has no pose)"
    )
    doc = beyond.to_dict()
    assert doc["worst_position_error_mm"] is None and doc["margin_mm"] is None and doc["beyond_linear_model"] is True


def test_no_bound_no_margin_no_limiting_line():
    free = dataclasses.replace(FIT, margin_mm=math.nan, max_position_error_mm=None, limiting="", pick_height_mm=None)
    lines = free.words().splitlines()
    assert lines[1] == "worst position error 0.123 mm, rotation error 0.0188 deg"
    assert not any(line.startswith(("limiting", "fails first", "pick height")) for line in lines)
    assert free.to_dict()["margin_mm"] is None and free.to_dict()["pick_height_mm"] is None


def test_a_platform_that_does_not_turn_states_no_rotation():
    d3 = dataclasses.replace(FIT, turns=False, alpha_deg=(0.0,), alpha_verified_step_deg=None,
                             worst_orientation_error_deg=math.nan)  # fmt: skip
    lines = d3.words().splitlines()
    assert lines[0] == "task cylinder Ø 300 x 80 mm, z 850-930 mm (on the belt), centre (0, 0): fits"
    assert lines[1] == "worst position error 0.123 mm (margin +0.377 mm to 0.5 mm)"
    doc = d3.to_dict()
    for key in ("worst_orientation_error_deg", "alpha_deg", "alpha_verified_step_deg", "max_orientation_error_deg"):
        assert key not in doc  # absent, not null
    assert doc["worst_position_error_mm"] == 0.1234


def test_the_drives_asked_and_guaranteed_in_words():
    cap = {
        "tool_speed_m_s": 2.0844,
        "tool_force_N": 237.93,
        "tool_rotation_speed_deg_s": 1284.2,
        "tool_torque_Nm": 33.77,
    }
    asked = dataclasses.replace(FIT, min_speed_m_s=1.5, min_force_N=200.0, worst_capability=cap)
    lines = asked.words().splitlines()
    assert "asked of every pose: the tool at least 1.5 m/s and 200 N in every direction" in lines
    assert (
        "the drives guarantee at every pose checked, in every direction: at least 2.08 m/s, 237.9 N, "
        "1284 deg/s about z, 33.77 N m about z"
    ) in lines
    one = dataclasses.replace(FIT, min_force_N=150.0).words().splitlines()
    assert "asked of every pose: the tool at least 150 N in every direction" in one
    assert asked.to_dict()["worst_capability"] == cap and asked.to_dict()["min_force_N"] == 200.0
