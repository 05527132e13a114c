"""``demokit convert`` for Rocket: a ``.rocket`` (or ``.track``) to YAML keys, a script to ``.rocket``.

Rocket keys sit on rows counted from the demo's start; a script's keys count from their
clip's start. Given the script as a second input, ``.rocket`` → YAML writes clip-local
times (``12r``) under each clip and parameter, ready to paste; without it the times are
rows from the demo's start (right for clips that start at 0). Vector components
(``.x/.y/.z``) become one vec3 track when their keys share rows and types.

A script → ``.rocket`` writes one track per animatable parameter (empty for constants, so
the editor shows every column). Rocket keys are whole rows with four types, so a key off
the row grid moves to the nearest row, a cubic segment becomes linear keys on every row,
and loop/ping-pong ends become Rocket's clamp; each of these is reported as a note.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from demokit.convert.output import check_output, write_atomic
from demokit.errors import UsageError
from demokit.script import Demo, load_demo
from demokit.sync import files
from demokit.sync.params import COMPONENTS, RocketParam, param_tracks
from demokit.sync.protocol import KEY_TYPES
from demokit.tracks import Track, VecTrack

ROCKET_INPUTS = (".rocket", ".track")


def is_rocket_conversion(inputs: list[Path], tracks: bool) -> bool:
    return tracks or (bool(inputs) and inputs[0].suffix.lower() in ROCKET_INPUTS)


def convert(inputs: list[Path], output: Path, force: bool, tracks: bool) -> list[str]:
    """Run one Rocket conversion; the notes for the user."""
    check_output(output, inputs, force)
    if tracks:
        if len(inputs) != 1 or output.suffix.lower() != ".rocket":
            raise UsageError(
                "--tracks takes one script and writes a .rocket: demokit convert demo.yaml --tracks -o demo.rocket"
            )
        return script_to_rocket(load_demo(inputs[0]), output)
    if len(inputs) > 2 or output.suffix.lower() not in (".yaml", ".yml"):
        raise UsageError("a .rocket converts to YAML keys: demokit convert tracks.rocket [demo.yaml] -o keys.yaml")
    demo = load_demo(inputs[1]) if len(inputs) == 2 else None
    return rocket_to_yaml(files.read_rocket(inputs[0]), demo, output)


def _rows(track) -> list[tuple[int, float, int]]:
    return [(r, v, k) for r, v, k in track.keys]


def rocket_to_yaml(project: files.RocketFile, demo: Demo | None, output: Path) -> list[str]:
    notes: list[str] = []
    starts = {c.name: c.start_beat * demo.tempo.rows_per_beat for c in demo.clips} if demo else {}
    grouped: dict[str, dict[str, Any]] = {}
    by_name = project.by_name()
    for track in project.tracks:
        if not track.keys:
            continue
        clip, _, param = track.name.rpartition(":")
        clip = clip or "default"
        base, dot, component = param.rpartition(".")
        if dot and component in COMPONENTS:
            if component != "x":
                continue
            parts = [by_name.get(f"{track.name[:-2]}.{c}") for c in COMPONENTS]
            if any(
                p is None or [(k.row, k.type) for k in p.keys] != [(k.row, k.type) for k in track.keys] for p in parts
            ):
                notes.append(f"{track.name[:-2]}.x/.y/.z: components with different rows or types; left out")
                continue
            found = [p for p in parts if p is not None]  # all three, checked just above
            keys: list[tuple[int, Any, int]] = [
                (k.row, [found[c].keys[i].value for c in range(3)], k.type) for i, k in enumerate(track.keys)
            ]
            param = base
        else:
            keys = [(k.row, k.value, k.type) for k in track.keys]
        if demo is not None and clip not in starts:
            notes.append(f"track {track.name!r}: the script has no clip {clip!r}; times are rows from the demo's start")
        start = starts.get(clip, 0.0)
        grouped.setdefault(clip, {})[param] = {
            "keys": [[f"{row - start:g}r", _number(value), KEY_TYPES[kind]] for row, value, kind in keys]
        }
    where = "from each clip's start" if demo else "from the demo's start (row = beat × rows_per_beat)"
    header = f"# Keys from {project.path}: times are rows {where}; paste under a clip's params.\n"
    write_atomic(output, header + yaml.safe_dump(grouped, sort_keys=False, default_flow_style=None), "utf-8")
    return notes


def _number(value):
    if isinstance(value, list):
        return [_number(v) for v in value]
    return float(files.format_value(value))


def script_to_rocket(demo: Demo, output: Path) -> list[str]:
    notes: list[str] = []
    rpb = demo.tempo.rows_per_beat
    out: dict[str, list[tuple[int, float, int]]] = {}
    for clip in demo.clips:
        for name, param, component in param_tracks(clip):
            value = clip.params.get(param)
            if isinstance(value, RocketParam):
                slot = value.slots[component or 0].track
                value = slot if slot is not None else value.fallback
                if slot is not None:
                    out[name] = _rows(slot)
                    continue
            if isinstance(value, VecTrack):
                value = value.tracks[component or 0]
            out[name] = _track_keys(value, clip.start_beat, rpb, name, notes) if isinstance(value, Track) else []
    rows = max(1, math.ceil(demo.tempo.rows(demo.duration)))
    files.write_rocket(output, out, rows)
    return notes


def _track_keys(track: Track, start_beat: float, rpb: int, name: str, notes: list[str]) -> list[tuple[int, float, int]]:
    """A YAML track's keys on Rocket's rows (see the module docstring for what changes)."""
    if track.outside != "clamp":
        notes.append(f"{name}: outside {track.outside!r} becomes Rocket's clamp")
    keys: dict[int, tuple[float, int]] = {}
    for i, key in enumerate(track.keys):
        exact = (start_beat + key.time) * rpb
        row = max(0, round(exact))
        if abs(row - exact) > 1e-6:
            notes.append(f"{name}: a key at row {exact:g} moves to row {row}")
        if key.mode != "cubic" or i == len(track.keys) - 1:
            kind = KEY_TYPES.index(key.mode) if key.mode != "cubic" else 1
            keys[row] = (float(key.value), kind)  # type: ignore[arg-type]  # a scalar Track's keys hold floats
            continue
        end = round((start_beat + track.keys[i + 1].time) * rpb)
        for r in range(row, max(end, row + 1)):
            keys[r] = (track(r / rpb - start_beat), 1)
        notes.append(f"{name}: a cubic segment becomes linear keys on rows {row}..{end}")
    return sorted((r, v, k) for r, (v, k) in keys.items())
