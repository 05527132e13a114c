"""The manifest inside an archive: what it holds, and what it needs to play.

It is JSON with ``format`` (1), ``demokit`` (the version that packed it), ``script``
(the archive name to load), ``folders`` (the script's ``assets:`` folders), ``files``
(``path``, ``size``, ``sha256`` for every file), ``effects`` (where each one used comes
from) and ``packages`` (installed distributions it uses, with versions). Reading checks
its shape and every path in it, so an archive's claims can be trusted or refused.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Any

FORMAT = 1
_SHA256 = re.compile(r"[0-9a-f]{64}")


class ManifestError(ValueError):
    """A manifest that is not one demokit wrote (the message says what is wrong)."""


@dataclass(frozen=True)
class Entry:
    path: str
    size: int
    sha256: str


@dataclass
class Manifest:
    script: str
    demokit: str
    files: list[Entry] = field(default_factory=list)
    folders: list[str] = field(default_factory=list)
    effects: dict[str, dict[str, str]] = field(default_factory=dict)
    packages: dict[str, str] = field(default_factory=dict)

    def to_json(self) -> bytes:
        data = {
            "format": FORMAT,
            "demokit": self.demokit,
            "script": self.script,
            "folders": self.folders,
            "files": [{"path": e.path, "size": e.size, "sha256": e.sha256} for e in self.files],
            "effects": self.effects,
            "packages": self.packages,
        }
        return (json.dumps(data, indent=1, sort_keys=True) + "\n").encode()


def safe_name(name: str) -> bool:
    """A relative POSIX path with no ``..``, empty, ``.`` or drive parts and no backslashes."""
    parts = name.split("/")
    return (
        bool(name)
        and "\\" not in name
        and "\x00" not in name
        and ":" not in parts[0]
        and all(p not in ("", ".", "..") for p in parts)
    )


def _expect(ok: bool, what: str) -> None:
    if not ok:
        raise ManifestError(what)


def _strings(value: Any, what: str) -> dict[str, str]:
    _expect(
        isinstance(value, dict) and all(isinstance(v, str) for v in value.values()),
        f"{what}: expected a mapping of strings",
    )
    return dict(value)


def parse(raw: bytes) -> Manifest:
    """Read and check a manifest; ManifestError names the first thing wrong."""
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ManifestError(f"not valid JSON: {e}") from None
    _expect(isinstance(data, dict), "expected a JSON object")
    _expect(data.get("format") == FORMAT, f"format: expected {FORMAT}, got {data.get('format')!r}")
    script, version = data.get("script"), data.get("demokit")
    _expect(isinstance(script, str) and safe_name(script), f"script: expected a relative archive name, got {script!r}")
    _expect(isinstance(version, str), "demokit: expected a version string")
    files = []
    for i, item in enumerate(data.get("files") if isinstance(data.get("files"), list) else [None]):
        what = f"files[{i}]"
        _expect(isinstance(item, dict), f"{what}: expected an object with path, size and sha256")
        path, size, digest = item.get("path"), item.get("size"), item.get("sha256")
        _expect(
            isinstance(path, str) and safe_name(path), f"{what}.path: expected a relative archive name, got {path!r}"
        )
        _expect(type(size) is int and size >= 0, f"{what}.size: expected a whole number of bytes, got {size!r}")
        _expect(
            isinstance(digest, str) and _SHA256.fullmatch(digest) is not None, f"{what}.sha256: expected 64 hex digits"
        )
        files.append(Entry(path, size, digest))
    names = [e.path for e in files]
    _expect(len(set(names)) == len(names), "files: a path is listed twice")
    _expect(script in names, f"script: {script!r} is not one of the files")
    folders = data.get("folders", [])
    _expect(
        isinstance(folders, list) and all(isinstance(f, str) and safe_name(f) for f in folders),
        "folders: expected relative archive names",
    )
    effects = data.get("effects", {})
    _expect(isinstance(effects, dict), "effects: expected a mapping")
    return Manifest(
        script,
        version,
        files,
        list(folders),
        {str(k): _strings(v, f"effects.{k}") for k, v in effects.items()},
        _strings(data.get("packages", {}), "packages"),
    )
