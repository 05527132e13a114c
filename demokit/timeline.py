"""The timeline: clips on layers, their parameters at a time, and palette events.

Everything here is a pure function of time: which clips are active at ``t`` (looked up in
precomputed intervals, one bisect), what their parameters are (constants or keyframe
tracks on the beat clock, so tracks follow tempo changes), and how palette events turn
the base palette into the palette of that frame.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from demokit import palette as pal
from demokit.effect import Param

Where = tuple[str, int, int]


@dataclass
class Clip:
    """One effect instance on the timeline, active for ``start <= t < end`` (seconds).

    ``params`` holds constants and tracks (callables of beats since the clip started);
    ``specs`` the effect's declarations, used to round ints and keep cubic overshoot inside
    the declared range. ``where`` is the clip's position in the script, for errors.
    """

    name: str
    effect: str
    start: float
    end: float
    layer: int = 0
    palette_range: tuple[int, int] = (0, 255)
    params: dict[str, Any] = field(default_factory=dict)
    specs: dict[str, Param] = field(default_factory=dict)
    start_beat: float = 0.0
    where: Where | None = None

    def __post_init__(self) -> None:
        self._constants = {k: v for k, v in self.params.items() if not callable(v)}
        self._animated = [(k, v, _fitter(self.specs.get(k))) for k, v in self.params.items() if callable(v)]

    @property
    def duration(self) -> float:
        return self.end - self.start

    def values(self, beat: float) -> dict[str, Any]:
        """Every parameter at demo time ``beat`` (in beats)."""
        out = dict(self._constants)
        local = beat - self.start_beat
        for name, track, fit in self._animated:
            out[name] = track(local) if fit is None else fit(track(local))
        return out


def _fitter(spec: Param | None) -> Callable[[Any], Any] | None:
    """How to keep an evaluated track value inside its declaration (range, int rounding);
    None when nothing needs doing, so unconstrained floats cost nothing."""
    if spec is None or (spec.type == "float" and spec.min is None and spec.max is None):
        return None
    lo = -math.inf if spec.min is None else spec.min
    hi = math.inf if spec.max is None else spec.max
    if spec.type == "vec3":
        return lambda v: tuple(min(max(c, lo), hi) for c in v)
    if spec.type == "int":
        return lambda v: int(math.floor(min(max(v, lo), hi) + 0.5))
    return lambda v: min(max(v, lo), hi)


@dataclass
class PaletteEvent:
    """A palette operation between ``start`` and ``end`` seconds over indices ``lo..hi``.

    ``fade``: move towards ``colour`` from ``amount_from`` to ``amount_to`` (0..1) and hold
    the final amount afterwards; ``flash``: jump to ``colour`` and decay to nothing by the
    end; ``cycle``: rotate the range ``speed`` entries per beat while active.
    """

    kind: str
    start: float
    end: float
    lo: int = 0
    hi: int = 255
    colour: tuple[int, int, int] = (0, 0, 0)
    amount_from: float = 0.0
    amount_to: float = 1.0
    speed: float = 1.0
    start_beat: float = 0.0

    def apply(self, palette: np.ndarray, t: float, beat: float) -> np.ndarray:
        """The palette with this event applied at time ``t`` (a copy if anything changed)."""
        if t < self.start:
            return palette
        length = self.end - self.start
        p = min((t - self.start) / length, 1.0) if length > 0 else 1.0
        if self.kind == "fade":
            amount = self.amount_from + (self.amount_to - self.amount_from) * p
            return pal.fade(palette, self.colour, amount, self.lo, self.hi) if amount > 0 else palette
        if t >= self.end:
            return palette
        if self.kind == "flash":
            return pal.flash(palette, 1.0 - p, self.colour, self.lo, self.hi)
        steps = math.floor(self.speed * (beat - self.start_beat))
        return pal.rotate(palette, self.lo, self.hi, steps)


class Timeline:
    """Clips indexed by time: ``active(t)`` is one bisect into precomputed intervals."""

    def __init__(self, clips: list[Clip]) -> None:
        self.clips = list(clips)
        order = sorted(range(len(self.clips)), key=lambda i: (self.clips[i].layer, i))
        self._bounds = sorted({c.start for c in self.clips} | {c.end for c in self.clips})
        self._active = [
            [self.clips[i] for i in order if self.clips[i].start <= b < self.clips[i].end] for b in self._bounds
        ]

    def active(self, t: float) -> list[Clip]:
        """The clips active at ``t``, lowest layer first (script order within a layer)."""
        i = bisect_right(self._bounds, t) - 1
        return self._active[i] if i >= 0 else []

    def evaluate(self, t: float, beat: float) -> list[tuple[Clip, dict[str, Any]]]:
        """Active clips with their parameters evaluated at ``t`` (``beat`` = tempo.beats(t))."""
        return [(c, c.values(beat)) for c in self.active(t)]
