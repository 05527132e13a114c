"""How a render's frames are cut into chunks, the unit of work a worker draws."""

from __future__ import annotations

#: Frames per chunk: half a second at 60 fps. Large enough that a chunk's task overhead
#: (a few milliseconds on Dask) is small against drawing it, small enough that frames
#: start coming back at once and a lost worker costs little.
CHUNK_FRAMES = 30


def chunk_ranges(total: int, size: int = CHUNK_FRAMES) -> list[tuple[int, int]]:
    """``(first, count)`` pairs covering frames ``0 .. total - 1`` in order."""
    if size < 1:
        raise ValueError(f"chunk size {size}: expected at least 1")
    return [(first, min(size, total - first)) for first in range(0, total, size)]


def window(workers: int) -> int:
    """Chunks kept in flight: every worker busy with one more queued, memory still bounded."""
    return 2 * max(1, workers) + 1
