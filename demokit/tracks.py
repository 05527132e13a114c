"""Keyframe tracks: a value over time from keys, GNU Rocket's four modes plus cubic.

A key's mode decides the segment that starts at it (as in GNU Rocket):

- ``step``: hold the key's value until the next key;
- ``linear``: lerp; ``smooth``: lerp with ``t²(3 − 2t)``; ``ramp``: lerp with ``t²``;
  the formulas and the order of operations are Rocket's, so values are identical;
- ``cubic``: a cubic Hermite segment with Kochanek–Bartels (TCB) tangents from
  :mod:`demokit.spline` (3D Studio's: adjusted for uneven key spacing, natural ends,
  optional ease to/from); tension = continuity = bias = 0 is Catmull-Rom.

Outside the keys a track clamps (first/last value, Rocket's rule), loops, or ping-pongs
over the keyed span. Segments are precomputed, so evaluating is a bisect and a few
multiplies. Times are plain floats on whatever axis the caller chooses (the timeline uses
beats since the clip started; Rocket uses rows).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass, replace
from itertools import pairwise

from demokit import spline

MODES = ("step", "linear", "smooth", "ramp", "cubic")
OUTSIDE = ("clamp", "loop", "pingpong")


@dataclass(frozen=True)
class Key:
    """One key of a script track: where, what value, how to go on to the next key, and its
    shape (used by ``cubic``)."""

    time: float
    value: float | tuple[float, float, float]
    mode: str = "linear"
    shape: spline.Tcb = spline.Tcb()


def _hermite(v0: float, v1: float, m0: float, m1: float) -> tuple[float, float, float, float]:
    """Coefficients (a, b, c, d) of a·s³ + b·s² + c·s + d for a Hermite segment on s∈[0,1]."""
    return (2 * v0 - 2 * v1 + m0 + m1, -3 * v0 + 3 * v1 - 2 * m0 - m1, m0, v0)


class Track:
    """A scalar channel over time. ``track(x)`` evaluates it at ``x``."""

    def __init__(self, keys: Sequence[Key], outside: str = "clamp") -> None:
        if not keys:
            raise ValueError("a track needs at least one key")
        if outside not in OUTSIDE:
            raise ValueError(f"outside mode {outside!r}: expected one of {', '.join(OUTSIDE)}")
        for k in keys:
            if k.mode not in MODES:
                raise ValueError(f"key mode {k.mode!r}: expected one of {', '.join(MODES)}")
        times = [float(k.time) for k in keys]
        if any(later <= earlier for earlier, later in pairwise(times)):
            raise ValueError("key times must increase strictly")
        self.keys = tuple(keys)
        self.outside = outside
        self._times = times
        values = [float(k.value) for k in keys]  # type: ignore[arg-type]  # scalar tracks: VecTrack splits vectors
        self._first, self._last = values[0], values[-1]
        self._start, self._span = times[0], times[-1] - times[0]
        if any(k.mode == "cubic" for k in keys[:-1]):
            t_in, t_out = spline.tcb_tangents(
                times,
                values,
                [k.shape.tension for k in keys],
                [k.shape.continuity for k in keys],
                [k.shape.bias for k in keys],
            )
        self._segments = []
        for i in range(len(keys) - 1):
            k0, k1 = keys[i], keys[i + 1]
            cubic = None
            if k0.mode == "cubic":
                cubic = _hermite(values[i], values[i + 1], float(t_out[i]), float(t_in[i + 1])) + (
                    k0.shape.ease_from,
                    k1.shape.ease_to,
                )
            self._segments.append((k0.mode, times[i], times[i + 1] - times[i], values[i], values[i + 1], cubic))

    def _wrap(self, x: float) -> float:
        """Map ``x`` into the keyed span for loop and ping-pong (clamp needs nothing)."""
        if self._span <= 0 or not math.isfinite(x):
            return x
        u = (x - self._start) % (2 * self._span if self.outside == "pingpong" else self._span)
        if u > self._span:
            u = 2 * self._span - u
        return self._start + u

    def __call__(self, x: float) -> float:
        if self.outside != "clamp":
            x = self._wrap(x)
        i = bisect_right(self._times, x) - 1
        if i < 0:
            return self._first
        if i >= len(self._segments):
            return self._last
        mode, t0, dt, v0, v1, cubic = self._segments[i]
        if mode == "step":
            return v0
        t = (x - t0) / dt
        if mode == "cubic":
            assert cubic is not None  # a cubic segment always has its coefficients
            a, b, c, d, ease_from, ease_to = cubic
            if ease_from or ease_to:
                t = spline.ease(t, ease_from, ease_to)
            return ((a * t + b) * t + c) * t + d
        if mode == "smooth":
            t = t * t * (3 - 2 * t)
        elif mode == "ramp":
            t = t * t
        return v0 + (v1 - v0) * t


class VecTrack:
    """A vec3 channel: keys whose values are (x, y, z); one scalar track per component."""

    def __init__(self, keys: Sequence[Key], outside: str = "clamp") -> None:
        if any(len(k.value) != 3 for k in keys):  # type: ignore[arg-type]  # the script checker gives vec3 keys tuples
            raise ValueError("every key of a vec3 track needs a value [x, y, z]")
        self.keys = tuple(keys)
        self.tracks = tuple(
            Track([replace(k, value=k.value[c]) for k in keys], outside)  # type: ignore[index]  # tuples, checked above
            for c in range(3)
        )

    def __call__(self, x: float) -> tuple[float, float, float]:
        tx, ty, tz = self.tracks
        return tx(x), ty(x), tz(x)
