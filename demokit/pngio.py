"""Write and read 8-bit palette PNGs with nothing but zlib, keeping the palette intact."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from demokit import atomic
from demokit.errors import InputError

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def encode_indexed(pixels: np.ndarray, palette: np.ndarray, level: int = 6) -> bytes:
    """PNG bytes of an (H, W) uint8 index image with a (256, 3) palette (colour type 3)."""
    h, w = pixels.shape
    raw = np.zeros((h, w + 1), dtype=np.uint8)
    raw[:, 1:] = pixels
    header = struct.pack(">IIBBBBB", w, h, 8, 3, 0, 0, 0)
    return b"".join(
        [
            _SIGNATURE,
            _chunk(b"IHDR", header),
            _chunk(b"PLTE", np.ascontiguousarray(palette, dtype=np.uint8).tobytes()),
            _chunk(b"IDAT", zlib.compress(raw.tobytes(), level)),
            _chunk(b"IEND", b""),
        ]
    )


def write_indexed(path: str | Path, pixels: np.ndarray, palette: np.ndarray) -> None:
    """Write an 8-bit PNG atomically: a failure leaves no half-written file behind."""
    atomic.write_bytes(path, encode_indexed(pixels, palette))


def read_indexed(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read an 8-bit palette PNG written by :func:`write_indexed` (or any non-interlaced one)."""
    data = Path(path).read_bytes()
    if not data.startswith(_SIGNATURE):
        raise InputError("not a PNG file (bad signature)", path)
    pos, idat, palette, w, h = 8, [], None, 0, 0
    while pos + 8 <= len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if (depth, ctype, interlace) != (8, 3, 0):
                raise InputError(f"PNG is depth {depth} colour type {ctype}; expected an 8-bit palette image", path)
        elif kind == b"PLTE":
            palette = np.zeros((256, 3), dtype=np.uint8)
            entries = np.frombuffer(body, dtype=np.uint8).reshape(-1, 3)
            palette[: len(entries)] = entries
        elif kind == b"IDAT":
            idat.append(body)
    if palette is None or not idat:
        raise InputError("PNG has no palette or no image data", path)
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), dtype=np.uint8).reshape(h, w + 1)
    if np.any(raw[:, 0] != 0):
        raise InputError("PNG rows use filters; only unfiltered 8-bit palette PNGs are read here", path)
    return raw[:, 1:].copy(), palette
