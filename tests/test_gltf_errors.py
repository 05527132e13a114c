"""Bad glTF files: one line naming the file and the JSON path, exit code 1, no output."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_gltf_files import QUAD, Builder, quad_builder

from demokit.cli import main


def truncated_glb(tmp_path):
    path = quad_builder().glb(tmp_path / "m.glb")
    path.write_bytes(path.read_bytes()[:-10])
    return path


def short_buffer(tmp_path):
    b = quad_builder()
    path = b.gltf(tmp_path / "m.gltf")
    doc = json.loads(path.read_text())
    doc["accessors"][0]["count"] = 400
    path.write_text(json.dumps(doc))
    return path


def index_past_count(tmp_path):
    b = Builder()
    b.mesh(QUAD, [0, 1, 2, 0, 2, 7])
    return b.gltf(tmp_path / "m.gltf")


def nan_position(tmp_path):
    b = Builder()
    b.mesh(np.array([[0, 0, 0], [1, np.nan, 0], [0, 1, 0]], np.float32), [0, 1, 2])
    return b.gltf(tmp_path / "m.gltf")


def missing_texture(tmp_path):
    b = quad_builder()
    b.doc |= {"images": [{"uri": "gone.png"}], "textures": [{"source": 0}]}
    b.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    b.doc["meshes"][0]["primitives"][0]["material"] = 0
    return b.gltf(tmp_path / "m.gltf")


def not_base64(tmp_path):
    path = quad_builder().gltf(tmp_path / "m.gltf")
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@not*base64@@"
    path.write_text(json.dumps(doc))
    return path


def skinned(tmp_path):
    b = quad_builder()
    b.doc["skins"] = [{"joints": [0]}]
    return b.gltf(tmp_path / "m.gltf")


def morph_targets(tmp_path):
    b = quad_builder()
    b.doc["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": 0}]
    return b.gltf(tmp_path / "m.gltf")


def bad_json(tmp_path):
    path = tmp_path / "m.gltf"
    path.write_text('{"asset": {"version": "2.0"},\n  "nodes": [1,]}')
    return path


def huge_implicit_accessor(tmp_path):
    path = quad_builder().gltf(tmp_path / "m.gltf")
    doc = json.loads(path.read_text())
    doc["accessors"][0] = {"componentType": 5126, "count": 1 << 40, "type": "VEC3"}
    path.write_text(json.dumps(doc))
    return path


CASES = {
    "huge accessor without data": (huge_implicit_accessor, "values without a bufferView"),
    "truncated .glb": (truncated_glb, "truncated .glb"),
    "buffer shorter than its accessor": (short_buffer, "accessors[0] (meshes[0].primitives[0].attributes.POSITION)"),
    "index past the vertex count": (index_past_count, "index 7 at position 5 is past the vertex count 4"),
    "NaN position": (nan_position, "vertex 1 is [1.0, nan, 0.0]"),
    "missing texture file": (missing_texture, "gone.png: no such file, named by images[0].uri of m.gltf"),
    "data URI not base64": (not_base64, "buffers[0].uri: data URI payload is not valid base64"),
    "skin": (skinned, "skins[0]: skinned meshes are not supported"),
    "morph targets": (morph_targets, "meshes[0].primitives[0].targets: morph targets are not supported"),
    "bad JSON": (bad_json, "m.gltf:2:"),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("command", ["scene", "convert"])
def test_bad_file_is_one_line_exit_1_and_no_output(tmp_path, capsys, case, command):
    make, expected = CASES[case]
    path = make(tmp_path)
    out = tmp_path / ("out.png" if command == "scene" else "out.asc")
    code = main([command, str(path), "-o", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 1, err
    assert expected in err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert str(path.parent) in err
    assert not out.exists()


def textured_glb(tmp_path):
    from demokit.pngio import write_indexed

    write_indexed(tmp_path / "t.png", np.zeros((4, 4), np.uint8), np.full((256, 3), 200, np.uint8))
    b = quad_builder()
    b.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = b.accessor(QUAD[:, :2])
    png = (tmp_path / "t.png").read_bytes()
    b.blob += png
    b.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(b.blob) - len(png), "byteLength": len(png)})
    b.doc |= {"images": [{"bufferView": len(b.doc["bufferViews"]) - 1, "mimeType": "image/png"}]}
    b.doc |= {"textures": [{"source": 0}], "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]}
    b.doc["meshes"][0]["primitives"][0]["material"] = 0
    return b.glb(tmp_path / "t.glb")


def test_glb_with_an_embedded_image_loads_its_texture(tmp_path):
    from demokit.formats.gltf import load_gltf

    scene = load_gltf(textured_glb(tmp_path))
    pixels, palette = scene.textures["material0"]
    assert palette[pixels[0, 0]].tolist() == [200, 200, 200]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_corrupted_or_truncated_glb_is_an_input_error_or_loads(tmp_path, data):
    from demokit.errors import InputError
    from demokit.formats.gltf import load_gltf

    good = textured_glb(tmp_path).read_bytes()
    raw = bytearray(good)
    if data.draw(st.booleans()):
        raw = raw[: data.draw(st.integers(0, len(raw) - 1))]
    else:
        for _ in range(data.draw(st.integers(1, 8))):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
    path = tmp_path / "bad.glb"
    path.write_bytes(bytes(raw))
    try:
        scene = load_gltf(path)
    except InputError as e:
        assert "\n" not in str(e) and str(e).startswith(str(path))
    else:
        assert all(np.isfinite(m.vertices).all() for m in scene.meshes)


@pytest.mark.parametrize("name", ["gone.gltf", "gone.glb", "gone.obj"])
def test_a_missing_scene_file_is_named(tmp_path, name):
    from demokit.errors import InputError
    from demokit.formats import load_scene

    with pytest.raises(InputError) as info:
        load_scene(tmp_path / name)
    assert str(info.value) == f"{tmp_path / name}: no such file"
