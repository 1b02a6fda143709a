"""Run a pure function over chunks: serially, on all local cores, or on a Dask cluster.

It knows nothing about robots: it maps ``fn`` over ``chunks`` and hands each
result, in chunk order, to ``sink``.
"""

from __future__ import annotations

import collections
import contextlib
import multiprocessing
import multiprocessing.connection
import multiprocessing.util
import os
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from ..errors import ParameterError
from ..sizes import MAX_WORKERS, check_count
from . import interrupts


class SchedulerError(ConnectionError):
    """The Dask scheduler cannot be reached, or has no workers: a fault of the environment (exit status 1)."""


class WorkerLost(ChildProcessError):
    """A local worker process died (killed, for lack of memory say): a fault of the environment (exit status 1)."""

    def __init__(self):
        super().__init__(
            "a worker process died in the middle of the run (killed, for lack of memory say, or crashed: see "
            "the system's log); the run stopped"
        )


#: Seconds to wait for a Dask scheduler before saying it cannot be reached.
CONNECT_TIMEOUT = 5.0
#: Seconds to wait for a scheduler's first worker (a cluster may still be starting) before saying it has none.
WORKER_TIMEOUT = 30.0


def connect(address: str, timeout: float | None = None):
    """A dask.distributed Client for ``address`` with at least one worker, or SchedulerError (before any work).

    A scheduler without workers would accept the chunks and never run them: the
    run would hang without a word.
    """
    if not isinstance(address, str) or not address.strip():
        raise ParameterError("scheduler", f"expected an address such as tcp://host:8786, got {address!r}")
    try:
        from dask.distributed import Client
    except ImportError:  # pragma: no cover
        raise ParameterError("scheduler", "needs dask.distributed (pip install 'dask[distributed]')") from None
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT if timeout is None else timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler at {address!r}: {exc}") from None
    try:
        client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
    except (TimeoutError, OSError) as exc:
        client.close()
        raise SchedulerError(
            f"the Dask scheduler at {address!r} has no worker (waited {WORKER_TIMEOUT:g} s): start one "
            f"(`dask worker {address}`) and run again"
        ) from exc
    return client


@contextlib.contextmanager
def connected(address: str | None):
    """A Client for ``address`` (None: yields None), closed at the end (a long-lived caller keeps no stale one)."""
    if not address:
        yield None
        return
    client = connect(address)
    try:
        yield client
    finally:
        client.close()


def check_workers(workers) -> None:
    """``workers`` must be None (all cores) or a whole number in [1, MAX_WORKERS]."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ParameterError("workers", f"expected a whole number >= 1, got {workers!r}")
    if workers is not None and workers > MAX_WORKERS:  # (the message names the cores: asked only then)
        check_count(
            "workers", "local worker processes", workers, MAX_WORKERS, f"this machine has {os.cpu_count()} cores"
        )


class _NoBar:
    """The bar of a quiet run: nothing (a disabled tqdm still takes its lock, a semaphore of the system's, at
    every call: the synthesis's workers make thousands)."""

    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total, quiet, label, unit="chunk"):
    if quiet or not sys.stderr.isatty():
        return _NoBar()
    from tqdm import tqdm

    # shown on a terminal only, and only for runs that last more than 2 s
    return tqdm(
        total=total,
        desc=label,
        unit=unit,
        file=sys.stderr,
        delay=2.0,
        leave=False,
    )


@contextlib.contextmanager
def local_pool(workers: int | None = None, client=None):
    """Local worker processes kept for several :func:`run` calls (a search runs one batch per generation).

    Yields None when no pool is needed (one worker, or a Dask ``client``: the
    cluster keeps its own workers), else a :class:`SharedPool` to pass as ``pool``:
    its processes start with the first :func:`run` of more than one chunk (a small
    question answered in this process never pays for them).
    """
    check_workers(workers)
    workers = workers or os.cpu_count() or 1
    if client is not None or workers == 1:
        yield None
        return
    pool = SharedPool(workers)
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False)
        raise
    pool.shutdown(wait=True)


class SharedPool:
    """Local worker processes started on first use and kept for every later :func:`run` (see :func:`local_pool`)."""

    def __init__(self, workers: int):
        self.workers = workers
        self._executor = None
        self._starting = threading.Lock()  # a report's figures thread and its own may both be first

    @property
    def executor(self) -> ProcessPoolExecutor:
        with self._starting:
            return self._start()

    def _start(self) -> ProcessPoolExecutor:
        if self._executor is None:
            from . import fork_server
            from .warmup import start

            # forked from the fork server, which loaded every module and kernel once (not from this process:
            # no copied BLAS or numba threads), or spawned; each worker loads the kernels first, so that a cold
            # start compiles each of them once (workspace.runs.warmup)
            start()
            served = fork_server.available()
            if served:
                fork_server.prepare()  # (the server starts with the first worker, in a submit: signals held)
            self._executor = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=_ServedKilled() if served else _SpawnKilled(),
                initializer=_worker_start,
                initargs=(os.getpid(),),
            )
        return self._executor

    def shutdown(self, wait: bool) -> None:
        if self._executor is None:
            return
        if wait:
            self._executor.shutdown(wait=True)
        else:
            # an interrupt (or a fault): the chunks not started are dropped, and the run stops as soon as the
            # workers' current ones end (terminating a worker mid-send can leave the pool's pipe waiting forever)
            self._executor.shutdown(wait=False, cancel_futures=True)


class _Killed:
    """A worker that the pool stops with SIGKILL: it ignores SIGTERM (:func:`_worker_start`), and the pool's
    clean-up after a worker died terminates the others and waits for them (it waited forever)."""

    def terminate(self):
        self.kill()

    def run(self):
        super().run()  # the pool's worker loop: it returns when the pool shuts down
        # every result is sent (the pool's result queue writes as it is put): no teardown of an interpreter that
        # holds the kernels (0.3-0.7 s at the end of every run, the pool waiting for it), but multiprocessing's
        # own exit work (what the process's bootstrap runs next: a library's semaphores given back)
        multiprocessing.util._exit_function()
        with contextlib.suppress(OSError):  # (a closed pipe: nothing to say to anyone)
            sys.stdout.flush()
            sys.stderr.flush()
        os._exit(0)


class _SpawnedProcess(_Killed, multiprocessing.context.SpawnProcess):
    """A spawned worker (:class:`_Killed`)."""


# (POSIX only: elsewhere fork_server.available() is False and these are never used)
_ForkServerProcess = getattr(multiprocessing.context, "ForkServerProcess", multiprocessing.context.SpawnProcess)
_ForkServerContext = getattr(multiprocessing.context, "ForkServerContext", multiprocessing.context.SpawnContext)


class _ServedProcess(_Killed, _ForkServerProcess):
    """A worker forked from the fork server (:class:`_Killed`, :mod:`.fork_server`)."""


class _SpawnKilled(multiprocessing.context.SpawnContext):
    """The spawn context, its processes :class:`_SpawnedProcess` (spawned, not forked: no copied BLAS or numba
    threads)."""

    Process = _SpawnedProcess


class _ServedKilled(_ForkServerContext):
    """The fork server's context, its processes :class:`_ServedProcess`."""

    Process = _ServedProcess


def _worker_start(parent: int) -> None:
    """A worker ignores Ctrl-C and SIGTERM (a terminal, or a batch system, signals the whole process group):
    the run's own process stops the pool, and a worker's traceback would only bury the one line that says
    what happened."""
    from .warmup import ready

    interrupts.ignored_here()  # it started with both blocked (interrupts.held_from_children)
    _watch_parent(parent)
    ready()


#: Seconds between a worker's looks at whether the run's process is still there.
PARENT_CHECK = 0.5


def _watch_parent(run: int) -> None:
    """End this worker when the run's process ``run`` is gone (SIGKILL, the out-of-memory killer): nothing
    else would.

    An orphaned worker waits on the pool's queue forever, and ignores SIGTERM.
    A thread waits on multiprocessing's sentinel of the parent process: a pipe
    whose other end only the run holds (for a worker forked from the fork
    server too, whose parent is that server), so it ends when the run does,
    even while the run's own parent has not collected it yet (a zombie still
    has its pid: a look at the pid missed it, and a caller reading the run's
    output waited for good), and before this worker's start if the run died
    during it.  Linux's PR_SET_PDEATHSIG would fire when the *thread* that
    started the worker ends, and a report's figures thread starts some.
    Without a sentinel (not a pool's worker), the parent's pid is watched.
    """
    parent = multiprocessing.parent_process()

    def watch():
        if parent is not None and parent.sentinel is not None:
            multiprocessing.connection.wait([parent.sentinel])
        else:
            while os.getppid() == run:
                time.sleep(PARENT_CHECK)
        os._exit(1)  # the chunk in hand has nobody to go to

    threading.Thread(target=watch, name="deltasens-parent-watch", daemon=True).start()


#: Chunks in flight per worker process: enough to keep every worker busy while this
#: process sinks a result, few enough that results never pile up here.
AHEAD = 2


def _map(pool, fn, chunks, sink, bar) -> None:
    """``sink(i, fn(chunks[i]))`` in order, on ``pool`` or (None) in this process.

    On a pool at most AHEAD chunks per worker are submitted ahead of the one
    being sunk (``pool.map`` would submit them all, and when the workers outrun
    the sink, say a disk writing chunk files, their results would wait here, in
    memory, without bound).
    """
    if pool is None:
        for i, c in enumerate(chunks):
            result = fn(c)
            interrupts.check()  # an interrupt lost inside the chunk's work stops the run here
            sink(i, result)
            bar.update()
        return
    window = AHEAD * getattr(pool, "_max_workers", os.cpu_count() or 1)  # the pool's own count
    pending = collections.deque()
    for i in range(len(chunks)):
        try:
            while len(pending) < window and i + len(pending) < len(chunks):
                with interrupts.held_from_children():  # a submit may start a worker (spawned on demand)
                    pending.append(pool.submit(fn, chunks[i + len(pending)]))
            result = pending.popleft().result()
        except BrokenProcessPool:
            interrupts.check()  # the signal that stopped the whole group, if it was one
            raise WorkerLost() from None
        interrupts.check()
        sink(i, result)
        bar.update()


def run(
    fn,
    chunks,
    sink,
    workers: int | None = None,
    client=None,
    quiet=False,
    label="grid",
    pool=None,
    unit="chunk",
    elsewhere=False,
):
    """Call ``sink(i, fn(chunks[i]))`` for every chunk, in order.

    Parameters
    ----------
    fn : picklable callable, chunk -> result (a pure function: a lost Dask
        worker's chunk is computed again elsewhere)
    chunks : list
    sink : callable(index, result), called in the parent, in chunk order
    workers : number of local processes (default: all cores; 1 = in this process)
    client : a dask.distributed Client; the chunks then run on its cluster
    quiet : no progress bar
    label : the progress bar's name
    pool : a pool of :func:`local_pool` to run on (instead of starting one for this call)
    unit : what a chunk is, for the progress bar
    elsewhere : with a ``pool``, even a single chunk runs on it (work started from a background thread that
        must not run in this process: matplotlib, say, is not thread-safe)
    """
    check_workers(workers)
    bar = _progress(len(chunks), quiet, label, unit)
    try:
        if client is not None:
            futures = client.map(fn, chunks, pure=False)
            for i, fut in enumerate(futures):
                result = fut.result()
                interrupts.check()
                sink(i, result)
                bar.update()
            return
        if pool is None and len(chunks) > 1:
            with local_pool(workers) as own:  # None for one worker: this process
                _map(own and own.executor, fn, chunks, sink, bar)
            return
        # one chunk is done here: starting processes for it would cost more than it
        on_pool = pool is not None and (len(chunks) > 1 or elsewhere)
        _map(pool.executor if on_pool else None, fn, chunks, sink, bar)
    finally:
        bar.close()
