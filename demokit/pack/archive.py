"""Write a :class:`Collection` as a zip archive with its manifest.

Entries are sorted, dated 1980-01-01 and given mode 0644, so the same demo always packs
to the same bytes (a render farm can key caches on the archive's hash). Each file is
hashed while it is copied, so the manifest describes exactly the bytes in the archive.
"""

from __future__ import annotations

import hashlib
import io
import zipfile
from pathlib import Path
from typing import BinaryIO

from demokit import __version__, atomic
from demokit.pack.collect import Collection
from demokit.pack.manifest import Entry, Manifest

MANIFEST = "demokit-pack.json"
_CHUNK = 1 << 20
_EPOCH = (1980, 1, 1, 0, 0, 0)


def _info(name: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name, date_time=_EPOCH)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o100644 << 16  # a regular file, rw-r--r--
    return info


def _copy(zf: zipfile.ZipFile, name: str, source: Path) -> Entry:
    digest, size = hashlib.sha256(), 0
    with source.open("rb") as src, zf.open(_info(name), "w", force_zip64=True) as dst:
        while chunk := src.read(_CHUNK):
            digest.update(chunk)
            size += len(chunk)
            dst.write(chunk)
    return Entry(name, size, digest.hexdigest())


def _write(collection: Collection, out: BinaryIO) -> None:
    if collection.problems:
        raise ValueError("a collection with problems cannot be written: " + "; ".join(collection.problems))
    with zipfile.ZipFile(out, "w") as zf:
        entries = [_copy(zf, name, collection.files[name]) for name in sorted(collection.files)]
        manifest = Manifest(
            collection.script,
            __version__,
            entries,
            sorted(collection.folders),
            collection.effects,
            dict(sorted(collection.packages.items())),
        )
        zf.writestr(_info(MANIFEST), manifest.to_json())


def write_archive(collection: Collection, path: str | Path) -> None:
    """Write the archive to ``path`` atomically (a failure leaves no partial file)."""
    with atomic.replacing(path) as tmp, tmp.open("wb") as out:
        _write(collection, out)


def archive_bytes(collection: Collection) -> bytes:
    """The archive as bytes (to send to another process or machine)."""
    buf = io.BytesIO()
    _write(collection, buf)
    return buf.getvalue()
