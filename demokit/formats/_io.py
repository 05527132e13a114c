"""The one place the formats package touches the file system.

Every file is read with a size limit, checked before reading, so a huge or endless input
(a 2 GB file of zero bytes, a device) costs a clean error, not memory proportional to a
multiple of its size. Text formats also refuse NUL bytes (no 1990s text export holds
one: it is a binary or zero-filled file) and accept a UTF-8 byte-order mark.
"""

from __future__ import annotations

import os
from pathlib import Path

from demokit.errors import InputError

#: The largest scene, animation or mesh file read (the real ones are well under 1 MB).
MAX_FILE_BYTES = 256 * 2**20
_BOM = b"\xef\xbb\xbf"


def read_bytes(path: Path, limit: int = MAX_FILE_BYTES, text: bool = False) -> bytes:
    """The file's bytes, or an InputError naming it (missing, a directory, unreadable, over
    ``limit``; with ``text``, one holding a NUL byte, reported at its line and column)."""
    too_big = InputError(f"file is larger than {limit / 2**20:.0f} MB: too big for this format", file=path)
    try:
        with open(path, "rb") as f:
            if os.fstat(f.fileno()).st_size > limit:
                raise too_big
            data = f.read(limit + 1)  # a device or pipe has no size: read one byte past the limit
    except FileNotFoundError:
        raise InputError("no such file", file=path) from None
    except IsADirectoryError:
        raise InputError("is a directory, expected a file", file=path) from None
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", file=path) from None
    if len(data) > limit:
        raise too_big
    nul = data.find(b"\0") if text else -1
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        column = nul - (data.rfind(b"\n", 0, nul) + 1) + 1
        raise InputError("NUL byte in a text file: expected text (a binary or zero-filled file?)", path, line, column)
    return data


def read_text(path: Path, limit: int = MAX_FILE_BYTES) -> str:
    """A 3D Studio text export as a string: DOS code pages map byte for byte through latin-1
    (names survive unchanged); a leading UTF-8 byte-order mark is dropped."""
    return read_bytes(path, limit, text=True).removeprefix(_BOM).decode("latin-1")
