"""glTF containers and accessors: .gltf embedded/external, .glb, every component type,
sparse accessors; and a small builder that other glTF tests use to write files."""

from __future__ import annotations

import base64
import json
import math
import struct
from pathlib import Path

import numpy as np
import pytest

from demokit.formats import load_scene
from demokit.formats.gltf import load_gltf
from demokit.pngio import write_indexed

DTYPES = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
QUAD = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)


class Builder:
    """Writes small glTF files: accessors over one buffer, then .gltf or .glb."""

    def __init__(self):
        self.blob = bytearray()
        self.doc: dict = {"asset": {"version": "2.0"}, "bufferViews": [], "accessors": [], "nodes": [], "meshes": []}

    def accessor(self, values, component: int = 5126, normalized: bool = False) -> int:
        arr = np.asarray(values)
        width = 1 if arr.ndim == 1 else arr.shape[1]
        data = arr.astype(np.dtype(DTYPES[component]).newbyteorder("<")).tobytes()
        while len(self.blob) % 4:
            self.blob.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(data)})
        self.blob += data
        acc = {"bufferView": len(self.doc["bufferViews"]) - 1, "componentType": component}
        acc |= {"count": len(arr), "type": TYPES[width]}
        if normalized:
            acc["normalized"] = True
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def mesh(self, positions, indices=None, index_type: int = 5123, node: dict | None = None, **attrs) -> int:
        prim: dict = {"attributes": {"POSITION": self.accessor(positions), **attrs}}
        if indices is not None:
            prim["indices"] = self.accessor(np.asarray(indices).reshape(-1), index_type)
        self.doc["meshes"].append({"primitives": [prim]})
        self.doc["nodes"].append({"mesh": len(self.doc["meshes"]) - 1, **(node or {})})
        self.doc["scenes"] = [{"nodes": list(range(len(self.doc["nodes"])))}]
        return len(self.doc["nodes"]) - 1

    def gltf(self, path: Path, external: str | None = None) -> Path:
        doc = json.loads(json.dumps(self.doc))
        if external:
            (path.parent / external).write_bytes(bytes(self.blob))
            uri = external
        else:
            uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.blob)).decode()
        doc["buffers"] = [{"uri": uri, "byteLength": len(self.blob)}]
        path.write_text(json.dumps(doc))
        return path

    def glb(self, path: Path) -> Path:
        doc = json.loads(json.dumps(self.doc))
        doc["buffers"] = [{"byteLength": len(self.blob)}]
        text = json.dumps(doc).encode()
        text += b" " * (-len(text) % 4)
        blob = bytes(self.blob) + b"\0" * (-len(self.blob) % 4)
        body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
        path.write_bytes(b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body)
        return path


def quad_builder(index_type: int = 5123) -> Builder:
    b = Builder()
    b.mesh(QUAD, [0, 1, 2, 0, 2, 3], index_type)
    return b


@pytest.mark.parametrize("index_type", [5121, 5123, 5125])
def test_every_index_component_type_reads_the_same(tmp_path, index_type):
    scene = load_gltf(quad_builder(index_type).gltf(tmp_path / "q.gltf"))
    assert scene.meshes[0].faces.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_y_up_becomes_z_up_without_mirroring(tmp_path):
    scene = load_gltf(quad_builder().gltf(tmp_path / "q.gltf"))
    v = scene.meshes[0].vertices
    # glTF (x, y, z) → engine (x, −z, y): the quad in glTF's XY plane stands up in the XZ plane.
    assert np.allclose(v, [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]])
    a, b, c = v[scene.meshes[0].faces[0]]
    # Counter-clockwise seen from glTF +Z (the front) stays counter-clockwise seen from engine −Y.
    assert np.cross(b - a, c - a) @ np.array([0, -1, 0]) > 0


def test_a_mirroring_node_keeps_faces_wound_outwards(tmp_path):
    b = quad_builder()
    b.doc["nodes"][0]["scale"] = [-1, 1, 1]
    mesh = load_gltf(b.gltf(tmp_path / "m.gltf")).meshes[0]
    a, p, c = mesh.vertices[mesh.faces[0]]
    assert np.cross(p - a, c - a) @ np.array([0, -1, 0]) > 0, "still counter-clockwise seen from the front"


def test_glb_and_external_buffer_give_the_same_mesh_as_embedded(tmp_path):
    b = quad_builder()
    embedded = load_gltf(b.gltf(tmp_path / "e.gltf")).meshes[0]
    for scene in (load_gltf(b.glb(tmp_path / "q.glb")), load_gltf(b.gltf(tmp_path / "x.gltf", external="x y.bin"))):
        assert np.array_equal(scene.meshes[0].vertices, embedded.vertices)
        assert np.array_equal(scene.meshes[0].faces, embedded.faces)


@pytest.mark.parametrize(("component", "scale"), [(5126, 1.0), (5121, 255.0), (5123, 65535.0)])
def test_texcoords_float_or_normalised_integers(tmp_path, component, scale):
    b = Builder()
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]]) * 0.5
    stored = uv if component == 5126 else np.rint(uv * scale)
    b.mesh(QUAD, [0, 1, 2], TEXCOORD_0=b.accessor(stored, component, normalized=component != 5126))
    mesh = load_gltf(b.gltf(tmp_path / "t.gltf")).meshes[0]
    # The engine's V runs up from the image's bottom row, glTF's down from the top.
    assert np.allclose(mesh.uv, np.column_stack([uv[:, 0], 1 - uv[:, 1]]), atol=1.0 / scale)


def test_khr_texture_transform_moves_the_texcoords(tmp_path):
    b = Builder()
    b.mesh(QUAD, [0, 1, 2], TEXCOORD_0=b.accessor(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)))
    transform = {"offset": [0.5, 0.0], "rotation": math.pi / 2, "scale": [2.0, 1.0]}
    info = {"index": 0, "extensions": {"KHR_texture_transform": transform}}
    b.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": info}}]
    b.doc |= {
        "images": [{"uri": "t.png"}],
        "textures": [{"source": 0}],
        "extensionsRequired": ["KHR_texture_transform"],
    }
    b.doc["meshes"][0]["primitives"][0]["material"] = 0
    write_indexed(tmp_path / "t.png", np.zeros((2, 2), np.uint8), np.zeros((256, 3), np.uint8))
    uv = load_gltf(b.gltf(tmp_path / "t.gltf")).meshes[0].uv
    # (1, 0) scaled to (2, 0), turned by the extension's matrix to (0, 2), moved to (0.5, 2); V flipped: −1.
    assert np.allclose(uv[1], [0.5, -1.0])


def test_non_indexed_strip_and_fan_primitives(tmp_path):
    b = Builder()
    b.mesh(QUAD[[0, 1, 3, 2]])
    b.doc["meshes"][0]["primitives"][0]["mode"] = 5
    b.mesh(QUAD)
    b.doc["meshes"][1]["primitives"][0]["mode"] = 6
    meshes = load_gltf(b.gltf(tmp_path / "s.gltf")).meshes
    assert meshes[0].faces.tolist() == [[0, 1, 2], [1, 3, 2]]  # the spec's order: odd triangles swap
    assert meshes[1].faces.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_sparse_accessor_replaces_listed_values(tmp_path):
    b = quad_builder()
    idx, vals = b.accessor(np.array([2], np.uint16), 5123), b.accessor(np.array([[5.0, 5.0, 0.0]]))
    sparse = {"count": 1, "indices": {"bufferView": b.doc["accessors"][idx]["bufferView"], "componentType": 5123}}
    sparse["values"] = {"bufferView": b.doc["accessors"][vals]["bufferView"]}
    b.doc["accessors"][0]["sparse"] = sparse
    assert np.allclose(load_gltf(b.gltf(tmp_path / "p.gltf")).meshes[0].vertices[2], [5, 0, 5])


def test_node_hierarchy_composes_matrix_and_trs(tmp_path):
    b = quad_builder()
    b.doc["nodes"][0]["translation"] = [0, 0, 2]
    b.doc["nodes"].append({"children": [0], "matrix": [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 10, 0, 0, 1]})
    b.doc["scenes"] = [{"nodes": [1]}]
    v = load_gltf(b.gltf(tmp_path / "h.gltf")).meshes[0].vertices
    # world = parent (scale 2, +10 x) · child (+2 z): glTF (1, 1, 2)·2 + (10, 0, 0) = (12, 2, 4) → engine (12, −4, 2)
    assert np.allclose(v[2], [12, -4, 2])


def test_corpus_files_load_with_materials_and_textures(shared_data):
    duck = load_scene(shared_data / "gltf" / "Duck.gltf")
    assert len(duck.meshes) == 1 and len(duck.meshes[0].faces) == 4212
    pixels, palette = duck.textures[duck.meshes[0].materials[0]]
    assert pixels.shape == (256, 256)
    mean = palette[pixels].reshape(-1, 3).mean(axis=0)
    assert mean[0] > 150 and mean[1] > 120 and mean[2] < 100  # a yellow duck
    box = load_scene(shared_data / "gltf" / "BoxAnimated.gltf")
    inner = box.textures["inner"][1][0]
    assert inner.tolist() == [204, 106, 203]  # baseColorFactor 0.8, 0.416, 0.795
    assert len(duck.cameras) == 1 and 20 < duck.cameras[0].fov < 60


def test_perspective_camera_and_punctual_lights_in_engine_space(tmp_path):
    import math

    from demokit.engine.playback import Playback

    b = quad_builder()
    b.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.5, "aspectRatio": 2.0, "znear": 0.5}}]
    b.doc["nodes"].append({"camera": 0, "translation": [0.5, 0.5, 4.0]})
    lights = [
        {"type": "point", "color": [1, 0.5, 0]},
        {"type": "spot", "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.4}},
    ]
    b.doc["extensions"] = {"KHR_lights_punctual": {"lights": lights}}
    b.doc["nodes"].append({"translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}})
    b.doc["nodes"].append({"translation": [0, 0, 2], "extensions": {"KHR_lights_punctual": {"light": 1}}})
    b.doc["scenes"] = [{"nodes": [0, 1, 2, 3]}]
    scene = load_gltf(b.gltf(tmp_path / "c.gltf"))
    (cam,) = scene.cameras
    assert np.allclose(cam.position, [0.5, -4.0, 0.5])
    assert np.allclose((cam.target - cam.position) / np.linalg.norm(cam.target - cam.position), [0, 1, 0])
    assert cam.fov == pytest.approx(math.degrees(2 * math.atan(math.tan(0.25) * 2.0)))
    point, spot = scene.lights
    assert np.allclose(point.position, [0, 0, 3]) and point.colour.tolist() == [1, 0.5, 0]
    assert np.allclose(spot.position, [0, -2, 0]) and np.allclose(spot.target - spot.position, [0, 1, 0])
    assert (spot.hotspot, spot.falloff) == pytest.approx((math.degrees(0.4), math.degrees(0.8)))
    view = Playback(scene).state(0.0).camera
    assert view is not None and view.near == 0.5 and np.allclose(view.basis()[1], [0, 0, 1])


@pytest.mark.parametrize("tilt", [0.0, 30.0, -75.0])
@pytest.mark.parametrize("forward", [(0.3, 1.0, -0.2), (0.0, 0.0, -1.0), (-1.0, 0.2, 0.9)])
def test_roll_reproduces_the_camera_up_vector(forward, tilt):
    from demokit.engine.camera import Camera
    from demokit.formats.gltf_model import roll_for

    f = np.array(forward) / np.linalg.norm(forward)
    _, level_up, _ = Camera(np.zeros(3), f, 0.0).basis()
    right = np.cross(f, level_up)
    a = math.radians(tilt)
    up = math.cos(a) * level_up - math.sin(a) * right
    assert np.allclose(Camera(np.zeros(3), f, roll_for(f, up)).basis()[1], up, atol=1e-9)
