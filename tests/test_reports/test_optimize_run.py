"""reports.optimize's run and writing (``run_optimization``, ``_run``, ``_write``) on a search of four designs in
one generation, in about ten seconds: each file's numbers against the designs measured again here (outside the
run), the ranking and the template against rules written here, the check words from the caller's function, the
progress on stderr, the rerun that replays, and the folders the run refuses before work (the command line and a
real study are ``test_optimize.py``'s)."""

import copy
import csv
import json
import math
import shutil
import tomllib

import pytest
from helpers import record_bars, task_doc
from test_optimize import _files, _rows
from test_optimize_parts import _dominates_by_hand as _dominates

from reports import optimize
from workspace.design.candidate import evaluate_design, evaluate_template, template_design
from workspace.design.task_file import parse_task
from workspace.errors import InputError

#: four designs, one generation, a 160 mm search grid re-checked at 80 mm: the run's every step, in seconds
DOC = task_doc(
    **{
        "task.alpha_deg": [0.0, 10.0],
        "task.step_mm": 160.0,
        "search.population": 4,
        "search.generations": 1,
        "objectives.maximize": ["usable_volume_l"],
        "objectives.minimize": ["footprint_mm", "worst_position_error_mm"],
    }
)
SEED = 5


def _check(task, robot_file, step):
    """The caller's check words (run_optimization must use these, not its own)."""
    return f"CHECK {robot_file} AT {step!r} OF {len(task.names)}"


@pytest.fixture(scope="module")
def task():
    return parse_task(DOC)


def _same(a, b):
    """Equal, NaN equal to NaN (a value the design does not have)."""
    return a == b or (math.isnan(a) and math.isnan(b))


def _value(cell):
    return math.nan if cell == "" else float(cell)


def _the_files_and_nothing_else(out, summary):
    n = len(summary["front"])
    assert n >= 1
    expected = set(optimize.FIXED) | {f"designs/{k}.toml" for k in range(1, n + 1)}
    names = {k for k in _files(out) if not k.startswith((".", "figures/"))}
    assert names == expected
    assert (out / optimize.LOG).is_file() and len((out / optimize.LOG).read_text().splitlines()) == 4 + n + 2
    # the manifest lists every file of the run, the report's drawings included, and only those
    manifest = json.loads((out / ".deltasens-manifest.json").read_text())
    assert manifest["files"] == sorted(k for k in _files(out) if not k.startswith("."))
    assert {k for k in manifest["files"] if k.startswith("figures/")}
    assert json.loads((out / "summary.json").read_text()) == json.loads(json.dumps(summary))


STEPS = ((160.0, "search"), (80.0, "fine"))


def _measured_again(summary, task) -> dict:
    """The front's designs and the template measured again here, outside the run, at both steps:
    {"search" | "fine": ([evaluation per front row], template's evaluation)}."""
    designs = [tuple(e["design"].values()) for e in summary["front"]]
    return {
        key: ([evaluate_design(task, d, step) for d in designs], evaluate_template(task, step)) for step, key in STEPS
    }


def _each_row_is_its_design_measured_again_at_both_steps(out, summary, task, again_at):
    rows = _rows(out)
    assert [int(r["rank"]) for r in rows] == list(range(1, len(rows) + 1)) == [e["rank"] for e in summary["front"]]
    for k, (row, entry) in enumerate(zip(rows, summary["front"])):
        design = tuple(float(row[name]) for name in task.names)
        assert entry["design"] == dict(zip(task.names, design)) and entry["file"] == f"designs/{row['rank']}.toml"
        for step, key in STEPS:
            again = again_at[key][0][k]
            assert again.design == design
            tag = f"@{step:g}mm"
            assert row["feasible" + tag] == str(int(again.feasible)) and row["reason" + tag] == again.reason
            assert entry[key]["feasible"] == again.feasible and entry[key]["reason"] == again.reason
            for name in task.reported():
                assert _same(_value(row[name + tag]), again.values[name]), (row["rank"], name, step)
                stored = entry[key]["values"][name]
                assert _same(math.nan if stored is None else stored, again.values[name])


def _the_ranking_follows_the_fine_values(task, again_at):
    fine = again_at["fine"][0]
    # feasible first, then the non-dominated layers peeled one by one, then the first objective
    layer, left, depth = {}, [i for i, f in enumerate(fine) if f.feasible], 0
    while left:
        top = [i for i in left if not any(_dominates(task, fine[j], fine[i]) for j in left)]
        layer.update(dict.fromkeys(top, depth))
        left, depth = [i for i in left if i not in top], depth + 1
    name, sense = task.objectives[0]
    keys = [
        (not f.feasible, layer.get(i, len(fine)), (1 if sense == "min" else -1) * f.values[name])
        for i, f in enumerate(fine)
    ]
    assert keys == sorted(keys)


def _the_template_beside_the_front(summary, task, again_at):
    template = summary["template"]
    assert template["design"] == dict(zip(task.names, template_design(task)))
    for _, key in STEPS:
        again = again_at[key][1]
        assert template[key]["feasible"] == again.feasible and template[key]["reason"] == again.reason
        for name in task.reported():
            stored = template[key]["values"][name]
            assert _same(math.nan if stored is None else stored, again.values[name]), (key, name)
    fine, t_fine = again_at["fine"]
    expected = [e["rank"] for e, f in zip(summary["front"], fine) if _dominates(task, f, t_fine)]
    assert template["dominated_by"] == expected
    assert summary["steps_mm"] == [160.0, 80.0] and summary["seed"] == SEED and summary["evaluations"] == 4


def _the_design_files_and_the_check_words_are_the_callers(out, summary, task):
    assert summary["check"] == "CHECK designs/RANK.toml AT 160.0 OF 2"
    for entry in summary["front"]:
        rank = entry["rank"]
        text = (out / "designs" / f"{rank}.toml").read_text()
        head = [line for line in text.splitlines() if line.startswith("#")]
        assert head[0] == f"# Design {rank} of the front of a deltasens synthesis (seed {SEED})."
        assert head[1] == f"# Check it: CHECK designs/{rank}.toml AT 160.0 OF 2"
        doc = tomllib.loads(text)
        assert doc["name"] == f"design-{rank}"
        assert [doc["geometry"][name] for name in task.names] == list(entry["design"].values())


def _the_history_is_the_search(out, summary, task):
    with open(out / "history.csv") as f:
        history = list(csv.DictReader(f))
    assert [h["evaluation"] for h in history] == ["1", "2", "3", "4"] and {h["generation"] for h in history} == {"1"}
    designs = [tuple(float(h[n]) for n in task.names) for h in history]
    assert summary["distinct_designs"] == len(set(designs)) == 4
    assert summary["feasible_designs"] == sum(h["feasible"] == "1" for h in history)
    for h, design in zip(history, designs):
        again = evaluate_design(task, design, 160.0)
        assert h["feasible"] == str(int(again.feasible)) and h["reason"] == again.reason
    # the front is drawn from the search's designs
    assert {tuple(e["design"].values()) for e in summary["front"]} <= set(designs)


def test_a_run_its_files_and_a_rerun_that_replays_them(task, tmp_path, capsys, monkeypatch):
    """One test, so that mutation testing sees it reach the run: the run (quiet, through a symlink), each file's
    numbers, then a rerun (not quiet) that replays every evaluation to the same files."""
    bars = record_bars(monkeypatch)
    out, link = tmp_path / "out", tmp_path / "link"
    out.mkdir()
    link.symlink_to(out)
    summary = optimize.run_optimization(task, link, seed=SEED, workers=1, quiet=True, check=_check)
    assert capsys.readouterr().err == "" and bars and all(q is True for q in bars)
    assert json.loads((out / ".deltasens-manifest.json").read_text())["kind"] == "optimize"
    _the_files_and_nothing_else(out, summary)
    again_at = _measured_again(summary, task)
    _each_row_is_its_design_measured_again_at_both_steps(out, summary, task, again_at)
    _the_ranking_follows_the_fine_values(task, again_at)
    _the_template_beside_the_front(summary, task, again_at)
    _the_design_files_and_the_check_words_are_the_callers(out, summary, task)
    _the_history_is_the_search(out, summary, task)
    # summary.json for a reader: indented by one, its keys sorted
    text = (out / "summary.json").read_text()
    assert text.startswith('{\n "') and text.endswith("}\n") and '\n  "evaluations"' not in text
    keys = [line.split('"')[1] for line in text.splitlines() if line.startswith(' "')]
    assert keys == sorted(keys) and len(keys) == len(summary)

    before = _files(out)
    bars.clear()
    again = optimize.run_optimization(task, link, seed=SEED, workers=1, quiet=False, check=_check)
    err = capsys.readouterr().err
    n = len(summary["front"])
    assert f"deltasens: {str(link)!r} is a symlink: writing into {str(out.resolve())!r}" in err
    assert f"deltasens: resuming: {4 + n + 2} evaluations were saved by an earlier run; replaying them" in err
    assert "deltasens: generation 1/1: 4 evaluations (0 computed, 4 replayed or repeated)" in err  # the search's
    assert f"deltasens: re-checking the {n} designs of the front and the template at 80 mm" in err
    assert False in bars  # the designs' bar (the figures' never shows: the report draws them beside its text)
    assert again == summary and _files(out) == before


@pytest.fixture(scope="module")
def earlier(task, tmp_path_factory):
    """The folder of an earlier run of the task, for the refusals (each test works on a copy)."""
    out = tmp_path_factory.mktemp("earlier") / "out"
    optimize.run_optimization(task, out, seed=SEED, workers=1, quiet=True, check=_check)
    return out


def test_a_task_no_design_meets_still_writes_its_report(tmp_path, capsys):
    """And with the documented defaults: seed 1, and progress on stderr."""
    doc = copy.deepcopy(DOC)
    doc["task"]["max_position_error_mm"] = 1e-6
    strict = parse_task(doc)
    summary = optimize.run_optimization(strict, tmp_path / "o", workers=1, check=_check)
    err = capsys.readouterr().err
    assert summary["seed"] == 1 and "deltasens: generation 1/1: 4 evaluations (4 computed" in err
    assert "deltasens: re-checking the 0 designs of the front and the template at 80 mm" in err
    assert summary["front"] == [] and (tmp_path / "o" / "report.md").is_file()
    assert summary["check"] == "CHECK designs/RANK.toml AT 160.0 OF 2"


@pytest.mark.parametrize("name", ["front.csv", "report.md", "designs/1.toml", "designs/9.toml", "figures/mine.png"])
def test_a_users_file_among_the_outputs_is_refused_before_work(earlier, task, tmp_path, name):
    # the last run's folder, with a file of the user's among its outputs (a new one, or one of ours edited)
    out = tmp_path / "o"
    shutil.copytree(earlier, out)
    (out / name).write_text("mine")
    before = _files(out)
    with pytest.raises(InputError, match=f"already holds {name!r}"):
        optimize.run_optimization(task, out, seed=SEED, workers=1, quiet=True, check=_check)
    assert _files(out) == before


@pytest.mark.parametrize("seed, workers, words", [(-1, 1, "`seed`"), (1.5, 1, "`seed`"), (1, 0, "`workers`")])
def test_bad_seed_or_workers_refused_before_the_folder_is_read(earlier, task, tmp_path, seed, workers, words):
    out = tmp_path / "o"
    shutil.copytree(earlier, out)
    (out / "front.csv").write_text("mine")  # the folder would be refused too: the arguments are checked first
    before = _files(out)
    with pytest.raises(InputError, match=words):
        optimize.run_optimization(task, out, seed=seed, workers=workers, quiet=True)
    assert _files(out) == before


def test_a_folder_of_another_task_is_refused_before_work(earlier, tmp_path):
    out = tmp_path / "o"
    shutil.copytree(earlier, out)
    before = _files(out)
    other = copy.deepcopy(DOC)
    other["task"]["alpha_deg"] = [0.0, 20.0]
    with pytest.raises(InputError, match="holds the optimize of a different task"):
        optimize.run_optimization(parse_task(other), out, seed=SEED, workers=1, quiet=True, check=_check)
    assert _files(out) == before
