"""Schema checks on YAML nodes, collecting every error with its line and column.

The script is composed (not loaded) with ``yaml.SafeLoader``, so every value is still a
node that knows where it is. A :class:`Checker` reads typed values from nodes; each
failed check records one :class:`InputError` at the offending node and returns ``None``,
so a whole script is checked in one pass and all its errors are reported together.
:func:`param_value` checks an effect parameter (a constant or a keyframe track) against
the effect's :class:`~demokit.effect.Param` declaration.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from demokit import assets, yamlnodes
from demokit.effect import Param
from demokit.errors import InputError
from demokit.palette import parse_colour
from demokit.spline import Tcb
from demokit.tempo import TimeSpec, parse_time
from demokit.tracks import MODES, OUTSIDE, Key, Track, VecTrack

_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_BOOL = "tag:yaml.org,2002:bool"
_NULL = "tag:yaml.org,2002:null"
#: Whole numbers beyond 2**53 lose digits as floats; no setting needs them.
_LARGEST_EXACT = 2**53
#: The largest time a script may write, in any unit (a million seconds is 11 days).
MAX_TIME = 1e6


def did_you_mean(word: str, options: Sequence[str], noun: str = "choices") -> str:
    """`` (did you mean 'x'?); valid choices: a, b`` for an unknown ``word``."""
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"{hint}; valid {noun}: {', '.join(options) if options else '(none)'}"


def shown(node: Node) -> str:
    """A node as a message quotes it: the scalar as written, or what kind of thing it is."""
    if isinstance(node, ScalarNode):
        text = node.value if len(node.value) <= 60 else node.value[:57] + "…"
        return repr(text) if node.tag != _NULL else "nothing"
    return "a list" if isinstance(node, SequenceNode) else "a mapping"


class Checker:
    """Typed reads from YAML nodes for one file, recording errors instead of raising."""

    def __init__(self, file: str | Path | None) -> None:
        self.source = None if file is None else str(file)
        self.errors: list[InputError] = []

    def error(self, node: Node, message: str) -> None:
        mark = node.start_mark
        self.errors.append(InputError(message, self.source, mark.line + 1, mark.column + 1))

    def fields(
        self, node: Node, what: str, known: Sequence[str], required: Sequence[str] = ()
    ) -> dict[str, Node] | None:
        """A mapping's values by key; unknown, duplicate and missing keys are errors."""
        if not isinstance(node, MappingNode):
            self.error(node, f"{what}: expected a mapping with keys {', '.join(known)}, got {shown(node)}")
            return None
        out: dict[str, Node] = {}
        for key, value in node.value:
            name = key.value if isinstance(key, ScalarNode) else None
            if name is None or name not in known:
                self.error(
                    key,
                    f"unknown key {name if name is not None else shown(key)!r} in {what}"
                    + did_you_mean(str(name), known, "keys"),
                )
            elif name in out:
                self.error(key, f"duplicate key {name!r} in {what}")
            else:
                out[name] = value
        for name in required:
            if name not in out:
                self.error(node, f"{what}: missing key {name!r}")
        return out

    def mapping(self, node: Node, what: str) -> list[tuple[str, Node, Node]] | None:
        """A mapping with free-form string keys: (key, key node, value node); duplicates are errors."""
        if not isinstance(node, MappingNode):
            self.error(node, f"{what}: expected a mapping, got {shown(node)}")
            return None
        seen, out = set(), []
        for key, value in node.value:
            if not isinstance(key, ScalarNode):
                self.error(key, f"{what}: keys must be names, got {shown(key)}")
            elif key.value in seen:
                self.error(key, f"duplicate key {key.value!r} in {what}")
            else:
                seen.add(key.value)
                out.append((key.value, key, value))
        return out

    def seq(self, node: Node, what: str) -> list[Node] | None:
        if not isinstance(node, SequenceNode):
            self.error(node, f"{what}: expected a list, got {shown(node)}")
            return None
        return list(node.value)

    def number(
        self,
        node: Node,
        what: str,
        *,
        lo: float | None = None,
        hi: float | None = None,
        integer: bool = False,
        above: float | None = None,
    ) -> float | None:
        """A finite number (an int if ``integer``) within ``lo..hi`` (or strictly above ``above``)."""
        kind = "an integer" if integer else "a number"
        ok = (
            isinstance(node, ScalarNode)
            and (node.tag == _INT or (node.tag == _FLOAT and not integer))
            and ":" not in node.value
        )
        if not ok:
            self.error(node, f"{what}: expected {kind}, got {shown(node)}")
            return None
        try:
            value = yamlnodes.scalar(node)
        except ValueError as e:
            self.error(node, f"{what}: expected {kind}, got {e}")
            return None
        if isinstance(value, int) and abs(value) > _LARGEST_EXACT:
            self.error(node, f"{what}: {node.value[:20]}… ({len(node.value)} digits) is too large for {kind}")
            return None
        if not math.isfinite(value):
            self.error(node, f"{what}: expected {kind}, got {shown(node)}")
            return None
        if (lo is not None and value < lo) or (hi is not None and value > hi) or (above is not None and value <= above):
            if above is not None:
                bounds = f"above {above:g}"
            elif hi is None:
                bounds = f"at least {lo:g}"
            elif lo is None:
                bounds = f"at most {hi:g}"
            else:
                bounds = f"between {lo:g} and {hi:g}"
            self.error(node, f"{what}: {node.value} is out of range; expected {kind} {bounds}")
            return None
        return int(value) if integer else float(value)

    def numbers(
        self, node: Node, what: str, names: str = "x, y, z", *, lo: float | None = None, hi: float | None = None
    ) -> tuple[float, ...] | None:
        """A list of as many numbers as ``names`` has (``[x, y, z]``), each within ``lo..hi``."""
        items = self.seq(node, what)
        if items is None:
            return None
        if len(items) != len(names.split(",")):
            self.error(node, f"{what}: expected [{names}], got {len(items)} values")
            return None
        values = [self.number(n, what, lo=lo, hi=hi) for n in items]
        return None if None in values else tuple(v for v in values if v is not None)

    def tcb(self, fields: dict[str, Node], what: str) -> Tcb | None:
        """A key's tension, continuity and bias (-1..1) and eases (0..1); 0 where not given."""
        values = [
            self.number(fields[n], f"{what} {n}", lo=0.0 if n.startswith("ease") else -1.0, hi=1.0)
            if n in fields
            else 0.0
            for n in Tcb.FIELDS
        ]
        return None if None in values else Tcb(*(v for v in values if v is not None))

    def string(self, node: Node, what: str) -> str | None:
        if not isinstance(node, ScalarNode) or node.tag == _NULL:
            self.error(node, f"{what}: expected text, got {shown(node)}")
            return None
        return node.value

    def boolean(self, node: Node, what: str) -> bool | None:
        if not (isinstance(node, ScalarNode) and node.tag == _BOOL):
            self.error(node, f"{what}: expected true or false, got {shown(node)}")
            return None
        try:
            return bool(yamlnodes.scalar(node))
        except ValueError as e:
            self.error(node, f"{what}: expected true or false, got {e}")
            return None

    def choice(self, node: Node, what: str, choices: Sequence[str]) -> str | None:
        value = self.string(node, what)
        if value is not None and value not in choices:
            self.error(node, f"{what}: unknown value {value!r}" + did_you_mean(value, choices))
            return None
        return value

    def colour(self, node: Node, what: str) -> tuple[int, int, int] | None:
        value = self.string(node, what)
        if value is None:
            return None
        try:
            return parse_colour(value)
        except ValueError as e:
            self.error(node, f"{what}: {e}")
            return None

    def time(self, node: Node, what: str) -> TimeSpec | None:
        """A time as written (``12.5``, ``12.5s``, ``16b``, ``4:2``, ``128r``), read from the
        raw text so YAML's base-60 reading of ``4:2`` never applies."""
        if not isinstance(node, ScalarNode) or node.tag in (_NULL, _BOOL):
            self.error(node, f"{what}: expected a time (12.5, 12.5s, 16b, 4:2 or 128r), got {shown(node)}")
            return None
        try:
            spec = parse_time(node.value)
        except ValueError as e:
            self.error(node, f"{what}: {e}")
            return None
        except OverflowError:  # a bar number of hundreds of digits
            spec = None
        if spec is None or not (spec.amount <= MAX_TIME and spec.beat <= MAX_TIME):
            self.error(node, f"{what}: {node.value[:20]!r} is too large; expected at most {MAX_TIME:g} of its unit")
            return None
        return spec

    def file(self, node: Node, what: str, folders: Sequence[Path]) -> Path | None:
        """A file that must exist; relative names are searched in ``folders`` (see demokit.assets)."""
        value = self.string(node, what)
        if value is None:
            return None
        path = assets.resolve(value, folders)
        if not path.is_file():
            where = ", ".join(str(f / value) for f in folders[:-1])
            also = f"; also looked in {where}" if where and not Path(value).expanduser().is_absolute() else ""
            self.error(node, f"{what}: file {value!r} not found (looked for {path}{also}){assets.missing_hint(value)}")
            return None
        return path

    def index_range(self, node: Node, what: str) -> tuple[int, int] | None:
        """A palette index range: ``[lo, hi]`` (inclusive) or one index."""
        if isinstance(node, ScalarNode):
            i = self.number(node, what, lo=0, hi=255, integer=True)
            return None if i is None else (int(i), int(i))
        items = self.seq(node, what)
        if items is None:
            return None
        if len(items) != 2:
            self.error(node, f"{what}: expected [first, last] palette indices, got {len(items)} values")
            return None
        lo, hi = (self.number(n, what, lo=0, hi=255, integer=True) for n in items)
        if lo is None or hi is None:
            return None
        if hi < lo:
            self.error(node, f"{what}: range [{lo}, {hi}] is backwards; expected first <= last")
            return None
        return int(lo), int(hi)


KEY_FIELDS = ("at", "value", "mode", *Tcb.FIELDS)
TRACK_FIELDS = ("keys", "mode", "outside")


def _animatable(ch: Checker, node: Node, what: str, spec: Param) -> Any:
    """A float, int or vec3 value (what a key holds), within the declared range."""
    if spec.type != "vec3":
        return ch.number(node, what, lo=spec.min, hi=spec.max, integer=spec.type == "int")
    return ch.numbers(node, what, lo=spec.min, hi=spec.max)


def _constant(ch: Checker, node: Node, what: str, spec: Param, folders: Sequence[Path], files: list[Path]) -> Any:
    kind = spec.type
    if spec.animatable:
        return _animatable(ch, node, what, spec)
    if kind == "bool":
        return ch.boolean(node, what)
    if kind == "str":
        return ch.string(node, what)
    if kind == "colour":
        return ch.colour(node, what)
    if kind == "choice":
        return ch.choice(node, what, spec.choices or ())
    path = ch.file(node, what, folders)
    if path is not None and spec.suffixes and path.suffix.lower() not in spec.suffixes:
        ch.error(node, f"{what}: {node.value!r} is not a file of a known type; expected {', '.join(spec.suffixes)}")
        return None
    if path is not None:
        files.append(path)
    return path


def _key(ch: Checker, node: Node, what: str, spec: Param, mode: str, local: Callable[[TimeSpec], float]) -> Key | None:
    """One key: ``[at, value]``, ``[at, value, mode]`` or a mapping of :data:`KEY_FIELDS`."""
    if isinstance(node, SequenceNode):
        if not 2 <= len(node.value) <= 3:
            ch.error(node, f"{what}: a key is [time, value] or [time, value, mode], got {len(node.value)} values")
            return None
        parts: dict[str, Node] | None = dict(zip(("at", "value", "mode"), node.value, strict=False))
    else:
        parts = ch.fields(node, what, KEY_FIELDS, required=("at", "value"))
    if parts is None or "at" not in parts or "value" not in parts:
        return None
    at = ch.time(parts["at"], f"{what} time")
    value = _animatable(ch, parts["value"], f"{what} value", spec)
    own_mode = ch.choice(parts["mode"], f"{what} mode", MODES) if "mode" in parts else mode
    tcb = ch.tcb(parts, what)
    if at is None or value is None or own_mode is None or tcb is None:
        return None
    try:
        time = local(at)
    except ValueError as e:
        ch.error(parts["at"], f"{what} time: {e}")
        return None
    return Key(time, value, own_mode, tcb)


def _track(
    ch: Checker, node: Node, what: str, spec: Param, local: Callable[[TimeSpec], float]
) -> Track | VecTrack | None:
    parts = ch.fields(node, what, TRACK_FIELDS, required=("keys",))
    if parts is None or "keys" not in parts:
        return None
    mode = ch.choice(parts["mode"], f"{what} mode", MODES) if "mode" in parts else "linear"
    outside = ch.choice(parts["outside"], f"{what} outside", OUTSIDE) if "outside" in parts else "clamp"
    items = ch.seq(parts["keys"], f"{what} keys")
    if items is None or mode is None or outside is None:
        return None
    if not items:
        ch.error(parts["keys"], f"{what} keys: a track needs at least one key")
        return None
    read = [_key(ch, n, f"{what} key {i + 1}", spec, mode, local) for i, n in enumerate(items)]
    keys = [k for k in read if k is not None]
    if len(keys) < len(read):
        return None
    for i in range(1, len(keys)):
        if keys[i].time <= keys[i - 1].time:
            ch.error(
                items[i],
                f"{what} key {i + 1}: time {shown(_time_node(items[i]))} is not after key {i}'s; key times must increase",
            )
            return None
    return VecTrack(keys, outside) if spec.type == "vec3" else Track(keys, outside)


def _time_node(node: Node) -> Node:
    if isinstance(node, SequenceNode):
        return node.value[0]
    return next(v for k, v in node.value if k.value == "at")


def _has_key(node: Node, name: str) -> bool:
    return isinstance(node, MappingNode) and any(isinstance(k, ScalarNode) and k.value == name for k, _ in node.value)


def param_value(
    ch: Checker,
    node: Node,
    what: str,
    spec: Param,
    folders: Sequence[Path],
    files: list[Path],
    local: Callable[[TimeSpec], float],
    audio: Callable[[Node], Any] | None = None,
) -> Any:
    """A parameter's value: a constant checked against ``spec``, or a track of keys (a
    mapping with ``keys``) for animatable kinds. ``local`` turns a key time into the
    track's axis (beats since the clip started). Path values are appended to ``files``.
    A mapping with ``audio`` is handed to ``audio`` (see :mod:`demokit.audio.schema`)."""
    if audio is not None and _has_key(node, "audio"):
        return audio(node)
    if _has_key(node, "keys"):
        if not spec.animatable:
            ch.error(node, f"{what}: a {spec.type} parameter cannot be keyframed; only float, int and vec3 can")
            return None
        return _track(ch, node, what, spec, local)
    return _constant(ch, node, what, spec, folders, files)
