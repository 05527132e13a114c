"""One batch on several threads: horizontal screen bands, claimed one at a time.

A band is the serial kernel restricted to a range of rows: it draws every triangle
reaching those rows, in the input order, and computes each row's span and attributes from
the row number alone, so the pixels and the z-test order are those of one call over all
rows, whatever the bands. The kernels release the GIL (``nogil``), so Python threads draw
bands at the same time.

Each thread of a batch calls the raster kernel once, and the kernel claims bands from a
shared counter with an atomic add until none is left (:mod:`.kernel`, :mod:`.atomic`), so
a thread goes back to Python, and to the GIL, once per batch rather than once per band.
Where the bands are cut: :mod:`.balance`. The calling
thread draws bands too, and helpers only take bands nobody has started: on a machine busy
with other work, a helper that is not scheduled in time costs nothing (the caller draws
its bands), where a fixed split would wait for it. The caller returns when every thread
that joined is finished.

Handing a batch over and waiting for the last band are busy waits of at most
``SPIN_SECONDS`` outside the GIL (:mod:`.spin`): waking a sleeping thread costs tens of
microseconds per batch, several percent of a frame. After that a helper sleeps until the
next batch. Helper threads are daemons started on first use; after a fork the child
starts its own.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable

import numpy as np

from demokit.raster import spin
from demokit.raster.threads import LIMIT

#: Longest busy wait for the next batch (helpers) or the last band (the caller): frames
#: hand out batches this close together, and a helper that spins longer only burns a core.
SPIN_SECONDS = 0.002


class _Job:
    """One batch: the draw every thread runs once, the helpers seated in it, their results."""

    def __init__(
        self,
        draw: Callable[[np.ndarray], int],
        claim: np.ndarray,
        seats: int,
        lock: threading.Lock,
        idle: threading.Condition,
    ) -> None:
        self.draw = draw
        self.claim = claim
        self.seats = seats
        self.seated: list[int] = []
        self.running = 0
        self.closed = False
        self.total = 0
        self.error: BaseException | None = None
        # The pool's (``idle`` waits on ``lock``): one batch at a time uses them, and a helper
        # late for a closed batch only reads that batch's fields under the lock. A new
        # Condition per batch cost ~30 µs of cold Python in a frame.
        self.lock = lock
        self.idle = idle

    def seat(self, helper: int) -> bool:
        """Seat ``helper`` (False when the batch has its threads already, or is over)."""
        with self.lock:
            if self.closed or len(self.seated) >= self.seats:
                return False
            self.seated.append(helper)
            return True

    def work(self) -> None:
        """Run the draw on this thread: it draws bands until none is left unclaimed. Not
        once the batch is closed: its counter may already be the next batch's."""
        with self.lock:
            if self.error is not None or self.closed:
                return
            self.running += 1
        error: BaseException | None = None
        try:
            n = self.draw(self.claim)
        except BaseException as e:  # handed to the caller, which re-raises it
            n, error = 0, e
        with self.lock:
            self.total += n
            self.running -= 1
            if error is not None and self.error is None:
                self.error = error
            if self.running == 0:
                self.idle.notify_all()

    def result(self) -> int:
        """The pixels written by every thread, once all are done (re-raises a draw's error)."""
        with self.lock:
            while self.running:
                self.idle.wait()
        if self.error is not None:
            raise self.error
        return self.total


class BandPool:
    """Helper threads waiting for bands (the caller is the first worker).

    ``posted`` counts the batches handed out; helper h writes the last batch it is done
    with into ``parked[h]`` once it has released the GIL, and spins on ``posted``.
    ``claim`` is the batch's band counter, handed to every draw: the first band claimed
    (from compiled code, outside the GIL) tells the spinning helpers that the GIL is free.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._posted = spin.new_flags(1)
        self._parked = spin.new_flags(LIMIT)
        self._claim = spin.new_flags(1)
        self._job_lock = threading.Lock()
        self._idle = threading.Condition(self._job_lock)
        self._job: _Job | None = None
        self._sleepers = 0
        self._helpers = 0
        self._spin = -1

    def _helper(self, h: int) -> None:
        seen = 0
        busy_wait = True
        while True:
            posted = spin.park(
                self._parked, h, seen, self._posted, 0, seen, self._claim, self._spin if busy_wait else 0
            )
            if posted == seen:
                with self._lock:
                    while self._posted[0] == seen:
                        self._sleepers += 1
                        self._wake.wait()
                        self._sleepers -= 1
                    posted = int(self._posted[0])
            seen = posted
            job = self._job
            busy_wait = job is not None  # after rest(): straight to sleep
            if job is not None and job.seat(h):
                job.work()

    def rest(self) -> None:
        """End the helpers' busy wait now: they sleep until the next batch."""
        with self._lock:
            self._job = None
            self._claim[0] = 1  # no draw starts: nothing to wait for
            self._posted[0] += 1

    def _start_helpers(self, count: int) -> None:
        if self._spin < 0:
            self._spin = spin.ticks_for(SPIN_SECONDS)
        while self._helpers < count:
            h = self._helpers
            threading.Thread(target=self._helper, args=(h,), name=f"demokit-raster-{h + 1}", daemon=True).start()
            self._helpers += 1

    def run(self, draw: Callable[[np.ndarray], int], threads: int) -> int:
        """Run ``draw(claim)`` once on each of up to ``threads`` threads (the caller first);
        their total. ``claim`` (int64, one slot, 0) is shared by the threads of the batch: the
        raster kernel counts the bands it hands out there."""
        self._start_helpers(threads - 1)
        self._claim[0] = 0  # the last batch is closed and its draws have returned: nobody reads it now
        job = _Job(draw, self._claim, threads - 1, self._job_lock, self._idle)
        with self._lock:
            self._job = job
            self._posted[0] += 1
            batch = int(self._posted[0])
            if self._sleepers:
                self._wake.notify_all()
        job.work()
        with job.lock:
            job.closed = True  # a helper that has not started now never will
            seated = list(job.seated) if job.running else []
        for h in seated:  # still drawing: wait, without sleeping, until each is done and parked
            while (mark := int(self._parked[h])) < batch:
                if spin.wait_change(self._parked, h, mark, self._spin) == mark:
                    break  # a long band: sleep until it ends instead
        return job.result()


_pool = BandPool()


def _after_fork() -> None:
    global _pool
    _pool = BandPool()


os.register_at_fork(after_in_child=_after_fork)


def run(draw: Callable[[np.ndarray], int], threads: int) -> int:
    """:meth:`BandPool.run` on the process's pool."""
    return _pool.run(draw, threads)


def rest() -> None:
    """:meth:`BandPool.rest` on the process's pool (a benchmark handing the cores to another
    renderer calls it, so that no helper busy-waits on a core that renderer needs)."""
    _pool.rest()
