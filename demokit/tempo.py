"""The tempo map: musical time (beats, rows, bars) against seconds, both ways.

Beat 0 sits at ``offset`` seconds (the music's lead-in); from there the tempo is ``bpm``
until the first change, then each change sets a new bpm from its beat on. Between changes
time is linear, so every conversion is one bisect plus one multiply. Rows follow GNU
Rocket: ``rows_per_beat`` rows per beat (a track row is a fraction of a beat). Bars count
from 0, so ``bar_beat`` and the ``bar:beat`` notation of a script agree: ``4:2`` is
``4 * beats_per_bar + 2`` beats.

Times in a script are written as seconds (``12.5``, ``12.5s``), beats (``16b``), bars and
beats (``4:2``) or rows (``128r``); :func:`parse_time` reads that notation and
:meth:`TempoMap.at` / :meth:`TempoMap.after` turn it into seconds.
"""

from __future__ import annotations

import math
import re
from bisect import bisect_right
from dataclasses import dataclass

_NUMBER = r"\d+(?:\.\d*)?|\.\d+"
_TIME = re.compile(rf"^(?P<num>{_NUMBER})\s*(?P<unit>s|b|r)?$")
_BARS = re.compile(rf"^(?P<bar>\d+):(?P<beat>{_NUMBER})$")


@dataclass(frozen=True)
class TimeSpec:
    """A time as written: an amount in one unit (``s`` seconds, ``b`` beats, ``r`` rows,
    ``bar`` for bars:beats, where ``amount`` is the bar and ``beat`` the beat in it)."""

    unit: str
    amount: float
    beat: float = 0.0

    def __str__(self) -> str:
        if self.unit == "bar":
            return f"{int(self.amount)}:{self.beat:g}"
        return f"{self.amount:g}{self.unit}"


def parse_time(text: str | float | int) -> TimeSpec:
    """Read ``12.5``, ``12.5s``, ``16b``, ``4:2`` or ``128r``; ValueError otherwise.

    Times are never negative: a demo starts at 0.
    """
    if isinstance(text, bool):
        raise ValueError(
            f"time {text!r}: expected seconds (12.5 or 12.5s), beats (16b), bars:beats (4:2) or rows (128r)"
        )
    if isinstance(text, (int, float)):
        if not math.isfinite(text) or text < 0:
            raise ValueError(f"time {text!r}: expected a finite time of at least 0")
        return TimeSpec("s", float(text))
    s = str(text).strip()
    m = _TIME.match(s)
    if m:
        return TimeSpec(m["unit"] or "s", float(m["num"]))
    m = _BARS.match(s)
    if m:
        return TimeSpec("bar", float(int(m["bar"])), float(m["beat"]))
    raise ValueError(f"time {s!r}: expected seconds (12.5 or 12.5s), beats (16b), bars:beats (4:2) or rows (128r)")


class TempoMap:
    """Seconds ⇄ beats ⇄ rows ⇄ bar:beat, with tempo changes.

    ``changes`` are (beat, bpm) pairs at strictly increasing beats above 0. Before beat 0
    (t < offset) the first tempo extends backwards, so beats are negative there.
    """

    def __init__(
        self,
        bpm: float = 120.0,
        rows_per_beat: int = 4,
        beats_per_bar: int = 4,
        offset: float = 0.0,
        changes: list[tuple[float, float]] | tuple = (),
    ) -> None:
        if not (bpm > 0 and math.isfinite(bpm)):
            raise ValueError(f"bpm {bpm!r}: expected a positive number")
        if rows_per_beat < 1 or beats_per_bar < 1:
            raise ValueError("rows_per_beat and beats_per_bar must be at least 1")
        self.bpm = float(bpm)
        self.rows_per_beat = int(rows_per_beat)
        self.beats_per_bar = int(beats_per_bar)
        self.offset = float(offset)
        # Segment i starts at _beat0[i] (beats) = _sec0[i] (seconds) with tempo _bpm[i].
        self._beat0 = [0.0]
        self._sec0 = [self.offset]
        self._bpm = [self.bpm]
        for beat, new_bpm in changes:
            self._add_change(float(beat), float(new_bpm))

    def _add_change(self, beat: float, bpm: float) -> None:
        if not (bpm > 0 and math.isfinite(bpm)):
            raise ValueError(f"bpm {bpm!r}: expected a positive number")
        if not beat > self._beat0[-1]:
            raise ValueError(
                f"a tempo change at beat {beat:g} must come after the one before it (beat {self._beat0[-1]:g})"
            )
        self._sec0.append(self.seconds(beat))
        self._beat0.append(beat)
        self._bpm.append(bpm)

    @property
    def changes(self) -> list[tuple[float, float]]:
        """The tempo changes as (beat, bpm) pairs."""
        return list(zip(self._beat0[1:], self._bpm[1:], strict=True))

    def beats(self, t: float) -> float:
        """Demo time in seconds → beats since beat 0."""
        i = max(bisect_right(self._sec0, t) - 1, 0)
        return self._beat0[i] + (t - self._sec0[i]) * self._bpm[i] / 60.0

    def seconds(self, beats: float) -> float:
        """Beats since beat 0 → demo time in seconds."""
        i = max(bisect_right(self._beat0, beats) - 1, 0)
        return self._sec0[i] + (beats - self._beat0[i]) * 60.0 / self._bpm[i]

    def rows(self, t: float) -> float:
        """Seconds → GNU Rocket rows (``rows_per_beat`` per beat)."""
        return self.beats(t) * self.rows_per_beat

    def seconds_at_row(self, row: float) -> float:
        """GNU Rocket row → seconds."""
        return self.seconds(row / self.rows_per_beat)

    def bar_beat(self, t: float) -> tuple[int, float]:
        """Seconds → (bar, beat within the bar), both counted from 0."""
        b = self.beats(t)
        bar = math.floor(b / self.beats_per_bar)
        return bar, b - bar * self.beats_per_bar

    def bpm_at(self, t: float) -> float:
        """The tempo in force at time ``t``."""
        return self._bpm[max(bisect_right(self._sec0, t) - 1, 0)]

    def spec_beats(self, spec: TimeSpec) -> float:
        """A musical amount (beats, rows, bars:beats) in beats; ValueError for seconds."""
        if spec.unit == "b":
            return spec.amount
        if spec.unit == "r":
            return spec.amount / self.rows_per_beat
        if spec.unit == "bar":
            if spec.beat >= self.beats_per_bar:
                raise ValueError(f"bars:beats {spec}: the beat must be below beats_per_bar ({self.beats_per_bar})")
            return spec.amount * self.beats_per_bar + spec.beat
        raise ValueError(f"time {spec} is in seconds, not beats")

    def at(self, spec: TimeSpec) -> float:
        """An absolute time as written → seconds (beats count from beat 0 at ``offset``)."""
        return spec.amount if spec.unit == "s" else self.seconds(self.spec_beats(spec))

    def after(self, start: float, spec: TimeSpec) -> float:
        """The time ``spec`` after ``start`` seconds (a length: ``16b`` is 16 beats later)."""
        if spec.unit == "s":
            return start + spec.amount
        return self.seconds(self.beats(start) + self.spec_beats(spec))

    def add_change_at(self, spec: TimeSpec, bpm: float) -> None:
        """Append a tempo change at a written time (seconds are read with the map so far)."""
        self._add_change(self.beats(spec.amount) if spec.unit == "s" else self.spec_beats(spec), bpm)
