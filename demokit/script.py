"""Load a demo script (YAML) into a :class:`Demo`, checking all of it first.

The file is composed with ``yaml.SafeLoader`` so every value keeps its line and column;
each section is read through a :class:`~demokit.validate.Checker`, and if anything is
wrong :func:`load_demo` raises one :class:`InputErrors` with every problem at once. The
format is documented in ``docs/script-format.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from demokit import assets, plugins, yamlnodes
from demokit import palette as pal
from demokit.audio.analysis import Analysis
from demokit.audio.schema import AudioReader
from demokit.errors import InputError, InputErrors
from demokit.sync.sources import Sources, SyncSpec, is_param_source
from demokit.tempo import TempoMap, TimeSpec
from demokit.timeline import Clip, PaletteEvent
from demokit.validate import Checker, did_you_mean, param_value, shown

TOP = (
    "title",
    "screen",
    "assets",
    "palette",
    "music",
    "tempo",
    "clips",
    "palette_events",
    "markers",
    "duration",
    "sync",
)
SCREEN = ("size", "pixel_aspect", "background")
TEMPO = ("bpm", "rows_per_beat", "beats_per_bar", "offset", "changes")
CHANGE = ("at", "bpm")
CLIP = ("effect", "name", "start", "end", "length", "layer", "palette", "params")
PALETTE_ENTRY = ("range", "colour", "gradient")
EVENT_KINDS = ("fade", "flash", "cycle")
EVENT_EXTRAS = {
    "range": ("fade", "flash"),
    "from": ("fade",),
    "to": ("fade",),
    "speed": ("cycle",),
    "on": ("flash",),
    "decay": ("flash",),
}
AUDIO_MARKER = ("on", "start", "end", "length")
#: Seconds a flash on an onset or beat takes to fade, unless ``decay`` says otherwise.
FLASH_DECAY = 0.25
EVENT = EVENT_KINDS + ("start", "end", "length") + tuple(EVENT_EXTRAS)


@dataclass
class Demo:
    """A checked demo script: screen, tempo, music, clips and palette, ready to run."""

    path: Path
    title: str = ""
    width: int = 320
    height: int = 200
    pixel_aspect: float = 1.0
    background: int = 0
    music: Path | None = None
    duration: float = 0.0
    tempo: TempoMap = field(default_factory=TempoMap)
    palette: np.ndarray = field(default_factory=pal.grey)
    clips: list[Clip] = field(default_factory=list)
    palette_events: list[PaletteEvent] = field(default_factory=list)
    markers: list[tuple[str, float]] = field(default_factory=list)
    watch_files: list[Path] = field(default_factory=list)
    #: Folders searched for relative file names before the script's own (``--assets``, ``assets:``).
    assets: list[Path] = field(default_factory=list)
    registry: plugins.Registry = field(default_factory=plugins.Registry)
    warnings: list[str] = field(default_factory=list)
    #: The ``sync:`` entry (GNU Rocket): where the editor's keys are saved, extra tracks.
    sync: SyncSpec | None = None
    #: The music's analysis when the script uses audio (``{audio: ...}``, ``on:``), else None.
    audio: Analysis | None = None


def compose(path: Path) -> Node | None:
    """The YAML node tree of a file (None for an empty file); InputError with position on bad YAML."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError("demo script not found", path) from None
    except OSError as e:
        raise InputError(f"cannot read demo script: {e}", path) from None
    text = yamlnodes.decode(data, path)
    return yamlnodes.compose(text, path)


class _Reader:
    """Reads the sections of one script; ``ch`` collects the errors."""

    def __init__(self, path: Path, registry: plugins.Registry, assets: list[Path]) -> None:
        self.ch = Checker(path)
        self.base = path.resolve().parent
        self.demo = Demo(path=path, registry=registry, watch_files=[path], assets=list(assets))
        self.names: set[str] = set()  # of the clips read so far, kept as they are added (a set per clip is quadratic)
        self.next_suffix: dict[str, int] = {}
        self.rocket = Sources(self.ch, self.folders, self.demo.watch_files)
        self.music_node: Node | None = None
        self.audio = AudioReader(self.ch, lambda: (self.demo.music, self.music_node))

    @property
    def folders(self) -> list[Path]:
        """Where relative file names are looked up, in order."""
        return [*self.demo.assets, self.base]

    def read(self, root: Node) -> Demo:
        top = self.ch.fields(root, "the script", TOP)
        if top is None:
            return self.demo
        d = self.demo
        if "title" in top:
            d.title = self.ch.string(top["title"], "title") or ""
        if "assets" in top:
            self.asset_folders(top["assets"])
            self.rocket.folders = self.folders
        if "screen" in top:
            self.screen(top["screen"])
        if "tempo" in top:
            self.tempo(top["tempo"])
        if "music" in top:
            self.music_node = top["music"]
            d.music = self.ch.file(top["music"], "music", self.folders)
            if d.music:
                d.watch_files.append(d.music)
        if "palette" in top:
            self.palette(top["palette"])
        for i, node in enumerate(self.items(top, "clips")):
            self.clip(node, f"clip {i + 1}")
        for i, node in enumerate(self.items(top, "palette_events")):
            self.event(node, f"palette event {i + 1}")
        if "markers" in top:
            self.markers(top["markers"])
        if "sync" in top:
            d.sync, d.clips = self.rocket.sync(top["sync"], self.base, d.clips, d.tempo.rows_per_beat)
        ends = [c.end for c in d.clips] + [e.end for e in d.palette_events] + [t for _, t in d.markers]
        d.duration = max(ends, default=0.0)
        if "duration" in top:
            duration = self.absolute(self.ch.time(top["duration"], "duration"), top["duration"], "duration")
            d.duration = d.duration if duration is None else duration
        d.watch_files = list(dict.fromkeys(d.watch_files + plugins.folder_files(self.base)))
        d.warnings = [str(f) for f in d.registry.failures] + self.rocket.warnings
        d.audio = self.audio.result
        return d

    def asset_folders(self, node: Node) -> None:
        """``assets: DIR`` or a list of folders, relative to the script, searched after ``--assets``."""
        nodes = node.value if isinstance(node, SequenceNode) else [node]
        for item in nodes:
            name = self.ch.string(item, "assets")
            if name is None:
                continue
            folder = assets.resolve(name, [self.base])
            if not folder.is_dir():
                self.ch.error(item, f"assets: folder {name!r} not found (looked for {folder})")
            else:
                self.demo.assets.append(folder)

    def items(self, top: dict[str, Node], name: str) -> list[Node]:
        return (self.ch.seq(top[name], name) or []) if name in top else []

    def absolute(self, spec: TimeSpec | None, node: Node, what: str) -> float | None:
        """A written time in seconds (None, with an error, when it cannot be placed)."""
        if spec is None:
            return None
        try:
            return self.demo.tempo.at(spec)
        except ValueError as e:
            self.ch.error(node, f"{what}: {e}")
            return None

    def after(self, start: float, spec: TimeSpec | None, node: Node, what: str) -> float | None:
        if spec is None:
            return None
        try:
            return self.demo.tempo.after(start, spec)
        except ValueError as e:
            self.ch.error(node, f"{what}: {e}")
            return None

    def screen(self, node: Node) -> None:
        f = self.ch.fields(node, "screen", SCREEN)
        if f is None:
            return
        d = self.demo
        if "size" in f:
            size = self.size(f["size"])
            if size:
                d.width, d.height = size
        if "pixel_aspect" in f:
            d.pixel_aspect = self.ratio(f["pixel_aspect"]) or d.pixel_aspect
        if "background" in f:
            d.background = int(self.ch.number(f["background"], "screen background", lo=0, hi=255, integer=True) or 0)

    def size(self, node: Node) -> tuple[int, int] | None:
        """``[320, 200]`` or ``320x200``."""
        if isinstance(node, ScalarNode):
            w, _, h = node.value.lower().partition("x")
            if w.isdigit() and h.isdigit() and len(w + h) < 10 and 1 <= int(w) <= 4096 and 1 <= int(h) <= 4096:
                return int(w), int(h)
            self.ch.error(
                node,
                f"screen size: expected WIDTHxHEIGHT (e.g. 320x200) or [width, height] between 1 and 4096, got {shown(node)}",
            )
            return None
        items = self.ch.seq(node, "screen size")
        if items is None:
            return None
        if len(items) != 2:
            self.ch.error(node, f"screen size: expected [width, height], got {len(items)} values")
            return None
        w, h = (self.ch.number(n, "screen size", lo=1, hi=4096, integer=True) for n in items)
        return (int(w), int(h)) if w and h else None

    def ratio(self, node: Node) -> float | None:
        """A pixel's width over its height: a number or ``W:H`` (``5:6`` for 320x200 on 4:3)."""
        if isinstance(node, ScalarNode) and ":" in node.value:
            w, _, h = node.value.partition(":")
            try:
                value = float(w) / float(h)
            except (ValueError, ZeroDivisionError):
                value = 0.0
            if 0.1 <= value <= 10:
                return value
            self.ch.error(node, f"screen pixel_aspect: expected W:H or a number between 0.1 and 10, got {shown(node)}")
            return None
        return self.ch.number(node, "screen pixel_aspect", lo=0.1, hi=10.0)

    def tempo(self, node: Node) -> None:
        f = self.ch.fields(node, "tempo", TEMPO)
        if f is None:
            return
        ch = self.ch
        bpm = ch.number(f["bpm"], "tempo bpm", above=0, hi=10000) if "bpm" in f else 120.0
        rpb = (
            ch.number(f["rows_per_beat"], "tempo rows_per_beat", lo=1, hi=256, integer=True)
            if "rows_per_beat" in f
            else 4
        )
        bpb = (
            ch.number(f["beats_per_bar"], "tempo beats_per_bar", lo=1, hi=64, integer=True)
            if "beats_per_bar" in f
            else 4
        )
        offset = ch.number(f["offset"], "tempo offset") if "offset" in f else 0.0
        # Carry on with defaults for bad values, so the changes are checked too.
        tempo = TempoMap(bpm or 120.0, int(rpb or 4), int(bpb or 4), offset or 0.0)
        for i, change in enumerate(self.items(f, "changes")):
            what = f"tempo change {i + 1}"
            c = ch.fields(change, what, CHANGE, required=CHANGE)
            if c is None or "at" not in c or "bpm" not in c:
                continue
            at, new_bpm = ch.time(c["at"], f"{what} at"), ch.number(c["bpm"], f"{what} bpm", above=0, hi=10000)
            if at is None or new_bpm is None:
                continue
            try:
                tempo.add_change_at(at, new_bpm)
            except ValueError as e:
                ch.error(c["at"], f"{what}: {e}")
        self.demo.tempo = tempo

    def palette(self, node: Node) -> None:
        for i, entry in enumerate(self.ch.seq(node, "palette") or []):
            what = f"palette entry {i + 1}"
            f = self.ch.fields(entry, what, PALETTE_ENTRY, required=("range",))
            if f is None or "range" not in f:
                continue
            rng = self.ch.index_range(f["range"], f"{what} range")
            kinds = [k for k in ("colour", "gradient") if k in f]
            if len(kinds) != 1:
                self.ch.error(entry, f"{what}: give exactly one of 'colour' or 'gradient'")
                continue
            if kinds[0] == "colour":
                stops = [self.ch.colour(f["colour"], f"{what} colour")]
            else:
                stops = [
                    self.ch.colour(n, f"{what} gradient") for n in self.ch.seq(f["gradient"], f"{what} gradient") or []
                ]
                if not stops:
                    self.ch.error(f["gradient"], f"{what} gradient: expected a list of at least one colour")
            colours = [stop for stop in stops if stop is not None]
            if rng is None or not colours or len(colours) < len(stops):
                continue
            colours = colours * 2 if len(colours) == 1 else colours
            pal.gradient(
                self.demo.palette, rng[0], rng[1], list(zip(np.linspace(0.0, 1.0, len(colours)), colours, strict=True))
            )

    def span(self, f: dict[str, Node], node: Node, what: str) -> tuple[float, float] | None:
        """``start`` plus ``end`` or ``length`` → (start, end) seconds; end must be later."""
        ch = self.ch
        if "start" not in f:
            ch.error(node, f"{what}: missing key 'start'")
            return None
        if ("end" in f) == ("length" in f):
            ch.error(node, f"{what}: give exactly one of 'end' or 'length'")
            return None
        spec = ch.time(f["start"], f"{what} start")
        key = "end" if "end" in f else "length"
        other = ch.time(f[key], f"{what} {key}")
        start = self.absolute(spec, f["start"], f"{what} start")
        if key == "end":
            end = self.absolute(other, f[key], f"{what} end")
        else:
            end = None if start is None else self.after(start, other, f[key], f"{what} length")
        if start is None or end is None:
            return None
        if end <= start:
            ch.error(f[key], f"{what}: ends at {other} ({end:g}s), not after its start {spec} ({start:g}s)")
            return None
        return start, end

    def clip(self, node: Node, what: str) -> None:
        ch = self.ch
        f = ch.fields(node, what, CLIP, required=("effect",))
        if f is None:
            return
        effect = ch.string(f["effect"], f"{what} effect") if "effect" in f else None
        info = None
        if effect is not None:
            info = self.demo.registry.effects.get(effect)
            if info is None:
                failed = "".join(f"; note: {fail}" for fail in self.demo.registry.failures)
                ch.error(
                    f["effect"],
                    f"{what}: unknown effect {effect!r}"
                    + did_you_mean(effect, sorted(self.demo.registry.effects), "effects")
                    + failed,
                )
            what = (
                f"clip {f['name'].value!r}"
                if "name" in f and isinstance(f["name"], ScalarNode)
                else f"{what} ({effect})"
            )
        span = self.span(f, node, what)
        name = ch.string(f["name"], f"{what} name") if "name" in f else None
        layer = ch.number(f["layer"], f"{what} layer", integer=True) if "layer" in f else 0
        prange = ch.index_range(f["palette"], f"{what} palette") if "palette" in f else (0, 255)
        if effect is None or info is None:  # info is None whenever effect is
            return
        start = span[0] if span else 0.0
        start_beat = self.demo.tempo.beats(start)
        track_base = name if name is not None else self.unique(effect)  # Rocket tracks are named after the clip
        params = self.params(f.get("params"), what, info.cls.params, start, start_beat, track_base)
        if span is None or layer is None or prange is None or params is None or ("name" in f and name is None):
            return
        if name is None:
            name = track_base
        elif name in self.names:
            ch.error(f["name"], f"{what}: duplicate clip name {name!r}")
            return
        self.names.add(name)
        self.demo.clips.append(
            Clip(
                name,
                effect,
                span[0],
                span[1],
                int(layer),
                prange,
                params,
                dict(info.cls.params),
                start_beat,
                (str(self.demo.path), node.start_mark.line + 1, node.start_mark.column + 1),
            )
        )

    def unique(self, base: str) -> str:
        """``base``, or ``base-2``, ``base-3``… : the first name no clip has yet."""
        n = self.next_suffix.get(base, 1)
        name = base if n == 1 else f"{base}-{n}"
        while name in self.names:
            n += 1
            name = f"{base}-{n}"
        self.next_suffix[base] = n + 1
        return name

    def params(
        self, node: Node | None, what: str, specs: dict, start: float, start_beat: float, track_base: str
    ) -> dict | None:
        ch, tempo = self.ch, self.demo.tempo

        def local(spec: TimeSpec) -> float:
            return tempo.beats(start + spec.amount) - start_beat if spec.unit == "s" else tempo.spec_beats(spec)

        out = {name: p.default for name, p in specs.items()}
        before = len(ch.errors)
        for name, key, value in (ch.mapping(node, f"{what} params") or []) if node is not None else []:
            spec = specs.get(name)
            if spec is None:
                ch.error(key, f"{what}: unknown parameter {name!r}" + did_you_mean(name, list(specs), "parameters"))
                continue
            label = f"{what} param {name!r}"
            if is_param_source(value):
                out[name] = self.rocket.param(
                    value, label, spec, f"{track_base}:{name}", start_beat, tempo.rows_per_beat
                )
                continue
            audio = partial(self.audio.source, what=label, spec=spec, tempo=tempo, start_beat=start_beat, local=local)
            out[name] = param_value(ch, value, label, spec, self.folders, self.demo.watch_files, local, audio)
        return out if len(ch.errors) == before else None

    def event(self, node: Node, what: str) -> None:
        ch = self.ch
        f = ch.fields(node, what, EVENT)
        if f is None:
            return
        kinds = [k for k in EVENT_KINDS if k in f]
        if len(kinds) != 1:
            ch.error(node, f"{what}: give exactly one of {', '.join(map(repr, EVENT_KINDS))}")
            return
        kind = kinds[0]
        span = self.span(f, node, f"{what} ({kind})")
        ev: dict[str, Any] = {"kind": kind}  # PaletteEvent's keyword arguments, of several types
        if kind == "cycle":
            rng = ch.index_range(f["cycle"], f"{what} cycle")
            ev["speed"] = ch.number(f["speed"], f"{what} speed") if "speed" in f else 1.0
        else:
            rng = ch.index_range(f["range"], f"{what} range") if "range" in f else (0, 255)
            ev["colour"] = ch.colour(f[kind], f"{what} {kind}")
        if kind == "fade":
            ev["amount_from"] = ch.number(f["from"], f"{what} from", lo=0, hi=1) if "from" in f else 0.0
            ev["amount_to"] = ch.number(f["to"], f"{what} to", lo=0, hi=1) if "to" in f else 1.0
        for k in EVENT_EXTRAS:
            if k in f and kind not in EVENT_EXTRAS[k]:
                ch.error(f[k], f"{what}: key {k!r} does not apply to a {kind} event")
        if "decay" in f and "on" not in f:
            ch.error(f["decay"], f"{what}: 'decay' applies to flashes 'on: onsets' or 'on: beats'")
        if span is None or rng is None or None in ev.values():
            return
        if kind == "flash" and "on" in f:
            self.audio_flashes(f, what, span, rng, ev["colour"])
            return
        self.demo.palette_events.append(
            PaletteEvent(
                lo=rng[0], hi=rng[1], start=span[0], end=span[1], start_beat=self.demo.tempo.beats(span[0]), **ev
            )
        )

    def audio_flashes(
        self, f: dict[str, Node], what: str, span: tuple[float, float], rng: tuple[int, int], colour
    ) -> None:
        """``flash: COLOUR, on: onsets|beats``: one flash at each onset or beat in the span,
        decaying over ``decay`` (default 0.25 s)."""
        times = self.audio.times(f["on"], what)
        decay = self.ch.time(f["decay"], f"{what} decay") if "decay" in f else TimeSpec("s", FLASH_DECAY)
        if decay is not None and decay.amount <= 0:
            self.ch.error(f["decay"], f"{what} decay: expected a time above 0, got {decay}")
            return
        if times is None or decay is None:
            return
        tempo = self.demo.tempo
        for t in times[(times >= span[0]) & (times < span[1])].tolist():
            end = tempo.after(t, decay)
            self.demo.palette_events.append(
                PaletteEvent("flash", t, end, rng[0], rng[1], colour, start_beat=tempo.beats(t))
            )

    def audio_markers(self, name: str, node: Node) -> list[tuple[str, float]]:
        """``NAME: {on: onsets|beats, start, end}``: markers ``NAME 1``, ``NAME 2``... there."""
        what = f"marker {name!r}"
        f = self.ch.fields(node, what, AUDIO_MARKER, required=("on",))
        if f is None or "on" not in f:
            return []
        span = self.span(f, node, what)
        times = self.audio.times(f["on"], what)
        if span is None or times is None:
            return []
        inside = times[(times >= span[0]) & (times < span[1])].tolist()
        return [(f"{name} {i + 1}", t) for i, t in enumerate(inside)]

    def markers(self, node: Node) -> None:
        out = []
        for name, _, value in self.ch.mapping(node, "markers") or []:
            if isinstance(value, MappingNode):
                out.extend(self.audio_markers(name, value))
                continue
            at = self.absolute(self.ch.time(value, f"marker {name!r}"), value, f"marker {name!r}")
            if at is not None:
                out.append((name, at))
        self.demo.markers = sorted(out, key=lambda m: m[1])


def load_demo(path: str | Path, registry: plugins.Registry | None = None, assets: Sequence[str | Path] = ()) -> Demo:
    """Read and check a demo script; :class:`InputErrors` lists every problem at once.

    Effects come from ``registry`` (default: installed plugins plus ``plugins/`` next to
    the script, loaded afresh so an edited plugin file is picked up on reload). Relative
    file names are looked up in the ``assets`` folders first, then next to the script.
    """
    path = Path(path)
    folders = [Path(a).expanduser().resolve() for a in assets]
    missing = [InputError(f"assets folder not found: {a}") for a in folders if not a.is_dir()]
    if missing:
        raise InputErrors(missing)
    try:
        root = compose(path)
    except InputError as e:
        raise InputErrors([e]) from None
    if root is None:
        raise InputErrors([InputError("the script is empty; expected a mapping with clips", path, 1, 1)])
    reader = _Reader(path, registry if registry is not None else plugins.registry(path.parent), folders)
    demo = reader.read(root)
    if reader.ch.errors:
        raise InputErrors(reader.ch.errors)
    return demo


def at_size(demo: Demo, size: tuple[int, int] | None) -> Demo:
    """``demo`` drawn at ``size`` (WIDTH, HEIGHT) instead of its script's screen size; None keeps it."""
    return demo if size is None else replace(demo, width=size[0], height=size[1])
