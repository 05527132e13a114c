"""Reader for 3D Studio's binary .3DS files: meshes, lights, cameras and keyframer nodes.

A .3DS file is a tree of chunks: ``u16 id, u32 length`` (little-endian, the length
includes the 6-byte header), then the body, which may hold more chunks. Every length is
checked against its parent's end before anything is read, so a truncated or corrupt
file gives one :class:`InputError` naming the byte offset, never a read past the end.
Unknown chunks are skipped (the format grew over releases; skipping is what 3D Studio
itself does).

The keyframer (chunk 0xB000) is returned raw here — nodes with their tracks of keys —
and evaluated by :mod:`demokit.convert.keyframer`.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from demokit.errors import InputError
from demokit.formats._io import read_bytes
from demokit.formats.model import MAX_FRAMES, Camera, Light, Mesh, Scene, camera_problem, coordinate_problem
from demokit.spline import Tcb

# Chunk ids (names as in the 3D Studio developer notes of the time).
MAIN, EDITOR, KEYFRAMER = 0x4D4D, 0x3D3D, 0xB000
OBJECT, TRIMESH, LIGHT, CAMERA, OBJ_HIDDEN = 0x4000, 0x4100, 0x4600, 0x4700, 0x4010
VERTICES, FACES, FACE_MATERIAL, UVS, SMOOTHING, MESH_MATRIX = 0x4110, 0x4120, 0x4130, 0x4140, 0x4150, 0x4160
SPOTLIGHT = 0x4610
COLOR_F, COLOR_24, COLOR_LIN_24, COLOR_LIN_F = 0x0010, 0x0011, 0x0012, 0x0013
AMBIENT = 0x2100
SEGMENT = 0xB008
NODE_KINDS = {
    0xB001: "ambient",
    0xB002: "object",
    0xB003: "camera",
    0xB004: "target",
    0xB005: "light",
    0xB006: "spot_target",
    0xB007: "spot",
}
NODE_ID, NODE_HEADER, INSTANCE_NAME, PIVOT = 0xB030, 0xB010, 0xB011, 0xB013
#: Track chunk → (track name, floats per key value; None for a name, 0 for none).
TRACKS = {
    0xB020: ("position", 3),
    0xB021: ("rotation", 4),
    0xB022: ("scale", 3),
    0xB023: ("fov", 1),
    0xB024: ("roll", 1),
    0xB025: ("colour", 3),
    0xB026: ("morph", None),
    0xB027: ("hotspot", 1),
    0xB028: ("falloff", 1),
    0xB029: ("hide", 0),
}
NODE_HIDDEN = 0x0800
#: The optional key parameters in the order of their flag bits.
SPLINE_TERMS = ("tension", "continuity", "bias", "ease to", "ease from")
NO_PARENT = 0xFFFF


@dataclass
class StoredKey:
    """One key as the .3DS file stores it: frame, value floats (angle first for rotations:
    angle in radians, then the axis) or a name (morph tracks), and its shape."""

    frame: int
    value: tuple
    shape: Tcb = Tcb()


@dataclass
class RawTrack:
    """A track's flags (bits 0-1: 0 single, 2 repeat, 3 loop) and its keys."""

    flags: int
    keys: list[StoredKey]

    @property
    def mode(self) -> str:
        return {2: "repeat", 3: "loop"}.get(self.flags & 3, "single")


@dataclass
class Node:
    """One keyframer node: what it animates (``kind``, ``name``), where it hangs in the
    hierarchy (``node_id``, ``parent_id``, NO_PARENT for none) and its tracks."""

    kind: str
    name: str
    node_id: int
    parent_id: int
    flags: int = 0
    instance: str = ""
    pivot: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tracks: dict[str, RawTrack] = field(default_factory=dict)
    offset: int = 0

    @property
    def hidden(self) -> bool:
        return bool(self.flags & NODE_HIDDEN)


@dataclass
class Keyframer:
    """The keyframer: active segment (first and last frame) and its nodes in file order."""

    start: int = 0
    end: int = 0
    nodes: list[Node] = field(default_factory=list)


@dataclass
class ThreeDS:
    """A parsed .3DS file: the editor scene (world-space meshes), each mesh's local matrix
    (4, 3) in VUE row form, the keyframer, and which objects the editor hides."""

    scene: Scene
    matrices: dict[str, np.ndarray]
    keyframer: Keyframer
    hidden: set[str] = field(default_factory=set)


class _Reader:
    """Bounds-checked little-endian reads from one buffer, errors naming the byte offset."""

    def __init__(self, data: bytes, file: str | Path | None):
        self.data = data
        self.file = file

    def fail(self, offset: int, message: str) -> InputError:
        return InputError(f"byte {offset}: {message}", self.file)

    def need(self, offset: int, size: int, end: int, what: str) -> None:
        if offset + size > end:
            raise self.fail(offset, f"{what} needs {size} bytes but only {max(0, end - offset)} remain in its chunk")

    def unpack(self, fmt: str, offset: int, end: int, what: str) -> tuple:
        self.need(offset, struct.calcsize(fmt), end, what)
        return struct.unpack_from(fmt, self.data, offset)

    def floats(self, offset: int, count: int, end: int, what: str) -> np.ndarray:
        self.need(offset, 4 * count, end, what)
        with np.errstate(invalid="ignore"):  # a signalling NaN in a corrupt file is refused later, not warned about
            return np.frombuffer(self.data, "<f4", count, offset).astype(np.float64)

    def cstr(self, offset: int, end: int, what: str) -> tuple[str, int]:
        """A zero-terminated string and the offset after it."""
        stop = self.data.find(b"\0", offset, end)
        if stop < 0:
            raise self.fail(offset, f"{what} has no terminating zero byte before the chunk ends at byte {end}")
        return self.data[offset:stop].decode("latin-1"), stop + 1

    def chunks(self, start: int, end: int):
        """The (id, body start, body end) of each chunk between ``start`` and ``end``."""
        off = start
        while off < end:
            if off + 6 > end:
                raise self.fail(off, f"a chunk header needs 6 bytes but only {end - off} remain (file truncated?)")
            cid, length = struct.unpack_from("<HI", self.data, off)
            if length < 6:
                raise self.fail(off, f"chunk 0x{cid:04X} has length {length}, expected at least 6")
            if off + length > end:
                raise self.fail(
                    off,
                    f"chunk 0x{cid:04X} of {length} bytes runs past byte {end}, the end of its "
                    f"{'file' if end == len(self.data) else 'parent chunk'} (file truncated or corrupt)",
                )
            yield cid, off + 6, off + length
            off += length


def parse_3ds(data: bytes, file: str | Path | None = None) -> ThreeDS:
    """Parse the bytes of a .3DS file (``file`` names it in errors)."""
    r = _Reader(data, file)
    if len(data) < 6:
        raise r.fail(0, f"a .3DS file starts with a 6-byte chunk header; the file has {len(data)} bytes")
    cid, length = struct.unpack_from("<HI", data, 0)
    if cid != MAIN:
        raise r.fail(0, f"not a .3DS file: first chunk is 0x{cid:04X}, expected 0x4D4D")
    out = ThreeDS(Scene(source=Path(file) if file else None), {}, Keyframer())
    for cid, s, e in r.chunks(0, len(data)):
        if cid != MAIN:
            continue
        for sub, ss, se in r.chunks(s, e):
            if sub == EDITOR:
                _editor(r, ss, se, out)
            elif sub == KEYFRAMER:
                _keyframer(r, ss, se, out.keyframer)
    return out


def _colour(r: _Reader, s: int, e: int) -> np.ndarray | None:
    """The first colour sub-chunk (float or 24-bit) between s and e."""
    for cid, cs, ce in r.chunks(s, e):
        if cid in (COLOR_F, COLOR_LIN_F):
            return r.floats(cs, 3, ce, "a float colour")
        if cid in (COLOR_24, COLOR_LIN_24):
            return np.array(r.unpack("<3B", cs, ce, "a 24-bit colour"), dtype=np.float64) / 255.0
    return None


def _editor(r: _Reader, s: int, e: int, out: ThreeDS) -> None:
    for cid, cs, ce in r.chunks(s, e):
        if cid == AMBIENT:
            c = _colour(r, cs, ce)
            if c is not None:
                out.scene.ambient = c
        elif cid == OBJECT:
            name, body = r.cstr(cs, ce, "an object name")
            _object(r, name, body, ce, out)
    for m in out.scene.meshes:
        m.hidden = m.name in out.hidden


def _object(r: _Reader, name: str, s: int, e: int, out: ThreeDS) -> None:
    for cid, cs, ce in r.chunks(s, e):
        if cid == OBJ_HIDDEN:
            out.hidden.add(name)
        elif cid == TRIMESH:
            mesh, matrix = _trimesh(r, name, cs, ce)
            out.scene.meshes.append(mesh)
            out.matrices[name] = matrix
        elif cid == LIGHT:
            pos = r.floats(cs, 3, ce, "a light position")
            light = Light(name, pos)
            c = _colour(r, cs + 12, ce)
            if c is not None:
                light.colour = c
            for sub, ss, se in r.chunks(cs + 12, ce):
                if sub == SPOTLIGHT:
                    spot = r.floats(ss, 5, se, "a spotlight")
                    light.target, light.hotspot, light.falloff = spot[:3], float(spot[3]), float(spot[4])
            out.scene.lights.append(light)
        elif cid == CAMERA:
            v = r.floats(cs, 8, ce, "a camera")
            problem = "its numbers are not finite" if not np.isfinite(v).all() else camera_problem(v[:3], v[3:6], v[7])
            if problem is not None:
                raise r.fail(cs, f"camera {name!r}: {problem}")
            out.scene.cameras.append(Camera(name, v[:3], v[3:6], float(v[6]), float(v[7])))


def _trimesh(r: _Reader, name: str, s: int, e: int) -> tuple[Mesh, np.ndarray]:
    vertices = np.zeros((0, 3))
    faces = np.zeros((0, 3), np.int32)
    flags = np.zeros(0, np.uint16)
    uv = None
    matrix = np.vstack([np.eye(3), np.zeros(3)])
    materials: list[str] = []
    face_material: np.ndarray | None = None
    smoothing: np.ndarray | None = None
    faces_at = vertices_at = s
    for cid, cs, ce in r.chunks(s, e):
        if cid == VERTICES:
            vertices_at = cs + 2
            (n,) = r.unpack("<H", cs, ce, "a vertex count")
            vertices = r.floats(cs + 2, 3 * n, ce, f"{n} vertices").reshape(n, 3)
        elif cid == UVS:
            (n,) = r.unpack("<H", cs, ce, "a mapping count")
            uv = r.floats(cs + 2, 2 * n, ce, f"{n} mapping coordinates").reshape(n, 2)
        elif cid == MESH_MATRIX:
            matrix = r.floats(cs, 12, ce, "a mesh matrix").reshape(4, 3)
        elif cid == FACES:
            faces_at = cs + 2
            (n,) = r.unpack("<H", cs, ce, "a face count")
            r.need(cs + 2, 8 * n, ce, f"{n} faces")
            raw = np.frombuffer(r.data, "<u2", 4 * n, cs + 2).reshape(n, 4)
            faces, flags = raw[:, :3].astype(np.int32), raw[:, 3].copy()
            face_material = np.full(n, -1, np.int32)
            for sub, ss, se in r.chunks(cs + 2 + 8 * n, ce):
                if sub == FACE_MATERIAL:
                    mat, p = r.cstr(ss, se, "a face material name")
                    (k,) = r.unpack("<H", p, se, "a material face count")
                    r.need(p + 2, 2 * k, se, f"{k} material face indices")
                    idx = np.frombuffer(r.data, "<u2", k, p + 2).astype(np.int64)
                    if k and idx.max() >= n:
                        raise r.fail(
                            p + 2, f"object {name!r}: material {mat!r} names face {idx.max()}, but there are {n} faces"
                        )
                    if mat not in materials:
                        materials.append(mat)
                    face_material[idx] = materials.index(mat)
                elif sub == SMOOTHING:
                    r.need(ss, 4 * n, se, f"smoothing groups of {n} faces")
                    smoothing = np.frombuffer(r.data, "<u4", n, ss).copy()
    if len(faces) and faces.max() >= len(vertices):
        face = int(np.flatnonzero((faces >= len(vertices)).any(axis=1))[0])
        raise r.fail(
            faces_at + 8 * face,
            f"object {name!r}: face {face} uses vertex {faces[face].max()}, but there are {len(vertices)} vertices",
        )
    bad = coordinate_problem(vertices)
    if bad is not None:
        raise r.fail(
            vertices_at + 4 * bad,
            f"object {name!r}: vertex {bad // 3} has {'XYZ'[bad % 3]} = {vertices.flat[bad]:g}, out of range "
            "(coordinates must be finite and within ±1e7)",
        )
    if uv is not None and len(uv) != len(vertices):
        uv = None
    # Face flag bits 2, 1, 0 are the AB, BC, CA edge-visibility flags.
    edges = np.stack([(flags >> 2) & 1, (flags >> 1) & 1, flags & 1], axis=1).astype(bool)
    mesh = Mesh(name, vertices, faces, uv, materials, face_material, smoothing, edges)
    return mesh, matrix


def _keyframer(r: _Reader, s: int, e: int, kf: Keyframer) -> None:
    for cid, cs, ce in r.chunks(s, e):
        if cid == SEGMENT:
            kf.start, kf.end = r.unpack("<II", cs, ce, "the keyframer segment")
            if kf.end - kf.start >= MAX_FRAMES:
                raise r.fail(
                    cs,
                    f"the keyframer segment runs from frame {kf.start} to {kf.end}: more than {MAX_FRAMES} frames",
                )
        elif cid in NODE_KINDS:
            kf.nodes.append(_node(r, NODE_KINDS[cid], cs, ce, len(kf.nodes)))


def _node(r: _Reader, kind: str, s: int, e: int, index: int) -> Node:
    node = Node(kind, "", index, NO_PARENT, offset=s - 6)
    for cid, cs, ce in r.chunks(s, e):
        if cid == NODE_ID:
            (node.node_id,) = r.unpack("<H", cs, ce, "a node id")
        elif cid == NODE_HEADER:
            node.name, p = r.cstr(cs, ce, "a node name")
            node.flags, _, node.parent_id = r.unpack("<HHH", p, ce, "a node header")
        elif cid == INSTANCE_NAME:
            node.instance = r.cstr(cs, ce, "an instance name")[0]
        elif cid == PIVOT:
            node.pivot = r.floats(cs, 3, ce, "a pivot")
            bad = coordinate_problem(node.pivot)
            if bad is not None:
                raise r.fail(
                    cs + 4 * bad,
                    f"{kind} node {node.name!r}: pivot {'XYZ'[bad]} = {node.pivot[bad]:g}, out of range "
                    "(coordinates must be finite and within ±1e7)",
                )
        elif cid in TRACKS:
            name, size = TRACKS[cid]
            node.tracks[name] = _track(r, cs, ce, size, f"{kind} node {node.name!r} {name} track")
    return node


def _track(r: _Reader, s: int, e: int, size: int | None, what: str) -> RawTrack:
    flags, _, _, n = r.unpack("<HIII", s, e, f"the header of the {what}")
    p = s + 14
    keys = []
    for _ in range(n):
        frame, spline = r.unpack("<iH", p, e, f"a key of the {what}")
        p += 6
        params = [0.0] * 5
        for bit in range(5):
            if spline & (1 << bit):
                (params[bit],) = r.unpack("<f", p, e, f"a key parameter of the {what}")
                if not math.isfinite(params[bit]):
                    raise r.fail(
                        p,
                        f"a key of the {what} at frame {frame} has a {SPLINE_TERMS[bit]} of {params[bit]:g}: expected a finite number",
                    )
                p += 4
        if size is None:
            name, p = r.cstr(p, e, f"a morph target name in the {what}")
            value: tuple = (name,)
        else:
            numbers = r.floats(p, size, e, f"a key value of the {what}")
            bad = np.flatnonzero(~np.isfinite(numbers))
            if bad.size:
                raise r.fail(
                    p + 4 * int(bad[0]),
                    f"a key of the {what} at frame {frame} holds {numbers[bad[0]]:g}: expected a finite number",
                )
            value = tuple(float(x) for x in numbers)
            p += 4 * size
        keys.append(StoredKey(frame, value, Tcb(*params)))
    return RawTrack(flags, keys)


def load_3ds(path: str | Path) -> ThreeDS:
    """Read and parse a .3DS file."""
    path = Path(path)
    return parse_3ds(read_bytes(path), path)
