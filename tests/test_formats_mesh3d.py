"""The PC Underground .3D text mesh."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from demokit.errors import InputError
from demokit.formats import load, load_scene
from demokit.formats.mesh3d import parse_3d

MESHES = ["LUDWIG.3D", "TEMPEL.3D", "DING.3D", "BODEN.3D", "KUPPEL.3D"]


@pytest.mark.parametrize("name", MESHES)
def test_real_meshes(shared_data: Path, name: str) -> None:
    path = shared_data / "pcu_199809" / name
    lines = path.read_text(encoding="latin-1").split()
    nv, nf = int(lines[0]), int(lines[1])
    mesh = load(path)
    assert mesh.name == path.stem
    assert mesh.vertices.shape == (nv, 3) and mesh.uv.shape == (nv, 2) and mesh.faces.shape == (nf, 3)
    assert len(lines) == 2 + 5 * nv + 4 * nf  # every number was read
    assert mesh.materials == ["1"] and not mesh.face_material.any()
    assert mesh.smoothing.tolist() == [1] * nf


def test_ludwig_3d_matches_the_asc_export(shared_data: Path) -> None:
    mesh = load(shared_data / "pcu_199809/LUDWIG.3D")
    asc = load(shared_data / "pcu_199809/derived/LUDWIG.ASC").meshes[0]
    np.testing.assert_allclose(mesh.vertices, asc.vertices, atol=1e-6)
    np.testing.assert_array_equal(mesh.faces, asc.faces)  # winding turned to 3D Studio's
    np.testing.assert_allclose(mesh.uv, asc.uv, atol=1e-6)


GOOD = "4 2\r\n0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n0 0\r\n1 0\r\n1 1\r\n0 1\r\n0 1 2 3\r\n0 2 3 7\r\n"


def test_small_mesh_and_scene_wrapper(tmp_path: Path) -> None:
    mesh = parse_3d(GOOD, "quad")
    assert mesh.faces.tolist() == [[0, 2, 1], [0, 3, 2]]
    assert mesh.materials == ["3", "7"] and mesh.face_material.tolist() == [0, 1]
    path = tmp_path / "quad.3d"
    path.write_text(GOOD)
    scene = load_scene(path)
    assert [m.name for m in scene.meshes] == ["quad"] and scene.source == path


@pytest.mark.parametrize(
    "text, line, words",
    [
        (GOOD[: GOOD.index("1 1\r\n")], 7, "truncated"),
        (GOOD.replace("0 2 3 7", "0 2 4 7"), 11, "out of range"),
        (GOOD.replace("1 1 0", "1 l 0"), 4, "got 'l'"),
        (GOOD.replace("1 1 0", "1 1"), 4, "expected 3 numbers"),
        (GOOD.replace("0 1 2 3", "0 1 2.5 3"), 10, "whole number"),
        (GOOD + "5 5 5 5\r\n", 12, "unexpected line"),
        ("four two\r\n", 1, "whole number"),
        ("", 1, "empty"),
    ],
)
def test_broken_input(text: str, line: int, words: str) -> None:
    with pytest.raises(InputError) as info:
        parse_3d(text)
    assert info.value.line == line and words in info.value.message
