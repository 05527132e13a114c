"""demokit convert on bad options and hostile output folders: one line, the right exit code,
nothing left behind, no input ever written."""

import errno
import math
import os
import shutil
import struct
import subprocess
from contextlib import contextmanager
from pathlib import Path

import pytest

from demokit import atomic, cli


@pytest.fixture
def pcmag(shared_data, tmp_path) -> Path:
    src = tmp_path / "in" / "PCMAG.3DS"
    src.parent.mkdir()
    shutil.copy(shared_data / "pcu_199809" / "PCMAG.3DS", src)
    return src


def _convert(capsys, *args) -> tuple[int, str]:
    code = cli.main(["convert", *map(str, args)])
    err = capsys.readouterr().err
    assert "Traceback" not in err and "Warning" not in err
    return code, err


@pytest.mark.parametrize("fps", ["inf", "nan", "0", "-30", "1e9"])
def test_impossible_frame_rates_are_usage_errors(pcmag, tmp_path, capsys, fps):
    code, err = _convert(capsys, pcmag, "-o", tmp_path / "x.vue", "--fps", fps)
    assert code == 2 and f"--fps {float(fps):g}: expected" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.vue").exists()


def test_a_non_finite_number_names_the_file_it_came_from(pcmag, tmp_path, capsys):
    data = bytearray(pcmag.read_bytes())
    track = data.find(struct.pack("<H", 0xB020))  # the first position track: first key's x
    struct.pack_into("<f", data, track + 6 + 14 + 6, math.nan)
    pcmag.write_bytes(bytes(data))
    out = tmp_path / "x.vue"
    code, err = _convert(capsys, pcmag, "-o", out)
    assert code == 1 and err == (
        f"{pcmag}: byte {track + 26}: a key of the object node 'Boden' position track at frame 0 holds nan: "
        "expected a finite number\n"
    )
    assert not out.exists()


def test_a_missing_output_folder_is_named(pcmag, tmp_path, capsys):
    code, err = _convert(capsys, pcmag, "-o", tmp_path / "nodir" / "x.vue")
    assert code == 2 and f"folder {tmp_path / 'nodir'} does not exist" in err


@contextmanager
def _tmpfs(path: Path, options: str):
    """A real tmpfs mounted at ``path`` (root only); skips where mounting is not allowed."""
    path.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", str(path)], check=True)


def test_a_read_only_folder_is_one_line(pcmag, tmp_path, capsys):
    with _tmpfs(tmp_path / "ro", "ro,size=64k") as ro:
        code, err = _convert(capsys, pcmag, "-o", ro / "x.vue")
        assert code == 1 and err == f"{ro / 'x.vue'}: cannot write: Read-only file system\n"


def test_a_full_disk_is_one_line_and_leaves_nothing(pcmag, tmp_path, capsys):
    with _tmpfs(tmp_path / "full", "size=64k") as full:
        code, err = _convert(capsys, pcmag, "-o", full / "x.vue")  # 6.9 MB into 64 KB
        assert code == 1 and err == f"{full / 'x.vue'}: cannot write: No space left on device\n"
        assert list(full.iterdir()) == []


def test_a_folder_without_write_permission_is_one_line(pcmag, tmp_path, capsys, monkeypatch):
    """Root ignores permission bits, so EACCES is simulated where the temporary file is made."""

    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(atomic.tempfile, "mkstemp", refuse)
    code, err = _convert(capsys, pcmag, "-o", tmp_path / "x.vue")
    assert code == 1 and err == f"{tmp_path / 'x.vue'}: cannot write: Permission denied\n"


def test_held_never_overwrites_without_force_nor_writes_onto_an_input(pcmag, tmp_path, capsys):
    before = pcmag.read_bytes()
    out = tmp_path / "x.asc"
    out.write_text("keep")
    code, err = _convert(capsys, pcmag, "-o", out)
    assert code == 2 and "--force" in err and out.read_text() == "keep"
    hard = tmp_path / "hard.asc"
    os.link(pcmag, hard)
    soft = tmp_path / "soft.vue"
    soft.symlink_to(pcmag)
    for target in (hard, soft, pcmag):
        code, err = _convert(capsys, pcmag, "-o", target, "--force")
        assert code == 2 and "also an input" in err
    assert pcmag.read_bytes() == before
    assert _convert(capsys, pcmag, "-o", out, "--force")[0] == 0 and out.read_text().startswith("Ambient")
