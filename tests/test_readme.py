"""The README's published numbers: every example run it shows (``    $ deltasens ...`` and the lines after it)
is run again here, and every line it prints must come out (``...`` stands for lines left out), so the README
cannot drift from what the program says."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _examples():
    """(command words, expected lines) of each indented ``$ deltasens`` block of the README."""
    lines = (ROOT / "README.md").read_text().splitlines()
    out = []
    for i, line in enumerate(lines):
        m = re.match(r"^    \$ deltasens (.*)$", line)
        if not m:
            continue
        expected = []
        for follow in lines[i + 1 :]:
            if not follow.startswith("    ") or follow.startswith("    $"):
                break
            expected.append(follow[4:])
        out.append((m.group(1).split(), expected))
    return out


EXAMPLES = _examples()


def _words(line: str) -> str:
    return " ".join(line.split())  # the columns' widths are the program's business


def test_the_readme_shows_examples():
    assert len(EXAMPLES) >= 3 and all(expected for _, expected in EXAMPLES)


@pytest.mark.slow
@pytest.mark.parametrize("words, expected", EXAMPLES, ids=[" ".join(w[:2]) for w, _ in EXAMPLES])
def test_every_readme_example_prints_what_the_readme_says(tmp_path, words, expected):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    done = subprocess.run(
        [sys.executable, "-m", "reports.cli", *words, "--workers", "2"]
        if words[0] in ("usable", "optimize")
        else [sys.executable, "-m", "reports.cli", *words],
        cwd=tmp_path,
        capture_output=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr.decode()[-2000:]
    printed = [_words(s) for s in done.stdout.decode().splitlines()]
    for line in expected:
        if line.strip() == "...":
            continue
        assert _words(line) in printed, f"the README says {line!r}; the program printed:\n" + "\n".join(printed)
