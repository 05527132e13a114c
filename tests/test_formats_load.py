"""load(): dispatch by suffix, and every class of broken input as ``file:line: message``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from demokit.errors import InputError
from demokit.formats import Mesh, Scene, Vue, load, load_scene, load_vue

ASC = (
    'Named object: "tri"\r\nTri-mesh, Vertices: 3     Faces: 1\r\nVertex list:\r\n'
    "Vertex 0:  X: 0     Y: 0     Z: 0\r\nVertex 1:  X: 1     Y: 0     Z: 0\r\n"
    "Vertex 2:  X: 0     Y: 1     Z: 0\r\nFace list:\r\nFace 0:    A:0 B:1 C:2 AB:1 BC:1 CA:1\r\n"
    'Material:"RED"\r\nSmoothing:  1\r\n'
)
VUE = 'VERSION 201\r\n\r\nframe 0\r\ntransform "tri" 1 0 0 0 1 0 0 0 1 0 0 0\r\ncamera 0 -5 0 0 0 0 0 50\r\n'


@pytest.mark.parametrize(
    "name, text, kind",
    [
        ("a.asc", ASC, Scene),
        ("a.ASC", ASC, Scene),
        ("b.vue", VUE, Vue),
        ("c.3d", "3 1\n0 0 0\n1 0 0\n0 1 0\n0 0\n1 0\n0 1\n0 1 2 1\n", Mesh),
    ],
)
def test_dispatch_by_suffix(tmp_path: Path, name: str, text: str, kind: type) -> None:
    path = tmp_path / name
    path.write_text(text, encoding="latin-1")
    assert isinstance(load(path), kind)


@pytest.mark.parametrize(
    "name, text, line, words",
    [
        ("truncated.asc", ASC[: ASC.index("Vertex 2")], 5, "the file ends after 2 of the 3 vertices"),
        ("index.asc", ASC.replace("C:2", "C:3"), 8, "C:3 is out of range"),
        ("number.asc", ASC.replace("Y: 1", "Y: 1,5"), 6, "'1,5'"),
        ("unknown.asc", ASC.replace("Face list:", "Faces list:"), 7, "unknown line"),
        ("eleven.vue", VUE.replace(" 0 0 0\r\ncamera", " 0 0\r\ncamera"), 4, "takes 12 numbers"),
        ("unknown.vue", VUE.replace("camera", "kamera"), 5, "unknown command"),
        ("number.vue", VUE.replace("-5", "-5x"), 5, "'-5x'"),
    ],
)
def test_broken_files_report_file_and_line(tmp_path: Path, name: str, text: str, line: int, words: str) -> None:
    path = tmp_path / name
    path.write_text(text, encoding="latin-1")
    with pytest.raises(InputError) as info:
        load(path)
    assert re.match(rf"{re.escape(str(path))}:{line}(:\d+)?: ", str(info.value)), str(info.value)
    assert words in str(info.value)


def test_latin1_names_survive(tmp_path: Path) -> None:
    path = tmp_path / "umlaut.asc"
    path.write_bytes(ASC.replace('"tri"', '"Türme"').encode("latin-1"))
    assert load(path).meshes[0].name == "Türme"


def test_missing_and_unknown_files(tmp_path: Path) -> None:
    for loader, name in (
        (load, "gone.asc"),
        (load_scene, "gone.asc"),
        (load_vue, "gone.vue"),
        (load, "gone.bmp"),
        (load, "gone.png"),
    ):
        with pytest.raises(InputError) as info:
            loader(tmp_path / name)
        assert str(info.value) == f"{tmp_path / name}: no such file"
    odd = tmp_path / "scene.lwo"
    odd.write_text("v 0 0 0\n")
    with pytest.raises(InputError, match="unknown file type '.lwo'"):
        load(odd)
    with pytest.raises(InputError, match="not a scene file"):
        load_scene(odd)
    folder = tmp_path / "folder.asc"
    folder.mkdir()
    with pytest.raises(InputError, match="is a directory"):
        load(folder)
