"""ASC parsing: the real exports, every quirk of FORMATS.md, and each class of broken input."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_fuzz_formats import EXAMPLE_SECONDS, deadline

from demokit.errors import InputError
from demokit.formats import load
from demokit.formats.asc import parse_asc

ASC_FILES = [
    "secondreality/UUSALKU.ASC",
    "secondreality/TESTI.ASC",
    "pcu_199809/derived/LUDWIG.ASC",
    "pcu_199809/derived/PCMAG.ASC",
    "spot/derived/spot_3ds.asc",
]


def _raw_counts(text: str) -> list[tuple[str, int, int]]:
    """(name, vertex lines, face lines) per mesh, counted straight from the file with regexes."""
    out = []
    for block in re.split(r"^Named object: ", text, flags=re.M)[1:]:
        if "Tri-mesh" in block:
            name = re.match(r'"(.*)"', block).group(1)
            vertices = len(re.findall(r"^Vertex \d+:", block, re.M))
            out.append((name, vertices, len(re.findall(r"^Face \d+:", block, re.M))))
    return out


@pytest.mark.parametrize("rel", ASC_FILES)
def test_real_files_parse_with_exact_counts(shared_data: Path, rel: str) -> None:
    path = shared_data / rel
    scene = load(path)
    expected = _raw_counts(path.read_bytes().decode("latin-1"))
    assert [(m.name, len(m.vertices), len(m.faces)) for m in scene.meshes] == expected
    assert scene.source == path
    for mesh in scene.meshes:
        assert mesh.vertices.shape == (len(mesh.vertices), 3) and mesh.vertices.dtype == np.float64
        assert mesh.faces.dtype == np.int32 and mesh.faces.min() >= 0 and mesh.faces.max() < len(mesh.vertices)
        assert mesh.smoothing.shape == mesh.face_material.shape == (len(mesh.faces),)
        assert mesh.edge_visible.shape == (len(mesh.faces), 3)


def test_provenance_counts(shared_data: Path) -> None:
    ludwig = load(shared_data / "pcu_199809/derived/LUDWIG.ASC")
    assert [(m.name, len(m.vertices), len(m.faces)) for m in ludwig.meshes] == [("tie", 2843, 4994)]
    assert ludwig.meshes[0].uv.shape == (2843, 2) and ludwig.meshes[0].materials == ["ASPHALT"]
    pcmag = load(shared_data / "pcu_199809/derived/PCMAG.ASC")
    assert [(m.name, len(m.vertices)) for m in pcmag.meshes] == [
        ("Boden", 121),
        ("Tempel", 178),
        ("Ding", 153),
        ("Kuppel", 65),
    ]
    assert [m.materials for m in pcmag.meshes] == [
        ["SAND TEXTURE"],
        ["MARBLE- BENEDITI"],
        ["BRUSHED METAL"],
        ["SKY TEXTURE"],
    ]
    spot = load(shared_data / "spot/derived/spot_3ds.asc")
    assert (len(spot.meshes[0].vertices), len(spot.meshes[0].faces)) == (3225, 5856)


def test_uusalku_lights_camera_materials_smoothing(shared_data: Path) -> None:
    scene = load(shared_data / "secondreality/UUSALKU.ASC")
    np.testing.assert_allclose(scene.ambient, [0.3, 0.3, 0.3])
    (light,) = scene.lights
    assert light.name == "Light01" and not light.is_spot
    np.testing.assert_allclose(light.position, [426.159027, 1339.46167, -934.576965])
    (camera,) = scene.cameras
    assert (camera.name, camera.lens, camera.roll) == ("Camera01", 50.000004, 0.0)
    np.testing.assert_allclose(camera.target, [-22.03578, -37.885574, -51.699242])
    s01 = scene.mesh("s01")
    assert s01.materials == ["LIGHT_BLUE", "BLACK", "ORANGE", "GREY"]
    counts = np.bincount(s01.face_material, minlength=4)
    assert counts.tolist() == [208, 20, 6, 38]  # grep -c of each Material line
    # Face 45 lies across a "Page 5" footer; its smoothing line "2, 11" comes before it.
    assert scene.mesh("Object").face_material.tolist() == [-1] * 52
    text = (shared_data / "secondreality/UUSALKU.ASC").read_bytes().decode("latin-1")
    first = re.search(r"^Smoothing:\s+(\d+), (\d+)", text, re.M)
    assert s01.smoothing.tolist().count((1 << int(first[1]) - 1) | (1 << int(first[2]) - 1)) > 0


def test_testi_minus_zero_and_faceted_group(shared_data: Path) -> None:
    scene = load(shared_data / "secondreality/TESTI.ASC")
    obj = scene.mesh("Object02")
    assert obj.vertices[4, 1] == 0.0 and np.signbit(obj.vertices[4, 1])
    assert obj.smoothing.tolist() == [0] * 7  # no Smoothing line: group 0, faceted
    assert scene.mesh("Object01").smoothing.tolist() == [1 << 16]  # "Smoothing:  17"


QUIRKS = (
    "Ambient light color: Red=0.1 Green=0.2 Blue=0.3\r\n"
    "Solid background color: Red=0 Green=0.5 Blue=1\r\n"
    'Background image: "SKY.GIF"\r\n'
    "Fog settings: Near 0 Level 0.5 Far 1000 Level: 1\r\n"
    "Dcue settings: Near 0 Level 0 Far 1000 Level: 1\r\n"
    "\r\n"
    'Named object: "spot 1"\r\n'
    "Direct light\r\n"
    "Position:  X:1 Y:2 Z:3\r\n"
    "Spotlight to:  X:0\tY:0\tZ:-0\r\n"
    "Hotspot size: 20 degrees\r\n"
    "Falloff size: 35.5 degrees\r\n"
    "Light color: Red=1 Green=0.5 Blue=0\r\n"
    "\r\n"
    'Named object: "cam"\r\n'
    "Camera (35mm)\r\n"
    "Position: X:0 Y:-10 Z:0\r\n"
    "Target: X:0 Y:0 Z:0\r\n"
    "Bank angle: 15.5 degrees\r\n"
    "\r\n"
    'Named object: "quad"\r\n'
    "TRI-MESH, Vertices: 4     Faces: 2\r\n"
    "Mapped\r\n"
    "Vertex List:\r\n"
    "Vertex 0:  X:-0     Y:1.5e2     Z:-2.5E-1     U:0     V:1\r\n"
    "Vertex 1:  X: 1 Y: 0 Z: 0 U: 1 V: 1.25\r\n"
    "\r\n"
    "                                     Page 1\r\n"
    "\r\n"
    "vertex 2:\tx:1\ty:1\tz:0\tu:1\tv:0\r\n"
    "Vertex 3:  X:0     Y:1     Z:0     U:-0.5     V:0\r\n"
    "Face list:\r\n"
    "Face 0:    A:0 B:1 C:2 AB:1 BC:0 CA:1\r\n"
    'Material:"STONE"\r\n'
    "\r\n"
    "                                     Page 2\r\n"
    "Smoothing:  1, 10\r\n"
    "face 1:    a:0 b:2 c:3 ab:0 bc:1 ca:0\r\n"
    'Material: "WOOD"\r\n'
    "Smoothing: 32 \r\n"
)


def test_every_quirk() -> None:
    scene = parse_asc(QUIRKS)
    np.testing.assert_allclose(scene.ambient, [0.1, 0.2, 0.3])
    assert scene.background == (0.0, 0.5, 1.0)
    (light,) = scene.lights
    assert light.name == "spot 1" and light.is_spot and (light.hotspot, light.falloff) == (20.0, 35.5)
    np.testing.assert_allclose(light.colour, [1, 0.5, 0])
    np.testing.assert_allclose(light.target, [0, 0, 0])
    (camera,) = scene.cameras
    assert (camera.lens, camera.roll) == (35.0, 15.5)
    (quad,) = scene.meshes
    np.testing.assert_allclose(quad.vertices, [[0, 150, -0.25], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_allclose(quad.uv, [[0, 1], [1, 1.25], [1, 0], [-0.5, 0]])
    assert quad.faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert quad.edge_visible.tolist() == [[True, False, True], [False, True, False]]
    assert quad.materials == ["STONE", "WOOD"] and quad.face_material.tolist() == [0, 1]
    assert quad.smoothing.tolist() == [(1 << 0) | (1 << 9), 1 << 31]


def test_lf_endings_and_no_edge_flags() -> None:
    text = (
        'Named object: "t"\nTri-mesh, Vertices: 3 Faces: 1\nVertex list:\n'
        + "".join(f"Vertex {i}: X:{i} Y:0 Z:0\n" for i in range(3))
        + "Face list:\nFace 0: A:0 B:1 C:2\n"
    )
    mesh = parse_asc(text).meshes[0]
    assert mesh.uv is None and mesh.edge_visible.tolist() == [[True] * 3]
    assert mesh.face_material.tolist() == [-1] and mesh.smoothing.tolist() == [0]


def _write_asc(meshes: list[tuple[np.ndarray, np.ndarray, list[int]]], footer_every: int, crlf: bool) -> str:
    """A minimal ASC writer with page footers every ``footer_every`` lines (a test oracle)."""
    lines = ["Ambient light color: Red=0.3 Green=0.3 Blue=0.3", ""]
    for k, (vertices, faces, groups) in enumerate(meshes):
        lines += [
            f'Named object: "m {k}"',
            f"Tri-mesh, Vertices: {len(vertices)}     Faces: {len(faces)}",
            "Vertex list:",
        ]
        lines += [f"Vertex {i}:  X:{x!r}     Y:{y!r}     Z:{z!r}" for i, (x, y, z) in enumerate(vertices.tolist())]
        lines.append("Face list:")
        for i, ((a, b, c), g) in enumerate(zip(faces.tolist(), groups, strict=True)):
            lines.append(f"Face {i}:    A:{a} B:{b} C:{c} AB:1 BC:1 CA:1")
            lines.append(f'Material:"M{g % 3}"')
            if g:
                lines.append("Smoothing:  " + ", ".join(str(b + 1) for b in range(32) if g >> b & 1))
        lines.append("")
    paged = []
    for i, line in enumerate(lines):
        paged.append(line)
        if i % footer_every == footer_every - 1:
            paged += ["", " " * 37 + f"Page {i // footer_every + 1}", "", ""]
    return ("\r\n" if crlf else "\n").join(paged) + "\n"


@st.composite
def _meshes(draw):
    out = []
    for _ in range(draw(st.integers(1, 3))):
        nv = draw(st.integers(1, 12))
        vertices = np.array(
            draw(st.lists(st.tuples(*[st.floats(-1e6, 1e6, allow_nan=False, width=32)] * 3), min_size=nv, max_size=nv)),
            np.float64,
        )
        nf = draw(st.integers(0, 10))
        faces = np.array(
            draw(st.lists(st.tuples(*[st.integers(0, nv - 1)] * 3), min_size=nf, max_size=nf)), np.int64
        ).reshape(-1, 3)
        groups = draw(st.lists(st.integers(0, 2**32 - 1), min_size=nf, max_size=nf))
        out.append((vertices, faces, groups))
    return out


@settings(max_examples=60, deadline=None)
@given(_meshes(), st.integers(2, 30), st.booleans())
def test_round_trip_with_footers_anywhere(meshes, footer_every: int, crlf: bool) -> None:
    scene = parse_asc(_write_asc(meshes, footer_every, crlf))
    assert len(scene.meshes) == len(meshes)
    for mesh, (vertices, faces, groups) in zip(scene.meshes, meshes, strict=True):
        np.testing.assert_array_equal(mesh.vertices, vertices)
        np.testing.assert_array_equal(mesh.faces, faces)
        assert mesh.smoothing.tolist() == groups
        assert [mesh.materials[i] for i in mesh.face_material] == [f"M{g % 3}" for g in groups]


def _error(text: str) -> InputError:
    with pytest.raises(InputError) as info:
        parse_asc(text)
    assert info.value.file is None  # parsers never name the file; load() does
    return info.value


@pytest.fixture
def good() -> str:
    return QUIRKS


def test_truncated_inside_vertex_list(good: str) -> None:
    cut = good[: good.index("Vertex 3:")]
    e = _error(cut)
    assert "file ends after 3 of the 4 vertices" in e.message and "truncated" in e.message


def test_truncated_in_the_middle_of_a_line(good: str) -> None:
    cut = good[: good.index("Vertex 3:") + 20]
    e = _error(cut)
    assert e.line == cut.count("\n") + 1 and "truncated" in e.message


def test_truncated_inside_face_list(good: str) -> None:
    e = _error(good[: good.index("face 1:")])
    assert "file ends after 1 of the 2 faces" in e.message


def test_truncated_before_face_list(good: str) -> None:
    e = _error(good[: good.index("Face list:")] + "Face list:\r\n")
    assert "0 of the 2 faces" in e.message


def test_face_index_out_of_range(good: str) -> None:
    bad = good.replace("a:0 b:2 c:3", "a:0 b:2 c:4")
    e = _error(bad)
    assert e.line == bad[: bad.index("a:0 b:2 c:4")].count("\n") + 1
    assert "C:4 is out of range" in e.message and "4 vertices (0..3)" in e.message
    assert e.column == bad.splitlines()[e.line - 1].index("c:4") + 3


def test_non_number_names_line_and_column(good: str) -> None:
    bad = good.replace("Y: 0 Z: 0 U: 1", "Y: 0 Z: 0x U: 1")
    e = _error(bad)
    line = bad.splitlines()[e.line - 1]
    assert line.startswith("Vertex 1:") and e.column == line.index("0x") + 1
    assert "'0x'" in e.message and "Z" in e.message


def test_non_number_in_a_head_line(good: str) -> None:
    e = _error(good.replace("Position:  X:1 Y:2", "Position:  X:1 Y:two"))
    assert e.line == 9 and "'two'" in e.message and e.column == len("Position:  X:1 Y:") + 1


def test_unknown_line(good: str) -> None:
    e = _error(good.replace("Bank angle: 15.5 degrees", "Bank angle: 15.5 degrees\r\nTeapot mode: on"))
    assert e.line == 20 and "unknown line 'Teapot mode: on'" in e.message


def test_counts_that_do_not_match(good: str) -> None:
    e = _error(good.replace("Vertices: 4", "Vertices: 5"))
    assert "has 4 vertices, its Tri-mesh line (line 22) says 5" in e.message
    e = _error(good.replace("Faces: 2", "Faces: 1"))
    assert "more faces than the 1" in e.message
    assert e.line == good.splitlines().index("face 1:    a:0 b:2 c:3 ab:0 bc:1 ca:0") + 1


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("Vertex 1:", "Vertex 7:", "out of order"),
        ("Face list:\r\n", 'Face list:\r\nMaterial:"X"\r\n', "before the first face"),
        ("Smoothing: 32", "Smoothing: 33", "group 33"),
        ('Material: "WOOD"', 'Material: "WOOD"\r\nMaterial: "X"', "repeated"),
        ("Falloff size: 35.5 degrees\r\n", "", "Falloff"),
        ("Target: X:0 Y:0 Z:0\r\n", "", "no Target"),
        ("Camera (35mm)", "Camera (35)", "Camera (LENSmm)"),
        ("Camera (35mm)", "Camera (-35mm)", "out of range"),
        ('Named object: "quad"\r\n', "", "without a Named object"),
        ("Mapped\r\n", "Mapped\r\nMapped\r\n", "out of place"),
        ("U:-0.5     V:0", "", "no U: V:"),
        ("Vertex 3:", "Face 3:", "inside the vertex list"),
        (
            "Bank angle: 15.5 degrees",
            "Bank angle: 15.5 degrees\r\nVertex 0: X:1 Y:2 Z:3",
            "outside a vertex or face list",
        ),
        ("Hotspot size: 20 degrees", "Hotspot size: 20 degrees sideways", "unexpected 'sideways'"),
    ],
)
def test_each_malformation_is_named(good: str, old: str, new: str, words: str) -> None:
    assert old in good
    e = _error(good.replace(old, new, 1))
    assert words in e.message and e.line is not None


def test_a_long_number_in_a_smoothing_line_is_one_error_not_a_hang(good: str) -> None:
    """A damaged Smoothing line (400 digits, then a stray character) once sent the regex
    engine into exponential backtracking; the fuzz tests found it. Bounded like them."""
    line = "Smoothing: " + "9" * 400 + ")9"
    with deadline(EXAMPLE_SECONDS):
        e = _error(good.replace("Smoothing: 32", line, 1))
    assert "group numbers" in e.message
    assert e.line == good.replace("Smoothing: 32", line, 1).splitlines().index(line + " ") + 1


def test_empty_file_is_an_error() -> None:
    assert "no objects" in _error("\r\n\r\n").message


def test_load_attributes_errors_to_the_file(tmp_path: Path, good: str) -> None:
    path = tmp_path / "broken.asc"
    path.write_bytes(good.replace("a:0 b:2 c:3", "a:0 b:2 c:99").encode("latin-1"))
    with pytest.raises(InputError) as info:
        load(path)
    assert re.fullmatch(
        rf"{re.escape(str(path))}:\d+:\d+: face 1 of object \"quad\": C:99 is out of range.*", str(info.value)
    )
