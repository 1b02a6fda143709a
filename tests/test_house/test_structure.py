"""The house rules, checked on the source: one-way layers, no import cycle, flags and units in one place each."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("sensitivity", "workspace", "reports")
#: which packages each may import (the layers: sensitivity <- workspace <- reports)
ALLOWED = {"sensitivity": {"sensitivity"}, "workspace": {"sensitivity", "workspace"}, "reports": set(PACKAGES)}


def _modules() -> dict[str, Path]:
    """Every module of the packages, subpackages included (``reports.cli.parser``)."""
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = path
    return out


MODULES = _modules()


def _package(name: str, path: Path) -> str:
    """The package a module's relative imports start from: itself for an ``__init__``, else its parent."""
    return name if path.stem == "__init__" else name.rpartition(".")[0]


def _imports(name: str, path: Path) -> set[str]:
    """The project modules that ``name`` imports, at any level (inside functions too)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = _package(name, path)
                for _ in range(node.level - 1):
                    pkg = pkg.rpartition(".")[0]
                base = f"{pkg}.{base}" if base else pkg
            # `from pkg import mod` names a module when one exists by that name
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in MODULES:
                t = t.rpartition(".")[0]
            if t:
                found.add(t)
    found.discard(name)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def test_the_graph_was_read():
    # a sanity check on the parser itself: known edges are there, subpackages and relative imports included
    assert "workspace.robots.geometry" in GRAPH["workspace.robots.kinematics"]
    assert "sensitivity" in GRAPH["workspace.filters.evaluate"]
    assert "workspace.runs.executor" in GRAPH["reports.background"]
    assert {"reports.cli.parser", "reports.cli.values", "reports.commands"} <= GRAPH["reports.cli"]
    assert "reports.cli.parser" in GRAPH["reports.cli.values"]


@pytest.mark.parametrize("pkg", PACKAGES)
def test_layers_point_one_way(pkg):
    for name, deps in GRAPH.items():
        if name.split(".")[0] == pkg:
            bad = {d for d in deps if d.split(".")[0] not in ALLOWED[pkg]}
            assert not bad, f"{name} imports {sorted(bad)}"


#: workspace's floors, lowest first: a module imports only from its own floor or the ones below (the top-level
#: modules are the helpers every floor uses: errors, units, sizes, the file formats)
FLOORS = (
    "workspace",
    "workspace.robots",
    "workspace.filters",
    "workspace.runs",
    "workspace.motion",
    "workspace.design",
)


def _floor(name: str) -> int:
    parts = name.split(".")
    return FLOORS.index(".".join(parts[:2])) if len(parts) > 2 or name in FLOORS[1:] else 0


def test_workspace_floors_point_down():
    assert {n.rpartition(".")[0] for n in GRAPH if n.count(".") == 2 and n.startswith("workspace.")} == set(
        FLOORS[1:]
    )  # every subpackage is a floor
    for name, deps in GRAPH.items():
        if not name.startswith("workspace.") or name in FLOORS:
            continue  # the packages' own __init__ re-export what their users need
        up = {d for d in deps if d.startswith("workspace.") and d not in FLOORS and _floor(d) > _floor(name)}
        assert not up, f"{name} (floor {FLOORS[_floor(name)]}) imports from above: {sorted(up)}"


def test_an_arrow_up_would_be_found(monkeypatch):
    monkeypatch.setitem(
        GRAPH, "workspace.robots.robot", GRAPH["workspace.robots.robot"] | {"workspace.filters.classify"}
    )
    with pytest.raises(AssertionError, match="imports from above"):
        test_workspace_floors_point_down()


def test_no_import_cycle():
    # depth-first search; a module met again on the current path closes a cycle
    state, path = {}, []

    def visit(n):
        state[n] = "open"
        path.append(n)
        for d in sorted(GRAPH[n]):
            if state.get(d) == "open":
                cycle = path[path.index(d) :] + [d]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if d not in state:
                visit(d)
        path.pop()
        state[n] = "done"

    for n in sorted(GRAPH):
        if n not in state:
            visit(n)


def test_a_cycle_would_be_found(monkeypatch):
    # the check above can fail: plant a cycle and watch it fail
    monkeypatch.setitem(
        GRAPH, "workspace.robots.geometry", GRAPH["workspace.robots.geometry"] | {"workspace.robots.kinematics"}
    )
    with pytest.raises(pytest.fail.Exception, match="import cycle"):
        test_no_import_cycle()


def _strings(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            yield node.value


def test_only_the_command_line_speaks_of_flags():
    flag = re.compile(r"(?<![\w-])--[a-z][a-z-]+")
    for name, path in MODULES.items():
        if name == "reports.cli" or name.startswith("reports.cli."):
            continue
        said = [s for s in _strings(path) if flag.search(s)]
        assert not said, f"{name} names a flag: {said[0]!r}"


def test_degrees_are_converted_in_one_place():
    pattern = re.compile(r"np\.(radians|degrees|deg2rad|rad2deg)\(")
    for name, path in MODULES.items():
        if name != "workspace.units":
            assert not pattern.search(path.read_text()), f"{name} converts degrees itself"


def test_modules_stay_small():
    for name, path in MODULES.items():
        assert len(path.read_text().splitlines()) <= 400, f"{name} is over 400 lines"


def test_every_file_named_is_in_the_repository():
    # the model document and the robot file are named across the repo; a file outside it never is
    tracked = [p for p in ROOT.rglob("*") if p.is_file() and ".git" not in p.parts and ".venv" not in p.parts]
    texts = [p for p in tracked if p.suffix in (".py", ".md", ".toml") and "__pycache__" not in p.parts]
    for p in texts:
        text = p.read_text(errors="replace")
        if p != Path(__file__):
            assert "MODEL" + ".md" not in text and "seed" + "/" not in text, p
        for ref in re.findall(r"docs/[\w./-]+\.md", text):
            assert (ROOT / ref).is_file(), f"{p} names {ref}"
