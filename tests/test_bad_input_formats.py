"""Bad ASC, .3D, VUE and .3DS input: one positioned error each, never a traceback or a runaway.

Each case starts from a real 1993-1998 file and changes one thing, as a user's broken
export would; the memory cases run in a subprocess and read its peak RSS.
"""

import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from demokit import cli
from demokit.convert.threeds import load_3ds
from demokit.errors import InputError
from demokit.formats import load, parse_asc, parse_vue

CAMERA = "Camera (50.000004mm)"
CAMERA_AT = "Position:  X:-22.035801 Y:681.26532 Z:-50.255699"
TARGET = "Target:  X:-22.03578 Y:-37.885574 Z:-51.699242"
LUDWIG_CAMERA = "camera 45.052 15.0126 0 3.4456 1.7157 0 0 50"
LUDWIG_TRANSFORM = 'transform "tie" 1 0 0 0 1 0 0 0 1 1.188 0 -2.1962'


@pytest.fixture
def uusalku(shared_data) -> str:
    return (shared_data / "secondreality" / "UUSALKU.ASC").read_bytes().decode("latin-1")


@pytest.fixture
def ludwig_vue(shared_data) -> str:
    return (shared_data / "pcu_199809" / "LUDWIG.VUE").read_bytes().decode("latin-1")


def _asc_error(text: str) -> InputError:
    with pytest.raises(InputError) as e:
        parse_asc(text)
    return e.value


def _vue_error(text: str) -> InputError:
    with pytest.raises(InputError) as e:
        parse_vue(text)
    return e.value


def _replace(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new, 1)


def test_a_vertex_far_out_is_named_at_its_column(uusalku):
    line = next(s for s in uusalku.splitlines() if s.startswith("Vertex 0:"))
    x = line.split("X:")[1].split()[0]
    e = _asc_error(_replace(uusalku, f"X: {x}", "X: 1e30"))
    assert "1e30 is out of range" in e.message and e.line is not None and e.column is not None


def test_a_face_index_of_2_to_the_63_is_out_of_range_not_an_overflow(uusalku):
    e = _asc_error(_replace(uusalku, "Face 0:    A:", "Face 0:    A:9223372036854775808 Q:"))
    assert e.line is not None  # the unreadable-line path, not an OverflowError
    face = next(s for s in uusalku.splitlines() if s.startswith("Face 0:"))
    a = face.split("A:")[1].split()[0]
    e = _asc_error(_replace(uusalku, f"Face 0:    A:{a} ", "Face 0:    A:9223372036854775808 "))
    assert "A:9223372036854775808 is out of range" in e.message and e.column is not None


def test_a_camera_on_its_target_and_an_impossible_lens(uusalku):
    e = _asc_error(_replace(uusalku, TARGET, CAMERA_AT.replace("Position", "Target")))
    assert "camera position equals its target" in e.message
    assert e.line == uusalku.splitlines().index(TARGET) + 1
    e = _asc_error(_replace(uusalku, CAMERA, "Camera (1e308mm)"))
    assert "lens 1e308 mm is out of range" in e.message and (e.line, e.column) == (9, 9)


def test_a_utf8_bom_is_accepted(tmp_path, shared_data):
    for name in ("secondreality/UUSALKU.ASC", "pcu_199809/LUDWIG.VUE"):
        real = shared_data / name
        bom = tmp_path / real.name
        bom.write_bytes(b"\xef\xbb\xbf" + real.read_bytes())
        plain, with_bom = load(real), load(bom)
        if hasattr(plain, "meshes"):
            assert [m.name for m in with_bom.meshes] == [m.name for m in plain.meshes]
        else:
            assert len(with_bom.frames) == len(plain.frames) and with_bom.version == 201


def test_vue_transform_camera_and_lens_errors(ludwig_vue):
    e = _vue_error(_replace(ludwig_vue, LUDWIG_TRANSFORM, 'transform "tie" 0 0 0 0 0 0 0 0 0 0 0 0'))
    assert "singular" in e.message and (e.line, e.column) == (4, 17)
    e = _vue_error(_replace(ludwig_vue, LUDWIG_CAMERA, "camera 1 2 3 1 2 3 0 50"))
    assert "equals its target" in e.message and (e.line, e.column) == (5, 14)
    e = _vue_error(_replace(ludwig_vue, LUDWIG_CAMERA, LUDWIG_CAMERA[:-2] + "-50"))
    assert "lens -50 mm is out of range" in e.message and e.line == 5
    e = _vue_error(_replace(ludwig_vue, LUDWIG_CAMERA, "camera 1e30 15 0 3 1 0 0 50"))
    assert "(1e+30) is out of range" in e.message and (e.line, e.column) == (5, 8)
    e = _vue_error(_replace(ludwig_vue, "frame 1\r\n", "frame 1e400\r\n"))
    assert "out of range" in e.message and e.line == 7


def test_3d_mesh_far_vertex_and_huge_index(tmp_path, shared_data):
    lines = (shared_data / "pcu_199809" / "KUPPEL.3D").read_text().splitlines()
    nv = int(lines[0].split()[0])
    far = tmp_path / "far.3d"
    far.write_text("\n".join([lines[0], "1e30 0 0", *lines[2:]]))
    with pytest.raises(InputError, match=r"far.3d:2:1: vertex 0: x 1e30 is out of range"):
        load(far)
    face = 1 + 2 * nv
    huge = tmp_path / "huge.3d"
    huge.write_text("\n".join([*lines[:face], "9223372036854775808 0 1 1", *lines[face + 1 :]]))
    with pytest.raises(InputError, match=rf"huge.3d:{face + 1}:1: face 0: vertex index out of range"):
        load(huge)


def _patched_3ds(shared_data: Path, tmp_path: Path, find: bytes, at: int, fmt: str, value) -> Path:
    data = bytearray((shared_data / "pcu_199809" / "PCMAG.3DS").read_bytes())
    i = data.find(find)
    assert i >= 0
    struct.pack_into(fmt, data, i + at, value)
    out = tmp_path / "patched.3ds"
    out.write_bytes(bytes(data))
    return out


def test_3ds_keyframer_segment_to_0x7fffffff_is_refused_at_once(tmp_path, shared_data, capsys):
    bad = _patched_3ds(shared_data, tmp_path, struct.pack("<HI", 0xB008, 14), 10, "<I", 0x7FFFFFFF)
    assert cli.main(["convert", str(bad), "-o", str(tmp_path / "x.vue")]) == 1
    err = capsys.readouterr().err
    assert "byte " in err and "more than 100000 frames" in err and not (tmp_path / "x.vue").exists()


def test_3ds_face_errors_name_the_byte_offset(tmp_path, shared_data):
    data = (shared_data / "pcu_199809" / "PCMAG.3DS").read_bytes()
    faces = data.find(struct.pack("<H", 0x4120))
    (count,) = struct.unpack_from("<H", data, faces + 6)
    bad = _patched_3ds(shared_data, tmp_path, data[faces : faces + 16], 8 + 8 * 2, "<H", 60000)
    with pytest.raises(InputError, match=rf"byte {faces + 8 + 16}: object .*: face 2 uses vertex 60000") as e:
        load_3ds(bad)
    assert count > 2 and e.value.file == bad


def _peak_rss_mb(code: str, timeout: float = 120) -> tuple[float, str]:
    """Run ``code`` in a fresh interpreter; (its peak RSS in MB, its stderr)."""
    probe = f"{code}\nimport resource, sys\nprint(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)"
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=timeout)
    lines = proc.stderr.strip().splitlines()
    return int(lines[-1]) / 1024, "\n".join(lines[:-1])


@pytest.mark.parametrize("size", [2 * 2**30, 100 * 2**20], ids=["2GB", "100MB"])
@pytest.mark.parametrize("suffix", [".vue", ".asc", ".3d", ".3ds"])
def test_a_zero_file_costs_memory_only_for_what_it_holds(tmp_path, suffix, size):
    big = tmp_path / f"zeros{suffix}"
    with open(big, "wb") as f:
        f.truncate(size)  # sparse: no disk used
    base, _ = _peak_rss_mb("import demokit.formats, demokit.convert.threeds")
    code = (
        "from demokit.errors import InputError\n"
        "from demokit.formats import load\nfrom demokit.convert.threeds import load_3ds\n"
        f"try:\n    (load_3ds if {suffix!r} == '.3ds' else load)({str(big)!r})\n"
        "except InputError as e:\n    import sys; print(e, file=sys.stderr)\n"
    )
    peak, err = _peak_rss_mb(code)
    assert str(big) in err and ("NUL byte" in err or "larger than" in err or "chunk" in err), err
    # At most the bytes read once (100 MB); before, 100 MB took 3.2 GB and 2 GB was killed at 24 GB.
    assert peak - base < 250, f"{peak:.0f} MB peak against {base:.0f} MB for the imports alone"


def test_a_text_file_with_a_nul_byte_names_line_and_column(tmp_path):
    f = tmp_path / "x.vue"
    f.write_bytes(b"VERSION 201\r\n\r\nfra\0me 0\r\n")
    with pytest.raises(InputError) as e:
        load(f)
    assert (e.value.line, e.value.column) == (3, 4) and "NUL byte" in e.value.message


def test_limits_leave_every_real_file_readable(shared_data):
    for path in sorted(shared_data.rglob("*")):
        if path.suffix.lower() in (".asc", ".vue", ".3d"):
            loaded = load(path)
            assert loaded is not None
        elif path.suffix.lower() == ".3ds":
            assert load_3ds(path).scene.meshes
    assert np.isfinite(load(shared_data / "pcu_199809" / "LUDWIG.3D").vertices).all()


def test_a_morph_is_checked_like_a_transform():
    head = 'frame 0\nmorph "m" 1 "t" 1 '
    tail = "\ncamera 1 2 3 4 5 6 0 50\n"
    e = _vue_error(head + "0 0 0 0 0 0 0 0 0 0 0 0" + tail)
    assert "morph: the rotation and scale T1..T9 are singular" in e.message and (e.line, e.column) == (2, 19)
    e = _vue_error(head + "1 0 0 0 1 0 0 0 1 0 0 1e30" + tail)
    assert "morph: number 12 (1e+30) is out of range" in e.message and (e.line, e.column) == (2, 41)
