"""The vertex and face lists of an ASC mesh, read in bulk.

A list is the text between two head lines (page footers and blank lines included). One
``findall`` matches every line, numpy converts the captured strings; when the number of
matches differs from the number of non-blank lines, the first line that did not match is
explained with its line and column.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from demokit.errors import InputError
from demokit.formats._lex import NUM, int_array, keyed_numbers, line_at, value_column
from demokit.formats.model import MAX_COORDINATE, coordinate_problem

_F = re.IGNORECASE | re.MULTILINE
#: Blank lines and the printer's "Page N" footers, skipped wherever they are.
SKIP = r"[ \t]*(?:page[ \t]+\d+)?[ \t]*$"
_CONTENT = re.compile(rf"^(?!{SKIP}).+$", _F)

XYZ, UV = ("X", "Y", "Z"), ("U", "V")
ABC, EDGES = ("A", "B", "C"), ("AB", "BC", "CA")


def _keyed(keys: tuple[str, ...], value: str) -> str:
    return r"[ \t]+".join(rf"{k}[ \t]*:[ \t]*({value})" for k in keys)


_VERTEX = re.compile(rf"^[ \t]*vertex[ \t]+(\d+)[ \t]*:[ \t]*{_keyed(XYZ, NUM)}(?:[ \t]+{_keyed(UV, NUM)})?[ \t]*$", _F)
_DIGITS = r"\d+"
#: Smoothing groups: numbers split by blanks and commas. Each number after the first needs a
#: separator before it, so a run of digits splits into numbers one way only: as
#: ``(?:[ \t,]*\d+)*`` a 400-digit run with a stray character after it took the regex engine
#: longer than any timeout (the ways to split it grow exponentially with its length).
_GROUP_LIST = r"(?:[ \t,]*\d+(?:[ \t,]+\d+)*)?"
_FACE_ITEM = re.compile(
    rf"^[ \t]*(?:face[ \t]+(\d+)[ \t]*:[ \t]*{_keyed(ABC, _DIGITS)}(?:[ \t]+{_keyed(EDGES, _DIGITS)})?"
    r'|(material)[ \t]*:[ \t]*"(.*)"'
    rf"|(smoothing)[ \t]*:({_GROUP_LIST})[ \t,]*)[ \t]*$",
    _F,
)
_VERTEX_LABEL = re.compile(r"[ \t]*vertex[ \t]+(\d+)[ \t]*:", re.IGNORECASE)
_FACE_LABEL = re.compile(r"[ \t]*face[ \t]+(\d+)[ \t]*:", re.IGNORECASE)
# Columns of a _FACE_ITEM row.
_NUMBER, _CORNERS, _FLAGS, _MAT, _MAT_NAME, _SMOOTH, _GROUPS = 0, slice(1, 4), slice(4, 7), 7, 8, 9, 10


@dataclass
class FaceList:
    faces: np.ndarray
    edge_visible: np.ndarray
    materials: list[str]
    face_material: np.ndarray
    smoothing: np.ndarray


@dataclass
class Region:
    """The text between two head lines; its offset 0 lies on line ``line0``."""

    text: str
    line0: int
    at_end: bool  # the file ends after it
    next_head: str = ""  # the head line that ends it

    def content(self, row: int) -> tuple[int, str]:
        """(line number, text) of the ``row``-th non-blank, non-footer line."""
        m = next(itertools.islice(_CONTENT.finditer(self.text), row, None))
        return line_at(self.text, m.start(), self.line0)[0], m.group()

    def first_stray(self) -> tuple[int, str] | None:
        m = _CONTENT.search(self.text)
        return None if m is None else (line_at(self.text, m.start(), self.line0)[0], m.group())

    def end_line(self) -> int:
        """The next head line, or the last line with text when the file ends here."""
        text = self.text.rstrip() if self.at_end else self.text
        return self.line0 + text.count("\n")

    def match_all(self, pattern: re.Pattern[str], explain: Callable[[int, str, int], None]) -> list[tuple]:
        """``pattern.findall``, after making sure every content line matched."""
        rows = pattern.findall(self.text)
        if len(rows) != len(_CONTENT.findall(self.text)):
            for row, m in enumerate(_CONTENT.finditer(self.text)):
                if not pattern.fullmatch(m.group()):
                    explain(row, m.group(), line_at(self.text, m.start(), self.line0)[0])
                    raise InputError(
                        f"unreadable line {m.group().strip()[:40]!r}",
                        line=line_at(self.text, m.start(), self.line0)[0],
                        column=1,
                    )
        return rows

    def check_count(
        self, found: int, expected: int, what: str, name: str, header_line: int, rows: np.ndarray | None = None
    ) -> None:
        if found > expected:
            line, _ = self.content(expected if rows is None else int(rows[expected]))
            raise InputError(
                f'object "{name}" has more {what} than the {expected} its Tri-mesh line (line {header_line}) says',
                line=line,
                column=1,
            )
        if found < expected and self.at_end:
            raise InputError(
                f'the file ends after {found} of the {expected} {what} of object "{name}" (truncated file?)',
                line=self.end_line(),
            )
        if found < expected:
            raise InputError(
                f'object "{name}" has {found} {what}, its Tri-mesh line (line {header_line}) says '
                f"{expected}; the list ends at {self.next_head.strip()[:40]!r}",
                line=self.end_line(),
                column=1,
            )

    def check_numbering(self, digits: np.ndarray, what: str, name: str, rows: np.ndarray | None = None) -> None:
        """Items are numbered 0, 1, 2, …; ``digits`` are the numbers as written."""
        wrong = np.flatnonzero(int_array(digits) != np.arange(digits.size))
        if wrong.size:
            i = int(wrong[0])
            line, _ = self.content(i if rows is None else int(rows[i]))
            raise InputError(
                f'{what} {digits[i]} of object "{name}" is out of order: expected {what} {i}', line=line, column=1
            )


def parse_vertices(
    region: Region, name: str, nv: int, mapped: bool, header_line: int
) -> tuple[np.ndarray, np.ndarray | None]:
    """(vertices (nv, 3), uv (nv, 2) or None) of one vertex list."""
    rows = region.match_all(_VERTEX, lambda row, text, line: _explain_vertex(name, nv, mapped, row, text, line))
    region.check_count(len(rows), nv, "vertices", name, header_line)
    if nv == 0:
        return np.zeros((0, 3)), None
    arr = np.array(rows)
    region.check_numbering(arr[:, 0], "Vertex", name)
    has_uv = arr[:, 4] != ""
    if not has_uv.all() and (mapped or has_uv.any()):
        row = int(np.flatnonzero(~has_uv)[0])
        line, text = region.content(row)
        raise InputError(
            f'vertex {row} of mapped object "{name}" has no U: V:', line=line, column=len(text.rstrip()) + 1
        )
    uv = arr[:, 4:6].astype(np.float64) if has_uv.all() else None
    vertices = arr[:, 1:4].astype(np.float64)
    bad = coordinate_problem(vertices)
    if bad is not None:
        row, axis = divmod(bad, 3)
        line, text = region.content(row)
        raise InputError(
            f'vertex {row} of object "{name}": {XYZ[axis]}: {arr[row, 1 + axis]} is out of range; coordinates '
            f"must lie within ±{MAX_COORDINATE:g}",
            line=line,
            column=value_column(text, XYZ[axis]),
        )
    return vertices, uv


def parse_faces(region: Region, name: str, nv: int, nf: int, header_line: int) -> FaceList:
    """Faces with their edge flags, materials and smoothing groups, checked against ``nv``."""
    rows = region.match_all(_FACE_ITEM, lambda row, text, line: _explain_face(name, text, line))
    arr = np.array(rows, dtype=str).reshape(-1, 11)
    is_face = arr[:, _NUMBER] != ""
    face_rows = np.flatnonzero(is_face)
    region.check_count(face_rows.size, nf, "faces", name, header_line, face_rows)
    owner = np.cumsum(is_face) - 1  # the face each Material/Smoothing line belongs to
    is_mat, is_smooth = arr[:, _MAT] != "", arr[:, _SMOOTH] != ""
    for mask, what in ((is_mat, "Material"), (is_smooth, "Smoothing")):
        _check_one_per_face(region, np.flatnonzero(mask), owner, what, name)
    faces_arr = arr[is_face]
    region.check_numbering(faces_arr[:, _NUMBER], "Face", name, face_rows)
    faces = int_array(faces_arr[:, _CORNERS])
    bad = np.flatnonzero((faces >= nv).any(axis=1))
    if bad.size:
        _index_error(region, name, nv, int(bad[0]), faces[bad[0]], faces_arr[bad[0], _CORNERS], int(face_rows[bad[0]]))
    flags = faces_arr[:, _FLAGS]
    visible = int_array(np.where(flags == "", "1", flags)) != 0
    names = arr[is_mat, _MAT_NAME].tolist()
    materials = list(dict.fromkeys(names))
    index = {m: i for i, m in enumerate(materials)}
    face_material = np.full(nf, -1, np.int32)
    face_material[owner[is_mat]] = [index[m] for m in names]
    smoothing = np.zeros(nf, np.uint32)
    smooth_rows = np.flatnonzero(is_smooth)
    if smooth_rows.size:
        groups, inverse = np.unique(arr[smooth_rows, _GROUPS], return_inverse=True)
        masks = [_smoothing_mask(region, g, int(smooth_rows[inverse == i][0]), name) for i, g in enumerate(groups)]
        smoothing[owner[smooth_rows]] = np.array(masks, np.uint32)[inverse]
    return FaceList(faces.astype(np.int32), visible, materials, face_material, smoothing)


def _check_one_per_face(region: Region, rows: np.ndarray, owner: np.ndarray, what: str, name: str) -> None:
    owners = owner[rows]
    bad = rows[(owners < 0) | (np.diff(owners, prepend=-1) == 0)]
    if bad.size:
        line, _ = region.content(int(bad[0]))
        reason = "before the first face" if owner[bad[0]] < 0 else "repeated for one face"
        raise InputError(f'{what} line {reason} in object "{name}"', line=line, column=1)


def _index_error(
    region: Region, name: str, nv: int, face: int, corners: np.ndarray, written: np.ndarray, row: int
) -> None:
    line, text = region.content(row)
    corner = int(np.flatnonzero(corners >= nv)[0])
    key = ABC[corner]
    raise InputError(
        f'face {face} of object "{name}": {key}:{written[corner]} is out of range, the object has '
        f"{nv} vertices (0..{nv - 1})",
        line=line,
        column=value_column(text, key),
    )


def _smoothing_mask(region: Region, groups: str, row: int, name: str) -> int:
    """Bit g-1 for each group g of a ``Smoothing:  1, 10`` list."""
    mask = 0
    for g in re.findall(r"\d+", groups):
        if len(g) > 2 or not 1 <= int(g) <= 32:
            line, text = region.content(row)
            raise InputError(
                f'Smoothing group {g} in object "{name}" is out of range: groups are 1..32',
                line=line,
                column=text.index(g, text.index(":")) + 1,
            )
        mask |= 1 << (int(g) - 1)
    return mask


def _explain_vertex(name: str, nv: int, mapped: bool, row: int, text: str, line: int) -> None:
    m = _VERTEX_LABEL.match(text)
    if m is None:
        raise InputError(
            f'{text.split()[0]} line inside the vertex list of object "{name}" (after {row} of {nv} vertices)',
            line=line,
            column=1,
        )
    what = f'Vertex {m.group(1)} of "{name}"'
    has_uv = mapped or re.search(r"\bU[ \t]*:", text, re.IGNORECASE)
    _, end = keyed_numbers(text, line, m.end(), XYZ + UV if has_uv else XYZ, what)
    expect_end(text, end, line, what)


def _explain_face(name: str, text: str, line: int) -> None:
    low = text.strip().lower()
    if low.startswith("material"):
        raise InputError(f'expected Material:"NAME", got {text.strip()[:40]!r}', line=line, column=1)
    if low.startswith("smoothing"):
        raise InputError(
            f"expected Smoothing: followed by group numbers 1..32, got {text.strip()[:40]!r}", line=line, column=1
        )
    m = _FACE_LABEL.match(text)
    if m is None:
        raise InputError(f'{text.split()[0]} line inside the face list of object "{name}"', line=line, column=1)
    what = f'Face {m.group(1)} of "{name}"'
    _, end = keyed_numbers(text, line, m.end(), ABC, what, integer=True)
    if text[end:].strip():
        _, end = keyed_numbers(text, line, end, EDGES, what, integer=True)
    expect_end(text, end, line, what)
    raise InputError(f"{what}: vertex indices and edge flags must not be negative", line=line, column=1)


def expect_end(text: str, end: int, line: int, what: str) -> None:
    """Nothing but spaces may follow ``text[end:]``."""
    rest = text[end:].strip()
    if rest:
        column = end + 1 + len(text[end:]) - len(text[end:].lstrip())
        raise InputError(f"{what}: unexpected {rest[:30]!r} at the end of the line", line=line, column=column)
