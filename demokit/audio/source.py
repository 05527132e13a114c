"""An audio source as a parameter track: a per-frame level shaped once, read at any time.

``{audio: bass, gain: 2, attack: 0.01, release: 0.2, range: [1, 3], keys: [...]}``
becomes an :class:`AudioTrack`. At load time the level of every analysis frame is
computed from the :class:`~demokit.audio.analysis.Analysis`, smoothed by an attack /
release follower, multiplied by ``gain``, clipped to 0..1 and mapped onto ``range``.
Evaluating is then a linear interpolation between two frames, plus the ``keys`` track
(on the clip's beat clock) when there is one: ``value = keys(t) + lerp(range, level)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from demokit.audio.analysis import FRAME_RATE, NAMED_BANDS, Analysis
from demokit.tempo import TempoMap

#: Sources and what they read.
KINDS = ("bass", "mid", "treble", "band", "rms", "onset", "beat")
#: Default release (seconds) of the pulse sources, so a one-frame pulse is seen at any frame rate.
PULSE_RELEASE = 0.15


def raw_level(analysis: Analysis, kind: str, lo: float = 0.0, hi: float = 0.0) -> np.ndarray:
    """The unshaped per-frame level 0..1 of one source."""
    if kind in NAMED_BANDS:
        return analysis.level(*NAMED_BANDS[kind])
    if kind == "band":
        return analysis.level(lo, hi)
    if kind == "rms":
        return analysis.rms()
    if kind == "onset":
        return analysis.pulses(analysis.onsets)
    if kind == "beat":
        return analysis.pulses(analysis.beats)
    raise ValueError(f"audio source {kind!r}: expected one of {', '.join(KINDS)}")


def follow(level: np.ndarray, attack: float, release: float) -> list[float]:
    """An envelope follower: rises with time constant ``attack`` s, falls with ``release`` s
    (0 = at once), one step per analysis frame."""
    up = 1.0 - math.exp(-1.0 / (attack * FRAME_RATE)) if attack > 0 else 1.0
    down = 1.0 - math.exp(-1.0 / (release * FRAME_RATE)) if release > 0 else 1.0
    out, y = [], 0.0
    for x in level.tolist():
        y += (x - y) * (up if x > y else down)
        out.append(y)
    return out


class AudioTrack:
    """A scalar or vec3 parameter driven by the music (see the module docstring).

    Called with beats since the clip started, like a keyframe track; the demo's tempo
    map and the clip's start beat turn those into music time. No closures, so a demo's
    clips can be pickled (to worker processes).
    """

    def __init__(
        self,
        level: Sequence[float],
        low: float | tuple[float, ...],
        high: float | tuple[float, ...],
        tempo: TempoMap,
        start_beat: float,
        keys: Callable[[float], Any] | None = None,
    ) -> None:
        self._level = list(level)
        self._last = len(self._level) - 1
        self._scalar = not isinstance(low, tuple)
        self._low = (low,) if isinstance(low, (int, float)) else tuple(low)
        self._high = (high,) if isinstance(high, (int, float)) else tuple(high)
        self._tempo, self._start_beat = tempo, start_beat
        self._keys = keys

    def level(self, t: float) -> float:
        """The shaped level 0..1 at music time ``t`` seconds, between frames linearly."""
        p = min(max(t * FRAME_RATE, 0.0), float(self._last))
        i = min(int(p), self._last - 1) if self._last > 0 else 0
        f = p - i
        a = self._level[i]
        return a + (self._level[i + 1] - a) * f if f > 0 else a

    def __call__(self, beats: float) -> float | tuple[float, ...]:
        x = self.level(self._tempo.seconds(self._start_beat + beats))
        values = [a + (b - a) * x for a, b in zip(self._low, self._high, strict=True)]
        if self._keys is not None:
            keyed = self._keys(beats)
            values = [v + k for v, k in zip(values, (keyed,) if self._scalar else keyed, strict=True)]
        return values[0] if self._scalar else tuple(values)


def shaped(level: np.ndarray, gain: float, attack: float, release: float) -> list[float]:
    """``level`` smoothed, times ``gain``, clipped to 0..1: what an AudioTrack reads."""
    return [min(max(gain * y, 0.0), 1.0) for y in follow(level, attack, release)]
