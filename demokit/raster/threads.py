"""How many threads the rasterizer draws one batch with: one setting for the whole process.

``--threads N`` on the commands, or ``DEMOKIT_THREADS=N``, asks for N threads (see
:mod:`.bands`); the picture is the same for every N. Without either, every core is used
while the machine has cores to spare. When the load average exceeds ``BUSY`` times the
thread count (our own threads count in it too, and an encoder beside them), other processes
keep every core busy, a helper thread then waits milliseconds for its turn and a frame on
one thread is faster (4 times, measured at a load of 11 on 2 cores), so batches are drawn
on the calling thread until the load drops (checked once a second).
"""

from __future__ import annotations

import os
import time

ENV = "DEMOKIT_THREADS"
#: Largest thread count accepted (more bands than this only adds overhead).
LIMIT = 256
#: Seconds between looks at the load average in the default (automatic) mode.
LOAD_CHECK = 1.0
#: Load average per thread above which the automatic mode draws on one thread.
BUSY = 1.5

_count: int | None = None
_automatic = True
_busy = False
_checked = -LOAD_CHECK


def parse(text: str, source: str) -> int:
    """A thread count ``1..LIMIT`` from ``source`` (an option or variable name); ValueError otherwise."""
    value = text.strip()
    if not value.isdigit() or not 1 <= int(value) <= LIMIT:
        raise ValueError(f"{source} {text!r}: expected a whole number of threads from 1 to {LIMIT}")
    return int(value)


def cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def configure(n: int | None) -> int:
    """Draw with ``n`` threads from now on; None: ``DEMOKIT_THREADS`` when set, else every
    core (automatic mode). Returns the count set; ValueError for a bad count or variable."""
    global _count, _automatic
    text = os.environ.get(ENV, "").strip() if n is None else str(n)
    _count = parse(text, ENV if n is None else "threads") if text else cores()
    _automatic = not text
    return _count


def per_process(processes: int) -> int:
    """Threads for each of ``processes`` local worker processes sharing this machine: the
    count asked for (``--threads``, ``DEMOKIT_THREADS``), else the cores shared out."""
    n = count()
    return max(1, cores() // max(processes, 1)) if _automatic else n


def count() -> int:
    """The thread count set (configured on first use)."""
    return _count if _count is not None else configure(None)


def now() -> int:
    """The threads to draw the next batch with: :func:`count`, or 1 in automatic mode while
    the load average says other work keeps every core busy."""
    global _busy, _checked
    n = count()
    if not _automatic or n == 1:
        return n
    t = time.monotonic()
    if t - _checked >= LOAD_CHECK:
        _checked = t
        _busy = hasattr(os, "getloadavg") and os.getloadavg()[0] > BUSY * n
    return 1 if _busy else n
