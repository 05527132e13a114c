"""Wavefront OBJ (+ MTL) → an :class:`~demokit.formats.gltf_model.ImportedScene`.

``v``/``vt`` (``vn`` is read past: the engine makes its own normals), polygons
fan-triangulated, negative (relative) indices, ``o``/``g`` start a new mesh, ``usemtl``
picks the material of the faces that follow, ``s N`` puts them in smoothing group N
(``s off``/``s 0``: faceted). A file with no ``s`` line at all is drawn smooth, since
exporters that write vertex normals instead rely on that. OBJ is Y up, like glTF, and
is turned into the engine's Z-up world the same way (no mirroring).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from demokit.errors import InputError
from demokit.formats._io import read_bytes
from demokit.formats.gltf_model import Y_UP_TO_Z_UP, ImportedScene, unique_name
from demokit.formats.image import load_texture
from demokit.formats.model import Mesh
from demokit.formats.obj_mtl import MtlMaterial, material_textures, parse_mtl

#: Ambient light of imported scenes, as for glTF.
AMBIENT = 0.15


@dataclass
class _Group:
    name: str
    corners: list[list[tuple[int, int]]] = field(default_factory=list)
    material: list[str | None] = field(default_factory=list)
    smoothing: list[int] = field(default_factory=list)


@dataclass
class ObjData:
    """What the OBJ text says, indices resolved to 0-based."""

    positions: np.ndarray
    uvs: np.ndarray
    groups: list[_Group]
    mtllibs: list[tuple[str, int]]
    smoothing_given: bool


def parse_obj(text: str) -> ObjData:
    """The OBJ's vertices and faces; errors name line and column."""
    pos: list[list[float]] = []
    uvs: list[list[float]] = []
    groups = [_Group("default")]
    mtllibs: list[tuple[str, int]] = []
    material: str | None = None
    smooth, smoothing_given = 0, False
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0]
        words = line.split()
        if not words:
            continue
        key = words[0]
        if key == "v":
            pos.append(_floats(words[1:4], 3, raw, number))
        elif key == "vt":
            uvs.append((_floats(words[1:3], 1, raw, number) + [0.0])[:2])
        elif key == "f":
            groups[-1].corners.append(_face(words[1:], raw, number, len(pos), len(uvs)))
            groups[-1].material.append(material)
            groups[-1].smoothing.append(smooth)
        elif key in ("o", "g"):
            groups.append(_Group(" ".join(words[1:]) or groups[-1].name))
        elif key == "usemtl":
            material = " ".join(words[1:]) or None
        elif key == "mtllib":
            mtllibs.extend((w, number) for w in words[1:])
        elif key == "s":
            smoothing_given = True
            smooth = _smoothing(words[1:], raw, number)
    return ObjData(
        np.array(pos, float).reshape(-1, 3), np.array(uvs, float).reshape(-1, 2), groups, mtllibs, smoothing_given
    )


def _floats(values: list[str], least: int, raw: str, number: int) -> list[float]:
    out = []
    for v in values:
        try:
            x = float(v)
        except ValueError:
            raise InputError(f"{v!r}: expected a number", line=number, column=raw.find(v) + 1) from None
        if not np.isfinite(x):
            raise InputError(f"{v!r}: expected a finite number", line=number, column=raw.find(v) + 1)
        out.append(x)
    if len(out) < least:
        raise InputError(f"{raw.strip()!r}: expected {least} numbers", line=number, column=1)
    return out


def _face(tokens: list[str], raw: str, number: int, nv: int, nt: int) -> list[tuple[int, int]]:
    if len(tokens) < 3:
        raise InputError(f"face with {len(tokens)} vertices: expected at least 3", line=number, column=1)
    corners, at = [], 0
    for tok in tokens:
        at = raw.find(tok, at)
        parts = tok.split("/")
        v = _index(parts[0], nv, "vertex", tok, number, at)
        t = _index(parts[1], nt, "texture coordinate", tok, number, at) if len(parts) > 1 and parts[1] else -1
        corners.append((v, t))
        at += len(tok)
    return corners


def _index(text: str, count: int, what: str, tok: str, number: int, at: int) -> int:
    """0-based index of an OBJ reference (1-based, or negative = counted back from the last)."""
    try:
        i = int(text)
    except ValueError:
        raise InputError(f"face corner {tok!r}: {text!r} is not a {what} index", line=number, column=at + 1) from None
    resolved = i - 1 if i > 0 else count + i
    if i == 0 or not 0 <= resolved < count:
        raise InputError(
            f"face corner {tok!r}: {what} {i} does not exist ({count} defined so far)", line=number, column=at + 1
        )
    return resolved


def _smoothing(values: list[str], raw: str, number: int) -> int:
    word = values[0] if values else "off"
    if word.lower() == "off":
        return 0
    try:
        group = int(word)
    except ValueError:
        raise InputError(
            f"s {word!r}: expected a group number or off", line=number, column=raw.find(word) + 1
        ) from None
    return 0 if group <= 0 else 1 << ((group - 1) % 32)


def build_meshes(data: ObjData) -> list[Mesh]:
    """One engine mesh per group with faces; vertices per (position, texcoord) pair."""
    meshes: list[Mesh] = []
    taken: set[str] = set()
    for g in data.groups:
        if not g.corners:
            continue
        tris, mats, smooth = [], [], []
        for corners, material, s in zip(g.corners, g.material, g.smoothing, strict=True):
            for k in range(1, len(corners) - 1):
                tris.append((corners[0], corners[k], corners[k + 1]))
                mats.append(material)
                smooth.append(s)
        pairs = np.array(tris, dtype=np.int64).reshape(-1, 2)
        uniq, inverse = np.unique(pairs, axis=0, return_inverse=True)
        vertices = data.positions[uniq[:, 0]] @ Y_UP_TO_Z_UP[:3, :3].T
        mapped = bool(np.any(uniq[:, 1] >= 0))
        uv = np.where(uniq[:, 1:2] >= 0, data.uvs[np.maximum(uniq[:, 1], 0)], 0.0) if mapped else None
        names = list(dict.fromkeys(m for m in mats if m is not None))
        face_material = np.array([names.index(m) if m is not None else -1 for m in mats], np.int32)
        meshes.append(
            Mesh(
                unique_name(g.name, taken),
                vertices,
                inverse.reshape(-1, 3).astype(np.int32),
                uv=uv,
                materials=names,
                face_material=face_material,
                smoothing=np.array(smooth, np.uint32) if data.smoothing_given else np.ones(len(mats), np.uint32),
            )
        )
    return meshes


def load_obj(path: str | Path) -> ImportedScene:
    """An OBJ file with its MTL libraries and their textures, read from beside it."""
    path = Path(path)
    try:
        data = parse_obj(_text(path))
    except InputError as e:
        raise (e if e.file is not None else e.at(path)) from None
    scene = ImportedScene(meshes=build_meshes(data), ambient=np.full(3, AMBIENT), source=path)
    materials: dict[str, MtlMaterial] = {}
    for name, line in data.mtllibs:
        mtl_path = path.parent / name
        if not mtl_path.is_file():
            raise InputError(f"mtllib {name!r}: no such file beside the OBJ", path, line, 1)
        try:
            library = parse_mtl(_text(mtl_path))
        except InputError as e:
            raise e.at(mtl_path) from None
        materials |= library
        # each library's textures are found beside that library, and loaded once
        scene.textures |= material_textures(library, functools.partial(_texture, mtl_path))
    used = {n for m in scene.meshes for n in m.materials}
    missing = sorted(used - set(materials))
    if missing:
        scene.notes.append(f"materials not in any MTL library, drawn in default colours: {', '.join(missing)}")
    return scene


def _text(path: Path) -> str:
    """An OBJ or MTL file as text: NUL bytes refused at their position, a UTF-8 byte-order mark dropped."""
    return read_bytes(path, text=True).decode("utf-8-sig", errors="replace")


def _texture(mtl_path: Path, material: MtlMaterial):
    image = mtl_path.parent / str(material.texture)
    if not image.is_file():
        raise InputError(
            f"map_Kd {material.texture!r} of material {material.name!r}: no such file",
            mtl_path,
            material.texture_line,
            1,
        )
    return load_texture(image)
