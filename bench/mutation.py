"""Mutation testing (mutmut) of the design layer and of the numpy twins of the compiled kernels.

Run by hand:  .venv/bin/python bench/mutation.py [--only NAME ...] [--max-children N] [--again]

Needs mutmut, from the test extra (``pip install -e '.[test]'``).  For each module below, a copy of the
working tree goes into a temporary folder. There mutmut mutates that module alone (a flipped comparison,
a changed constant, a dropped call, ...) and runs, for each mutant, the fast tests (``-m "not slow"``)
of the files named for it that reach the mutated function.  A mutant is *killed* when a test fails.  The
script prints and writes ``bench/mutation-report.md``: the share killed per module, and the diff of
every survivor, for a reader to call equivalent or to kill with a test.  Each module's result is kept in
``bench/mutation-results.json`` as soon as it is known, and the report is written from all the modules
recorded there, so a run of one module (``--only``) updates its row and keeps the others.  ``--again`` runs,
for a module whose source has not changed since its recorded commit, only the mutants that survived there
(the others are the same mutants, killed by tests that have only grown since): the row says which commit's
run it completes.  Where only some functions changed since (module-level code, imports and the other functions
the same), ``--again`` runs those functions' every mutant too, and the others' survivors only: the row names
the functions.  (A mutant of an unchanged function is then the same change in a module that differs in the
changed functions: counted killed as it was, which holds where those changes cannot reach it, as for a
keyword passed on.)

The compiled kernels themselves cannot be mutated this way (mutmut wraps every function in a Python
trampoline, which numba cannot compile); their numpy twins are mutated instead, and the tests hold each
twin against its kernel, against finite differences and against python-fcl.
"""

import argparse
import ast
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from mutation_equivalent import EQUIVALENT  # noqa: E402  (beside this script)

#: module -> the test files whose fast tests may kill its mutants
MODULES = {
    # the design layer, in the order of the answers a designer reads
    "workspace/design/usable_set.py": [
        "tests/test_workspace/test_usable_set.py",
        "tests/test_workspace/test_usable_drives.py",
        "tests/test_workspace/test_design_oracles.py",
        "tests/test_workspace/test_usable.py",
        "tests/test_workspace/test_linear_model.py",
    ],
    "workspace/design/cylinders.py": [
        "tests/test_workspace/test_cylinder_parts.py",
        "tests/test_workspace/test_design_oracles.py",
        "tests/test_workspace/test_belt_fit.py",
    ],
    "workspace/design/usable.py": [
        "tests/test_workspace/test_usable_answer.py",
        "tests/test_workspace/test_write_usable.py",
        "tests/test_workspace/test_usable_drives.py",
        "tests/test_reports/test_cli_belt.py",
        "tests/test_workspace/test_cylinder_record.py",
        "tests/test_workspace/test_belt_fit.py",
        "tests/test_workspace/test_usable_records.py",
        "tests/test_workspace/test_design_oracles.py",
        "tests/test_workspace/test_usable.py",
        "tests/test_workspace/test_convex_grids.py",
        "tests/test_workspace/test_delta3_design.py",
    ],
    "workspace/design/candidate.py": [
        "tests/test_workspace/test_candidate_objectives.py",
        "tests/test_workspace/test_candidate_fit.py",
        "tests/test_workspace/test_cycle_synthesis.py",
        "tests/test_workspace/test_candidate_checks.py",
        "tests/test_workspace/test_task_synthesis.py",
        "tests/test_workspace/test_synthesis.py",
        "tests/test_workspace/test_design_oracles.py",
    ],
    # (as for seeded.py: test_seeded.py's full sweeps would take hours; test_seeded_parts.py compares the two
    # paths on a few designs)
    "workspace/design/grown.py": [
        "tests/test_workspace/test_grown_parts.py",
        "tests/test_workspace/test_seeded_parts.py",
    ],
    # (test_seeded.py's full sweeps, 90 s a run, would take hours; its comparison on a few designs at 80 mm is in
    # test_seeded_parts.py)
    "workspace/design/seeded.py": ["tests/test_workspace/test_seeded_parts.py"],
    "workspace/design/synthesis.py": [
        "tests/test_workspace/test_synthesis_parts.py",
        "tests/test_workspace/test_synthesis.py",
        "tests/test_workspace/test_design_oracles.py",
    ],
    # (test_optimize.py's whole study, test_folders.py's and test_trust.py's commands reach these too, at a minute
    # per mutant: hours a run; their fast files alone, so each share is a lower bound. test_optimize_run.py runs a
    # search of four designs in ten seconds, for the command's own run and writing)
    "reports/optimize.py": [
        "tests/test_reports/test_optimize_parts.py",
        "tests/test_reports/test_optimize_run.py",
        "tests/test_workspace/test_design_oracles.py",
    ],
    "workspace/runs/folder.py": [
        "tests/test_workspace/test_folder_refusals.py",
        "tests/test_workspace/test_folder_rules.py",
    ],
    # the numpy twins of the compiled kernels
    "sensitivity/closed.py": ["tests/test_sensitivity"],
    "sensitivity/vertices.py": ["tests/test_sensitivity"],
    "sensitivity/_validate.py": ["tests/test_sensitivity"],
    "sensitivity/capability.py": [
        "tests/test_sensitivity/test_capability.py",
        "tests/test_sensitivity/test_capability_certificates.py",
        "tests/test_workspace/test_robot_capability.py",
    ],
    "workspace/robots/kinematics.py": [
        "tests/test_workspace/test_kinematics_edges.py",
        "tests/test_workspace/test_kinematics.py",
        "tests/test_workspace/test_properties.py",
    ],
    "workspace/filters/collision.py": [
        "tests/test_workspace/test_conveyor_collision.py",
        "tests/test_workspace/test_link_collision.py",
        "tests/test_workspace/test_collision.py",
        "tests/test_workspace/test_classify.py",
    ],
    "workspace/filters/classify.py": [
        "tests/test_workspace/test_classify_paths.py",
        "tests/test_workspace/test_classify.py",
        "tests/test_workspace/test_delta3_bodies.py",
        "tests/test_workspace/test_field_oracles.py",
        "tests/test_workspace/test_properties.py",
    ],
    "workspace/filters/limits.py": [
        "tests/test_workspace/test_classify_paths.py",
        "tests/test_workspace/test_classify.py",
        "tests/test_workspace/test_delta3_bodies.py",
        "tests/test_workspace/test_properties.py",
    ],
    "workspace/filters/plates.py": [
        "tests/test_workspace/test_plates.py",
        "tests/test_workspace/test_field_oracles.py",
        "tests/test_workspace/test_delta3_bodies.py",
        "tests/test_workspace/test_classify.py",
    ],
    "workspace/robots/forward.py": [
        "tests/test_workspace/test_forward_batches.py",
        "tests/test_workspace/test_forward.py",
        "tests/test_workspace/test_delta3_design.py",
    ],
    # the task at the belt and the rotation ranges
    "workspace/design/belt.py": ["tests/test_workspace/test_belt_fit.py"],
    "workspace/design/task_cylinder.py": [
        "tests/test_workspace/test_task_cylinder.py",
        "tests/test_workspace/test_belt_fit.py",
        "tests/test_workspace/test_task_synthesis.py",
    ],
    "workspace/design/fit.py": [
        "tests/test_workspace/test_fit_where.py",
        "tests/test_workspace/test_belt_fit.py",
        "tests/test_workspace/test_fit_reasons.py",
        "tests/test_workspace/test_delta3_design.py",
        "tests/test_workspace/test_usable_drives.py",
    ],
    "workspace/design/fit_record.py": [
        "tests/test_workspace/test_fit_record.py",
        "tests/test_workspace/test_belt_fit.py",
        "tests/test_workspace/test_fit_reasons.py",
        "tests/test_workspace/test_usable_drives.py",
        "tests/test_workspace/test_delta3_design.py",
    ],
    "workspace/design/cylinder_capability.py": [
        "tests/test_workspace/test_cylinder_capability.py",
        "tests/test_workspace/test_usable_drives.py",
        "tests/test_workspace/test_cycle_synthesis.py",
    ],
    "workspace/design/task_objectives.py": [
        "tests/test_workspace/test_task_objectives.py",
        "tests/test_workspace/test_task_synthesis.py",
    ],
    # (test_usable.py reaches it too, with whole commands: seconds per mutant, a run of half an hour)
    "workspace/design/rotation_range.py": [
        "tests/test_workspace/test_rotation_folds.py",
        "tests/test_workspace/test_usable_answer.py",
    ],
    # the motion issue's inverse dynamics (Lagrange's equations, statics, a hand case)
    "workspace/robots/dynamics.py": ["tests/test_workspace/test_dynamics.py"],
}

CONFIG = """
[tool.mutmut]
source_paths = ["sensitivity", "workspace", "reports"]
only_mutate = [{module!r}]
also_copy = ["docs/", "README.md", "examples/", "bench/", ".ci/"]
pytest_add_cli_args = ["-m", "not slow", "-q", "-p", "no:cacheprovider", "--ignore=tests/test_house"]
pytest_add_cli_args_test_selection = {tests!r}
use_git_change_detection = false
process_isolation = "forkserver"
timeout_multiplier = 2.0
"""
# forkserver, not mutmut's default fork: with fork its main process reaps its children with os.wait(), and a
# child process some test left behind (a worker pool being shut down) ends the run with a KeyError, which is
# why the folder module once reported 0 mutants; the fork server hands results back through a pipe
# timeout_multiplier: a mutant's CPU limit is (its tests' time + 1 s) x multiplier x 2; mutmut's 15 let a
# mutant that loops for ever (a search that never removes a failing point) hold a child for 40 minutes on the
# seeded search's tests


def _copy_tree(target: Path) -> None:
    """The working tree (not .git, the venv, earlier mutants or caches) into ``target``."""
    skip = {".git", ".venv", "mutants", "__pycache__", ".hypothesis", "reports-out", "workspace-out"}
    shutil.copytree(ROOT, target, ignore=lambda d, names: [n for n in names if n in skip or n.endswith(".egg-info")])


def _results(work: Path, module: str) -> dict:
    """{mutant name: exit code} from mutmut's record of the module's mutants."""
    meta = work / "mutants" / f"{module}.meta"
    return json.loads(meta.read_text())["exit_code_by_key"]


def _show(work: Path, env, name: str) -> str:
    done = subprocess.run([sys.executable, "-m", "mutmut", "show", name], cwd=work, env=env, capture_output=True)
    return done.stdout.decode(errors="replace").strip()


def unchanged_since(module: str, record: dict | None) -> bool:
    """Whether ``module``'s source is as it was at the commit its ``record`` was measured on (then its mutants
    are the same, by name and change, and a mutant killed then is killed by today's tests, which only grow)."""
    if not record or str(record.get("commit", "+")).endswith("+") or _dirty(module):
        return False
    done = subprocess.run(["git", "diff", "--quiet", record["commit"], "--", module], cwd=ROOT, capture_output=True)
    return done.returncode == 0


def _functions(source: str) -> dict:
    """{mutmut's stem of each function and method of ``source`` (x_f, xǁClassǁm): its syntax tree's dump}."""
    out = {}
    for node in ast.parse(source).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out[f"x_{node.name}"] = ast.dump(node)
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    out[f"xǁ{node.name}ǁ{item.name}"] = ast.dump(item)
    return out


def changed_functions(module: str, record: dict | None) -> set | None:
    """The stems of the functions of ``module`` that differ from the commit its ``record`` was measured on, when
    everything else (module-level code, imports, classes' bodies) is the same; None when more changed (or
    nothing is recorded).  Then the mutants of the other functions are those of the record, by name and change."""
    if not record or str(record.get("commit", "+")).endswith("+") or _dirty(module):
        return None
    old = subprocess.run(["git", "show", f"{record['commit']}:{module}"], cwd=ROOT, capture_output=True, text=True)
    if old.returncode:
        return None
    new = (ROOT / module).read_text()

    def rest(source):  # the module without the functions and methods _functions compares (nested ones stay)
        tree = ast.parse(source)
        for node in tree.body:
            for f in [node] if not isinstance(node, ast.ClassDef) else node.body:
                if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    f.body, f.decorator_list, f.returns = [ast.Pass()], [], None
                    f.args = ast.arguments(posonlyargs=[], args=[], kwonlyargs=[], kw_defaults=[], defaults=[])
        return ast.dump(tree)

    if rest(old.stdout) != rest(new):
        return None
    before, after = _functions(old.stdout), _functions(new)
    return {name for name in after if before.get(name) != after[name]}


def run_module(
    module: str, tests: list, max_children: int, record: dict | None = None, changed: set | None = None
) -> dict:
    """mutmut on ``module`` with the fast tests of ``tests``; given the ``record`` of an earlier run on the same
    source (:func:`unchanged_since`), only the mutants that were not killed then are run again; on a source
    where only the functions ``changed`` differ (:func:`changed_functions`), those functions' every mutant too
    (the others' survivors only, their functions being the same)."""
    changed = changed or set()

    def of_changed(name):
        return name.split(".")[-1].split("__mutmut_")[0] in changed

    # (a survivor read and found equivalent stays one, whatever the tests: it is not run again)
    again = (
        sorted(n for n in {**record["survived"], **record["no_tests"]} if not _equivalent(n) and not of_changed(n))
        if record
        else []
    )
    if record and not again and not changed:
        return record
    with tempfile.TemporaryDirectory(prefix="deltasens-mutation-") as tmp:
        work = Path(tmp) / "tree"
        _copy_tree(work)
        text = (work / "pyproject.toml").read_text()
        if "[tool.mutmut]" in text:
            text = text[: text.index("[tool.mutmut]")]
        (work / "pyproject.toml").write_text(text + CONFIG.format(module=module, tests=tests))
        # the property tests on their fixed examples: the same mutants killed run after run
        env = dict(os.environ, HYPOTHESIS_PROFILE="ci")
        start = time.perf_counter()
        stem = module.removesuffix(".py").replace("/", ".")
        again += [f"{stem}.{f}__mutmut_*" for f in sorted(changed)]  # (mutmut matches the names with fnmatch)
        cmd = [sys.executable, "-m", "mutmut", "run", "--max-children", str(max_children), *again]
        done = subprocess.run(cmd, cwd=work, env=env, capture_output=True)
        seconds = time.perf_counter() - start
        if not (work / "mutants" / f"{module}.meta").exists():
            raise SystemExit(
                f"mutmut failed on {module}:\n{done.stdout.decode()[-3000:]}\n{done.stderr.decode()[-3000:]}"
            )
        every = _results(work, module)
        codes, kept, kept_other = every, {}, {}
        if record:  # the others were killed on this same source (function), or are equivalent survivors
            codes = {n: c for n, c in every.items() if n in again or of_changed(n)}
            kept = {
                k: {n: d for n, d in record[k].items() if _equivalent(n) and not of_changed(n)}
                for k in ("survived", "no_tests")
            }
            kept_other = {n: c for n, c in record["other"].items() if not of_changed(n)}
        killed = [n for n, c in codes.items() if c in (1, 3, 36, 24, -24, 152, 255, 37)]
        survived = [n for n, c in codes.items() if c == 0]
        untested = [n for n, c in codes.items() if c in (5, 33)]
        other = [n for n in codes if n not in killed and n not in survived and n not in untested]
        # every mutant not run now and not kept as a survivor or other was killed on the record's run
        killed_then = len(every) - len(codes) - sum(map(len, kept.values())) - len(kept_other) if record else 0
        if record and not (killed_then <= record["killed"] and (changed or killed_then == record["killed"])):
            raise SystemExit(  # (mutants the record never saw: another mutmut, or a partial record)
                f"{module}: its mutants are not those of its record ({killed_then} not run now, killed then: "
                f"{record['killed']} recorded); run it in full (without --again)"
            )
        in_full = changed | set((record or {}).get("changed", []))  # (functions run in full now or by the runs before)
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
        return {
            "module": module,
            "commit": commit.stdout.strip() + ("+" if _dirty() else ""),
            "mutants": len(every),
            "killed": len(killed) + killed_then,
            "survived": {**kept.get("survived", {}), **{n: _show(work, env, n) for n in survived}},
            "no_tests": {**kept.get("no_tests", {}), **{n: _show(work, env, n) for n in untested}},
            "other": {**kept_other, **{n: codes[n] for n in other}},
            "seconds": seconds + (record["seconds"] if record else 0.0),
            **({"completes": record.get("completes", record["commit"])} if record else {}),
            **({"changed": sorted(in_full)} if in_full else {}),
        }


def _dirty(*paths: str) -> bool:
    """Whether the working tree (or the ``paths`` of it) differs from its commit (a result measured on uncommitted
    code says so: +)."""
    cmd = ["git", "status", "--porcelain", "--untracked-files=no", "--", *paths]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    # the results this script writes as it goes are not the code measured
    own = {"bench/mutation-results.json", "bench/mutation-report.md"}
    return any(line[3:].strip() not in own for line in done.stdout.splitlines() if line.strip())


def _equivalent(name: str) -> str | None:
    """Why the mutant ``name`` (module.function mutant) is equivalent, or None: not known to be."""
    stem, mutant = name.split(".")[-2:]
    return EQUIVALENT.get(stem, {}).get(mutant)


def _report(results) -> str:
    lines = [
        "# Mutation testing (bench/mutation.py)",
        "",
        "Each row was measured on the tree of its commit, with that commit's tests.",
        "",
        "The share counts every mutant tested; *of the rest* leaves out the survivors read and found equivalent",
        "(no test can tell them from the module: bench/mutation_equivalent.py, and each one's reason below).",
        "",
        "| module | commit | mutants | killed | share | survived | equivalent | of the rest | no test | time |",
    ]
    lines.append("|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        tested = r["mutants"] - len(r["other"])
        share = r["killed"] / tested if tested else float("nan")
        equivalent = sum(1 for n in {**r["survived"], **r["no_tests"]} if _equivalent(n))
        rest = r["killed"] / (tested - equivalent) if tested > equivalent else float("nan")
        commit = r.get("commit", "?") + (f" (survivors of {r['completes']})" if r.get("completes") else "")
        if r.get("changed"):  # (and every mutant of the functions changed since)
            commit = commit[:-1] + "; every mutant of " + ", ".join(f"`{f}`" for f in r["changed"]) + ")"
        lines.append(
            f"| `{r['module']}` | {commit} | {r['mutants']} | {r['killed']} | {share:.1%} | "
            f"{len(r['survived'])} | {equivalent} | {rest:.1%} | "
            f"{len(r['no_tests'])} | {r['seconds']:.0f} s |"
        )
    for r in results:
        if r.get("not_run_again"):
            n = len(r["not_run_again"])
            lines += ["", f"`{r['module']}`: {n} of its survivors were not run again (the run was stopped): they "
                      "count as survivors, listed below with the others"]  # fmt: skip
    for r in results:
        for label in ("survived", "no_tests"):
            for name, diff in r[label].items():
                known = _equivalent(name)
                why = f": equivalent ({known})" if known else ""
                lines += ["", f"## {name} ({label.replace('_', ' ')}){why}", "", "```diff", diff, "```"]
        for name, code in r["other"].items():
            lines += ["", f"## {name}: exit code {code}"]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", nargs="*", help="modules (or parts of their paths) to run, default all")
    ap.add_argument("--max-children", type=int, default=os.cpu_count() or 1)
    ap.add_argument(
        "--again",
        action="store_true",
        help="a module unchanged since its recorded run: run only the mutants that survived it (with today's tests)",
    )
    ap.add_argument("--report", default=str(ROOT / "bench" / "mutation-report.md"))
    ap.add_argument("--results", default=str(ROOT / "bench" / "mutation-results.json"))
    args = ap.parse_args()
    chosen = [m for m in MODULES if not args.only or any(o in m for o in args.only)]
    store = Path(args.results)
    recorded = json.loads(store.read_text()) if store.exists() else {}
    for module in chosen:
        earlier = recorded.get(module) if args.again and unchanged_since(module, recorded.get(module)) else None
        changed = None
        if args.again and earlier is None:
            changed = changed_functions(module, recorded.get(module))
            earlier = recorded.get(module) if changed is not None else None
        if args.again and earlier is None:
            print(f"{module}: changed since its recorded run (or none recorded): every mutant is run", flush=True)
        elif changed:
            print(f"{module}: only {', '.join(sorted(changed))} changed since its recorded run", flush=True)
        r = run_module(module, MODULES[module], args.max_children, earlier, changed)
        tested = r["mutants"] - len(r["other"])
        print(
            f"{module}: {r['killed']} of {tested} mutants killed ({r['killed'] / max(tested, 1):.1%}), "
            f"{len(r['survived'])} survived, {len(r['no_tests'])} reached by no test, {r['seconds']:.0f} s",
            flush=True,
        )
        recorded[module] = r
        # written after each module, so an interrupted run keeps what it measured
        store.write_text(json.dumps(recorded, indent=1) + "\n")
        Path(args.report).write_text(_report([recorded[m] for m in MODULES if m in recorded]))
    print(f"wrote {args.report}")


if __name__ == "__main__":
    main()
