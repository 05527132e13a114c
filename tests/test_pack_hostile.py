"""Opening packed demos is safe: hand-made hostile archives are refused before anything escapes."""

import hashlib
import io
import json
import stat
import zipfile
from pathlib import Path

import pytest

from demokit.errors import InputError
from demokit.pack import MANIFEST, Limits, open_archive, unpack

SCRIPT = b"clips:\n  - {effect: solid, start: 0, end: 1}\n"


def manifest_for(contents: dict[str, bytes], **override) -> bytes:
    data = {
        "format": 1,
        "demokit": "0.1.0",
        "script": "demo.yaml",
        "folders": [],
        "files": [{"path": n, "size": len(b), "sha256": hashlib.sha256(b).hexdigest()} for n, b in contents.items()],
        "effects": {},
        "packages": {},
    }
    data.update(override)
    return json.dumps(data).encode()


def zip_of(entries: list[tuple[str | zipfile.ZipInfo, bytes]], manifest: bytes | None) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in entries:
            zf.writestr(name, data)
        if manifest is not None:
            zf.writestr(MANIFEST, manifest)
    return buf.getvalue()


def honest(files: dict[str, bytes]) -> bytes:
    return zip_of(list(files.items()), manifest_for(files))


@pytest.fixture
def unpack_dir(tmp_path: Path) -> Path:
    folder = tmp_path / "unpack"
    folder.mkdir()
    return folder


def refused(data: bytes, folder: Path, match: str, **kw) -> None:
    """The archive is refused with ``match`` in one line, and nothing is left in ``folder``."""
    with pytest.raises(InputError, match=match) as e:
        open_archive(data, folder=folder, **kw)
    assert "\n" not in str(e.value)
    assert list(folder.iterdir()) == []


def test_an_honest_archive_opens(unpack_dir):
    script = open_archive(honest({"demo.yaml": SCRIPT, "data/a.bin": b"abc"}), folder=unpack_dir)
    assert script.read_bytes() == SCRIPT and (script.parent / "data" / "a.bin").read_bytes() == b"abc"
    assert stat.S_IMODE(script.parent.stat().st_mode) == 0o700  # a private folder


@pytest.mark.parametrize("evil", ["../evil.txt", "data/../../evil.txt", "/tmp/evil.txt", "C:/evil.txt", "..\\evil.txt"])
def test_zip_slip_names_are_refused_in_the_zip_and_in_the_manifest(unpack_dir, tmp_path, evil):
    files = {"demo.yaml": SCRIPT}
    entry = zipfile.ZipInfo("x")
    entry.filename = evil  # ZipInfo() would clean the name; a hostile archive does not
    refused(zip_of([("demo.yaml", SCRIPT), (entry, b"pwned")], manifest_for(files)), unpack_dir, "plain relative path")
    refused(
        zip_of([("demo.yaml", SCRIPT)], manifest_for({**files, evil: b"pwned"})),
        unpack_dir,
        "expected a relative archive name",
    )
    assert not (tmp_path / "evil.txt").exists() and not Path("/tmp/evil.txt").exists()


def test_symlink_entries_are_refused(unpack_dir):
    link = zipfile.ZipInfo("data/passwd")
    link.external_attr = (stat.S_IFLNK | 0o777) << 16
    files = {"demo.yaml": SCRIPT, "data/passwd": b"/etc/passwd"}
    refused(zip_of([("demo.yaml", SCRIPT), (link, b"/etc/passwd")], manifest_for(files)), unpack_dir, "symbolic link")


def test_a_zip_bomb_is_refused_before_anything_is_unpacked(unpack_dir, monkeypatch):
    monkeypatch.setattr(unpack, "_extract", lambda *a: pytest.fail("unpacked before the sizes were checked"))
    bomb = bytes(64 << 20)  # 64 MiB of zeros: 64 KiB compressed
    data = honest({"demo.yaml": SCRIPT, "bomb.bin": bomb})
    assert len(data) < 1 << 20
    refused(data, unpack_dir, r"unpacks to \d+ bytes; at most 16777216 allowed", limits=Limits(total_bytes=16 << 20))


def test_a_manifest_that_understates_a_size_is_refused_before_unpacking(unpack_dir, monkeypatch):
    monkeypatch.setattr(unpack, "_extract", lambda *a: pytest.fail("unpacked before the sizes were checked"))
    big = bytes(1 << 20)
    lie = manifest_for({"demo.yaml": SCRIPT, "big.bin": b"small"})
    refused(zip_of([("demo.yaml", SCRIPT), ("big.bin", big)], lie), unpack_dir, "1048576 bytes, the manifest says 5")


def declare_size(data: bytes, name: bytes, size: int) -> bytes:
    """``data`` with ``name``'s uncompressed size set to ``size`` in its local and central headers."""
    out = bytearray(data)
    for sig, size_at, name_at in ((b"PK\x03\x04", 22, 30), (b"PK\x01\x02", 24, 46)):
        at = out.find(sig)
        while at != -1:
            if out[at + name_at : at + name_at + len(name)] == name:
                out[at + size_at : at + size_at + 4] = size.to_bytes(4, "little")
            at = out.find(sig, at + 4)
    return bytes(out)


def test_an_entry_holding_more_than_its_headers_say_is_refused(unpack_dir):
    lie = manifest_for({"demo.yaml": SCRIPT, "a.bin": b"x" * 10})
    data = declare_size(zip_of([("demo.yaml", SCRIPT), ("a.bin", b"x" * 100_000)], lie), b"a.bin", 10)
    assert zipfile.ZipFile(io.BytesIO(data)).getinfo("a.bin").file_size == 10
    refused(data, unpack_dir, "a.bin")


def test_a_wrong_hash_is_refused_and_the_folder_removed(unpack_dir):
    files = {"demo.yaml": SCRIPT, "a.bin": b"real"}
    tampered = json.loads(manifest_for(files))
    tampered["files"][1]["sha256"] = hashlib.sha256(b"fake").hexdigest()
    refused(zip_of(list(files.items()), json.dumps(tampered).encode()), unpack_dir, "SHA-256 does not match")


def test_entries_must_match_the_manifest_exactly(unpack_dir):
    files = {"demo.yaml": SCRIPT}
    refused(
        zip_of([("demo.yaml", SCRIPT), ("extra.py", b"x")], manifest_for(files)), unpack_dir, "'extra.py' is not in"
    )
    refused(zip_of([], manifest_for(files)), unpack_dir, "'demo.yaml' of the manifest is missing")
    with pytest.warns(UserWarning, match="Duplicate name"):
        twice = zip_of([("demo.yaml", SCRIPT), ("demo.yaml", SCRIPT)], manifest_for(files))
    refused(twice, unpack_dir, "appears twice")


@pytest.mark.parametrize(
    ("manifest", "match"),
    [
        (None, "no demokit-pack.json"),
        (b"{not json", "not valid JSON"),
        (b"[]", "expected a JSON object"),
        (manifest_for({"demo.yaml": SCRIPT}, format=99), "format: expected 1"),
        (manifest_for({"demo.yaml": SCRIPT}, script="other.yaml"), "'other.yaml' is not one of the files"),
        (manifest_for({"demo.yaml": SCRIPT}, files=[{"path": "demo.yaml", "size": -1, "sha256": "0" * 64}]), "size"),
        (b" " * (2 << 20), "at most 1048576 expected"),
    ],
)
def test_bad_manifests_are_refused(unpack_dir, manifest, match):
    refused(zip_of([("demo.yaml", SCRIPT)], manifest), unpack_dir, match)


def test_not_a_zip_and_a_missing_file_are_one_line_errors(unpack_dir, tmp_path):
    refused(b"this is not a zip", unpack_dir, "cannot read packed demo")
    with pytest.raises(InputError, match="cannot read packed demo"):
        open_archive(tmp_path / "nope.zip", folder=unpack_dir)
