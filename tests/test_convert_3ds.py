""".3DS → VUE against the VUE files 3D Studio R4 itself wrote from the same keys.

"Relative" error of a number: |a - b| / max(1, |b|) (b = 3D Studio's value), so values
near zero are compared absolutely. The files carry 4 decimals, so ~5e-5 is exact.
"""

import struct
import subprocess
import sys

import numpy as np
import pytest

from demokit.convert.keyframer import to_vue
from demokit.convert.threeds import load_3ds, parse_3ds
from demokit.errors import InputError
from demokit.formats.vue import parse_vue


def relative(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)) / np.maximum(1.0, np.abs(np.asarray(b)))


def worst_errors(mine, real):
    """Worst relative error per track: (kind, name, part) → (error, frame)."""
    assert [f.number for f in mine.frames] == [f.number for f in real.frames]
    worst = {}

    def note(key, err, frame):
        if key not in worst or err > worst[key][0]:
            worst[key] = (float(err), frame)

    for a, b in zip(mine.frames, real.frames, strict=True):
        assert [t.name for t in a.transforms] == [t.name for t in b.transforms]
        assert [light.name for light in a.lights] == [light.name for light in b.lights]
        for ta, tb in zip(a.transforms, b.transforms, strict=True):
            note(("transform", ta.name, "rotation"), relative(ta.rotation, tb.rotation).max(), a.number)
            note(("transform", ta.name, "translation"), relative(ta.translation, tb.translation).max(), a.number)
        for la, lb in zip(a.lights, b.lights, strict=True):
            note(("light", la.name, "position"), relative(la.position, lb.position).max(), a.number)
            note(("light", la.name, "colour"), relative(la.colour, lb.colour).max(), a.number)
        va, vb = a.viewport, b.viewport
        assert va.kind == vb.kind == "camera"
        note(("camera", "", "position"), relative(va.position, vb.position).max(), a.number)
        note(("camera", "", "target"), relative(va.target, vb.target).max(), a.number)
        note(("camera", "", "roll"), relative(va.roll, vb.roll), a.number)
        note(("camera", "", "lens"), relative(va.lens, vb.lens), a.number)
    return worst


@pytest.mark.parametrize("name, frames", [("PCMAG", 501), ("LUDWIG", 401)])
def test_keyframer_reproduces_3d_studios_own_vue(shared_data, name, frames):
    folder = shared_data / "pcu_199809"
    mine = to_vue(load_3ds(folder / f"{name}.3DS"))
    real = parse_vue((folder / f"{name}.VUE").read_text(encoding="latin-1"))
    assert len(mine.frames) == len(real.frames) == frames
    assert mine.version == real.version == 201
    worst = worst_errors(mine, real)
    print(f"\n{name}: worst relative error per track")
    for key, (err, frame) in sorted(worst.items()):
        print(f"  {' '.join(k for k in key if k):28} {err:.2e} (frame {frame})")
        limit = 1e-2 if key[0] == "camera" else 1e-3
        assert err <= limit, (key, err, frame)


def test_rotating_object_is_checked_on_every_frame(shared_data):
    """PCMAG's "Ding" turns through 16 relative rotation keys: the hard track."""
    folder = shared_data / "pcu_199809"
    mine = to_vue(load_3ds(folder / "PCMAG.3DS"))
    ding = [t for f in mine.frames for t in f.transforms if t.name == "Ding"]
    turned = [abs(t.rotation[0, 0] - 1) > 1e-3 for t in ding]
    assert sum(turned) > 300  # moves on most frames, so the comparison above means something


def test_frame_zero_is_the_mesh_matrix(shared_data):
    scene = load_3ds(shared_data / "pcu_199809" / "PCMAG.3DS")
    first = to_vue(scene).frames[0]
    for t in first.transforms:
        np.testing.assert_allclose(np.vstack([t.rotation, t.translation]), scene.matrices[t.name], atol=1e-5)


def test_older_file_with_instances_ease_and_big_rotations_converts(shared_data):
    scene = load_3ds(shared_data / "secondreality" / "UUSALKU.3DS")
    assert [m.name for m in scene.scene.meshes] == ["s01", "Object"]
    vue = to_vue(scene)
    assert len(vue.frames) == 521
    names = [t.name for t in vue.frames[100].transforms]
    assert names == ["s01", "s01", "s01", "Object"]  # the instances share their object's name
    for f in vue.frames:
        for t in f.transforms:
            np.testing.assert_allclose(t.rotation @ t.rotation.T, np.eye(3), atol=1e-6)  # float32 keys
    ease = [f.transforms[0].translation[0] for f in vue.frames[:4]]
    assert abs(ease[1] - ease[0]) < abs(ease[3] - ease[2])  # ease from: starts slowly


@pytest.fixture
def pcmag_bytes(shared_data):
    return (shared_data / "pcu_199809" / "PCMAG.3DS").read_bytes()


@pytest.mark.parametrize("cut", [3, 100, 5000, 29000])
def test_truncated_file_is_one_error_with_a_byte_offset(pcmag_bytes, cut):
    with pytest.raises(InputError) as e:
        parse_3ds(pcmag_bytes[:cut], "cut.3ds")
    assert str(e.value).startswith("cut.3ds: byte ")


def test_chunk_length_past_the_end_names_the_chunk(pcmag_bytes):
    data = bytearray(pcmag_bytes)
    at = data.find(b"Tempel\0") - 6  # the object chunk's header
    data[at + 2 : at + 6] = (10**6).to_bytes(4, "little")
    with pytest.raises(InputError) as e:
        parse_3ds(bytes(data), "bad.3ds")
    assert f"byte {at}:" in str(e.value) and "0x4000" in str(e.value)


def _chunk(data: bytes, cid: int, length: int | None = None) -> int:
    """The body offset of the first chunk ``cid`` (of ``length`` bytes, when given)."""
    at = 0
    while True:
        at = data.index(struct.pack("<H", cid), at + 1)
        if length is None or struct.unpack_from("<I", data, at + 2)[0] == length:
            return at + 6


def test_a_nan_pivot_is_refused_with_its_byte(pcmag_bytes):
    data = bytearray(pcmag_bytes)
    body = _chunk(data, 0xB013, 18)
    data[body + 4 : body + 8] = struct.pack("<f", float("nan"))
    with pytest.raises(InputError) as e:
        parse_3ds(bytes(data), "bad.3ds")
    assert f"bad.3ds: byte {body + 4}:" in str(e.value) and "pivot Y = nan" in str(e.value)


def test_not_a_3ds_file():
    with pytest.raises(InputError, match="expected 0x4D4D"):
        parse_3ds(b"VERSION 201\r\n", "x.3ds")


def test_cli_bad_3ds_exits_1_and_leaves_no_output(tmp_path, pcmag_bytes):
    bad = tmp_path / "cut.3ds"
    bad.write_bytes(pcmag_bytes[:20000])
    out = tmp_path / "out.vue"
    r = subprocess.run(
        [sys.executable, "-m", "demokit", "convert", str(bad), "-o", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 1
    assert "cut.3ds: byte" in r.stderr and "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == [bad]


def test_cli_writes_what_3d_studio_wrote_line_for_line(tmp_path, shared_data):
    """LUDWIG has one object, so even the line order is 3D Studio's: the text matches
    except for a few last digits (3D Studio evaluated in 32-bit floats)."""
    out = tmp_path / "ludwig.vue"
    src = shared_data / "pcu_199809" / "LUDWIG.3DS"
    r = subprocess.run(
        [sys.executable, "-m", "demokit", "convert", str(src), "-o", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    mine = out.read_bytes().split(b"\r\n")
    real = (shared_data / "pcu_199809" / "LUDWIG.VUE").read_bytes().split(b"\r\n")
    assert len(mine) == len(real)
    differ = [(a, b) for a, b in zip(mine, real, strict=True) if a != b]
    assert len(differ) <= 0.01 * len(real)
    for a, b in differ:
        wa, wb = a.split(), b.split()
        assert wa[0] == wb[0] and len(wa) == len(wb)
        np.testing.assert_allclose([float(x) for x in wa[1:]], [float(x) for x in wb[1:]], atol=1.5e-4)


def test_3ds_to_asc_keeps_the_meshes(tmp_path, shared_data):
    from demokit.formats.asc import parse_asc

    out = tmp_path / "pcmag.asc"
    src = shared_data / "pcu_199809" / "PCMAG.3DS"
    r = subprocess.run(
        [sys.executable, "-m", "demokit", "convert", str(src), "-o", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    back = parse_asc(out.read_text(encoding="latin-1"))
    orig = load_3ds(src).scene
    for a, b in zip(orig.meshes, back.meshes, strict=True):
        assert a.name == b.name
        np.testing.assert_allclose(a.vertices, b.vertices, atol=1e-6)
        np.testing.assert_array_equal(a.faces, b.faces)
        np.testing.assert_array_equal(a.smoothing, b.smoothing)
        np.testing.assert_allclose(a.uv, b.uv, atol=1e-6)
    assert back.cameras[0].lens == pytest.approx(50, abs=1e-4)
