"""The one place the formats package touches the file system."""

from __future__ import annotations

from pathlib import Path

from demokit.errors import InputError


def read_bytes(path: Path) -> bytes:
    """The file's bytes, or an InputError naming it (missing, a directory, unreadable)."""
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise InputError("no such file", file=path) from None
    except IsADirectoryError:
        raise InputError("is a directory, expected a file", file=path) from None
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", file=path) from None
