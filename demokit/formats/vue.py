"""3D Studio VUE animations (one block of commands per frame) → :class:`Vue`.

Grammar (docs/formats.md): ``[VERSION n] { frame n {command} viewport }``; a command is
``transform``, ``morph``, ``light`` or ``spotlight``; the viewport (``camera``, ``user``
or an orthographic view) ends the frame. Each line is matched by one regex; only a line
that fails it is taken apart token by token to name the column of the problem.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import NoReturn

import numpy as np

from demokit.errors import InputError
from demokit.formats._lex import NUM, NUM_RE, hint_truncation, last_content_line, normalise_newlines
from demokit.formats.model import (
    MAX_COORDINATE,
    Light,
    Morph,
    Transform,
    Viewport,
    Vue,
    VueFrame,
    camera_problem,
    coordinate_problem,
)

_LINE = re.compile(rf'[ \t]*([A-Za-z]+)(?:[ \t]+"([^"]*)")?((?:[ \t]+{NUM})*)[ \t]*')
_TOKEN = re.compile(r'"[^"]*"?|\S+')
_ORTHO = ("top", "bottom", "left", "right", "front", "back")


@dataclass(frozen=True)
class _Shape:
    """What a command takes: a quoted name or not, and how many numbers (min..max)."""

    named: bool
    least: int
    most: int
    numbers: str  # for messages


_SHAPES = {
    "version": _Shape(False, 1, 1, "a version number"),
    "frame": _Shape(False, 1, 1, "a frame number"),
    "transform": _Shape(True, 12, 12, "12 numbers T1..T12"),
    "light": _Shape(True, 6, 7, "x y z r g b [shadow flag]"),
    "spotlight": _Shape(True, 11, 12, "x y z tx ty tz r g b hotspot falloff [shadow flag]"),
    "camera": _Shape(False, 8, 8, "x y z tx ty tz roll lens"),
    "user": _Shape(False, 7, 7, "x y z horiz vert roll width"),
    **{kind: _Shape(False, 4, 4, "x y z width") for kind in _ORTHO},
}
_COMMANDS = "VERSION, frame, transform, morph, light, spotlight, camera, user, " + ", ".join(_ORTHO)


def parse_vue(text: str) -> Vue:
    """Parse the text of a VUE file. Raises InputError (with line, column) on bad input."""
    text = normalise_newlines(text)
    try:
        return _Parser().run(text.split("\n"))
    except InputError as e:
        raise hint_truncation(e, last_content_line(text)) from None


class _Parser:
    def __init__(self) -> None:
        self.vue = Vue()
        self.frame: VueFrame | None = None
        self.frame_line = 0
        self.viewport_line = 0

    def run(self, lines: list[str]) -> Vue:
        last = 1
        for index, text in enumerate(lines):
            if text and not text.isspace():
                last = index + 1
                self._line(text, last)
        self._end_frame(last, at_end=True)
        if not self.vue.frames:
            raise InputError("no frames in the file: expected 'frame N' lines", line=1)
        return self.vue

    def _line(self, text: str, line: int) -> None:
        m = _LINE.fullmatch(text)
        if m is not None:
            keyword = m.group(1).lower()
        else:
            token = _TOKEN.search(text)
            assert token is not None, "run() passes only lines with a non-space character"
            keyword = token.group().lower()
        if keyword == "morph":
            self._morph(text, line)
            return
        shape = _SHAPES.get(keyword)
        if shape is None:
            raise InputError(
                f"unknown command {keyword[:30]!r}: expected one of {_COMMANDS}",
                line=line,
                column=len(text) - len(text.lstrip()) + 1,
            )
        if m is None or (m.group(2) is not None) != shape.named:
            _explain(text, line, keyword, shape)
        tokens = m.group(3).split()
        if not shape.least <= len(tokens) <= shape.most:
            too_many = len(tokens) > shape.most
            column = _column_of_number(text, m.start(3), shape.most) if too_many else len(text.rstrip()) + 1
            label = f'{keyword} "{m.group(2)}"' if shape.named else keyword
            raise InputError(
                f"{label} takes {shape.numbers}, got {len(tokens)} number{'s' * (len(tokens) != 1)}",
                line=line,
                column=column,
            )
        values = [float(t) for t in tokens]
        if keyword == "version":
            self._version(values[0], tokens[0], line)
        elif keyword == "frame":
            self._start_frame(values[0], tokens[0], line)
        else:
            columns = [n.start() + m.start(3) + 1 for n in re.finditer(r"\S+", m.group(3))]
            _check_values(keyword, values, columns, line)
            self._command(keyword, m.group(2) or "", values, line)

    def _version(self, value: float, token: str, line: int) -> None:
        if self.vue.frames or self.frame is not None or self.vue.version is not None:
            raise InputError("VERSION must be the first line of the file", line=line, column=1)
        self.vue.version = _integer(value, token, "VERSION", line)

    def _start_frame(self, value: float, token: str, line: int) -> None:
        self._end_frame(line, at_end=False)
        self.frame = VueFrame(_integer(value, token, "frame number", line))
        self.frame_line = line

    def _end_frame(self, line: int, at_end: bool) -> None:
        frame = self.frame
        if frame is None:
            return
        if frame.viewport is None:
            where = "the file ends (truncated file?)" if at_end else "the next frame starts"
            raise InputError(
                f"frame {frame.number} (line {self.frame_line}) has no viewport line (camera, user, "
                f"top, bottom, left, right, front or back); {where}",
                line=line,
            )
        self.vue.frames.append(frame)
        self.frame = None

    def _open_frame(self, keyword: str, line: int) -> VueFrame:
        frame = self.frame
        if frame is None:
            raise InputError(f"{keyword} before the first frame line", line=line, column=1)
        if frame.viewport is not None:
            raise InputError(
                f"{keyword} after the viewport line that ended frame {frame.number} (line "
                f"{self.viewport_line}); expected frame",
                line=line,
                column=1,
            )
        return frame

    def _command(self, keyword: str, name: str, v: list[float], line: int) -> None:
        """One transform, light, spotlight or viewport line; ``name`` is "" for the viewports, which have none."""
        frame = self._open_frame(keyword, line)
        if keyword == "transform":
            frame.transforms.append(Transform(name, np.array(v[:9]).reshape(3, 3), np.array(v[9:12])))
        elif keyword == "light":
            frame.lights.append(Light(name, np.array(v[0:3]), np.array(v[3:6])))
        elif keyword == "spotlight":
            frame.lights.append(Light(name, np.array(v[0:3]), np.array(v[6:9]), np.array(v[3:6]), v[9], v[10]))
        else:
            frame.viewport = _viewport(keyword, v)
            self.viewport_line = line

    def _morph(self, text: str, line: int) -> None:
        """``morph "name" k {"target" weight}×k T1..T12``: names interleave with numbers."""
        tokens = [(m.group(), m.start() + 1) for m in _TOKEN.finditer(text)]
        name = _quoted(tokens, 1, text, line, "morph")
        count = _token_number(tokens, 2, text, line, "morph target count k")
        if count != int(count) or count < 0:
            raise InputError(
                f"morph target count must be a whole number 0 or more, got {tokens[2][0]}",
                line=line,
                column=tokens[2][1],
            )
        targets = []
        for i in range(int(count)):
            at = 3 + 2 * i
            targets.append(
                (
                    _quoted(tokens, at, text, line, f"morph target {i + 1}"),
                    _token_number(tokens, at + 1, text, line, f"weight of morph target {i + 1}"),
                )
            )
        rest = tokens[3 + 2 * int(count) :]
        if len(rest) != 12:
            column = rest[12][1] if len(rest) > 12 else len(text.rstrip()) + 1
            raise InputError(
                f'morph "{name}" takes 12 numbers T1..T12 after its {int(count)} targets, got {len(rest)}',
                line=line,
                column=column,
            )
        v = [_token_number(rest, i, text, line, f"morph T{i + 1}") for i in range(12)]
        _check_values("morph", v, [column for _, column in rest], line)
        self._open_frame("morph", line).morphs.append(
            Morph(name, targets, np.array(v[:9]).reshape(3, 3), np.array(v[9:]))
        )


def _check_values(keyword: str, v: list[float], columns: list[int], line: int) -> None:
    """Refuse numbers no scene can use: coordinates beyond ±MAX_COORDINATE, a transform that
    flattens its object (singular matrix), a camera on its target or with an impossible lens.
    ``columns`` are where the numbers stand on the line."""
    bad = coordinate_problem(np.array(v))
    if bad is not None:
        raise InputError(
            f"{keyword}: number {bad + 1} ({v[bad]:g}) is out of range; values must lie within ±{MAX_COORDINATE:g}",
            line=line,
            column=columns[bad],
        )
    if keyword in ("transform", "morph") and not abs(np.linalg.det(np.array(v[:9]).reshape(3, 3))) > 0:
        raise InputError(
            f"{keyword}: the rotation and scale T1..T9 are singular (determinant 0): the object would be "
            "flattened to nothing",
            line=line,
            column=columns[0],
        )
    if keyword == "camera":
        problem = camera_problem(np.array(v[0:3]), np.array(v[3:6]), v[7])
        if problem is not None:
            raise InputError(problem, line=line, column=columns[7 if "lens" in problem else 3])


def _viewport(kind: str, v: list[float]) -> Viewport:
    position = np.array(v[0:3])
    if kind == "camera":
        return Viewport(kind, position, target=np.array(v[3:6]), roll=v[6], lens=v[7])
    if kind == "user":
        return Viewport(kind, position, horiz=v[3], vert=v[4], roll=v[5], width=v[6])
    return Viewport(kind, position, width=v[3])


def _integer(value: float, token: str, what: str, line: int) -> int:
    if not abs(value) <= 2**31:
        raise InputError(f"{what} {token[:20]} is out of range: expected a whole number within ±2**31", line=line)
    if value != int(value):
        raise InputError(f"{what} must be a whole number, got {token}", line=line)
    return int(value)


def _column_of_number(text: str, start: int, index: int) -> int:
    """Column of the ``index``-th number (0-based) in ``text[start:]``."""
    return list(re.finditer(r"\S+", text[start:]))[index].start() + start + 1


def _quoted(tokens: list[tuple[str, int]], i: int, text: str, line: int, what: str) -> str:
    if i >= len(tokens):
        raise InputError(
            f'{what}: expected a quoted name "NAME", the line ends (truncated file?)',
            line=line,
            column=len(text.rstrip()) + 1,
        )
    token, column = tokens[i]
    if not token.startswith('"'):
        raise InputError(f'{what}: expected a quoted name "NAME", got {token!r}', line=line, column=column)
    if len(token) < 2 or not token.endswith('"'):
        raise InputError(f"{what}: the name has no closing quote", line=line, column=column)
    return token[1:-1]


def _token_number(tokens: list[tuple[str, int]], i: int, text: str, line: int, what: str) -> float:
    if i >= len(tokens):
        raise InputError(
            f"{what}: expected a number, the line ends (truncated file?)", line=line, column=len(text.rstrip()) + 1
        )
    token, column = tokens[i]
    if not NUM_RE.fullmatch(token):
        raise InputError(f"{what}: expected a number, got {token!r}", line=line, column=column)
    return float(token)


def _explain(text: str, line: int, keyword: str, shape: _Shape) -> NoReturn:
    """A line that failed the fast regex: find its first bad token."""
    tokens = [(m.group(), m.start() + 1) for m in _TOKEN.finditer(text)]
    first = 1
    if shape.named:
        name = _quoted(tokens, 1, text, line, keyword)
        keyword, first = f'{keyword} "{name}"', 2
    elif len(tokens) > 1 and tokens[1][0].startswith('"'):
        raise InputError(f"{keyword} takes no name, got {tokens[1][0]}", line=line, column=tokens[1][1])
    for i in range(first, len(tokens)):
        _token_number(tokens, i, text, line, f"{keyword}, number {i - first + 1}")
    raise InputError(f"cannot read {text.strip()[:40]!r}", line=line, column=1)
