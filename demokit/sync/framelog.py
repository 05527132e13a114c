"""A test hook: one line per presented frame, so a test in another process sees the screen.

With ``DEMOKIT_FRAME_LOG=PATH`` set, ``demokit play`` appends ``MONOTONIC T HASH`` after
each frame it presents: the system-wide monotonic clock (comparable across processes, for
latency), the demo time shown (``repr``, exact) and a hash of the framebuffer's pixels and
palette, the same as :func:`frame_hash` of a rendered PNG.
"""

from __future__ import annotations

import hashlib
import os
import time
from typing import IO

import numpy as np

ENV = "DEMOKIT_FRAME_LOG"


def frame_hash(pixels: np.ndarray, palette: np.ndarray) -> str:
    """A short hash of an 8-bit frame: its indices (row-major) and its 256 RGB colours."""
    h = hashlib.blake2b(digest_size=8)
    h.update(np.ascontiguousarray(pixels, dtype=np.uint8).tobytes())
    h.update(np.ascontiguousarray(palette, dtype=np.uint8).tobytes())
    return h.hexdigest()


class FrameLog:
    """Appends one line per presented frame to a file (or does nothing without one)."""

    def __init__(self, stream: IO[str] | None) -> None:
        self.stream = stream

    @classmethod
    def from_environment(cls) -> FrameLog:
        path = os.environ.get(ENV)
        return cls(open(path, "a", encoding="utf-8", buffering=1) if path else None)  # noqa: SIM115 - open for the player's lifetime

    def presented(self, player) -> None:
        if self.stream is not None:
            fb = player.fb
            self.stream.write(f"{time.monotonic()!r} {player.t!r} {frame_hash(fb.pixels, fb.palette)}\n")

    def close(self) -> None:
        if self.stream is not None:
            self.stream.close()
