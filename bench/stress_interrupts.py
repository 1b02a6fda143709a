"""The SIGINT case of tests/test_workspace/test_resume.py, run many times: does it still flake?

Run by hand:  .venv/bin/python bench/stress_interrupts.py [--runs N]

The test once failed in one of three fresh-clone CI runs (exit 0 and an empty
stderr instead of 130).  The cause: a process started with SIGINT ignored (a
background job of a non-interactive shell, as a CI harness may start the suite)
passes that on to every process it starts, Python keeps an inherited SIG_IGN,
and the self-sent SIGINT then did nothing at all.  The test's driver now models
a Ctrl-C on a foreground run (it restores the default handler), and deltasens
keeps an ignored SIGINT ignored, as Unix programs do.

This script runs the test's driver N times with SIGINT at its default and N
times inherited as ignored, and counts the outcomes (expected: every run exits
130 with the one line, and 3 chunks saved).  With ``--old`` it also runs the
driver as it was (without the reset) under an ignored SIGINT, to show the flake.
"""

import argparse
import collections
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "test_workspace"))

from test_resume import ARGS, DRIVER  # noqa: E402

OLD_DRIVER = DRIVER.replace("signal.signal(signal.SIGINT, signal.default_int_handler)", "")
IGNORING = "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); os.execv(sys.argv[1], sys.argv[1:])"


def once(driver, ignored: bool) -> tuple:
    out = Path(tempfile.mkdtemp(prefix="stress-"))
    try:
        cmd = [sys.executable, "-c", driver, str(int(signal.SIGINT)), *ARGS, "--out", str(out / "o")]
        if ignored:
            cmd = [sys.executable, "-c", IGNORING, *cmd]
        done = subprocess.run(cmd, capture_output=True, check=False)
        saved = len(list((out / "o").glob(".deltasens-chunks-*/chunk-*.npz")))
        lines = done.stderr.decode().count("\n")
        return done.returncode, saved, lines
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--old", action="store_true", help="also the old driver under an ignored SIGINT")
    args = ap.parse_args()
    cases = [("default SIGINT", DRIVER, False), ("inherited SIG_IGN", DRIVER, True)]
    if args.old:
        cases.append(("old driver, inherited SIG_IGN", OLD_DRIVER, True))
    for label, driver, ignored in cases:
        counts = collections.Counter(once(driver, ignored) for _ in range(args.runs))
        text = ", ".join(f"{n} x (exit {c}, {s} chunks, {k} stderr lines)" for (c, s, k), n in counts.most_common())
        print(f"{label}: {args.runs} runs: {text}", flush=True)


if __name__ == "__main__":
    main()
