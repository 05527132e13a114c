"""How many threads the rasterizer draws one batch with: one setting for the whole process.

The default is every core, or ``DEMOKIT_THREADS`` when set; ``--threads N`` on the commands
calls :func:`configure`. N is the number of screen bands a batch is split into; they run on
numba's thread pool, which has ``NUMBA_NUM_THREADS`` threads (default: the core count), so
on a machine with fewer cores than N some threads draw several bands. The picture is the
same for every N (see :func:`demokit.raster.batch.compiled`).
"""

from __future__ import annotations

import os

ENV = "DEMOKIT_THREADS"
#: Largest thread count accepted (more bands than this only adds overhead).
LIMIT = 256

_count: int | None = None


def parse(text: str, source: str) -> int:
    """A thread count ``1..LIMIT`` from ``source`` (an option or variable name); ValueError otherwise."""
    value = text.strip()
    if not value.isdigit() or not 1 <= int(value) <= LIMIT:
        raise ValueError(f"{source} {text!r}: expected a whole number of threads from 1 to {LIMIT}")
    return int(value)


def default() -> int:
    """``DEMOKIT_THREADS`` when set, else every core this process may run on."""
    text = os.environ.get(ENV)
    if text is not None and text.strip():
        return parse(text, ENV)
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def configure(n: int | None) -> int:
    """Draw with ``n`` threads from now on (None: :func:`default`); returns the count set."""
    global _count
    _count = default() if n is None else parse(str(n), "threads")
    return _count


def count() -> int:
    """The thread count batches are drawn with (configured on first use)."""
    return _count if _count is not None else configure(None)
