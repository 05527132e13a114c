"""glTF 2.0 containers and binary data: .glb chunks, buffers (data URIs, files), accessors.

pygltflib reads the JSON into typed objects; the binary side is checked here, because a
bad file must fail with its JSON path (``accessors[3]``), never with a numpy exception.
Every accessor comes out as a (count, width) float64 array, normalised integers scaled
to -1..1 / 0..1 as the spec says, sparse substitutions applied.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
import urllib.parse
from collections.abc import Callable
from typing import Any

import numpy as np

from demokit.errors import InputError

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942

COMPONENTS: dict[int, type] = {
    5120: np.int8,
    5121: np.uint8,
    5122: np.int16,
    5123: np.uint16,
    5125: np.uint32,
    5126: np.float32,
}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
COMPONENT_NAMES = {5120: "BYTE", 5121: "UNSIGNED_BYTE", 5122: "SHORT", 5123: "UNSIGNED_SHORT"}
COMPONENT_NAMES |= {5125: "UNSIGNED_INT", 5126: "FLOAT"}
#: Normalised integers are divided by their type's largest value (signed ones clamp at -1).
NORMALISED_MAX = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0, 5125: 4294967295.0}

#: An accessor without a bufferView is all zeros; this caps what a tiny file can allocate.
MAX_IMPLICIT_COUNT = 1 << 22

#: Reads a file named by a relative URI (beside the .gltf), or raises InputError.
Resolver = Callable[[str], bytes]


def split_glb(data: bytes) -> tuple[str, bytes | None]:
    """(JSON text, BIN chunk or None) of a binary glTF; every length is checked."""
    if len(data) < 20:
        raise InputError(f"truncated .glb: {len(data)} bytes, a header and a JSON chunk need at least 20")
    magic, version, length = struct.unpack_from("<4sII", data)
    if magic != GLB_MAGIC:
        raise InputError(f"not a binary glTF: starts with {magic!r}, expected {GLB_MAGIC!r}")
    if version != 2:
        raise InputError(f"binary glTF version {version}: expected 2")
    if length > len(data):
        raise InputError(f"truncated .glb: header says {length} bytes, the file has {len(data)}")
    chunks: list[tuple[int, bytes]] = []
    at = 12
    while at < length:
        if at + 8 > length:
            raise InputError(f"truncated .glb: chunk header at byte {at} runs past the end ({length})")
        size, kind = struct.unpack_from("<II", data, at)
        if at + 8 + size > length:
            raise InputError(f"truncated .glb: chunk at byte {at} needs {size} bytes, {length - at - 8} are left")
        chunks.append((kind, data[at + 8 : at + 8 + size]))
        at += 8 + size
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise InputError("binary glTF: the first chunk must be JSON")
    binary = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == CHUNK_BIN else None
    return chunks[0][1].decode("utf-8", errors="replace"), binary


def parse_json(text: str):
    """The glTF document as pygltflib objects; bad JSON names its line and column."""
    import pygltflib

    try:
        raw = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"not valid JSON: {e.msg}", line=e.lineno, column=e.colno) from None
    if not isinstance(raw, dict):
        raise InputError(f"glTF JSON must be an object, got {type(raw).__name__}")
    version = str((raw.get("asset") or {}).get("version", ""))
    if not version.startswith("2."):
        raise InputError(f"asset.version {version or '(missing)'!r}: expected a glTF 2.x file")
    try:
        return pygltflib.GLTF2.from_json(text, infer_missing=True)
    except (TypeError, ValueError, KeyError, AttributeError) as e:
        raise InputError(f"malformed glTF JSON: {e}") from None


def decode_data_uri(uri: str, where: str) -> bytes:
    """The bytes of a ``data:...;base64,`` URI."""
    header, sep, payload = uri.partition(",")
    if not sep or not header.endswith(";base64"):
        raise InputError(f"{where}.uri: data URI is not base64 (expected 'data:<type>;base64,...')")
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        raise InputError(f"{where}.uri: data URI payload is not valid base64") from None


def read_uri(uri: str, where: str, resolve: Resolver) -> bytes:
    """Bytes of a data URI or of a file beside the glTF (percent-decoded relative path)."""
    if uri.startswith("data:"):
        return decode_data_uri(uri, where)
    if "://" in uri:
        raise InputError(f"{where}.uri {uri!r}: only data URIs and relative file paths are supported")
    try:
        return resolve(urllib.parse.unquote(uri))
    except InputError as e:
        raise InputError(f"{e.message}, named by {where}.uri", e.file) from None


class Document:
    """A parsed glTF with its buffers loaded; hands out checked arrays."""

    def __init__(self, gltf: Any, binary: bytes | None, resolve: Resolver):
        self.gltf = gltf
        self.resolve = resolve
        self.buffers: list[bytes] = []
        for i, buf in enumerate(gltf.buffers or []):
            where = f"buffers[{i}]"
            if buf.uri is None:
                if i != 0 or binary is None:
                    raise InputError(f"{where}: no uri and no .glb BIN chunk to use")
                data = binary
            else:
                data = read_uri(buf.uri, where, resolve)
            need = _int(buf.byteLength, f"{where}.byteLength")
            if len(data) < need:
                raise InputError(f"{where}: holds {len(data)} bytes, byteLength says {need}")
            self.buffers.append(data)

    def item(self, kind: str, index: Any, where: str) -> Any:
        """``gltf.<kind>[index]``, or an error naming the reference that points nowhere."""
        items = getattr(self.gltf, kind) or []
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
            raise InputError(f"{where}: {kind}[{index}] does not exist ({len(items)} {kind})")
        return items[index]

    def view_bytes(self, index: int, where: str) -> tuple[bytes, int | None]:
        """(bytes of bufferViews[index], byteStride)."""
        view = self.item("bufferViews", index, where)
        at = f"bufferViews[{index}]"
        buf = self.item("buffers", view.buffer, f"{at}.buffer")
        data = self.buffers[view.buffer]
        start = _int(view.byteOffset or 0, f"{at}.byteOffset")
        length = _int(view.byteLength, f"{at}.byteLength")
        if start + length > len(data):
            raise InputError(
                f"{at}: bytes {start}..{start + length} run past the end of buffers[{view.buffer}] "
                f"({len(data)} bytes{', byteLength ' + str(buf.byteLength) if buf.byteLength else ''})"
            )
        return data[start : start + length], view.byteStride

    def accessor(self, index: Any, where: str, types: tuple[str, ...] | None = None) -> np.ndarray:
        """accessors[index] as (count, width) float64; ``where`` says who refers to it."""
        acc = self.item("accessors", index, where)
        at = f"accessors[{index}] ({where})"
        if acc.type not in WIDTHS or (types and acc.type not in types):
            raise InputError(f"{at}: type {acc.type!r}, expected {' or '.join(types or tuple(WIDTHS))}")
        if acc.componentType not in COMPONENTS:
            raise InputError(f"{at}: componentType {acc.componentType!r}, expected one of {sorted(COMPONENTS)}")
        count = _int(acc.count, f"{at}.count")
        dtype = np.dtype(COMPONENTS[acc.componentType]).newbyteorder("<")
        width = WIDTHS[acc.type]
        if acc.bufferView is None:
            if count > MAX_IMPLICIT_COUNT:
                raise InputError(f"{at}: {count} values without a bufferView (at most {MAX_IMPLICIT_COUNT})")
            values = np.zeros((count, width), dtype=dtype)
        else:
            values = self._strided(acc, index, at, count, dtype, width)
        if acc.sparse is not None:
            values = self._sparse(acc, at, values, dtype, width)
        out = values.astype(np.float64)
        if acc.normalized and acc.componentType != 5126:
            out = np.maximum(out / NORMALISED_MAX[acc.componentType], -1.0)
        return out

    def _strided(self, acc, index: int, at: str, count: int, dtype: np.dtype, width: int) -> np.ndarray:
        data, stride = self.view_bytes(acc.bufferView, f"{at}.bufferView")
        elem = dtype.itemsize * width
        stride = stride or elem
        offset = _int(acc.byteOffset or 0, f"{at}.byteOffset")
        need = offset + stride * (count - 1) + elem if count else 0
        if need > len(data):
            raise InputError(
                f"{at}: {count} × {acc.type} {COMPONENT_NAMES[acc.componentType]} need {need} bytes "
                f"of bufferViews[{acc.bufferView}], it has {len(data)}"
            )
        if stride < elem:
            raise InputError(f"{at}: byteStride {stride} is smaller than one element ({elem} bytes)")
        raw = (
            np.frombuffer(data, dtype=np.uint8, count=need - offset, offset=offset) if count else np.zeros(0, np.uint8)
        )
        rows = np.lib.stride_tricks.as_strided(raw, shape=(count, elem), strides=(stride, 1)) if count else raw
        return np.ascontiguousarray(rows).view(dtype).reshape(count, width)

    def _sparse(self, acc, at: str, values: np.ndarray, dtype: np.dtype, width: int) -> np.ndarray:
        sp = acc.sparse
        n = _int(sp.count, f"{at}.sparse.count")
        idx_type = COMPONENTS.get(sp.indices.componentType)
        if idx_type not in (np.uint8, np.uint16, np.uint32):
            raise InputError(f"{at}.sparse.indices: componentType {sp.indices.componentType!r} is not unsigned")
        idx = self._packed(sp.indices, np.dtype(idx_type), n, 1, f"{at}.sparse.indices").reshape(-1)
        if n and int(idx.max()) >= len(values):
            raise InputError(f"{at}.sparse.indices: index {int(idx.max())} is past the count {len(values)}")
        out = values.copy()
        out[idx.astype(np.int64)] = self._packed(sp.values, dtype, n, width, f"{at}.sparse.values")
        return out

    def _packed(self, part, dtype: np.dtype, n: int, width: int, at: str) -> np.ndarray:
        data, _ = self.view_bytes(part.bufferView, f"{at}.bufferView")
        offset = _int(part.byteOffset or 0, f"{at}.byteOffset")
        need = offset + n * width * np.dtype(dtype).itemsize
        if need > len(data):
            raise InputError(f"{at}: needs {need} bytes of bufferViews[{part.bufferView}], it has {len(data)}")
        return np.frombuffer(data, dtype=np.dtype(dtype).newbyteorder("<"), count=n * width, offset=offset).reshape(
            n, width
        )


def _int(value: Any, where: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise InputError(f"{where}: {value!r}, expected a whole number >= 0")
    return value
