"""The PC Underground ``.3D`` text mesh of the 1998 engine → :class:`Mesh`.

Layout: a line ``nv nf``, nv lines ``x y z``, nv lines ``u v`` (0..1), nf lines
``a b c material``. Each section is checked line by line for its token count and
converted in one numpy call. The format has no smoothing groups, so every face is put
in group 1 (smooth shading across the whole mesh).
"""

from __future__ import annotations

import re

import numpy as np

from demokit.errors import InputError
from demokit.formats._lex import INT, NUM, int_array, number
from demokit.formats.model import MAX_COORDINATE, Mesh, coordinate_problem

_SECTION_NUMBERS = {"vertex": (3, NUM), "uv": (2, NUM), "face": (4, INT)}
_SEP = r"[ \t]+"
_ROW = {kind: re.compile(rf"[ \t]*{_SEP.join([f'(?:{p})'] * n)}[ \t]*") for kind, (n, p) in _SECTION_NUMBERS.items()}
_LABEL = {"vertex": "x y z", "uv": "u v", "face": "a b c material"}


def parse_3d(text: str, name: str = "mesh") -> Mesh:
    """Parse a ``.3D`` file's text; ``name`` becomes the mesh name (load() uses the file stem)."""
    lines = [(i + 1, s) for i, s in enumerate(text.replace("\r\n", "\n").rstrip("\x1a").split("\n")) if s.strip()]
    if not lines:
        raise InputError("empty .3D file: expected a first line 'vertices faces'", line=1)
    header_line, header = lines[0]
    tokens = header.split()
    if len(tokens) != 2:
        raise InputError(
            f"expected 'vertices faces' (two whole numbers), got {header.strip()!r}", line=header_line, column=1
        )
    nv, nf = (
        int(number(t, what, header_line, header.index(t) + 1, integer=True))
        for t, what in zip(tokens, ("vertex count", "face count"), strict=True)
    )
    if nv < 0 or nf < 0:
        raise InputError(f"counts must not be negative, got {nv} {nf}", line=header_line, column=1)
    sections = (("vertex", 1, nv), ("uv", 1 + nv, nv), ("face", 1 + 2 * nv, nf))
    expected = 1 + 2 * nv + nf
    if len(lines) < expected:
        last_line = lines[-1][0]
        kind = next(k for k, start, n in sections if len(lines) < start + n)
        raise InputError(
            f"the file ends after {len(lines)} of {expected} lines, in the {kind} list "
            f"({nv} vertices, {nf} faces; truncated file?)",
            line=last_line,
        )
    if len(lines) > expected:
        raise InputError(
            f"unexpected line after the {nf} faces: {lines[expected][1].strip()[:40]!r}",
            line=lines[expected][0],
            column=1,
        )
    arrays = {kind: _section(lines[start : start + n], kind) for kind, start, n in sections}
    bad_value = coordinate_problem(arrays["vertex"])
    if bad_value is not None:
        row, axis = divmod(bad_value, 3)
        line, text_ = lines[1 + row]
        raise InputError(
            f"vertex {row}: {'xyz'[axis]} {text_.split()[axis]} is out of range; coordinates must lie within "
            f"±{MAX_COORDINATE:g}",
            line=line,
            column=[m.start() + 1 for m in re.finditer(r"\S+", text_)][axis],
        )
    # The 1998 engine wound faces clockwise; Mesh follows 3D Studio (A→B→C counter-clockwise
    # seen from outside), so b and c swap: LUDWIG.3D then equals derived/LUDWIG.ASC face for face.
    faces = arrays["face"][:, [0, 2, 1]]
    bad = np.flatnonzero((faces < 0).any(axis=1) | (faces >= nv).any(axis=1))
    if bad.size:
        line, text_ = lines[1 + 2 * nv + int(bad[0])]
        raise InputError(
            f"face {int(bad[0])}: vertex index out of range, the mesh has {nv} vertices "
            f"(0..{nv - 1}): {text_.strip()!r}",
            line=line,
            column=1,
        )
    ids, face_material = np.unique(arrays["face"][:, 3], return_inverse=True)
    return Mesh(
        name,
        arrays["vertex"].astype(np.float64),
        faces.astype(np.int32),
        uv=arrays["uv"].astype(np.float64),
        materials=[str(i) for i in ids.tolist()],
        face_material=face_material.reshape(-1).astype(np.int32),
        smoothing=np.ones(nf, np.uint32),
        edge_visible=np.ones((nf, 3), bool),
    )


def _section(rows: list[tuple[int, str]], kind: str) -> np.ndarray:
    """One section as an (n, k) array; the first malformed line is reported with its column."""
    count, _ = _SECTION_NUMBERS[kind]
    pattern = _ROW[kind]
    for line, text in rows:
        if pattern.fullmatch(text) is None:
            _explain(line, text, kind, count)
    if not rows:
        return np.zeros((0, count), np.int64 if kind == "face" else np.float64)
    values = np.array(" ".join(text for _, text in rows).split()).reshape(len(rows), count)
    return int_array(values) if kind == "face" else values.astype(np.float64)


def _explain(line: int, text: str, kind: str, count: int) -> None:
    tokens = [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", text)]
    for i, (token, column) in enumerate(tokens[:count]):
        number(token, f"{kind} line '{_LABEL[kind]}', value {i + 1}", line, column, integer=kind == "face")
    raise InputError(
        f"{kind} line: expected {count} numbers '{_LABEL[kind]}', got {len(tokens)}: {text.strip()!r}",
        line=line,
        column=tokens[count][1] if len(tokens) > count else len(text.rstrip()) + 1,
    )
