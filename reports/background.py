"""Work handed to the report's worker processes (or cluster) while the report goes on in this process."""

from __future__ import annotations

import os
import threading

from workspace.executor import run


class Pending:
    """Figures being drawn elsewhere (worker processes or a cluster) while the report goes on; :meth:`wait` for them."""

    def __init__(self, work, background: bool):
        self.error = None
        self._thread = None
        if not background:  # matplotlib in this process: never from two threads at once
            work()
            return

        def guarded():
            try:
                work()
            except BaseException as exc:  # raised again in the report's thread by wait()
                self.error = exc

        self._thread = threading.Thread(target=guarded, name="deltasens-maps", daemon=True)
        self._thread.start()

    def wait(self) -> None:
        if self._thread is not None:
            self._thread.join()
        if self.error is not None:
            raise self.error


def in_background(study, fn, items, sink) -> Pending:
    """``sink(i, fn(items[i]))`` for every item on the study's executor, in the background when it has
    processes of its own (a pool or a cluster), else here and now; returns the :class:`Pending`."""

    def work():
        workers = min(study.workers or os.cpu_count() or 1, len(items))
        run(fn, items, sink, workers=workers, client=study.client, quiet=True, label="figures", pool=study.pool)

    return Pending(work, background=study.pool is not None or study.client is not None)
