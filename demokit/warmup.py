"""Kernel preparation before a demo's clock starts, shown only when something compiles.

On the first run after an install numba compiles each kernel the first time it is called
(seconds each); later runs load them from the cache. Drawing the kernels' callers once
before the music starts moves that wait out of the show. :func:`prepare` runs the steps
(one per clip: its effect's :meth:`~demokit.effect.Effect.prepare`) and calls ``show``
only once numba really compiles, so a cached run shows nothing. :class:`TerminalProgress`
is the terminal's view of it; :func:`progress_picture` the window's.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import IO

import numpy as np

from demokit import jit

LABEL = "first run only: compiling kernels"

#: ``show(done, total, what)``: ``done`` of ``total`` steps finished, ``what`` is being prepared.
Show = Callable[[int, int, str], None]


@dataclass(frozen=True)
class Step:
    """One thing to prepare: a label for the progress bar and the call that reaches its kernels."""

    label: str
    run: Callable[[], None]


@dataclass(frozen=True)
class Prepared:
    """What preparation did: kernels numba compiled (0 on a cached run) and the seconds it took."""

    compiled: int
    seconds: float


def prepare(steps: Sequence[Step], show: Show) -> Prepared:
    """Run every step; from the first real compile on, report progress through ``show``."""
    t0 = time.monotonic()
    current = 0

    def compiling(kernel: str) -> None:
        show(current, len(steps), f"{steps[current].label}: {kernel}")

    with jit.watch_compiles(compiling) as watch:
        for current, step in enumerate(steps):
            step.run()
            if watch.count:
                show(current + 1, len(steps), step.label)
    return Prepared(watch.count, time.monotonic() - t0)


class TerminalProgress:
    """``first run only: compiling kernels  40% |####      | 8/20 scene3d 'hall'`` on a terminal.

    On a pipe or a log file it writes one line when compiling starts instead of redrawing a
    bar; :meth:`finish` says how many kernels were compiled. Nothing at all when nothing compiled.
    """

    def __init__(
        self, stream: IO[str] = sys.stderr, prefix: str = "demokit", width: int = 24, unit: str = "clip"
    ) -> None:
        self.stream, self.prefix, self.width, self.unit = stream, prefix, width, unit
        self.tty = stream.isatty()
        self.started = False
        self._last = ""

    def __call__(self, done: int, total: int, what: str) -> None:
        if not self.started:
            self.started = True
            if not self.tty:
                steps = f"{total} {self.unit}{'' if total == 1 else 's'}"
                self._write(f"{self.prefix}: {LABEL} for {steps} (cached for the next run)\n")
        if self.tty:
            frac = done / total if total else 1.0
            line = f"{self.prefix}: {LABEL} {frac:4.0%} |{'#' * int(frac * self.width):<{self.width}}| {done}/{total} {what}"
            self._write("\r" + line[:119].ljust(len(self._last)))
            self._last = line[:119]

    def finish(self, prepared: Prepared) -> None:
        if self.started:
            end = "\n" if self.tty else ""
            self._write(f"{end}{self.prefix}: compiled {prepared.compiled} kernels in {prepared.seconds:.1f} s\n")

    def _write(self, text: str) -> None:
        self.stream.write(text)
        self.stream.flush()


def on_terminal(steps: Sequence[Step], stream: IO[str] | None, prefix: str, unit: str = "clip") -> Prepared:
    """Prepare ``steps`` with :class:`TerminalProgress` on ``stream`` (None: silently)."""
    if stream is None:
        return prepare(steps, lambda done, total, what: None)
    terminal = TerminalProgress(stream, prefix, unit=unit)
    prepared = prepare(steps, terminal)
    terminal.finish(prepared)
    return prepared


def progress_picture(width: int, height: int, done: int, total: int) -> tuple[np.ndarray, np.ndarray]:
    """An 8-bit frame with a progress bar across its middle: (pixels, 256×3 palette)."""
    pixels = np.zeros((height, width), dtype=np.uint8)
    palette = np.zeros((256, 3), dtype=np.uint8)
    palette[1], palette[2] = (90, 90, 110), (230, 230, 255)
    x0, x1 = width // 8, width - width // 8
    y0, y1 = height // 2 - max(height // 40, 2), height // 2 + max(height // 40, 2)
    pixels[y0 : y1 + 1, x0 : x1 + 1] = 1
    filled = x0 + 1 + round((x1 - x0 - 1) * (done / total if total else 1.0))
    pixels[y0 + 1 : y1, x0 + 1 : filled] = 2
    return pixels, palette
