"""workspace.design.synthesis's parts, each against a reference written here: pymoo's matrices from the
objectives' senses, the variables pressing against their ranges at the 2% line, the log's lines (torn, foreign,
a full disk), the runner's batches (each design once, the template as an item, the counts), the seed's range and
the progress line.  The evaluations are stand-ins (a design's values from its numbers), so nothing is swept."""

import errno
import json
import math

import numpy as np
import pytest
from helpers import record_run
from test_synthesis import task_doc

import workspace.design.synthesis as synthesis
from workspace.design.evaluation import Evaluation
from workspace.design.synthesis import (
    AT_BOUND,
    BEYOND_LINEAR_MM,
    TEMPLATE,
    EvaluationLog,
    Runner,
    at_bounds,
    check_search,
    objective_matrix,
)
from workspace.design.task_file import parse_task
from workspace.errors import ParameterError


@pytest.fixture(scope="module")
def task():
    # upper_arm_mm in [300, 450], forearm_mm in [700, 900]; maximise the volume, minimise the footprint
    return parse_task(task_doc())


def _ev(design, volume=1.0, footprint=1000.0, feasible=True, violation=0.0, step=80.0):
    values = {"usable_volume_l": volume, "footprint_mm": footprint}
    return Evaluation(tuple(design), step, feasible, "" if feasible else "why", violation, values, None)


def test_pymoos_matrices_follow_the_senses_and_the_violations(task):
    evs = [
        _ev((300.0, 700.0), volume=12.5, footprint=1340.0),
        _ev((310.0, 710.0), feasible=False, violation=2.25),
        _ev((320.0, 720.0), volume=math.inf, footprint=math.inf),  # beyond the linear model
    ]
    F, G = objective_matrix(task, evs)
    assert task.objectives == (("usable_volume_l", "max"), ("footprint_mm", "min"))
    assert F.tolist() == [[-12.5, 1340.0], [0.0, 0.0], [-BEYOND_LINEAR_MM, BEYOND_LINEAR_MM]]
    assert G.tolist() == [[0.0], [2.25], [0.0]]
    assert F.shape == (3, 2) and G.shape == (3, 1)


def test_a_variable_presses_against_its_range_from_the_two_percent_line_on(task):
    lo_a, hi_a, lo_b, hi_b = 300.0, 450.0, 700.0, 900.0
    at_lo, at_hi = lo_a + AT_BOUND * (hi_a - lo_a), hi_b - AT_BOUND * (hi_b - lo_b)  # 303 and 896, on the line
    assert at_bounds(task, (at_lo, 800.0)) == {"upper_arm_mm": "lower"}
    assert at_bounds(task, (np.nextafter(at_lo, 400.0), 800.0)) == {}
    assert at_bounds(task, (400.0, at_hi)) == {"forearm_mm": "upper"}
    assert at_bounds(task, (400.0, np.nextafter(at_hi, 800.0))) == {}
    assert at_bounds(task, (hi_a, lo_b)) == {"upper_arm_mm": "upper", "forearm_mm": "lower"}
    assert AT_BOUND == 0.02


@pytest.mark.parametrize("seed", [-1, 2**32, 1.0, True, "1", None])
def test_a_bad_seed_is_named(seed):
    with pytest.raises(ParameterError) as exc:
        check_search(1, seed)
    assert exc.value.parameter == "seed" and f"got {seed!r}" in exc.value.detail and "[0, 2^32)" in exc.value.detail


def test_the_seeds_range_ends():
    check_search(1, 0)
    check_search(None, 2**32 - 1)
    with pytest.raises(ParameterError) as exc:
        check_search(0, 1)
    assert exc.value.parameter == "workers"


@pytest.fixture
def stand_in(monkeypatch):
    """Evaluations computed from the design's numbers (volume = the first, footprint = the second), counted."""
    calls = []

    def evaluate_pair(task, pair):
        item, step = pair
        calls.append(pair)
        design = (0.0, 0.0) if item == TEMPLATE else item
        return _ev(design, volume=design[0] / 100, footprint=design[1], step=step)

    monkeypatch.setattr(synthesis, "_evaluate_pair", evaluate_pair)
    return calls


def test_the_runner_computes_each_design_once_and_counts_them(task, stand_in):
    runner = Runner(task, workers=1)
    got = runner.evaluate([(400.0, 800.0), (400.00004, 800.0), (350.0, 750.0)], 80.0)  # the first two round alike
    assert stand_in == [((400.0, 800.0), 80.0), ((350.0, 750.0), 80.0)] and runner.new == 2
    assert [ev.design for ev in got] == [(400.0, 800.0), (400.0, 800.0), (350.0, 750.0)]
    assert got[0] is got[1]
    # a step per item, the template an item of its own; what was computed before is not computed again
    got = runner.evaluate_at([(TEMPLATE, 80.0), ((400.0, 800.0), 40.0), ((400.0, 800.0), 80.0), (TEMPLATE, 40.0)])
    assert stand_in[2:] == [(TEMPLATE, 80.0), ((400.0, 800.0), 40.0), (TEMPLATE, 40.0)] and runner.new == 5
    assert [ev.step_mm for ev in got] == [80.0, 40.0, 80.0, 40.0] and got[0].design == (0.0, 0.0)
    with pytest.raises(ParameterError, match="design"):
        runner.evaluate([(250.0, 800.0)], 80.0)  # outside the task's range: refused before any evaluation
    assert len(stand_in) == 5


def test_the_runner_evaluates_where_it_was_told_and_says_what_it_counts(task, stand_in, monkeypatch):
    # the executor's arguments, recorded: the cluster, the pool, the workers and the progress bar the runner was
    # given, the bar counting designs; the designs themselves still evaluated, in order
    told = record_run(monkeypatch, synthesis)
    client, pool = object(), object()
    runner = Runner(task, workers=3, client=client, pool=pool, quiet=False)
    got = runner.evaluate([(400.0, 800.0), (350.0, 750.0)], 80.0)
    assert [ev.design for ev in got] == [(400.0, 800.0), (350.0, 750.0)]
    assert len(told) == 1 and told[0].keys() == {"workers", "client", "pool", "quiet", "label", "unit"}
    assert told[0]["client"] is client and told[0]["pool"] is pool
    assert (told[0]["workers"], told[0]["quiet"], told[0]["label"], told[0]["unit"]) == (3, False, "designs", "design")


def test_the_log_keeps_every_evaluation_and_skips_what_is_not_its_own(task, stand_in, tmp_path):
    path = tmp_path / "log.jsonl"
    log = EvaluationLog(path, task)
    runner = Runner(task, log, workers=1)
    first = runner.evaluate([(400.0, 800.0), (350.0, 750.0)], 80.0)
    lines = path.read_text().splitlines()
    assert len(lines) == 2 and [json.loads(line)["key"] for line in lines] == [
        log.key((400.0, 800.0), 80.0),
        log.key((350.0, 750.0), 80.0),
    ]
    with open(path, "a") as f:
        f.write('{"not": "ours"}\n[1, 2]\n{"key": "k", "evaluation": {"design": []}}\n{"key": "torn')
    again = EvaluationLog(path, task)
    assert list(again.saved) == [log.key((400.0, 800.0), 80.0), log.key((350.0, 750.0), 80.0)]
    assert list(again.saved.values()) == first
    replay = Runner(task, again, workers=1)
    assert replay.evaluate([(350.0, 750.0), (400.0, 800.0)], 80.0) == first[::-1] and replay.new == 0
    assert len(stand_in) == 2


def test_a_full_disk_names_the_log(task, tmp_path, monkeypatch):
    log = EvaluationLog(tmp_path / "log.jsonl", task)

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(synthesis.os, "fsync", full)
    with pytest.raises(OSError) as exc:
        log.put("k", _ev((400.0, 800.0)))
    assert exc.value.errno == errno.ENOSPC and exc.value.filename == str(tmp_path / "log.jsonl")
    # what the system said, with the file's name (write() alone would not say which)
    assert exc.value.strerror == "No space left on device"
    assert str(exc.value) == f"[Errno {errno.ENOSPC}] No space left on device: '{tmp_path / 'log.jsonl'}'"
    assert "k" not in log.saved  # not saved in memory either: the run stops, and a rerun evaluates it again


def test_the_progress_line(task):
    history = [(1, _ev((300.0, 700.0), volume=2.0, footprint=1500.0)), (1, _ev((310.0, 710.0), feasible=False))]
    history += [(2, _ev((320.0, 720.0), volume=3.5, footprint=1600.0))]
    line = synthesis._progress_line(task, 2, history, 2)
    assert line == (
        "generation 2/3: 3 evaluations (2 computed, 1 replayed or repeated), 2 feasible; "
        "best so far: usable_volume_l 3.5 L, footprint_mm 1500 mm"
    )
    none = synthesis._progress_line(task, 1, history[1:2], 1)
    assert (
        none == "generation 1/3: 1 evaluations (1 computed, 0 replayed or repeated), 0 feasible; no feasible design yet"
    )


def test_the_version_is_the_installed_packages(monkeypatch):
    from importlib import metadata

    assert synthesis.version() == metadata.version("deltasens")

    def missing(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "version", missing)
    assert synthesis.version() == "unknown"


def test_a_bad_line_amid_the_log_skips_that_line_only(task, stand_in, tmp_path):
    path = tmp_path / "log.jsonl"
    log = EvaluationLog(path, task)
    runner = Runner(task, log, workers=1)
    runner.evaluate([(400.0, 800.0)], 80.0)
    with open(path, "a") as f:
        f.write("{torn\n")
    runner.evaluate([(350.0, 750.0)], 80.0)  # written after the bad line
    again = EvaluationLog(path, task)
    assert set(again.saved) == {log.key((400.0, 800.0), 80.0), log.key((350.0, 750.0), 80.0)}


def test_a_put_is_in_memory_and_a_number_that_is_no_json_is_refused(task, tmp_path):
    log = EvaluationLog(tmp_path / "log.jsonl", task)
    ev = _ev((400.0, 800.0))
    log.put("k", ev)
    assert log.saved["k"] is ev
    with pytest.raises(ValueError):  # NaN is no JSON: refused, never written as a token no reader takes
        log.put("n", _ev((400.0, 800.0), feasible=False, violation=math.nan))
    assert len((tmp_path / "log.jsonl").read_text().splitlines()) == 1 and "n" not in log.saved


def test_an_error_the_system_gave_no_words_is_told_by_its_own(task, tmp_path, monkeypatch):
    log = EvaluationLog(tmp_path / "log.jsonl", task)

    def failing(fd):
        raise OSError("the device went away")  # no errno, no strerror: its message is all there is

    monkeypatch.setattr(synthesis.os, "fsync", failing)
    with pytest.raises(OSError) as exc:
        log.put("k", _ev((400.0, 800.0)))
    assert exc.value.strerror == "the device went away" and exc.value.filename == str(tmp_path / "log.jsonl")


def test_no_rows_have_no_non_dominated_row():
    got = synthesis.non_dominated(np.zeros((0, 2)))
    assert got.shape == (0,) and got.dtype.kind == "i"


def test_the_runner_evaluates_the_template_and_a_design_at_the_step_asked(task):
    from workspace.design.candidate import evaluate_design, evaluate_template

    runner = Runner(task, workers=1)
    template, design = runner.evaluate_at([(TEMPLATE, 160.0), ((370.0, 810.0), 160.0)])
    assert template.step_mm == 160.0 and design.step_mm == 160.0 and task.step_mm != 160.0
    assert template == evaluate_template(task, 160.0)
    assert design == evaluate_design(task, (370.0, 810.0), 160.0)


def test_a_search_tells_pymoo_what_it_evaluated_and_reports_each_generation(task, stand_in, monkeypatch, capsys):
    from pymoo.core.evaluator import Evaluator

    told = []
    real_eval = Evaluator.eval

    def eval_(self, problem, pop, **kwargs):
        told.append(np.array(pop.get("X")))
        return real_eval(self, problem, pop, **kwargs)

    monkeypatch.setattr(Evaluator, "eval", eval_)
    lines = []
    runner = Runner(task, workers=1)
    result = synthesis.search(task, 7, runner, lines.append)
    assert capsys.readouterr().out == ""  # pymoo says nothing
    assert len(told) == task.generations and len(result.history) == task.population * task.generations
    for g, X in enumerate(told):  # the rounded designs, as evaluated
        evaluated = [ev.design for gen, ev in result.history if gen == g + 1]
        np.testing.assert_array_equal(X, np.array(evaluated))
        assert all(v == round(v, 3) for row in evaluated for v in row)
    assert [line.split(":")[0] for line in lines] == [f"generation {g}/3" for g in (1, 2, 3)]
    assert lines[-1] == synthesis._progress_line(task, 3, result.history, runner.new)
    # every evaluation at the task's step, each distinct design once (the last population is replayed)
    assert {step for _, step in stand_in} == {task.step_mm}
    assert runner.new == len(stand_in) == len({ev.design for _, ev in result.history})
    # the seed decides the search: the same seed, the same history; another, another
    again = synthesis.search(task, 7, Runner(task, workers=1))
    assert [ev.design for _, ev in again.history] == [ev.design for _, ev in result.history]
    other = synthesis.search(task, 8, Runner(task, workers=1))
    assert [ev.design for _, ev in other.history] != [ev.design for _, ev in result.history]
