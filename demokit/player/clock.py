"""Clocks that tell the player what demo time it is: the music's, the wall's, or a fixed step.

The music is the truth when there is music: the picture must follow what is heard.
``pygame.mixer.music.get_pos()`` counts milliseconds since ``play()``; it ignores
``set_pos()`` and the start position, and it moves in steps of one audio buffer, so the
clock is *start position + get_pos*, smoothed against ``time.monotonic``: small errors are
slewed away a little every reading (no visible jumps), big ones (a stall) taken at once.
With no audio device or an unplayable file the demo plays silent on a wall clock, with a
warning. :class:`FixedClock` steps exactly ``1/fps`` per frame for rendering and tests.

Seeking tracker music: the SDL_mixer in pygame-ce 2.5 (libxmp) seeks MOD/XM in seconds,
like OGG and WAV (measured: ``play(start=8)`` of a MOD whose second pattern starts at
7.68 s sounds that pattern). SDL_mixer before 2.6 took a pattern-order index instead; there
the clock snaps a seek to the start of the pattern (64 rows of the demo's tempo map).
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Protocol

#: Music errors above this many seconds are jumps (a stall, a late start): taken at once.
SNAP_SECONDS = 0.1
#: Share of a small music error corrected per reading (slew: smooth, converges in ~30 frames).
SLEW = 0.1
#: Tracker formats: their seek unit depends on the SDL_mixer build.
TRACKER_SUFFIXES = (".mod", ".xm", ".s3m", ".it")
#: Rows of one tracker pattern (the seek unit of SDL_mixer before 2.6).
PATTERN_ROWS = 64


class Clock(Protocol):
    """What the player needs from a clock."""

    paused: bool

    def time(self) -> float: ...
    def seek(self, t: float) -> float: ...
    def pause(self) -> None: ...
    def resume(self) -> None: ...
    def close(self) -> None: ...


class FixedClock:
    """Exactly ``1/fps`` seconds per :meth:`tick`: frame k of a run is ``origin + k / fps``.

    Multiplying (not adding up) keeps frame times free of accumulated rounding, so two
    renders, or a render and a headless player, ask for bit-identical times.
    """

    def __init__(self, fps: float = 60.0, start: float = 0.0) -> None:
        if not (fps > 0 and math.isfinite(fps)):
            raise ValueError(f"fps {fps!r}: expected a positive number")
        self.fps = float(fps)
        self.paused = False
        self._origin, self._frame = float(start), 0

    def time(self) -> float:
        return self._origin + self._frame / self.fps

    def tick(self) -> None:
        """Advance one frame (nothing while paused)."""
        if not self.paused:
            self._frame += 1

    def seek(self, t: float) -> float:
        self._origin, self._frame = float(t), 0
        return self._origin

    def pause(self) -> None:
        self.paused = True

    def resume(self) -> None:
        self.paused = False

    def close(self) -> None:
        """Nothing to release."""


class WallClock:
    """Seconds of ``now()`` (monotonic) since start, stopping while paused."""

    def __init__(self, start: float = 0.0, now: Callable[[], float] = time.monotonic) -> None:
        self._now = now
        self.paused = False
        self._held, self._since = float(start), now()

    def time(self) -> float:
        return self._held if self.paused else self._held + (self._now() - self._since)

    def seek(self, t: float) -> float:
        self._held, self._since = float(t), self._now()
        return self._held

    def pause(self) -> None:
        if not self.paused:
            self._held, self.paused = self.time(), True

    def resume(self) -> None:
        if self.paused:
            self._since, self.paused = self._now(), False

    def close(self) -> None:
        """Nothing to release."""


class MusicSource(Protocol):
    """A playing piece of music (pygame's mixer, or a fake in tests)."""

    def play(self, start: float) -> float:
        """Play from ``start`` seconds; returns where playback really starts."""

    def position(self) -> float | None:
        """Seconds played since the last :meth:`play`; None once the music has ended."""

    def pause(self) -> None: ...
    def unpause(self) -> None: ...
    def stop(self) -> None: ...


class MusicClock:
    """Demo time from the music: start + playback position, drift-corrected and monotonic."""

    def __init__(self, source: MusicSource, start: float = 0.0, now: Callable[[], float] = time.monotonic) -> None:
        self._source, self._now = source, now
        self.paused = False
        self._offset = source.play(float(start))
        self._base, self._since, self._last = self._offset, now(), self._offset

    def time(self) -> float:
        if self.paused:
            return self._base
        now = self._now()
        t = self._base + (now - self._since)
        pos = self._source.position()
        if pos is not None:
            error = self._offset + pos - t
            t += error if abs(error) > SNAP_SECONDS else error * SLEW
        t = max(t, self._last)
        self._base, self._since, self._last = t, now, t
        return t

    def seek(self, t: float) -> float:
        self._offset = self._source.play(float(t))
        if self.paused:
            self._source.pause()
        self._base, self._since, self._last = self._offset, self._now(), self._offset
        return self._offset

    def pause(self) -> None:
        if not self.paused:
            self._base = self.time()
            self._source.pause()
            self.paused = True

    def resume(self) -> None:
        """Continue; the position→time mapping is re-anchored (the mixer may count paused time)."""
        if self.paused:
            self._source.unpause()
            pos = self._source.position()
            if pos is not None:
                self._offset = self._base - pos
            self._since, self._last, self.paused = self._now(), self._base, False

    def close(self) -> None:
        self._source.stop()


class PygameMusic:
    """``pygame.mixer.music`` as a :class:`MusicSource`.

    ``pattern_at`` (only for tracker music on an SDL_mixer that seeks by pattern) maps a
    time to (pattern index, that pattern's start time).
    """

    def __init__(self, path: Path, pattern_at: Callable[[float], tuple[int, float]] | None = None) -> None:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        self._music = pygame.mixer.music
        self._music.load(str(path))
        self._pattern_at = pattern_at

    def play(self, start: float) -> float:
        if self._pattern_at is not None:
            index, start = self._pattern_at(start)
            self._music.play(start=index)
        else:
            self._music.play(start=max(start, 0.0))
        return start

    def position(self) -> float | None:
        ms = self._music.get_pos()
        return None if ms < 0 else ms / 1000.0

    def pause(self) -> None:
        self._music.pause()

    def unpause(self) -> None:
        self._music.unpause()

    def stop(self) -> None:
        import pygame

        self._music.stop()
        pygame.mixer.quit()


def pattern_seeker(tempo) -> Callable[[float], tuple[int, float]]:
    """Time → (pattern index, pattern start) on the demo's tempo map (64 rows a pattern)."""

    def at(t: float) -> tuple[int, float]:
        index = max(0, math.floor(tempo.rows(t) / PATTERN_ROWS))
        return index, tempo.seconds_at_row(index * PATTERN_ROWS)

    return at


def _warn(message: str) -> None:
    print(f"demokit: warning: {message}", file=sys.stderr)


def open_clock(music: Path | None, start: float = 0.0, tempo=None, warn: Callable[[str], None] = _warn) -> Clock:
    """A :class:`MusicClock` playing ``music`` from ``start``; a :class:`WallClock` without.

    No audio device or an unplayable file is not fatal: ``warn`` says so, the demo plays silent.
    """
    if music is None:
        return WallClock(start)
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    try:
        pygame.mixer.init(44100, -16, 2, 1024)
    except pygame.error as e:
        warn(f"no audio device ({e}); playing silent")
        return WallClock(start)
    pattern_at = None
    if (
        Path(music).suffix.lower() in TRACKER_SUFFIXES
        and pygame.mixer.get_sdl_mixer_version() < (2, 6, 0)
        and tempo is not None
    ):
        pattern_at = pattern_seeker(tempo)
    try:
        return MusicClock(PygameMusic(Path(music), pattern_at), start)
    except pygame.error as e:
        pygame.mixer.quit()
        warn(f"cannot play {music} ({e}); playing silent")
        return WallClock(start)
