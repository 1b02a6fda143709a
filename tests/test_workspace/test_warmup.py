"""Compiling ahead: one process per group of kernels, the others wait for it (a file lock) and load."""

import subprocess
import sys
import time

import pytest

from sensitivity import _jit
from workspace.runs import warmup

pytestmark = pytest.mark.skipif(not _jit.HAVE_NUMBA or warmup.fcntl is None, reason="needs numba and POSIX locks")

CHILD = "from workspace.runs import warmup; warmup.ready('workspace'); print('loaded', flush=True)"


def test_a_group_being_compiled_elsewhere_is_waited_for():
    with warmup._locked("workspace"):  # as if this process were compiling the group
        child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, text=True)
        time.sleep(3.0)  # ample for the child to import and reach the lock
        assert child.poll() is None  # still waiting: it loads nothing before the lock is free
    out, _ = child.communicate(timeout=120)
    assert child.returncode == 0 and out.strip() == "loaded"


def test_start_compiles_once_per_process_in_the_background(monkeypatch):
    monkeypatch.setattr(warmup, "_started", None)
    monkeypatch.setattr(warmup, "is_warm", lambda group: False)  # as on the first run after an install
    first = warmup.start()
    assert warmup.start() is first  # one background compilation per process
    first.join(timeout=300)
    assert first.exitcode == 0
    warmup.ready()  # everything is in the cache now: a load, in this process too


def test_a_warm_cache_starts_no_compiling_process(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # an empty cache of its own
    _jit.cache_dir.cache_clear()
    monkeypatch.setattr(warmup, "_started", None)
    try:
        assert not warmup.is_warm("sensitivity") and not warmup.is_warm("workspace")
        warmup.ready("sensitivity")  # compiles into the new cache (the stamp is written only after that)
        assert warmup.is_warm("sensitivity") and not warmup.is_warm("workspace")
        assert warmup.start() is None  # nothing to compile: no process takes a core from the workers
    finally:
        _jit.cache_dir.cache_clear()
