"""What the fork server loads before it forks the local workers (:mod:`.fork_server`): every module a worker
runs, and the compiled kernels.

Imported in the fork server only.  The server then ignores Ctrl-C and SIGTERM,
as its workers do from their first instant (they inherit it): the run's own
process stops the pool, and the server ends when that process does.
"""

import contextlib
import importlib

from . import interrupts

#: The modules a worker runs: the synthesis's evaluations, the usable cylinder's and a sweep's chunks, and the
#: pool's own (the worker's first step).
MODULES = ("workspace.design.synthesis", "workspace.design.usable", "workspace.runs.sweep", "workspace.runs.executor")

interrupts.ignored_here()  # started with both blocked (held_from_children): a signal of the load is dropped
for _name in MODULES:
    importlib.import_module(_name)
# a failure here (a read-only cache, a compiler's fault) is met again, and reported, by each worker's own ready()
with contextlib.suppress(Exception):
    importlib.import_module(".warmup", __package__).ready()
