"""A Dask client: on the cluster at a scheduler address, or on a local cluster of N processes."""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager

from demokit.errors import UsageError


@contextmanager
def connect(jobs: int | None, scheduler: str | None) -> Iterator:
    """A ``distributed.Client``; a local cluster (``jobs`` single-threaded worker processes,
    quiet logs, its web server on a free port, never a fixed one another cluster holds)
    is started for the block and shut down after it. Its workers draw with the cores
    shared out between them (more threads than cores only wait for each other)."""
    from distributed import Client, LocalCluster

    from demokit.raster import threads

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as e:
            raise UsageError(f"--scheduler {scheduler}: cannot connect ({e})") from None
        with client:
            yield client
        return
    cluster = LocalCluster(
        n_workers=jobs or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
        env={threads.ENV: str(threads.per_process(jobs or 1))},
    )
    with cluster, Client(cluster) as client:
        yield client


def worker_count(client) -> int:
    """Workers the cluster has now (at least one, so a window is never empty)."""
    return max(1, len(client.scheduler_info().get("workers", {})))
