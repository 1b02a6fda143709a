"""The commands on a delta3 robot file: no rotation anywhere (alpha left out or 0), translation-only numbers
that are the library's; a rotation asked of it is refused in one line, before any work; the report's sections
adapt (one rotation, no rotation indices) and say so."""

import json
import subprocess
import sys

import numpy as np
import pytest

from workspace import Robot
from workspace.robots.robot_file import to_toml


@pytest.fixture(scope="module")
def delta_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("d3") / "delta3.toml"
    path.write_text(to_toml(Robot.delta3().to_dict()))
    return str(path)


def _run(*args):
    return subprocess.run([sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True)


def test_pose_of_a_delta3(delta_file):
    done = _run("pose", "100", "-200", "1100", "--robot", delta_file, "--json", "--worst-case")
    assert done.returncode == 0, done.stderr
    res = json.loads(done.stdout)
    assert res["architecture"] == "delta3" and res["pose"] == {"x_mm": 100.0, "y_mm": -200.0, "z_mm": 1100.0}
    assert not [k for k in res if k.startswith("sigma_r") or "orientation" in k or k == "characteristic_length_mm"]
    assert "orientation_error_deg" not in res["nonlinear"] and set(res["worst_case"]) == {
        "sigma_p_2_2", "sigma_p_2_inf", "sigma_p_inf_2", "sigma_p_inf_inf"
    }  # fmt: skip
    ref = Robot.delta3().indices([100.0, -200.0, 1100.0])
    assert res["sigma_p_inf_2"] == pytest.approx(float(ref["sigma_p_inf_2"]), rel=1e-12)
    assert len(res["K"]) == 3 and len(res["K"][0]) == 3
    assert res["nonlinear"]["position_error_mm"] == pytest.approx(res["position_error_mm"], rel=1e-3)
    # alpha 0 is the same pose; the text says the platform translates only and names no rotation
    zero = json.loads(_run("pose", "100", "-200", "1100", "0", "--robot", delta_file, "--json", "--worst-case").stdout)
    assert zero == res
    text = _run("pose", "100", "-200", "1100", "--robot", delta_file).stdout
    assert "translates only" in text and "alpha" not in text and "rotation" not in text.replace("translation", "")


@pytest.mark.parametrize(
    "args, words",
    [
        (["pose", "0", "0", "1000", "30"], "ALPHA_DEG: a delta3 platform does not turn"),
        (["usable", "--step", "100", "--alpha", "0,30"], "--alpha: a delta3 platform does not turn"),
        (["usable", "--step", "100", "--max-rotation-error", "0.1"], "--max-rotation-error: a delta3 platform does"),
        (["usable", "--fit", "800x200", "--alpha", "15"], "--alpha: a delta3 platform does not turn"),
        (["report", "--step", "100", "--alpha", "0,45"], "--alpha: a delta3 platform does not turn"),
        (
            ["slice", "--z", "900", "--index", "sigma_r_inf_inf", "--out", "x.png"],
            "--index: expected one of sigma_p_2_2",
        ),
        (["slice", "--z", "900", "--alpha", "30", "--index", "dexterity"], "--alpha: a delta3 platform does not turn"),
    ],
)
def test_a_rotation_asked_of_a_delta3_is_refused(delta_file, args, words):
    done = _run(*args, "--robot", delta_file)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1 and words in done.stderr


def test_the_paper_robot_still_needs_its_rotation():
    done = _run("pose", "0", "0", "850")
    assert done.returncode == 2 and "ALPHA_DEG: expected the platform's rotation" in done.stderr


def test_the_workspace_of_a_delta3(delta_file, tmp_path):
    import csv

    import xarray as xr

    from workspace.filters.evaluate import evaluate_poses
    from workspace.runs.grid import Grid

    out = tmp_path / "ws"
    done = _run("workspace", "--robot", delta_file, "--step", "60", "--out", str(out), "--quiet", "--workers", "1")
    assert done.returncode == 0, done.stderr
    with xr.open_dataset(out / "workspace.nc") as ds:
        assert ds.attrs["architecture"] == "delta3" and ds.alpha.values.tolist() == [0.0]
        assert not [v for v in ds.data_vars if v.startswith("sigma_r") or "orientation" in v]
        free = ds["collision_free"].values[0].astype(bool)
        err = ds["position_error_mm"].values[0]
        xs, ys, zs = ds.x.values, ds.y.values, ds.z.values
    # the same grid's poses evaluated here, one array: the same poses free, the same errors
    g = Grid(60.0, xs, ys, zs, [0.0])
    Z, Y, X = np.meshgrid(zs, ys, xs, indexing="ij")
    P = np.stack([X, Y, Z, np.zeros_like(X)], axis=-1)
    ref = evaluate_poses(Robot.delta3(), P)
    np.testing.assert_array_equal(free, ref["collision_free"])
    np.testing.assert_allclose(err[free], ref["position_error_mm"][free], rtol=1e-6)
    assert 1000 < free.sum() and g.size == free.size
    with open(out / "cfw.csv") as f:
        (row,) = list(csv.DictReader(f))
    assert int(row["collision_free"]) == int(free.sum()) and float(row["alpha_deg"]) == 0.0


def test_a_delta3_sweep_has_one_rotation(delta_file):
    done = _run("workspace", "--robot", delta_file, "--alpha", "0,30")
    assert done.returncode == 2 and "--alpha: a delta3 platform does not turn" in done.stderr
    from workspace.errors import ParameterError
    from workspace.runs.sweep import plan

    with pytest.raises(ParameterError, match="`alpha`: a delta3 platform does not turn"):
        plan(Robot.delta3(), 100.0, [0.0, 0.5])


def test_a_delta3_sweep_resumes_from_its_chunks(tmp_path, monkeypatch):
    # its chunks hold no rotation variables, and read back whole all the same
    import workspace.runs.sweep as sw
    from workspace.runs.checkpoint import ChunkStore
    from workspace.runs.grid import Grid

    robot = Robot.delta3()
    grid = Grid.from_bounds(80.0, (-800, 800), (-800, 800), (600, 1500), [0.0])
    store = ChunkStore(tmp_path / "chunks")
    sw.sweep_to_store(robot, grid, store, workers=1, quiet=True)
    calls = []
    monkeypatch.setattr(sw, "evaluate_chunk", lambda *a, **k: calls.append(a) or {})
    sw.sweep_to_store(robot, grid, store, workers=1, quiet=True)
    assert calls == []  # every chunk read back


def test_a_slice_of_a_delta3(delta_file, tmp_path):
    from reports.slices import compute_slices

    out = tmp_path / "s.png"
    done = _run(
        "slice", "--z", "1100", "--index", "sigma_p_inf_2", "--step", "40", "--robot", delta_file, "--out", str(out)
    )
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (sl,) = compute_slices(Robot.delta3(), [1100.0], [0.0], 40.0, ((-1200, 1200), (-1200, 1200)), workers=1)
    assert sl["turns"] is False and not [k for k in sl if k.startswith("sigma_r") or "orientation" in k]
    free = sl["collision_free"]
    P = np.stack(np.meshgrid(sl["x"], sl["y"]), axis=-1)[free]
    pts = np.column_stack([P, np.full(len(P), 1100.0)])
    np.testing.assert_allclose(sl["sigma_p_inf_2"][free], Robot.delta3().indices(pts)["sigma_p_inf_2"], rtol=1e-9)


def test_usable_of_a_delta3(delta_file, tmp_path):
    from workspace.design.usable import usable_cylinder

    out = tmp_path / "u"
    args = ["--step", "100", "--max-error", "0.06", "--robot", delta_file, "--workers", "1"]
    done = _run("usable", *args, "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert not [k for k in doc if "alpha" in k or "orientation" in k]
    ref = usable_cylinder(Robot.delta3(), alpha_deg=(0,), step=100.0, max_position_error_mm=0.06, workers=1)
    assert doc == json.loads(json.dumps(ref.to_dict())) and doc == json.loads((out / "usable.json").read_text())
    text = _run("usable", *args, "--out", str(tmp_path / "t")).stdout
    assert text.startswith(f"usable cylinder: Ø {ref.diameter_mm:.0f} x {ref.height_mm:.0f} mm")
    assert "rotation" not in text and "alpha" not in text
    fit = json.loads(_run("usable", "--fit", "800x200", *args, "--out", str(tmp_path / "f"), "--json").stdout)
    assert "worst_orientation_error_deg" not in fit and fit["worst_position_error_mm"] > 0


def test_the_report_of_a_delta3(delta_file, tmp_path):
    out = tmp_path / "r"
    done = _run("report", "--robot", delta_file, "--step", "100", "--out", str(out), "--quiet", "--workers", "1",
                "--certificate-poses", "200")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "at alpha" not in done.stdout
    md = (out / "report.md").read_text()
    assert md.count("## ") == 11 and "A 3-DOF (3T) Clavel delta robot" in md and "4-DOF" not in md
    assert "sigma_r" not in md and "alpha [deg]" not in md and "all four sensitivities" in md
    assert "A delta3 platform does not turn: one row, and no figure against a rotation." in md
    figures = {p.stem for p in (out / "figures").glob("*.png")}
    assert {"eta", "global"}.isdisjoint(figures) and not [f for f in figures if "sigma_r" in f]
    assert {"map_sigma_p_inf_2", "robot", "sections", "usable_front"} <= figures
    summary = json.loads((out / "summary.json").read_text())
    # the slice heights of a delta3: half-way and three quarters down the grid's z range, to 10 mm
    z0, z1 = summary["grid"]["bounds_mm"]["z"]
    assert summary["slices"]["z_mm"] == [round((z0 + k * (z1 - z0)) / 10) * 10 for k in (0.5, 0.75)]
    (row,) = summary["global"]
    assert not [k for k in row if k.startswith("sigma_r")] and row["poses"] == summary["cfw"][0]["collision_free"]
    assert set(summary["certificate"]["max_relative_difference"]) == {
        "sigma_p_2_2", "sigma_p_2_inf", "sigma_p_inf_2", "sigma_p_inf_inf"
    }  # fmt: skip
    assert all("alpha_deg" not in u for u in summary["usable"])
    found = [u for u in summary["usable"] if u["height_mm"] is not None]
    assert found and all(set(u["worst_capability"]) == {"tool_speed_m_s", "tool_force_N"} for u in found)
    # section 11: the standard cycle (no turn) as the library computes it, and its map over the belt
    from workspace.motion.pick_place import standard_cycle

    robot = Robot.from_toml(delta_file)
    cycle = summary["cycle"]
    assert cycle["cycle_time_s"] == pytest.approx(standard_cycle(robot).cycle_time_s, rel=1e-12)
    heavy = next(p for p in cycle["payloads"] if p["payload_kg"] == 3.0)
    assert heavy["cycle_time_s"] == pytest.approx(standard_cycle(robot, payload_kg=3.0).cycle_time_s, rel=1e-12)
    assert cycle["map"]["positions"] == 100 and 0 < cycle["map"]["with_a_cycle"] <= 100
    assert 0 < cycle["map"]["fastest_s"] <= cycle["map"]["slowest_s"]
    assert {"cycle_joints", "cycle_map"} <= figures and "11. The standard pick-and-place cycle" in md

    def keys(doc):
        if isinstance(doc, dict):
            return set(doc) | {k for v in doc.values() for k in keys(v)}
        return {k for v in doc for k in keys(v)} if isinstance(doc, list) else set()

    assert not [k for k in keys(summary) if k.startswith("alpha") or "orientation" in k or k.startswith("sigma_r")]
    sources = {a["field"]: a["source"] for a in summary["assumptions"]}
    assert "paper" not in sources.values() and "indices.characteristic_length_mm" not in sources


def test_a_report_whose_what_if_grid_has_no_room_is_refused_before_work(tmp_path):
    # a small robot: the report's 100 mm grid has 3 points across, section 10's (2 x the step) would have 1
    doc = Robot.delta3().to_dict()
    doc["geometry"]["forearm_mm"] = 100.0
    path = tmp_path / "small.toml"
    path.write_text(to_toml(doc))
    done = _run("report", "--robot", str(path), "--step", "100", "--out", str(tmp_path / "r"), "--workers", "1")
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1
    assert "--step: section 10's what-if table is computed at 2 x the step" in done.stderr
    assert "sweeping" not in done.stderr and not (tmp_path / "r").exists()  # refused before the sweep
