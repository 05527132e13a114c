"""One batch on several threads: horizontal screen bands, claimed one at a time.

A band is the serial kernel restricted to a range of rows (``rows`` argument): it draws
every triangle reaching those rows, in the input order, and computes each row's span and
attributes from the row number alone, so the pixels and the z-test order are those of one
call over all rows, whatever the bands. The kernels release the GIL (``nogil``), so
Python threads draw bands at the same time.

The calling thread draws bands too, and helpers only take bands nobody has started: on a
machine busy with other work, a helper that is not scheduled in time costs nothing (the
caller draws its bands), where a fixed split would wait for it. Bands are claimed from a
counter under a lock; the caller returns when every claimed band is finished. Helper
threads are daemons started on first use; after a fork the child starts its own.
"""

from __future__ import annotations

import os
import queue
import threading
from collections.abc import Callable, Sequence

#: Bands per thread: more than one, so a late thread leaves work for the others; few, since
#: a triangle crossing a band boundary is set up once per band (8 bands: 4 % more CPU time
#: than 4 bands at 640x480; both within 7 % of one thread's).
BANDS_PER_THREAD = 2


class _Job:
    """One batch's bands and who has claimed and finished which."""

    def __init__(self, draw: Callable[[tuple[int, int]], int], bounds: Sequence[int]) -> None:
        self.draw = draw
        self.bounds = bounds
        self.next = 0
        self.running = 0
        self.total = 0
        self.error: BaseException | None = None
        self.lock = threading.Lock()
        self.idle = threading.Condition(self.lock)

    def work(self) -> None:
        """Draw unclaimed bands until there are none left."""
        while True:
            with self.lock:
                k = self.next
                if k >= len(self.bounds) - 1 or self.error is not None:
                    return
                self.next += 1
                self.running += 1
            error: BaseException | None = None
            try:
                n = self.draw((self.bounds[k], self.bounds[k + 1]))
            except BaseException as e:  # handed to the caller, which re-raises it
                n, error = 0, e
            with self.lock:
                self.total += n
                self.running -= 1
                if error is not None and self.error is None:
                    self.error = error
                if self.running == 0:
                    self.idle.notify_all()

    def wait(self) -> int:
        """Block until every claimed band is drawn; the pixels written by all of them."""
        with self.lock:
            while self.running:
                self.idle.wait()
        if self.error is not None:
            raise self.error
        return self.total


class BandPool:
    """Helper threads waiting for bands (the caller is the first worker)."""

    def __init__(self) -> None:
        self._jobs: queue.SimpleQueue[_Job] = queue.SimpleQueue()
        self._helpers = 0

    def _helper(self) -> None:
        while True:
            self._jobs.get().work()

    def run(self, draw: Callable[[tuple[int, int]], int], bounds: Sequence[int], threads: int) -> int:
        """``draw`` each band ``bounds[k]..bounds[k + 1]`` on up to ``threads`` threads; total drawn."""
        while self._helpers < threads - 1:
            threading.Thread(target=self._helper, name=f"demokit-raster-{self._helpers + 1}", daemon=True).start()
            self._helpers += 1
        job = _Job(draw, bounds)
        for _ in range(threads - 1):
            self._jobs.put(job)
        job.work()
        return job.wait()


_pool = BandPool()


def _after_fork() -> None:
    global _pool
    _pool = BandPool()


os.register_at_fork(after_in_child=_after_fork)


def run(draw: Callable[[tuple[int, int]], int], bounds: Sequence[int], threads: int) -> int:
    """:meth:`BandPool.run` on the process's pool."""
    return _pool.run(draw, bounds, threads)
