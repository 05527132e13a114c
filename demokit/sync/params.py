"""Rocket tracks as demokit parameters: names, rows, and the fallback to the script.

Every animatable parameter of a clip has a track named ``<clip>:<param>`` (vec3:
``<clip>:<param>.x``, ``.y``, ``.z``). Rocket keys sit on the script's musical rows,
counted from the start of the demo: row = beats × ``tempo.rows_per_beat`` (so rows follow
tempo changes). A clip's tracks take the clip's local beats, so a :class:`RocketParam`
turns them back into rows before it evaluates its Rocket track with Rocket's own
interpolation (:class:`demokit.tracks.Track`, whose step/linear/smooth/ramp are Rocket's).
A component with no keys keeps the script's own value (a constant or a YAML track).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from typing import Any

from demokit.sync.protocol import KEY_TYPES
from demokit.timeline import Clip
from demokit.tracks import Key, Track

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


def rocket_track(keys: Iterable[tuple[int, float, int]]) -> Track | None:
    """A track over rows from Rocket keys (row, value, type); None without keys."""
    ks = [Key(float(row), float(value), KEY_TYPES[kind]) for row, value, kind in sorted(keys)]
    return Track(ks) if ks else None


class Slot:
    """One Rocket track's current keys as a callable of rows (None: no keys, use the script's)."""

    def __init__(self, track: Track | None = None) -> None:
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
