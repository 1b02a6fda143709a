"""A signal to the whole process group at a random moment of a run's first seconds, many times.

Run by hand:  .venv/bin/python bench/stress_group_signals.py [--runs N] [--signal INT|TERM] [--base WORKTREE]

A terminal's Ctrl-C (or a batch system's SIGTERM) reaches every process of the
group.  Stop 36's CI failed on one such case: the signal came while a local
worker was still importing (before it could ignore it), the worker printed its
traceback and died, and the run then hung.  This script runs
``deltasens workspace --step 20 --workers 2`` N times and sends the signal to its
group after a random 0.05-4 s (the command's own imports, the workers' starts,
the first chunks), then counts the outcomes: expected, every run exits 130 (143)
with one line on standard error, none hangs.  With ``--base`` the same for
another tree (a worktree of an older main: ``python -c`` on its ``reports.cli``),
to show what it did.
"""

import argparse
import collections
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ARGS = ["workspace", "--step", "20", "--workers", "2"]


def once(tree: Path, sig: int, delay: float) -> tuple:
    """(exit status, lines on standard error), or ("hang", 0) after 120 s."""
    entry = "console" if (tree / "reports" / "console.py").exists() else "cli"
    code = f"import sys\nfrom reports.{entry} import main\nsys.exit(main(sys.argv[1:]))"
    out = Path(tempfile.mkdtemp(prefix="group-"))
    env = {**os.environ, "PYTHONPATH": str(tree)}
    try:
        cmd = [sys.executable, "-c", code, *ARGS, "--out", str(out / "o")]
        proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, env=env, start_new_session=True)
        try:
            proc.wait(delay)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, sig)
        try:
            _, err = proc.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            return "hang", 0
        return proc.returncode, err.decode().count("\n")
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--signal", choices=["INT", "TERM"], default="INT")
    parser.add_argument("--base", type=Path, help="a worktree of an older main, run the same way")
    args = parser.parse_args()
    sig = getattr(signal, f"SIG{args.signal}")
    for tree in [ROOT] + ([args.base] if args.base else []):
        outcomes = collections.Counter()
        odd = []
        for _ in range(args.runs):
            delay = random.uniform(0.05, 4.0)
            status, lines = once(tree, sig, delay)
            said = "one line" if lines == 1 else f"{lines} lines"
            outcomes[f"exit {status}, {said}"] += 1
            if status != 128 + sig or lines != 1:
                odd.append(f"{delay:.2f} s: exit {status}, {said}")
        print(
            f"{tree}: SIG{args.signal} to the group, {args.runs} runs: "
            + "; ".join(f"{n} x {what}" for what, n in outcomes.most_common())
        )
        for line in odd:
            print(f"  signalled after {line}")


if __name__ == "__main__":
    main()
