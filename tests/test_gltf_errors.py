"""Bad glTF files: one line naming the file and the JSON path, exit code 1, no output."""

from __future__ import annotations

import json

import numpy as np
import pytest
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


CASES = {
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
