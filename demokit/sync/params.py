"""Rocket tracks as demokit parameters: names, rows, and the fallback to the script.

Every animatable parameter of a clip has a track named ``<clip>:<param>`` (vec3:
``<clip>:<param>.x``, ``.y``, ``.z``). Rocket keys sit on the script's musical rows,
counted from the start of the demo: row = beats × ``tempo.rows_per_beat`` (so rows follow
tempo changes). A clip's tracks take the clip's local beats, so a :class:`RocketParam`
turns them back into rows before it evaluates a :class:`RowTrack`: GNU Rocket's
``sync_get_val`` operation for operation (float32 key values, their difference taken in
float32 as C does, the rest in double), so values are bit-identical to the C library's.
A component with no keys keeps the script's own value (a constant or a YAML track).
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from demokit.timeline import Clip

STEP, LINEAR, SMOOTH, RAMP = range(4)

COMPONENTS = ("x", "y", "z")


def param_tracks(clip: Clip) -> Iterator[tuple[str, str, int | None]]:
    """(track name, parameter, component index or None) for each animatable parameter."""
    for name, spec in clip.specs.items():
        if spec.type == "vec3":
            for i, c in enumerate(COMPONENTS):
                yield f"{clip.name}:{name}.{c}", name, i
        elif spec.animatable:
            yield f"{clip.name}:{name}", name, None


def track_names(clips: Iterable[Clip], extra: Iterable[str] = ()) -> list[str]:
    """Every parameter's track name in clip order, then the script's extra tracks."""
    names = [name for clip in clips for name, _, _ in param_tracks(clip)]
    return list(dict.fromkeys(names + list(extra)))


class RowTrack:
    """Rocket keys (row, value, type) on rows, evaluated as GNU Rocket's C library does.

    Before the first key the first value, after the last the last value; otherwise the
    earlier key's type: step holds, linear/smooth/ramp blend with ``t``, ``t²(3 − 2t)``, ``t²``.
    """

    def __init__(self, keys: Iterable[tuple[int, float, int]]) -> None:
        ordered = sorted(keys)
        if not ordered:
            raise ValueError("a Rocket track needs at least one key")
        self.keys = tuple((int(r), float(np.float32(v)), int(k)) for r, v, k in ordered)
        self._rows = [r for r, _, _ in self.keys]
        values = [v for _, v, _ in self.keys]
        self._deltas = [float(np.float32(b - a)) for a, b in zip(values, values[1:], strict=False)]

    def __call__(self, row: float) -> float:
        i = bisect_right(self._rows, row) - 1
        if i < 0:
            return self.keys[0][1]
        if i >= len(self._deltas):
            return self.keys[-1][1]
        r0, v0, kind = self.keys[i]
        if kind == STEP:
            return v0
        t = (row - r0) / (self._rows[i + 1] - r0)
        if kind == SMOOTH:
            t = t * t * (3 - 2 * t)
        elif kind == RAMP:
            t = t * t
        return v0 + self._deltas[i] * t


def rocket_track(keys: Iterable[tuple[int, float, int]]) -> RowTrack | None:
    """A track over rows from Rocket keys (row, value, type); None without keys."""
    keys = list(keys)
    return RowTrack(keys) if keys else None


class Slot:
    """One Rocket track's current keys as a callable of rows (None: no keys, use the script's)."""

    def __init__(self, track: RowTrack | None = None) -> None:
        self.track = track


@dataclass
class RocketParam:
    """A parameter whose value comes from Rocket tracks (one per component), on rows.

    ``fallback`` is the script's own value (constant or track of local beats), used for
    components whose slot has no keys. ``from_sync_file`` marks keys read from the
    script's ``sync:`` file: the editor's keys replace them in a live session.
    """

    slots: tuple[Slot, ...]
    fallback: Any
    start_beat: float
    rows_per_beat: int
    from_sync_file: bool = False

    def __call__(self, local: float) -> Any:
        row = (local + self.start_beat) * self.rows_per_beat
        if len(self.slots) == 1:
            track = self.slots[0].track
            if track is not None:
                return track(row)
            return self.fallback(local) if callable(self.fallback) else self.fallback
        base = None
        out = []
        for i, slot in enumerate(self.slots):
            if slot.track is not None:
                out.append(slot.track(row))
                continue
            if base is None:
                base = self.fallback(local) if callable(self.fallback) else self.fallback
            out.append(float(base[i]))
        return tuple(out)


def bind(clip: Clip, slots: dict[str, Slot], rows_per_beat: int, sync_file: bool = False) -> Clip:
    """The clip with every parameter that has a slot in ``slots`` read from Rocket first.

    ``sync_file``: the slots hold the ``sync:`` file's keys. Otherwise they are the
    editor's, and replace the sync file's keys (never stack on them)."""
    params = dict(clip.params)
    grouped: dict[str, list[Slot | None]] = {}
    for track, name, component in param_tracks(clip):
        parts = grouped.setdefault(name, [None] * (1 if component is None else 3))
        parts[component or 0] = slots.get(track)
    changed = False
    for name, parts in grouped.items():
        if all(s is None for s in parts):
            continue
        value = params[name]
        if isinstance(value, RocketParam) and value.from_sync_file and not sync_file:
            value = value.fallback
        filled = tuple(s if s is not None else Slot() for s in parts)
        params[name] = RocketParam(filled, value, clip.start_beat, rows_per_beat, sync_file)
        changed = True
    return replace(clip, params=params) if changed else clip
