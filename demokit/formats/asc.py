"""3D Studio ASC scene exports → :class:`Scene`.

No specification exists; the grammar is rebuilt from real DOS and Max exports (see
docs/formats.md). One regex pass over the whole text finds the "head" lines (object
names, mesh headers, lights, cameras, global settings), which are few and read one by
one; the vertex and face lists between them are read in bulk by :mod:`asc_lists`.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from demokit.errors import InputError
from demokit.formats._lex import (
    hint_truncation,
    keyed_numbers,
    last_content_line,
    normalise_newlines,
    number,
    value_column,
)
from demokit.formats.asc_lists import SKIP, XYZ, Region, expect_end, parse_faces, parse_vertices
from demokit.formats.model import (
    MAX_COORDINATE,
    MAX_LENS_MM,
    MIN_LENS_MM,
    Camera,
    Light,
    Mesh,
    Scene,
    camera_problem,
    coordinate_problem,
)

_BULK = r"[ \t]*(?:vertex[ \t]+\d|face[ \t]+\d|material[ \t]*:|smoothing[ \t]*:)"
_HEAD = re.compile(rf"^(?!{_BULK})(?!{SKIP}).+$", re.IGNORECASE | re.MULTILINE)
_COLOUR = ("Red", "Green", "Blue")


@dataclass
class _MeshBuild:
    name: str
    line: int
    nv: int
    nf: int
    mapped: bool = False
    stage: str = "header"  # header → vertex list → vertices → face list → done
    mesh: Mesh | None = None

    def made(self) -> Mesh:
        """The mesh the vertex list made: every stage after "vertex list" has one."""
        assert self.mesh is not None, f"stage {self.stage!r} without a mesh: the vertex list makes it"
        return self.mesh


@dataclass
class _LightBuild:
    name: str
    values: dict = field(default_factory=dict)
    lines: dict = field(default_factory=dict)  # the line each value was read from


@dataclass
class _CameraBuild:
    name: str
    lens: float
    values: dict = field(default_factory=dict)
    lines: dict = field(default_factory=dict)


_Block = _MeshBuild | _LightBuild | _CameraBuild


def parse_asc(text: str) -> Scene:
    """Parse the text of an ASC export. Raises InputError (with line, column) on bad input."""
    text = normalise_newlines(text)
    try:
        return _Parser(text).run()
    except InputError as e:
        raise hint_truncation(e, last_content_line(text)) from None


class _Parser:
    """A small state machine over the head lines: which object is open, and how far it got."""

    def __init__(self, text: str):
        self.text = text
        self.scene = Scene()
        self.name: tuple[str, int] | None = None  # a Named object still waiting for its type line
        self.block: _Block | None = None

    def run(self) -> Scene:
        pos, line0 = 0, 1
        for m in _HEAD.finditer(self.text):
            region = Region(self.text[pos : m.start()], line0, at_end=False, next_head=m.group())
            self._region(region)
            line0 += region.text.count("\n")
            self._head(m.group(), line0)
            pos = m.end()
        region = Region(self.text[pos:], line0, at_end=True)
        self._region(region)
        self._close(region.end_line(), at_end=True)
        if not (self.scene.meshes or self.scene.lights or self.scene.cameras):
            raise InputError('no objects in the file: expected Named object: "NAME" lines', line=region.end_line())
        return self.scene

    # -- head lines -----------------------------------------------------------------
    def _head(self, text: str, line: int) -> None:
        for pattern, handler in _HEADS:
            m = pattern.match(text)
            if m is not None:
                handler(self, text, line, m.end())
                return
        raise InputError(
            f"unknown line {text.strip()[:40]!r}: expected Named object:, Tri-mesh, Mapped, Vertex list:, "
            "Face list:, Direct light, Camera (NNmm), Position:, Target:, Light color: or a scene setting "
            "such as Ambient light color:",
            line=line,
            column=1,
        )

    def _named(self, text: str, line: int, end: int) -> None:
        self._close(line, at_end=False)
        m = re.compile(r'[ \t]*"(.*)"[ \t]*$').match(text, end)
        if m is None:
            raise InputError(f'expected Named object: "NAME", got {text.strip()!r}', line=line, column=end + 1)
        self.name = (m.group(1), line)

    def _start(self, line: int, what: str, make: Callable[[str], _Block]) -> None:
        if self.name is None:
            raise InputError(f'{what} without a Named object: "NAME" line before it', line=line, column=1)
        self.block = make(self.name[0])
        self.name = None

    def _mesh(self, text: str, line: int, end: int) -> None:
        (nv, nf), end = keyed_numbers(text, line, end, ("Vertices", "Faces"), "Tri-mesh", integer=True)
        expect_end(text, end, line, "Tri-mesh")
        if min(nv, nf) < 0:
            raise InputError(f"Tri-mesh: counts must not be negative, got {min(nv, nf)}", line=line, column=1)
        self._start(line, "Tri-mesh", lambda name: _MeshBuild(name, line, nv, nf))

    def _light(self, text: str, line: int, end: int) -> None:
        expect_end(text, end, line, "Direct light")
        self._start(line, "Direct light", _LightBuild)

    def _camera(self, text: str, line: int, end: int) -> None:
        m = re.compile(r"[ \t]*(\S*?)[ \t]*mm[ \t]*\)", re.IGNORECASE).match(text, end)
        if m is None:
            raise InputError(f"expected Camera (LENSmm), got {text.strip()!r}", line=line, column=end + 1)
        lens = number(m.group(1), "Camera lens in mm", line, m.start(1) + 1)
        expect_end(text, m.end(), line, "Camera")
        if not MIN_LENS_MM <= lens <= MAX_LENS_MM:
            raise InputError(
                f"Camera lens {m.group(1)} mm is out of range: expected {MIN_LENS_MM:g} to {MAX_LENS_MM:g} mm",
                line=line,
                column=m.start(1) + 1,
            )
        self._start(line, "Camera", lambda name: _CameraBuild(name, lens))

    def _stage(self, text: str, line: int, end: int) -> None:
        """Mapped, Vertex list: and Face list: move a mesh through its stages."""
        keyword = " ".join(text[:end].split()).capitalize()
        expect_end(text, end, line, keyword)
        block = self.block
        if not isinstance(block, _MeshBuild):
            raise InputError(f"{keyword} outside a Tri-mesh object", line=line, column=1)
        wanted = "vertices" if keyword.startswith("Face") else "header"
        if block.stage != wanted or (keyword == "Mapped" and block.mapped):
            raise InputError(f'{keyword} out of place in object "{block.name}"', line=line, column=1)
        if keyword == "Mapped":
            block.mapped = True
        else:
            block.stage = "face list" if keyword.startswith("Face") else "vertex list"

    def _point(self, text: str, line: int, end: int) -> None:
        label = " ".join(text[:end].split())[:-1].capitalize()
        xyz, stop = keyed_numbers(text, line, end, XYZ, label)
        expect_end(text, stop, line, label)
        bad = coordinate_problem(np.array(xyz))
        if bad is not None:
            raise InputError(
                f"{label}: {XYZ[bad]}: {xyz[bad]:g} is out of range; coordinates must lie within ±{MAX_COORDINATE:g}",
                line=line,
                column=value_column(text, XYZ[bad]),
            )
        key = {"Target": "target", "Spotlight to": "target"}.get(label, "position")
        kind = _LightBuild if label == "Spotlight to" else _CameraBuild if label == "Target" else None
        self._set(kind, key, np.array(xyz), line, label)

    def _angle(self, text: str, line: int, end: int) -> None:
        label = " ".join(text[:end].split())[:-1].capitalize()
        token = re.compile(r"[ \t]*(\S*)").match(text, end)
        assert token is not None, "the pattern also matches an empty rest of line"
        value = number(token.group(1), label, line, token.start(1) + 1)
        unit = re.compile(r"[ \t]+degrees?\b", re.IGNORECASE).match(text, token.end())
        expect_end(text, unit.end() if unit else token.end(), line, label)
        if label == "Bank angle":
            self._set(_CameraBuild, "roll", value, line, label)
        else:
            self._set(_LightBuild, label.split()[0].lower(), value, line, label)

    def _light_colour(self, text: str, line: int, end: int) -> None:
        self._set(_LightBuild, "colour", self._colour(text, line, end, "Light color"), line, "Light color")

    def _ambient(self, text: str, line: int, end: int) -> None:
        self._close(line, at_end=False)
        self.scene.ambient = self._colour(text, line, end, "Ambient light color")

    def _background(self, text: str, line: int, end: int) -> None:
        self._close(line, at_end=False)
        red, green, blue = (float(c) for c in self._colour(text, line, end, "Solid background color"))
        self.scene.background = (red, green, blue)

    def _ignored(self, text: str, line: int, end: int) -> None:
        """Background images, gradients, fog and depth cue: nothing to render, but they end an object."""
        self._close(line, at_end=False)

    @staticmethod
    def _colour(text: str, line: int, end: int, label: str) -> np.ndarray:
        rgb, stop = keyed_numbers(text, line, end, _COLOUR, label)
        expect_end(text, stop, line, label)
        return np.array(rgb)

    def _set(self, kind: type | None, key: str, value, line: int, label: str) -> None:
        """Store a light or camera property; ``kind`` None accepts either (Position:)."""
        block = self.block
        kinds = (_LightBuild, _CameraBuild) if kind is None else (kind,)
        if not isinstance(block, kinds):
            what = "light or camera" if kind is None else "light" if kind is _LightBuild else "camera"
            raise InputError(f"{label}: line outside a {what} object", line=line, column=1)
        assert isinstance(block, (_LightBuild, _CameraBuild))  # checked just above, for the type checker
        if key in block.values:
            raise InputError(f'second {label}: line for "{block.name}"', line=line, column=1)
        block.values[key] = value
        block.lines[key] = line

    # -- vertex and face lists ------------------------------------------------------
    def _region(self, region: Region) -> None:
        block = self.block
        if isinstance(block, _MeshBuild) and block.stage == "vertex list":
            vertices, uv = parse_vertices(region, block.name, block.nv, block.mapped, block.line)
            block.mesh = Mesh(block.name, vertices, np.zeros((0, 3), np.int32), uv=uv)
            block.stage = "vertices"
        elif isinstance(block, _MeshBuild) and block.stage == "face list":
            f = parse_faces(region, block.name, block.nv, block.nf, block.line)
            mesh = block.made()
            mesh.faces, mesh.edge_visible, mesh.materials = f.faces, f.edge_visible, f.materials
            mesh.face_material, mesh.smoothing = f.face_material, f.smoothing
            block.stage = "done"
        else:
            stray = region.first_stray()
            if stray is not None:
                line, text = stray
                raise InputError(
                    f"{text.split()[0]} line outside a vertex or face list: {text.strip()[:40]!r}", line=line, column=1
                )

    # -- closing an object ----------------------------------------------------------
    def _close(self, line: int, at_end: bool) -> None:
        """Finish the object being read; ``line`` is where the next one starts or the file ends."""
        where = "the file ends (truncated file?)" if at_end else "the next object starts"
        if self.name is not None:
            name, name_line = self.name
            raise InputError(
                f'object "{name}" has no Tri-mesh, Direct light or Camera line; {where}',
                line=line if at_end else name_line,
                column=1,
            )
        block, self.block = self.block, None
        if isinstance(block, _MeshBuild):
            self.scene.meshes.append(self._finish_mesh(block, where, line))
        elif isinstance(block, _LightBuild):
            self._require(block, ("position",), where, line)
            v = block.values
            spot = {"target", "hotspot", "falloff"}
            if spot & v.keys() and not spot <= v.keys():
                missing = ", ".join(sorted(spot - v.keys()))
                raise InputError(
                    f'spotlight "{block.name}" needs Spotlight to:, Hotspot size: and Falloff size:; '
                    f"{where} without {missing}",
                    line=line,
                    column=1,
                )
            self.scene.lights.append(
                Light(
                    block.name,
                    v["position"],
                    v.get("colour", np.ones(3)),
                    v.get("target"),
                    v.get("hotspot"),
                    v.get("falloff"),
                )
            )
        elif isinstance(block, _CameraBuild):
            self._require(block, ("position", "target"), where, line)
            v = block.values
            problem = camera_problem(v["position"], v["target"], None)
            if problem is not None:
                raise InputError(f'object "{block.name}": {problem}', line=block.lines["target"], column=1)
            self.scene.cameras.append(Camera(block.name, v["position"], v["target"], v.get("roll", 0.0), block.lens))

    @staticmethod
    def _finish_mesh(block: _MeshBuild, where: str, line: int) -> Mesh:
        if block.stage == "header" and block.nv == 0 == block.nf:
            block.mesh, block.stage = Mesh(block.name, np.zeros((0, 3)), np.zeros((0, 3), np.int32)), "vertices"
        if block.stage == "vertices" and block.nf == 0:
            mesh = block.made()
            mesh.edge_visible = np.zeros((0, 3), bool)
            mesh.face_material = np.zeros(0, np.int32)
            mesh.smoothing = np.zeros(0, np.uint32)
            block.stage = "done"
        if block.stage != "done":
            missing = {"header": "Vertex list:", "vertices": "Face list:"}[block.stage]
            raise InputError(f'object "{block.name}" is incomplete: {where} before {missing}', line=line, column=1)
        return block.made()

    @staticmethod
    def _require(block, keys: tuple[str, ...], where: str, line: int) -> None:
        for key in keys:
            if key not in block.values:
                raise InputError(f'object "{block.name}" has no {key.capitalize()}: line; {where}', line=line, column=1)


def _prefix(pattern: str) -> re.Pattern[str]:
    return re.compile(rf"[ \t]*{pattern}", re.IGNORECASE)


_HEADS: list[tuple[re.Pattern[str], Callable]] = [
    (_prefix(r"named[ \t]+object[ \t]*:"), _Parser._named),
    (_prefix(r"tri-mesh[ \t]*,?"), _Parser._mesh),
    (_prefix(r"direct[ \t]+light\b"), _Parser._light),
    (_prefix(r"camera[ \t]*\("), _Parser._camera),
    (_prefix(r"(?:mapped\b|vertex[ \t]+list[ \t]*:|face[ \t]+list[ \t]*:)"), _Parser._stage),
    (_prefix(r"(?:position|target|spotlight[ \t]+to)[ \t]*:"), _Parser._point),
    (_prefix(r"(?:hotspot[ \t]+size|falloff[ \t]+size|bank[ \t]+angle)[ \t]*:"), _Parser._angle),
    (_prefix(r"light[ \t]+colou?r[ \t]*:"), _Parser._light_colour),
    (_prefix(r"ambient[ \t]+light[ \t]+colou?r[ \t]*:"), _Parser._ambient),
    (_prefix(r"solid[ \t]+background[ \t]+colou?r[ \t]*:"), _Parser._background),
    (
        _prefix(
            r"(?:background[ \t]+(?:image|dimmed|fogged)|gradient[ \t]+(?:top|middle|bottom)|fog\b|dcue\b"
            r"|layered[ \t]+fog|distance[ \t]+cue|depth[ \t]+cue)"
        ),
        _Parser._ignored,
    ),
]
