"""The editor's ``.rocket`` project files (XML) and the player's binary ``.track`` files.

A ``.rocket`` file is ``<sync rows="N"><tracks><track name="group:name"><key row="R"
value="V" interpolation="0..3"/>…``. It is read with expat (no DTDs, no entities: a
DOCTYPE is refused) so every track and key keeps its line and column for error messages.
A ``.track`` file holds one track: ``i32 count`` then ``count`` × ``(i32 row, f32 value,
u8 type)``, little-endian, named ``<base>_<name>.track`` with bytes outside
``[A-Za-z0-9._/]`` written as ``-XX`` (upper-case hex), as GNU Rocket's player writes them.
Since ``_`` is kept as it is, a file name alone cannot tell the base from the name: the
base is taken to end at the first ``_`` unless the caller knows it.
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat
from xml.sax.saxutils import quoteattr

import numpy as np

from demokit import atomic
from demokit.errors import InputError
from demokit.sync.protocol import KEY_TYPES

#: Largest row accepted from a file (Rocket rows are 32-bit; a demo never gets near).
MAX_ROW = 2**31 - 1
_ENCODED = re.compile(r"-([0-9a-fA-F]{2})")


@dataclass(frozen=True)
class RocketKey:
    row: int
    value: float
    type: int
    line: int = 0
    column: int = 0


@dataclass
class RocketTrack:
    name: str
    keys: list[RocketKey] = field(default_factory=list)
    line: int = 0
    column: int = 0


@dataclass
class RocketFile:
    """A read ``.rocket`` (or ``.track``) file: its tracks in file order."""

    path: Path
    tracks: list[RocketTrack]
    rows: int | None = None

    def by_name(self) -> dict[str, RocketTrack]:
        return {t.name: t for t in self.tracks}


class _Reader:
    """Expat callbacks collecting tracks and keys, raising InputError at the bad spot."""

    def __init__(self, source: Path, parser: expat.XMLParserType) -> None:
        self.source, self.parser = source, parser
        self.tracks: list[RocketTrack] = []
        self.names: set[str] = set()
        self.rows: int | None = None
        self.stack: list[str] = []

    def error(self, message: str) -> InputError:
        return InputError(message, self.source, self.parser.CurrentLineNumber, self.parser.CurrentColumnNumber + 1)

    def integer(self, attrs: dict[str, str], name: str, what: str, lo: int, hi: int) -> int:
        text = attrs.get(name)
        if text is None:
            raise self.error(f"{what}: missing attribute {name!r}")
        try:
            value = int(text.strip())
        except ValueError:
            value = lo - 1
        if not lo <= value <= hi:
            raise self.error(f"{what}: {name}={text!r}; expected a whole number from {lo} to {hi}")
        return value

    def start(self, tag: str, attrs: dict[str, str]) -> None:
        parent = self.stack[-1] if self.stack else None
        self.stack.append(tag)
        if parent is None:
            if tag not in ("sync", "tracks"):
                raise self.error(f"root element <{tag}>; expected <sync> or <tracks> (a GNU Rocket project)")
            if "rows" in attrs:
                self.rows = self.integer(attrs, "rows", "<sync>", 0, MAX_ROW)
        elif tag == "track" and parent == "tracks":
            name = attrs.get("name", "")
            if not name:
                raise self.error("<track>: missing attribute 'name'")
            if name in self.names:
                raise self.error(f"<track>: track {name!r} appears twice")
            self.names.add(name)
            line, column = self.parser.CurrentLineNumber, self.parser.CurrentColumnNumber + 1
            self.tracks.append(RocketTrack(name, [], line, column))
        elif tag == "key" and parent == "track":
            self.key(attrs)

    def key(self, attrs: dict[str, str]) -> None:
        track = self.tracks[-1]
        what = f"track {track.name!r} key"
        row = self.integer(attrs, "row", what, 0, MAX_ROW)
        text = attrs.get("value")
        try:
            value = float(np.float32(float(text))) if text is not None else math.nan
        except (ValueError, OverflowError):
            value = math.nan
        if not math.isfinite(value):
            raise self.error(f"{what} at row {row}: value={text!r}; expected a finite number")
        kind = self.integer(attrs, "interpolation", f"{what} at row {row}", 0, len(KEY_TYPES) - 1)
        if track.keys and row <= track.keys[-1].row:
            raise self.error(f"{what}: row {row} is not after row {track.keys[-1].row}; rows must increase")
        line, column = self.parser.CurrentLineNumber, self.parser.CurrentColumnNumber + 1
        track.keys.append(RocketKey(row, value, kind, line, column))

    def end(self, tag: str) -> None:
        self.stack.pop()

    def doctype(self, *args: object) -> None:
        raise self.error("a DOCTYPE is not allowed in a .rocket file")


def parse_rocket(data: bytes, source: Path) -> RocketFile:
    """A ``.rocket`` file's tracks; InputError (file:line:column) for anything malformed."""
    parser = expat.ParserCreate()
    reader = _Reader(source, parser)
    parser.StartElementHandler = reader.start
    parser.EndElementHandler = reader.end
    parser.StartDoctypeDeclHandler = reader.doctype
    parser.EntityDeclHandler = reader.doctype
    try:
        parser.Parse(data, True)
    except expat.ExpatError as e:
        raise InputError(f"not well-formed XML: {expat.ErrorString(e.code)}", source, e.lineno, e.offset + 1) from None
    return RocketFile(source, reader.tracks, reader.rows)


def read_rocket(path: Path) -> RocketFile:
    """Read a ``.rocket`` project, or one ``.track`` file (named after its track)."""
    try:
        data = path.read_bytes()
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", path) from None
    if path.suffix.lower() == ".track":
        return RocketFile(path, [RocketTrack(track_name_of(path), parse_track(data, path))])
    return parse_rocket(data, path)


def format_value(value: float) -> str:
    """The shortest text that reads back as the same float32 (the editor's own keeps 6 digits)."""
    return np.format_float_positional(np.float32(value), unique=True, trim="-")


def format_rocket(tracks: dict[str, list[tuple[int, float, int]]], rows: int) -> bytes:
    """A ``.rocket`` project in the editor's layout: tracks in the given order, keys by row."""
    lines = [f'<?xml version="1.0" encoding="utf-8"?>\n<sync rows="{rows}">', "\t<tracks>"]
    for name, keys in tracks.items():
        if not keys:
            lines.append(f"\t\t<track name={quoteattr(name)}/>")
            continue
        lines.append(f"\t\t<track name={quoteattr(name)}>")
        for row, value, kind in sorted(keys):
            lines.append(f'\t\t\t<key row="{row}" value="{format_value(value)}" interpolation="{kind}"/>')
        lines.append("\t\t</track>")
    lines += ["\t</tracks>", "</sync>", ""]
    return "\n".join(lines).encode("utf-8")


def write_rocket(path: Path, tracks: dict[str, list[tuple[int, float, int]]], rows: int) -> None:
    """Write a ``.rocket`` project atomically (a reader never sees half a file)."""
    atomic.write_bytes(path, format_rocket(tracks, rows))


_TRACK_HEADER = struct.Struct("<i")
_TRACK_KEY = struct.Struct("<ifB")


def parse_track(data: bytes, source: Path) -> list[RocketKey]:
    """The keys of one binary ``.track`` file; InputError for a short, long or bad file."""
    if len(data) < _TRACK_HEADER.size:
        raise InputError(f"{len(data)} bytes; a .track file starts with a 4-byte key count", source)
    (count,) = _TRACK_HEADER.unpack_from(data)
    expected = _TRACK_HEADER.size + count * _TRACK_KEY.size if count >= 0 else -1
    if len(data) != expected:
        raise InputError(
            f"{len(data)} bytes for {count} keys; expected 4 + 9 × count bytes (a GNU Rocket .track file)", source
        )
    keys: list[RocketKey] = []
    for i, (row, value, kind) in enumerate(_TRACK_KEY.iter_unpack(data[_TRACK_HEADER.size :])):
        where = f"key {i + 1} (byte {_TRACK_HEADER.size + i * _TRACK_KEY.size})"
        if row < 0 or (keys and row <= keys[-1].row):
            raise InputError(f"{where}: row {row}; expected rows from 0, increasing", source)
        if kind >= len(KEY_TYPES) or not math.isfinite(value):
            raise InputError(f"{where}: value {value} type {kind}; expected a finite value and type 0..3", source)
        keys.append(RocketKey(row, value, kind))
    return keys


def track_file_name(base: str, name: str) -> str:
    """``<base>_<name>.track`` with the name encoded as GNU Rocket's player does."""
    safe = "".join(
        chr(b) if chr(b).isascii() and (chr(b).isalnum() or chr(b) in "._/") else f"-{b:02X}"
        for b in name.encode("utf-8")
    )
    return f"{base}_{safe}.track"


def track_name_of(path: Path, base: str | None = None) -> str:
    """The track name a ``<base>_<name>.track`` file holds (``base``: its file name part;
    default: up to the first ``_``)."""
    stem = path.name[: -len(".track")] if path.name.lower().endswith(".track") else path.name
    encoded = stem[len(base) + 1 :] if base is not None and stem.startswith(base + "_") else stem.partition("_")[2]
    return _ENCODED.sub(lambda m: chr(int(m[1], 16)), encoded).encode("latin-1").decode("utf-8", "replace")
