"""OBJ + MTL import: polygons, negative indices, groups, materials with textures,
smoothing groups, the corpus files, and one-line errors with line and column."""

from __future__ import annotations

import numpy as np
import pytest

from demokit.cli import main
from demokit.formats import load_scene
from demokit.pngio import write_indexed

CUBE_TOP = """mtllib m.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 0.5 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
o base
usemtl red
s 1
f 1/1 4/4 3/3 2/2
o roof
usemtl tex
s 3
f -5/1 -4/2 -1/3
s off
f 2/2 3/3 5/1
f 3 4 5
"""
MTL = """newmtl red
Kd 1 0 0
newmtl tex
Kd 0.8 0.8 0.8
map_Kd t.png
"""


@pytest.fixture
def cube(tmp_path):
    (tmp_path / "m.mtl").write_text(MTL)
    pixels = np.zeros((4, 4), np.uint8)
    palette = np.zeros((256, 3), np.uint8)
    palette[0] = (0, 200, 0)
    write_indexed(tmp_path / "t.png", pixels, palette)
    path = tmp_path / "c.obj"
    path.write_text(CUBE_TOP)
    return path


def test_polygons_groups_negative_indices_and_materials(cube):
    scene = load_scene(cube)
    base, roof = scene.meshes
    assert (base.name, roof.name) == ("base", "roof")
    assert len(base.faces) == 2, "a quad is fanned into two triangles"
    assert roof.materials == ["tex"] and base.materials == ["red"]
    assert roof.face_material.tolist() == [0, 0, 0]
    # −5/−4/−1 are vertices 1, 2, 5; glTF-style Y-up → engine Z-up: (0.5, 0.5, 1) → (0.5, −1, 0.5).
    assert np.allclose(roof.vertices[roof.faces[0]], [[0, 0, 0], [1, 0, 0], [0.5, -1, 0.5]])
    assert np.allclose(roof.uv[roof.faces[0]], [[0, 0], [1, 0], [1, 1]])
    red = scene.textures["red"]
    assert red[1][red[0][0, 0]].tolist() == [255, 0, 0]
    tex = scene.textures["tex"]
    assert tex[1][tex[0][128, 128]].tolist() == [0, 200, 0], "map_Kd image, Kd not multiplied in"


def test_a_byte_order_mark_and_libraries_in_other_folders(cube):
    """An editor's UTF-8 BOM does not hide the first line, and each library's textures are
    found beside that library."""
    other = cube.parent / "other"
    other.mkdir()
    (other / "o.mtl").write_text("newmtl blue\nKd 0 0 1\n")
    cube.write_bytes(b"\xef\xbb\xbf" + CUBE_TOP.replace("mtllib m.mtl", "mtllib m.mtl other/o.mtl").encode())
    scene = load_scene(cube)
    assert set(scene.textures) == {"red", "tex", "blue"}
    tex = scene.textures["tex"]
    assert tex[1][tex[0][128, 128]].tolist() == [0, 200, 0]


def test_smoothing_groups_become_bit_masks(cube):
    base, roof = load_scene(cube).meshes
    assert base.smoothing.tolist() == [1, 1]
    assert roof.smoothing.tolist() == [4, 0, 0]  # s 3 → bit 2; s off → faceted


def test_cube_renders_and_converts_to_asc(cube, tmp_path):
    assert main(["scene", str(cube), "--size", "64x48", "-o", str(tmp_path / "c.png")]) == 0
    assert main(["convert", str(cube), "-o", str(tmp_path / "c.asc")]) == 0
    again = load_scene(tmp_path / "c.asc")
    assert [m.name for m in again.meshes] == ["base", "roof"]


def test_spot_matches_the_corpus_asc_made_from_it(shared_data, tmp_path):
    spot = shared_data / "spot"
    obj = tmp_path / "spot.obj"
    obj.write_text((spot / "spot_triangulated.obj").read_text())
    mesh = load_scene(obj).meshes[0]
    ref = load_scene(spot / "derived" / "spot_3ds.asc").meshes[0]
    assert mesh.vertices.shape == ref.vertices.shape and mesh.faces.shape == ref.faces.shape
    ours, theirs = np.hstack([mesh.vertices, mesh.uv]), np.hstack([ref.vertices, ref.uv])
    d = ((ours[:, None, :] - theirs[None, :, :]) ** 2).sum(axis=2)
    match = np.argmin(d, axis=1)
    assert d[np.arange(len(ours)), match].max() < 1e-10, "same (position, uv) vertices, same Z-up axes"
    mapped = {tuple(np.roll(f, -int(np.argmin(f)))) for f in match[mesh.faces]}
    assert mapped == {tuple(np.roll(f, -int(np.argmin(f)))) for f in ref.faces}, "same faces, same winding"


def test_beethoven_from_the_2003_article(shared_data):
    scene = load_scene(shared_data / "pcu_200310" / "beethoven.obj")
    (mesh,) = scene.meshes
    assert len(mesh.faces) == 5028 and len(mesh.vertices) == 2655
    extent = np.ptp(mesh.vertices, axis=0)
    assert extent[2] == pytest.approx(11.575, abs=1e-3), "the bust's height (OBJ Y) is the engine's Z"


@pytest.mark.parametrize(
    ("obj", "mtl", "expected"),
    [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", None, "c.obj:4:7: face corner '4': vertex 4 does not exist"),
        ("v 0 0 0\nv 1 nan 0\n", None, "c.obj:2:5: 'nan': expected a finite number"),
        ("v 0 0 0\nv 1 x 0\n", None, "c.obj:2:5: 'x': expected a number"),
        ("v 0 0 0\nf 1 0 1\n", None, "c.obj:2:5: face corner '0'"),
        ("mtllib gone.mtl\n", None, "c.obj:1:1: mtllib 'gone.mtl': no such file"),
        ("mtllib m.mtl\n", "newmtl a\nmap_Kd gone.png\n", "m.mtl:2:1: map_Kd 'gone.png' of material 'a': no such file"),
        ("mtllib m.mtl\n", "newmtl a\nKd 1 zz 0\n", "m.mtl:2:1: Kd '1 zz 0'"),
    ],
)
def test_bad_obj_is_one_line_with_line_and_column(tmp_path, capsys, obj, mtl, expected):
    (tmp_path / "c.obj").write_text(obj)
    if mtl:
        (tmp_path / "m.mtl").write_text(mtl)
    out = tmp_path / "o.png"
    assert main(["scene", str(tmp_path / "c.obj"), "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert expected in err and len(err.splitlines()) == 1
    assert not out.exists()
