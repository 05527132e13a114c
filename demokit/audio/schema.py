"""Reading the script's audio keys: ``{audio: ...}`` parameters and ``on: onsets|beats``.

One :class:`AudioReader` per script load. The music is analysed the first time the script
asks for it (and only then), through the cache; a music file that cannot be analysed is
one error at the ``music:`` line, and a script that uses audio without music one error
where it does.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from yaml.nodes import MappingNode, Node

from demokit.audio import cache
from demokit.audio.analysis import Analysis
from demokit.audio.decode import RATE, DecodeError
from demokit.audio.source import KINDS, PULSE_RELEASE, AudioTrack, raw_level, shaped
from demokit.effect import Param
from demokit.tempo import TempoMap, TimeSpec
from demokit.validate import TRACK_FIELDS, Checker, param_value

FIELDS = ("audio", "from", "to", "gain", "attack", "release", "range") + TRACK_FIELDS
#: What ``on:`` (flashes, markers) can follow.
EVENTS = ("onsets", "beats")
MAX_SMOOTHING = 60.0


class AudioReader:
    """Audio sources and onset/beat times for one script, analysing its music lazily."""

    def __init__(self, ch: Checker, music: Callable[[], tuple[Path | None, Node | None]]) -> None:
        self.ch = ch
        self._music = music
        self.result: Analysis | None = None
        self._failed = False

    def analysis(self, node: Node, what: str) -> Analysis | None:
        """The music's analysis; None (with one error) without music or when it cannot be read."""
        if self.result is not None or self._failed:
            return self.result
        path, music_node = self._music()
        if path is None:
            if music_node is None:  # no music: key at all (a bad music: is reported already)
                self.ch.error(node, f"{what}: audio needs music; add 'music: FILE' to the script")
            self._failed = True
            return None
        try:
            self.result = cache.analysis(path)
        except DecodeError as e:
            self.ch.error(music_node or node, f"music: cannot analyse it for audio tracks: {e}")
            self._failed = True
        return self.result

    def times(self, node: Node, what: str) -> np.ndarray | None:
        """``on: onsets`` or ``on: beats`` → the times (seconds) of the music's onsets or beats."""
        kind = self.ch.choice(node, f"{what} on", EVENTS)
        analysis = self.analysis(node, what) if kind else None
        if analysis is None:
            return None
        return analysis.onsets if kind == "onsets" else analysis.beats

    def source(
        self, node: Node, what: str, spec: Param, tempo: TempoMap, start_beat: float, local: Callable[[TimeSpec], float]
    ) -> AudioTrack | None:
        """An ``{audio: KIND, ...}`` parameter as a track (None, with errors, when it is wrong)."""
        ch = self.ch
        if not spec.animatable:
            ch.error(node, f"{what}: a {spec.type} parameter cannot follow audio; only float, int and vec3 can")
            return None
        f = ch.fields(node, what, FIELDS, required=("audio",))
        if f is None or "audio" not in f:
            return None
        before = len(ch.errors)
        kind = ch.choice(f["audio"], f"{what} audio", KINDS)
        lo_hz, hi_hz = self._band(f, node, what, kind)
        gain = ch.number(f["gain"], f"{what} gain", lo=0, hi=1000) if "gain" in f else 1.0
        pulse = kind in ("onset", "beat")
        attack = ch.number(f["attack"], f"{what} attack", lo=0, hi=MAX_SMOOTHING) if "attack" in f else 0.0
        release = ch.number(f["release"], f"{what} release", lo=0, hi=MAX_SMOOTHING) if "release" in f else None
        keys = None
        if "keys" in f:
            track_node = MappingNode(
                node.tag, [(k, v) for k, v in node.value if k.value in TRACK_FIELDS], node.start_mark, node.end_mark
            )
            keys = param_value(ch, track_node, what, spec, [], [], local)
        else:
            for name in TRACK_FIELDS[1:]:
                if name in f:
                    ch.error(f[name], f"{what}: {name!r} applies to 'keys', which is missing")
        low, high = self._range(f, what, spec, bounded=keys is None)
        if len(ch.errors) != before or kind is None or gain is None or attack is None:
            return None
        analysis = self.analysis(f["audio"], what)
        if analysis is None:
            return None
        level = shaped(
            raw_level(analysis, kind, lo_hz, hi_hz),
            float(gain),
            float(attack),
            (PULSE_RELEASE if pulse else 0.0) if release is None else release,
        )
        return AudioTrack(level, low, high, tempo, start_beat, keys)

    def _band(self, f: dict[str, Node], node: Node, what: str, kind: str | None) -> tuple[float, float]:
        """``from`` and ``to`` (Hz) of a ``band`` source; errors for other sources."""
        ch = self.ch
        if kind != "band":
            for name in ("from", "to"):
                if name in f and kind is not None:
                    ch.error(f[name], f"{what}: {name!r} applies only to 'audio: band'")
            return 0.0, 0.0
        if "from" not in f or "to" not in f:
            ch.error(node, f"{what}: 'audio: band' needs 'from' and 'to' (Hz)")
            return 0.0, 0.0
        lo = ch.number(f["from"], f"{what} from", lo=0, hi=RATE / 2)
        hi = ch.number(f["to"], f"{what} to", lo=0, hi=RATE / 2)
        if lo is not None and hi is not None and hi <= lo:
            ch.error(f["to"], f"{what}: band to {hi:g} Hz is not above from {lo:g} Hz")
        return lo or 0.0, hi or 0.0

    def _range(self, f: dict[str, Node], what: str, spec: Param, bounded: bool):
        """``range: [low, high]`` (vec3: two [x, y, z]); default 0..1. Without keys the ends
        must lie in the parameter's declared range; with keys they are offsets."""
        ch = self.ch
        vec = spec.type == "vec3"
        if "range" not in f:
            return ((0.0,) * 3, (1.0,) * 3) if vec else (0.0, 1.0)
        items = ch.seq(f["range"], f"{what} range")
        if items is None:
            return None, None
        if len(items) != 2:
            ch.error(f["range"], f"{what} range: expected [low, high], got {len(items)} values")
            return None, None
        lo, hi = (spec.min, spec.max) if bounded else (None, None)
        ends: list[Any] = []
        for item in items:
            if not vec:
                ends.append(ch.number(item, f"{what} range", lo=lo, hi=hi))
                continue
            xyz = ch.seq(item, f"{what} range")
            if xyz is not None and len(xyz) != 3:
                ch.error(item, f"{what} range: expected [x, y, z], got {len(xyz)} values")
                xyz = None
            values = [ch.number(n, f"{what} range", lo=lo, hi=hi) for n in xyz or []]
            ends.append(tuple(values) if xyz is not None and None not in values else None)
        return ends[0], ends[1]
