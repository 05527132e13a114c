"""Frames of a render drawn on a Dask cluster, handed back in frame order."""

from __future__ import annotations

from collections import deque
from collections.abc import Generator
from pathlib import Path

import numpy as np

from demokit.errors import InputError, InputErrors
from demokit.farm import chunks, cluster, ship
from demokit.farm.worker import DEMO_FOLDER, Chunk, render_chunk

#: A task whose worker died is given to another this many times (Dask's allowed-failures
#: counts crashed workers separately; retries cover a task that failed on a sick worker).
RETRIES = 2


def _result(future) -> Chunk:
    """A chunk, or one error line when the cluster gave up on it (its workers kept dying)."""
    from distributed import KilledWorker

    try:
        return future.result()
    except KilledWorker as e:
        raise InputError(f"the cluster gave up on a chunk of frames: {e}") from None


def farmed_frames(
    demo,
    fps: float,
    start: float,
    total: int,
    jobs: int | None,
    scheduler: str | None,
    chunk_frames: int = chunks.CHUNK_FRAMES,
) -> Generator[tuple[np.ndarray, np.ndarray], None, None]:
    """Frames ``0 .. total - 1`` of a render from ``start`` at ``fps`` as (pixels, palette),
    drawn by the cluster; at most :func:`chunks.window` chunks are in flight or waiting."""
    archive = ship.demo_archive(demo)
    key = ship.digest(archive)
    size = (demo.width, demo.height)  # the script's, or the one the render asked for
    with cluster.connect(jobs, scheduler) as client:
        shipped = client.scatter(archive, broadcast=True, hash=False)
        todo = iter(chunks.chunk_ranges(total, chunk_frames))
        pending: deque = deque()

        def submit_next() -> None:
            for first, count in todo:
                pending.append(
                    client.submit(
                        render_chunk, shipped, key, size, fps, start, first, count, retries=RETRIES, pure=False
                    )
                )
                return

        try:
            for _ in range(chunks.window(cluster.worker_count(client))):
                submit_next()
            while pending:
                chunk = _result(pending.popleft())
                if chunk.errors:
                    folder = str(Path(demo.path).parent)
                    raise InputErrors([InputError(line.replace(DEMO_FOLDER, folder)) for line in chunk.errors])
                submit_next()
                yield from chunk.unpacked()
        finally:
            client.cancel(list(pending))
