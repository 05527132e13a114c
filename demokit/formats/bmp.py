"""8-bit palettised Windows BMP → (pixels, palette), the texture format of the 1998 engine.

Reads uncompressed (BI_RGB) 8 bits per pixel, bottom-up or top-down, with a
BITMAPINFOHEADER (40 bytes), its V4/V5 successors or the OS/2 core header (12 bytes).
Other depths and RLE compression are refused by name: :func:`demokit.formats.load_texture`
reads those through pygame and quantises them instead.
"""

from __future__ import annotations

import struct

import numpy as np

from demokit.errors import InputError

_FILE_HEADER = 14
_COMPRESSION = {1: "RLE8", 2: "RLE4", 3: "BITFIELDS", 4: "JPEG", 5: "PNG", 6: "ALPHABITFIELDS"}


def is_8bit_bmp(data: bytes) -> bool:
    """True when ``data`` looks like a BMP that :func:`parse_bmp` reads (8 bpp, uncompressed)."""
    try:
        _header(data)
    except InputError:
        return False
    return True


def parse_bmp(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """(pixels (H, W) uint8 with row 0 the top of the image, palette (256, 3) uint8 RGB)."""
    width, height, top_down, pixel_offset, palette = _header(data)
    stride = (width + 3) & ~3  # rows are padded to 4 bytes
    size = stride * height
    if pixel_offset + size > len(data):
        raise InputError(
            f"truncated BMP: {width}x{height} pixels need {size} bytes from offset {pixel_offset}, "
            f"the file has {max(0, len(data) - pixel_offset)}"
        )
    rows = np.frombuffer(data, np.uint8, size, pixel_offset).reshape(height, stride)[:, :width]
    pixels = rows if top_down else rows[::-1]
    return np.ascontiguousarray(pixels), palette


def _header(data: bytes) -> tuple[int, int, bool, int, np.ndarray]:
    if len(data) < _FILE_HEADER + 4 or data[:2] != b"BM":
        raise InputError(
            f"not a BMP file: expected 'BM' at offset 0, got {data[:2]!r}"
            if len(data) >= 2
            else f"not a BMP file: only {len(data)} bytes"
        )
    pixel_offset = struct.unpack_from("<I", data, 10)[0]
    dib = struct.unpack_from("<I", data, _FILE_HEADER)[0]
    if dib == 12:
        if len(data) < _FILE_HEADER + 12:
            raise InputError(f"truncated BMP: header at offset {_FILE_HEADER} needs 12 bytes")
        width, height, planes, bpp = struct.unpack_from("<HHHH", data, _FILE_HEADER + 4)
        compression, colours, entry = 0, 0, 3
    elif dib in (40, 52, 56, 108, 124):
        if len(data) < _FILE_HEADER + 40:
            raise InputError(
                f"truncated BMP: header at offset {_FILE_HEADER} needs {dib} bytes, "
                f"the file has {len(data) - _FILE_HEADER}"
            )
        width, height, planes, bpp, compression = struct.unpack_from("<iiHHI", data, _FILE_HEADER + 4)
        colours = struct.unpack_from("<I", data, _FILE_HEADER + 32)[0]
        entry = 4
    else:
        raise InputError(f"unsupported BMP header size {dib} at offset {_FILE_HEADER} (expected 12, 40, 108 or 124)")
    if bpp != 8:
        raise InputError(
            f"BMP has {bpp} bits per pixel (header offset 28); only 8-bit palettised BMP is read "
            "directly: use load_texture to quantise it"
        )
    if compression != 0:
        name = _COMPRESSION.get(compression, str(compression))
        raise InputError(f"BMP compression {name} (header offset 30) is not supported: save it uncompressed")
    top_down = height < 0
    height = abs(height)
    if width <= 0 or height == 0 or planes != 1:
        raise InputError(f"bad BMP header at offset 18: width {width}, height {height}, planes {planes}")
    colours = colours or 256
    if colours > 256:
        raise InputError(f"BMP palette claims {colours} colours (header offset 46); 8-bit images have at most 256")
    palette_offset = _FILE_HEADER + dib
    end = palette_offset + colours * entry
    if end > len(data):
        raise InputError(f"truncated BMP: palette at offset {palette_offset} needs {colours * entry} bytes")
    if pixel_offset < end:
        raise InputError(
            f"bad BMP: pixel data offset {pixel_offset} (offset 10) points into the header or palette, "
            f"which end at {end}"
        )
    bgr = np.frombuffer(data, np.uint8, colours * entry, palette_offset).reshape(colours, entry)[:, 2::-1]
    palette = np.zeros((256, 3), np.uint8)
    palette[:colours] = bgr
    return width, height, top_down, pixel_offset, palette
