"""The console script: a signal while the command line loads (1-2 s of imports) gives the one line of any
interrupt, never the traceback of the import it stopped."""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# a finder that sends the signal as reports.cli starts to load: the moment a Ctrl-C usually lands; with
# swallow, the module being loaded catches everything (a bare except, a compiled extension that clears errors)
DRIVER = """import os, signal, sys
class Stop:
    def find_spec(self, name, path=None, target=None):
        if name == "reports.cli":
            try:
                os.kill(os.getpid(), signal.{sig})
            except BaseException:
                if not {swallow}:
                    raise
        return None
sys.meta_path.insert(0, Stop())
from reports.{entry} import main
sys.exit(main(["pose", "0", "0", "850", "0"]))
"""


def _run(sig, entry="console", swallow=False):
    code = DRIVER.format(sig=sig, entry=entry, swallow=swallow)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)


@pytest.mark.parametrize("sig, status, word", [("SIGINT", 130, "interrupted"), ("SIGTERM", 143, "terminated")])
@pytest.mark.parametrize("swallow", [False, True])
def test_a_signal_while_the_command_line_loads_gives_one_line(sig, status, word, swallow):
    done = _run(sig, swallow=swallow)
    assert done.returncode == status and done.stdout == "", (done.returncode, done.stderr)
    assert done.stderr.count("\n") == 1 and word in done.stderr and "while starting" in done.stderr, done.stderr


def test_the_command_line_loaded_directly_shows_the_traceback_the_console_script_spares():
    # the control: reports.cli itself cannot catch what lands in its own imports
    done = _run("SIGINT", entry="cli")
    assert done.returncode != 0 and "Traceback" in done.stderr and "KeyboardInterrupt" in done.stderr


def test_the_console_script_runs_the_command_and_hands_the_signals_over():
    code = (
        "import signal, sys\nfrom reports.console import main\nstatus = main(['pose', '0', '0', '850', '0'])\n"
        "from workspace.runs import interrupts\n"
        "print(signal.getsignal(signal.SIGINT) is interrupts._handler, signal.getsignal(signal.SIGTERM) is "
        "interrupts._handler)\nsys.exit(status)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 0 and done.stdout.splitlines()[-1] == "True True", done.stderr
    assert done.stdout.startswith("robot 'paper': pose x = 0 mm") and "theta [deg]: 31.315915" in done.stdout


def test_an_ignored_signal_stays_ignored_through_the_load():
    code = (
        "import signal, sys\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\nfrom reports.console import main\n"
        "status = main(['pose', '0', '0', '850', '0'])\nprint(signal.getsignal(signal.SIGINT) is signal.SIG_IGN)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 0 and done.stdout.splitlines()[-1] == "True", done.stderr


def test_the_installed_command_is_the_console_script():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"deltasens": "reports.console:command"}
