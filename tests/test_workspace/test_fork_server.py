"""The fork server the local workers come from: what they find loaded, where it is not used, the console's
head start, the ordinary exit's work without the teardown, and a package that loads nothing heavy."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_executor import _alive

from workspace.runs import fork_server
from workspace.runs.executor import local_pool, run

ROOT = Path(__file__).resolve().parents[2]


def _what_a_worker_finds(_):
    time.sleep(0.2)  # long enough that both workers take a chunk
    loaded = sorted(n for n in fork_server.MODULES + ("workspace.runs.preload",) if n in sys.modules)
    return os.getpid(), os.getppid(), loaded, _kernels_loaded()


def _kernels_loaded() -> bool:
    from workspace.filters import _kernel_classify

    # compiled, or loaded from the cache, before this chunk asked (the fork server's preload ran the kernel)
    return bool(getattr(_kernel_classify.classify_kernel, "signatures", [True]))


def test_the_workers_are_forked_from_the_server_with_every_module_and_kernel_loaded():
    import multiprocessing.forkserver

    assert fork_server.available()  # (POSIX, and the suite's folder holds this package itself)
    got = []
    with local_pool(2) as pool:
        run(_what_a_worker_finds, list(range(4)), lambda i, v: got.append(v), pool=pool, quiet=True)
    server = multiprocessing.forkserver._forkserver._forkserver_pid
    assert server is not None and len({pid for pid, *_ in got}) == 2
    for pid, parent, loaded, kernels in got:
        assert parent == server and pid != os.getpid()  # forked from the server, not spawned by this process
        assert loaded == sorted(fork_server.MODULES + ("workspace.runs.preload",)) and kernels  # the server's load


def test_a_folder_with_a_package_of_the_same_name_is_not_served(tmp_path):
    assert not fork_server.shadowed(str(tmp_path))
    assert not fork_server.shadowed(str(ROOT))  # the checkout's own packages are the ones loaded
    (tmp_path / "workspace").mkdir()
    assert not fork_server.shadowed(str(tmp_path))  # a plain folder: a namespace, never loaded first
    (tmp_path / "workspace" / "__init__.py").write_text("")
    assert fork_server.shadowed(str(tmp_path))
    (tmp_path / "workspace" / "__init__.py").unlink()
    (tmp_path / "workspace").rmdir()
    (tmp_path / "sensitivity").mkdir()
    (tmp_path / "sensitivity" / "__init__.py").write_text("")
    assert not fork_server.shadowed(str(tmp_path))  # found by the run's path, which the server takes first
    (tmp_path / "workspace.py").write_text("")
    assert fork_server.shadowed(tmp_path)  # (a Path as well as a str)
    with pytest.raises(TypeError, match="folder: expected a path or None, got 3"):
        fork_server.shadowed(3)


def _served_workers(folder) -> str:
    """A pool's workers' parents, started in ``folder`` (run in a process of its own: the server is one per
    process)."""
    code = (
        f"import os, sys\nsys.path.insert(0, {os.path.dirname(__file__)!r})\n"
        "from test_fork_server import _what_a_worker_finds\nfrom workspace.runs.executor import local_pool, run\n"
        f"os.chdir({str(folder)!r})\ngot = []\nwith local_pool(2) as pool:\n"
        "    run(_what_a_worker_finds, [0, 1, 2, 3], lambda i, v: got.append(v[1]), pool=pool, quiet=True)\n"
        "print(sorted(set(got)) == [os.getpid()])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_where_a_package_is_shadowed_the_workers_are_spawned_as_before(tmp_path):
    (tmp_path / "workspace").mkdir()
    (tmp_path / "workspace" / "__init__.py").write_text("raise ImportError('not ours')\n")
    assert _served_workers(tmp_path) == "True"  # spawned: this process is their parent
    assert _served_workers(tmp_path / "workspace") == "False"  # (the control: no such package there)


CONSOLE = """import multiprocessing.forkserver, os, signal, sys, time
from reports import console
console._start_fork_server({argv!r})
pid = multiprocessing.forkserver._forkserver._forkserver_pid
print(pid is not None, "numpy" in sys.modules, flush=True)
if pid is not None:
    time.sleep(3)  # the server's load, under way
    os.kill(pid, signal.SIGINT)
    os.kill(pid, signal.SIGTERM)
    time.sleep(1)
    print(os.waitpid(pid, os.WNOHANG) == (0, 0))
"""


def _console(argv):
    code = CONSOLE.format(argv=argv)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT)


def test_the_console_starts_the_server_for_the_commands_with_workers_and_it_ignores_the_group_signals():
    done = _console(["optimize", "examples/task.toml"])
    # started before anything heavy is loaded; a Ctrl-C or SIGTERM to the whole group leaves it to the run
    assert done.returncode == 0 and done.stdout.split() == ["True", "False", "True"], done.stderr
    assert "Traceback" not in done.stderr, done.stderr
    for argv in (["pose", "0", "0", "850", "0"], ["--help"], []):
        done = _console(argv)
        assert done.returncode == 0 and done.stdout.split() == ["False", "False"], (argv, done.stderr)


FINISH = """import atexit, sys, threading, time
from reports.console import finish
atexit.register(lambda: print("exit handler", flush=False))
print("said", end=" ")
if {thread}:
    threading.Thread(target=lambda: (time.sleep(0.5), print("thread done", end=" "))).start()
finish({status})
print("never")
"""


def test_finish_says_an_output_it_could_not_write_by_its_status():
    code = "from reports.console import finish\nprint('said')\nfinish(0)\n"
    with open("/dev/full", "w") as full:  # every write fails: no space left
        env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # (buffered: the flush is finish's)
        done = subprocess.run([sys.executable, "-c", code], stdout=full, stderr=subprocess.PIPE, timeout=60, env=env)
    assert done.returncode == 120  # as an ordinary exit's failed flush


def test_finish_runs_the_exit_handlers_flushes_and_keeps_the_status():
    for status, thread, want, out in ((3, False, 3, "said exit handler"), (None, False, 0, "said exit handler"),
                                      (0, True, 0, "said thread done exit handler")):  # fmt: skip
        code = FINISH.format(status=status, thread=thread)
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        assert done.returncode == want and done.stdout.split() == out.split(), (status, thread, done)


def test_the_package_loads_nothing_heavy_until_a_name_is_used():
    code = (
        "import sys\nimport workspace\nprint('numpy' in sys.modules)\nfrom workspace import Robot, usable_cylinder\n"
        "print('numpy' in sys.modules, Robot.__module__, set(workspace.__all__) <= set(dir(workspace)))\n"
        "try:\n    workspace.nothing\nexcept AttributeError as e:\n    print(e)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "False",
        "True workspace.robots.robot True",
        "module 'workspace' has no attribute 'nothing'",
    ]


def _raised_through(files_and_exception):
    """An exception whose traceback passes through functions compiled as the given files (outermost first)."""
    *files, exc = files_and_exception
    scope = {"exc": exc}
    for depth, name in reversed(list(enumerate(files))):
        inner = f"f{depth + 1}()" if depth + 1 < len(files) else "raise exc"
        exec(compile(f"def f{depth}():\n    {inner}\n", name, "exec"), scope)
    try:
        scope["f0"]()
    except BaseException as e:
        return type(e), e, e.__traceback__


def test_a_worker_whose_run_is_gone_starts_without_a_traceback(capsys):
    from workspace.runs.preload import _quiet_when_the_run_is_gone as hook

    spawn, sync = "/py/multiprocessing/spawn.py", "/py/multiprocessing/synchronize.py"
    hook(*_raised_through([spawn, sync, FileNotFoundError(2, "No such file or directory")]))  # semaphores gone
    hook(*_raised_through([spawn, "/py/multiprocessing/reduction.py", EOFError("Ran out of input")]))  # data cut
    assert capsys.readouterr().err == ""
    # anything else is a fault, and says so: another error at the start, the same error elsewhere
    hook(*_raised_through([spawn, sync, ValueError("a real fault")]))
    hook(*_raised_through(["/work/mine.py", sync, FileNotFoundError(2, "not a worker's start")]))
    err = capsys.readouterr().err
    assert err.count("Traceback") == 2 and "a real fault" in err and "not a worker's start" in err


# the fork server's load ends by stopping its run's whole group, as a Ctrl-C in the middle of a start would: the
# run has asked for its workers, and the server forks them while the run stops (they find its semaphores gone)
SLOW_LOAD = "import os, signal, time\ntime.sleep(1.5)\nos.killpg(os.getpgrp(), signal.SIGTERM)\n"
STOPPED_RUN = """import multiprocessing.forkserver, signal, sys
from workspace.runs import fork_server
from reports.console import command
multiprocessing.forkserver.set_forkserver_preload([fork_server.PRELOAD, "stop_at_the_end_of_the_load"])
old = signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT, signal.SIGTERM])
multiprocessing.forkserver.ensure_running()  # (the console's own start then finds it running)
signal.pthread_sigmask(signal.SIG_SETMASK, old)
sys.exit(command())
"""


def test_a_run_stopped_as_its_workers_start_says_one_line_and_leaves_no_process(tmp_path):
    (tmp_path / "stop_at_the_end_of_the_load.py").write_text(SLOW_LOAD)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    cmd = [sys.executable, "-c", STOPPED_RUN, "optimize", str(ROOT / "examples" / "task.toml"), "--quiet"]
    for attempt in range(3):
        out = ["--out", str(tmp_path / f"out{attempt}")]
        proc = subprocess.Popen(cmd + out, stderr=subprocess.PIPE, text=True, cwd=tmp_path, env=env,
                                start_new_session=True)  # fmt: skip
        _, err = proc.communicate(timeout=120)  # (its stderr closes when the last process holding it ends)
        assert proc.returncode == 143 and err.count("\n") == 1 and "terminated (SIGTERM)" in err, err
        deadline = time.time() + 20  # (the last ones, such as multiprocessing's resource tracker, end just after)
        while (left := _session(proc.pid)) and time.time() < deadline:
            time.sleep(0.1)
        assert not left, f"processes of the stopped run are left: {left}"


def _session(sid: int) -> list[str]:
    return subprocess.run(["pgrep", "-s", str(sid)], capture_output=True, text=True).stdout.split()


QUEUE = "import pathlib\npathlib.Path({marker!r}).write_text('loaded')\nraise ImportError('a user file')\n"


def test_a_user_module_in_the_working_folder_is_not_loaded_by_the_server(tmp_path):
    # Python 3.11's fork server has the working folder first on its path: a user's queue.py was run there
    (tmp_path / "queue.py").write_text(QUEUE.format(marker=str(tmp_path / "marker")))
    code = (
        # the run itself as the deltasens script runs: the working folder not on its path
        "import os, sys\nsys.path[:] = [p for p in sys.path if p not in ('', '.')]\n"
        f"sys.path.insert(0, {os.path.dirname(__file__)!r})\n"
        "from test_fork_server import _what_a_worker_finds\nfrom workspace.runs.executor import local_pool, run\n"
        "got = []\nwith local_pool(2) as pool:\n"
        "    run(_what_a_worker_finds, [0, 1, 2, 3], lambda i, v: got.append(v[1]), pool=pool, quiet=True)\n"
        "print(len(got), sorted(set(got)) != [os.getpid()])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180, cwd=tmp_path,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})  # fmt: skip
    assert done.returncode == 0 and done.stdout.split() == ["4", "True"], done.stderr  # served, and done
    assert not (tmp_path / "marker").exists()


HEAD_START = """import multiprocessing.forkserver, signal, sys, time
signal.signal(signal.SIGINT, signal.SIG_DFL)
from reports import console
console._start_fork_server(["optimize"])
pid = multiprocessing.forkserver._forkserver._forkserver_pid
seen = []
for _ in range(40):  # the server's first instants: each signal blocked, or (from its load on) ignored
    fields = dict(line.split(":", 1) for line in open(f"/proc/{pid}/status"))
    blocked, ignored = (int(fields[k], 16) for k in ("SigBlk", "SigIgn"))
    seen.append(all((blocked | ignored) >> (s - 1) & 1 for s in (signal.SIGINT, signal.SIGTERM)))
    time.sleep(0.005)
print(all(seen), len(seen))
"""


def test_the_server_is_born_with_the_group_signals_held():
    # multiprocessing's resource tracker, started on the way, unblocked both: the server's first 40 ms were open
    done = subprocess.run([sys.executable, "-c", HEAD_START], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 0 and done.stdout.split() == ["True", "40"], done.stderr


ZOMBIE = """import os, sys, time
sys.path.insert(0, {here!r})
from test_fork_server import _what_a_worker_finds
from workspace.runs.executor import local_pool, run
with local_pool(2) as pool:
    got = []
    run(_what_a_worker_finds, [0, 1, 2, 3], lambda i, v: got.append(v[0]), pool=pool, quiet=True)
    print(" ".join(map(str, sorted(set(got)))), flush=True)
    time.sleep(300)
"""


def test_the_workers_of_a_killed_run_end_while_it_is_not_collected_yet():
    # a killed run's pid lives on until its parent collects it (a zombie): workers that looked at the pid stayed,
    # holding the run's output open, and a caller reading it (communicate, capture_output) waited for good
    code = ZOMBIE.format(here=os.path.dirname(__file__))
    run_ = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, cwd=ROOT)
    workers = []
    try:
        workers += [int(p) for p in run_.stdout.readline().split()]
        assert len(workers) == 2
        os.kill(run_.pid, signal.SIGKILL)  # and not collected until the end
        deadline = time.time() + 30
        while any(map(_alive, workers)) and time.time() < deadline:
            time.sleep(0.1)
        assert not any(map(_alive, workers)), "the workers outlived their killed run"
    finally:
        for pid in filter(_alive, workers):
            os.kill(pid, signal.SIGKILL)
        run_.kill()
        run_.communicate()
