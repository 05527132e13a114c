"""Open a packed demo safely: check everything, then unpack into a private temporary folder.

An archive is untrusted input. Before a byte is written: every entry name must be a
plain relative path (no ``..``, no absolute or drive paths, no backslashes), no entry may
be a link or special file, the entries must be exactly the manifest's files, and their
sizes must match the manifest and stay within :class:`Limits`. While unpacking, no entry
may produce more bytes than it declared, and each file's SHA-256 must match. Files are
created with ``O_EXCL | O_NOFOLLOW`` in a fresh ``mkdtemp`` folder (mode 0700); on any
error that folder is removed and one :class:`InputError` names the archive and entry.
"""

from __future__ import annotations

import atexit
import hashlib
import io
import os
import shutil
import stat
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from demokit import plugins
from demokit.errors import InputError
from demokit.pack.archive import MANIFEST
from demokit.pack.manifest import Entry, Manifest, ManifestError, parse, safe_name

_CHUNK = 1 << 20


@dataclass(frozen=True)
class Limits:
    """How much an archive may unpack to: refused before anything is written when exceeded."""

    total_bytes: int = 4 << 30
    entries: int = 10_000
    manifest_bytes: int = 1 << 20


def _entry_problem(info: zipfile.ZipInfo) -> str | None:
    mode = info.external_attr >> 16
    kind = stat.S_IFMT(mode)
    if not safe_name(info.filename.removesuffix("/") if info.is_dir() else info.filename):
        return "entry name is not a plain relative path (absolute, '..', drive or backslash)"
    if kind == stat.S_IFLNK:
        return "entry is a symbolic link"
    if kind not in (0, stat.S_IFREG, stat.S_IFDIR):
        return "entry is not a regular file"
    if info.flag_bits & 0x1:
        return "entry is encrypted"
    return None


def _read_manifest(zf: zipfile.ZipFile, limits: Limits) -> Manifest:
    try:
        info = zf.getinfo(MANIFEST)
    except KeyError:
        raise ManifestError(f"no {MANIFEST}: not an archive written by demokit pack") from None
    if info.file_size > limits.manifest_bytes:
        raise ManifestError(f"{MANIFEST} is {info.file_size} bytes; at most {limits.manifest_bytes} expected")
    with zf.open(info) as f:
        raw = f.read(limits.manifest_bytes + 1)
    if len(raw) > limits.manifest_bytes:
        raise ManifestError(f"{MANIFEST} is larger than it says")
    return parse(raw)


def _check_entries(zf: zipfile.ZipFile, manifest: Manifest, limits: Limits) -> dict[str, zipfile.ZipInfo]:
    """The zip's files by name, after checking names, kinds and sizes against the manifest."""
    infos = zf.infolist()
    if len(infos) > limits.entries:
        raise ManifestError(f"{len(infos)} entries; at most {limits.entries} expected")
    files: dict[str, zipfile.ZipInfo] = {}
    for info in infos:
        problem = _entry_problem(info)
        if problem:
            raise ManifestError(f"entry {info.filename!r}: {problem}")
        if info.filename in files:
            raise ManifestError(f"entry {info.filename!r} appears twice")
        if not info.is_dir() and info.filename != MANIFEST:
            files[info.filename] = info
    listed = {e.path: e for e in manifest.files}
    for name in files.keys() - listed.keys():
        raise ManifestError(f"entry {name!r} is not in the manifest")
    for name in listed.keys() - files.keys():
        raise ManifestError(f"file {name!r} of the manifest is missing from the archive")
    for name, entry in listed.items():
        if files[name].file_size != entry.size:
            raise ManifestError(f"entry {name!r}: {files[name].file_size} bytes, the manifest says {entry.size}")
    total = sum(e.size for e in manifest.files)
    if total > limits.total_bytes:
        raise ManifestError(f"unpacks to {total} bytes; at most {limits.total_bytes} allowed")
    return files


def _extract(zf: zipfile.ZipFile, info: zipfile.ZipInfo, entry: Entry, root: Path) -> None:
    target = root.joinpath(*entry.path.split("/"))
    target.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(
        target, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_BINARY", 0), 0o600
    )
    digest, size = hashlib.sha256(), 0
    with os.fdopen(fd, "wb") as out, zf.open(info) as src:
        while chunk := src.read(min(_CHUNK, entry.size - size + 1)):
            size += len(chunk)
            if size > entry.size:
                raise ManifestError(f"entry {entry.path!r} holds more than the {entry.size} bytes it declares")
            digest.update(chunk)
            out.write(chunk)
    if size != entry.size:
        raise ManifestError(f"entry {entry.path!r} holds {size} bytes, not the {entry.size} it declares")
    if digest.hexdigest() != entry.sha256:
        raise ManifestError(f"entry {entry.path!r}: SHA-256 does not match the manifest (damaged or altered)")


def _missing_effects(manifest: Manifest, script: Path) -> list[InputError]:
    registry = plugins.registry(script.parent)
    errors = []
    for name, origin in sorted(manifest.effects.items()):
        if name in registry.effects:
            continue
        if "package" in origin:
            pin = f"{origin['package']}=={origin['version']}" if origin.get("version") else origin["package"]
            how = (
                f"it comes from package {origin['package']!r} {origin.get('version', '')}".rstrip()
                + f"; pip install '{pin}'"
            )
        else:
            how = f"its plugin {origin.get('plugin', '?')} did not load" + "".join(f"; {f}" for f in registry.failures)
        errors.append(InputError(f"the demo needs effect {name!r}, which is not installed: {how}", script.name))
    return errors


def _unpack(source: zipfile.ZipFile, root: Path, limits: Limits) -> Manifest:
    manifest = _read_manifest(source, limits)
    files = _check_entries(source, manifest, limits)
    for entry in manifest.files:
        _extract(source, files[entry.path], entry, root)
    for folder in manifest.folders:
        root.joinpath(*folder.split("/")).mkdir(parents=True, exist_ok=True)
    return manifest


def open_archive(
    source: str | Path | bytes,
    folder: str | Path | None = None,
    limits: Limits = Limits(),
    check_effects: bool = True,
) -> Path:
    """Check and unpack a packed demo; the path of its script, ready for ``load_demo``.

    It is unpacked into a new private folder inside ``folder`` (the caller removes
    ``folder``), or by default in the system temp folder, removed when the process exits.
    With ``check_effects``, an effect the demo needs that is not installed is an error
    naming the package to install. Every problem is an :class:`InputError`.
    """
    name = "<archive bytes>" if isinstance(source, bytes) else str(source)
    root = Path(tempfile.mkdtemp(prefix="demokit-pack-", dir=folder))
    try:
        with zipfile.ZipFile(io.BytesIO(source) if isinstance(source, bytes) else source) as zf:
            manifest = _unpack(zf, root, limits)
    except ManifestError as e:
        shutil.rmtree(root, ignore_errors=True)
        raise InputError(f"refused to open packed demo: {e}", name) from None
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError, ValueError) as e:
        shutil.rmtree(root, ignore_errors=True)
        raise InputError(f"cannot read packed demo: {type(e).__name__}: {e}", name) from None
    if folder is None:
        atexit.register(shutil.rmtree, root, True)
    script = root.joinpath(*manifest.script.split("/"))
    if check_effects:
        missing = _missing_effects(manifest, script)
        if missing:
            raise InputError("; ".join(e.message for e in missing), name)
    return script
