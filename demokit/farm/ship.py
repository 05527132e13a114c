"""A demo's files as one archive (``demokit pack``'s), for workers that share no disk with the client."""

from __future__ import annotations

import hashlib
from pathlib import Path

from demokit.errors import InputError, InputErrors
from demokit.pack import archive_bytes, collect


def demo_archive(demo) -> bytes:
    """The packed script, assets and plugin files of ``demo``; InputErrors if it cannot travel."""
    found = collect(Path(demo.path), demo.assets)
    if found.problems:
        raise InputErrors([InputError(f"cannot ship the demo to the workers: {p}") for p in found.problems])
    return archive_bytes(found)


def digest(archive: bytes) -> str:
    """The archive's identity: a worker opens each archive once."""
    return hashlib.sha256(archive).hexdigest()
