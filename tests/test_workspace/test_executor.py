"""The executor: where a run's chunks go, and the report's work in the background."""

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import Future

import numpy as np

from reports.background import Later, in_background
from workspace.runs import interrupts
from workspace.runs.executor import WorkerLost, _map, local_pool, run


def _pid(_):
    return os.getpid()


class _Study:
    def __init__(self, pool):
        self.pool, self.client, self.workers = pool, None, 2


def test_one_chunk_runs_here_unless_it_must_go_elsewhere():
    with local_pool(2) as pool:
        here, there = [], []
        run(_pid, [0], lambda i, v: here.append(v), pool=pool, quiet=True)
        run(_pid, [0], lambda i, v: there.append(v), pool=pool, quiet=True, elsewhere=True)
        assert here == [os.getpid()]  # one chunk: starting processes for it would cost more than it
        assert there[0] != os.getpid()  # a figure drawn from a background thread never runs in this process


def test_background_work_runs_in_the_workers_and_later_returns_its_value():
    with local_pool(2) as pool:
        study = _Study(pool)
        got = []
        pending = in_background(study, _pid, [0, 1, 2], lambda i, v: got.append((i, v, threading.current_thread())))
        later = Later(study, _pid, 0)
        pending.wait()
        assert [i for i, _, _ in got] == [0, 1, 2] and all(v != os.getpid() for _, v, _ in got)
        assert later.get() != os.getpid()
    # without processes of its own, the work is done here and now
    assert Later(_Study(None), _pid, 0).get() == os.getpid()


# -- a signal to the whole process group while a worker starts -------------------------------------------
def _signalled_while_starting(queue, signals):
    """A worker's start, with the group's signals arriving before its first step (as a Ctrl-C mid-import)."""
    group = {signal.SIGINT, signal.SIGTERM}
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, []) & group
    for sig in signals:
        os.kill(os.getpid(), sig)
    interrupts.ignored_here()
    queue.put((sorted(blocked), sorted(signal.pthread_sigmask(signal.SIG_BLOCK, []) & group)))


def test_a_worker_started_under_the_block_drops_the_signals_of_its_start():
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    before = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    with interrupts.held_from_children():
        worker = context.Process(target=_signalled_while_starting, args=(queue, [signal.SIGINT, signal.SIGTERM]))
        worker.start()
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == before  # this process's mask is as it was
    worker.join(60)
    assert worker.exitcode == 0
    assert queue.get(timeout=10) == ([signal.SIGINT, signal.SIGTERM], [])  # started blocked, ends unblocked
    # without the block the same start dies of the signal
    plain = context.Process(target=_signalled_while_starting, args=(queue, [signal.SIGTERM]))
    plain.start()
    plain.join(60)
    assert plain.exitcode == -signal.SIGTERM


class _Recording:
    """A pool whose submit records which group signals the submitting thread blocks (a submit may spawn)."""

    _max_workers = 2

    def __init__(self):
        self.masks = []

    def submit(self, fn, chunk):
        self.masks.append(signal.pthread_sigmask(signal.SIG_BLOCK, []) & {signal.SIGINT, signal.SIGTERM})
        done = Future()
        done.set_result(fn(chunk))
        return done


def test_every_submit_to_a_pool_holds_the_group_signals_from_the_workers_it_may_start():
    pool, got = _Recording(), []
    before = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    _map(pool, abs, [-1, -2, -3, -4, -5, -6], lambda i, v: got.append(v), _Bar())
    assert got == [1, 2, 3, 4, 5, 6] and len(pool.masks) == 6
    assert all(mask == {signal.SIGINT, signal.SIGTERM} for mask in pool.masks), pool.masks
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == before


class _Bar:
    def update(self):
        pass


# -- a worker that dies (killed for lack of memory, say) ----------------------------------------------
def _large_or_killed(i):
    if i == 3:
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(0.05)
    return np.zeros(2_000_000)  # 16 MB: more than a pipe holds, so a worker left alive blocks on its send


def _lost_worker_run() -> None:
    """The run of the test below, in a process of its own (a pool that hangs must not hang the suite)."""
    got = []
    try:
        with local_pool(2) as pool:
            run(_large_or_killed, list(range(12)), lambda i, v: got.append(i), pool=pool, quiet=True)
    except WorkerLost as exc:
        print("lost:", exc, "| sunk:", got)
    deadline = time.time() + 30  # the pool's workers: none may be left behind (the pool's thread joins them)
    while multiprocessing.active_children() and time.time() < deadline:
        time.sleep(0.1)
    print("alive:", len(multiprocessing.active_children()))


def test_a_worker_that_dies_stops_the_run_with_one_error_and_leaves_no_worker_behind():
    # the pool's clean-up sends SIGTERM to the other workers, which ignore it (a group's signal is for the
    # run's own process): it waited for them forever, and a CI run hung so
    here = os.path.dirname(__file__)
    code = f"import sys\nsys.path.insert(0, {here!r})\nfrom test_executor import _lost_worker_run\n_lost_worker_run()"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    lost, alive = done.stdout.splitlines()[-2:]
    sunk = json.loads(lost.rpartition("sunk: ")[2])
    assert lost.startswith("lost: a worker process died") and sunk == list(range(len(sunk))) and len(sunk) <= 3
    assert alive == "alive: 0"


def _pool_then_wait() -> None:
    """Start a pool, print its workers' pids, and wait (the test below kills this process with SIGKILL)."""
    pids = set()
    with local_pool(2) as pool:
        run(_slow_pid, list(range(6)), lambda i, v: pids.add(v), pool=pool, quiet=True)
        print(" ".join(map(str, sorted(pids))), flush=True)
        time.sleep(300)


def _slow_pid(_):
    time.sleep(0.2)  # long enough that both workers take a chunk
    return os.getpid()


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rpartition(")")[2].split()[0] != "Z"  # a zombie is dead, only not reaped yet
    except FileNotFoundError:
        return False


def test_the_workers_of_a_run_killed_with_sigkill_end_with_it():
    # an orphaned worker waited on the pool's queue forever (and ignores SIGTERM): a killed batch job left them
    here = os.path.dirname(__file__)
    code = f"import sys\nsys.path.insert(0, {here!r})\nfrom test_executor import _pool_then_wait\n_pool_then_wait()"
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    workers = []
    try:
        workers += [int(p) for p in parent.stdout.readline().split()]
        assert len(workers) == 2 and all(_alive(p) for p in workers)
        parent.kill()
        parent.wait(30)
        deadline = time.time() + 30
        while any(_alive(p) for p in workers) and time.time() < deadline:
            time.sleep(0.1)
        assert not any(_alive(p) for p in workers), "the workers outlived the run's process"
    finally:
        parent.kill()
        for pid in filter(_alive, workers):  # (they hold the pipe of this test's stdout open)
            os.kill(pid, signal.SIGKILL)
        parent.communicate()


def _takes_a_semaphore(_):
    """A library's semaphore of the system's, made in the worker and given back by a finalizer at its exit (as a
    tqdm bar's lock is)."""
    from multiprocessing import util

    lock = multiprocessing.get_context("spawn").Lock()
    _takes_a_semaphore.kept = lock  # alive until the worker ends: its finalizer is what gives it back
    assert util._finalizer_registry  # (the registry the exit must run)
    return os.getpid()


def _pool_that_takes_semaphores() -> None:
    pids = set()
    with local_pool(2) as pool:
        run(_takes_a_semaphore, list(range(4)), lambda i, v: pids.add(v), pool=pool, quiet=True)
    print("workers:", len(pids), "alive:", len(multiprocessing.active_children()), flush=True)


def test_the_workers_end_at_once_and_give_back_what_their_libraries_took():
    # a worker ends with os._exit after the pool's loop (no teardown of an interpreter that holds the kernels:
    # 0.3-0.7 s at every run's end), after multiprocessing's own exit work: without it the system's semaphores a
    # library made in the worker stayed registered, and the resource tracker warned of them at the run's end
    here = os.path.dirname(__file__)
    code = f"import sys\nsys.path.insert(0, {here!r})\nfrom test_executor import _pool_that_takes_semaphores\n"
    code += "_pool_that_takes_semaphores()"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("alive: 0")
    assert "leaked" not in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_a_quiet_run_makes_no_bar():
    from workspace.runs import executor

    bar = executor._progress(10, quiet=True, label="grid")
    assert not hasattr(bar, "n")  # not a tqdm (whose disabled bar still takes its lock at every call)
    bar.update()
    bar.close()
