"""The one place the formats package touches the file system.

Every file is read in bounded pieces with a size limit, so a huge or endless input
(a 2 GB file of zero bytes, a device) costs a clean error, not memory proportional to a
multiple of its size. Text formats also refuse NUL bytes (no 1990s text export holds
one: it is a binary or zero-filled file) and accept a UTF-8 byte-order mark.
"""

from __future__ import annotations

from pathlib import Path

from demokit.errors import InputError

#: The largest scene, animation or mesh file read (the real ones are well under 1 MB).
MAX_FILE_BYTES = 256 * 2**20
_PIECE = 2**20
_BOM = b"\xef\xbb\xbf"


def _megabytes(n: int) -> str:
    return f"{n / 2**20:.0f} MB"


def read_bytes(path: Path, limit: int = MAX_FILE_BYTES, text: bool = False) -> bytes:
    """The file's bytes, or an InputError naming it (missing, a directory, unreadable, too big;
    with ``text``, a NUL byte, reported at its line and column before the rest is read)."""
    pieces: list[bytes] = []
    size = 0
    try:
        with open(path, "rb") as f:
            while piece := f.read(_PIECE):
                if text and b"\0" in piece:
                    _nul_error(b"".join(pieces) + piece, size + piece.index(b"\0"))
                size += len(piece)
                if size > limit:
                    raise InputError(f"file is larger than {_megabytes(limit)}: too big for this format", file=path)
                pieces.append(piece)
    except FileNotFoundError:
        raise InputError("no such file", file=path) from None
    except IsADirectoryError:
        raise InputError("is a directory, expected a file", file=path) from None
    except InputError as e:
        raise e.at(path) from None
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", file=path) from None
    return b"".join(pieces)


def _nul_error(data: bytes, offset: int) -> None:
    line = data.count(b"\n", 0, offset) + 1
    column = offset - (data.rfind(b"\n", 0, offset) + 1) + 1
    raise InputError(
        "NUL byte in a text file: expected text (is this a binary or zero-filled file?)", None, line, column
    )


def read_text(path: Path, limit: int = MAX_FILE_BYTES) -> str:
    """A 3D Studio text export as a string: DOS code pages map byte for byte through latin-1
    (names survive unchanged); a leading UTF-8 byte-order mark is dropped."""
    data = read_bytes(path, limit, text=True)
    return data.removeprefix(_BOM).decode("latin-1")
