"""ASC writer, one ASC → one-frame VUE, and ASC sequences → VUE by fitted motion."""

import math
import subprocess
import sys

import numpy as np
import pytest

from demokit.convert.asc_sequence import fit_motion, order_sequence
from demokit.convert.asc_writer import write_asc
from demokit.convert.run import convert
from demokit.errors import InputError
from demokit.formats.asc import parse_asc
from demokit.formats.model import Camera, Light, Mesh, Scene
from demokit.formats.vue import parse_vue


def box_mesh(name="box") -> Mesh:
    """A closed, slightly irregular solid about 2 units across (not flat: affine is determined)."""
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * [1.0, 0.8, 0.6]
    v = np.vstack([v, [[0.1, 0.2, 1.2]]])
    faces = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [1, 5, 8],
            [5, 7, 8],
            [7, 3, 8],
            [3, 1, 8],
        ],
        np.int32,
    )
    n = len(faces)
    return Mesh(
        name,
        v,
        faces,
        uv=np.linspace(0, 1, 2 * len(v)).reshape(-1, 2),
        materials=["RED", "BLUE"],
        face_material=np.arange(n, dtype=np.int32) % 2,
        smoothing=(np.arange(n) % 3).astype(np.uint32) * 5,
        edge_visible=np.tile([True, False, True], (n, 1)),
    )


def scene_with(meshes, camera_x=0.0) -> Scene:
    return Scene(
        meshes=meshes,
        lights=[
            Light("Omni", np.array([10.0, -5, 20]), np.array([1.0, 0.9, 0.5])),
            Light("Spot", np.array([0.0, -10, 10]), np.ones(3), np.zeros(3), 25.0, 40.0),
        ],
        cameras=[Camera("Camera01", np.array([camera_x, -20, 5]), np.zeros(3), 3.0, 35.0)],
        ambient=np.array([0.1, 0.1, 0.1]),
    )


def motion(k: int) -> np.ndarray:
    """Frame k's row-form transform: rigid for the first frames, then shear and scale."""
    a = 0.3 * k
    r = np.array([[math.cos(a), math.sin(a), 0], [-math.sin(a), math.cos(a), 0], [0, 0, 1]])
    if k >= 4:
        r = r @ np.array([[1.2, 0.1, 0], [0, 0.9, 0.2], [0, 0, 1.1]])
    return np.vstack([r, [k * 0.7, -k * 0.2, k * 0.05]])


def test_asc_writer_round_trips_through_the_parser():
    scene = scene_with([box_mesh(), box_mesh("second box")])
    back = parse_asc(write_asc(scene))
    for a, b in zip(scene.meshes, back.meshes, strict=True):
        assert a.name == b.name
        np.testing.assert_allclose(a.vertices, b.vertices, atol=1e-6)
        np.testing.assert_allclose(a.uv, b.uv, atol=1e-6)
        np.testing.assert_array_equal(a.faces, b.faces)
        np.testing.assert_array_equal(a.smoothing, b.smoothing)
        np.testing.assert_array_equal(a.edge_visible, b.edge_visible)
        assert [a.materials[i] for i in a.face_material] == [b.materials[i] for i in b.face_material]
    assert back.lights[1].is_spot and back.lights[1].falloff == 40.0
    assert back.cameras[0].lens == 35.0 and back.cameras[0].roll == 3.0
    np.testing.assert_allclose(back.ambient, 0.1)


def test_one_asc_is_a_one_frame_vue_that_shows_the_pose(shared_data, tmp_path):
    src = shared_data / "secondreality" / "UUSALKU.ASC"
    out = tmp_path / "one.vue"
    convert([src], out)
    vue = parse_vue(out.read_text())
    scene = parse_asc(src.read_text(encoding="latin-1"))
    assert vue.version == 201 and len(vue.frames) == 1
    frame = vue.frames[0]
    assert [t.name for t in frame.transforms] == [m.name for m in scene.meshes]
    for t, m in zip(frame.transforms, scene.meshes, strict=True):  # M0 = M(0): v·M0⁻¹·M(0) = v
        m0 = np.vstack([t.rotation, t.translation])
        np.testing.assert_allclose(m.vertices @ m0[:3] + m0[3], m.vertices, atol=1e-9)
    assert frame.viewport.kind == "camera" and frame.viewport.lens == pytest.approx(scene.cameras[0].lens)
    assert [light.name for light in frame.lights] == [light.name for light in scene.lights]


def write_sequence(folder, count, mesh=None, names="walk{}.asc"):
    mesh = mesh or box_mesh()
    paths = []
    for k in range(count):
        m = motion(k)
        moved = Mesh(
            mesh.name,
            mesh.vertices @ m[:3] + m[3],
            mesh.faces,
            mesh.uv,
            mesh.materials,
            mesh.face_material,
            mesh.smoothing,
            mesh.edge_visible,
        )
        p = folder / names.format(k)
        p.write_text(write_asc(scene_with([moved, box_mesh("still")], camera_x=k)), newline="")
        paths.append(p)
    return paths


def test_sequence_plays_back_every_frames_vertices(tmp_path):
    paths = write_sequence(tmp_path, 12)
    out = tmp_path / "walk.vue"
    notes = convert(list(reversed(paths)), out)  # given out of order: sorted by number
    vue = parse_vue(out.read_text())
    assert len(vue.frames) == 12
    assert any('"box": affine' in n for n in notes) and any('"still": rigid' in n for n in notes)
    first = parse_asc(paths[0].read_text())
    m0 = {
        t.name: np.vstack([np.hstack([t.rotation, [[0], [0], [0]]]), np.append(t.translation, 1)])
        for t in vue.frames[0].transforms
    }
    for k, frame in enumerate(vue.frames):
        exported = parse_asc(paths[k].read_text())
        for t in frame.transforms:
            mk = np.vstack([np.hstack([t.rotation, [[0], [0], [0]]]), np.append(t.translation, 1)])
            v = np.hstack([first.mesh(t.name).vertices, np.ones((9, 1))])
            played = (v @ np.linalg.inv(m0[t.name]) @ mk)[:, :3]
            want = exported.mesh(t.name).vertices
            assert (np.abs(played - want) / np.maximum(1, np.abs(want))).max() <= 1e-3, (k, t.name)
        assert frame.viewport.position[0] == pytest.approx(k)


def test_files_are_ordered_by_number_not_by_name(tmp_path):
    names = [tmp_path / n for n in ("walk10.asc", "walk2.asc", "walk1.asc")]
    assert [p.name for p in order_sequence(names)] == ["walk1.asc", "walk2.asc", "walk10.asc"]
    with pytest.raises(InputError, match="frame number"):
        order_sequence([tmp_path / "a.asc", tmp_path / "b1.asc"])
    with pytest.raises(InputError, match="also belongs"):
        order_sequence([tmp_path / "a01.asc", tmp_path / "b1.asc"])


def test_a_morph_is_refused_naming_object_and_frame(tmp_path):
    paths = write_sequence(tmp_path, 4)
    scene = parse_asc(paths[2].read_text())
    scene.mesh("box").vertices[8] += [0.0, 0.0, 0.5]  # one vertex moves on its own
    paths[2].write_text(write_asc(scene), newline="")
    out = tmp_path / "m.vue"
    with pytest.raises(InputError) as e:
        convert(paths, out)
    assert str(e.value).startswith(str(paths[2])) and '"box" changes shape at frame 2' in str(e.value)
    assert not out.exists()


def test_an_object_missing_from_a_frame_is_an_error(tmp_path):
    paths = write_sequence(tmp_path, 3)
    scene = parse_asc(paths[1].read_text())
    scene.meshes = [m for m in scene.meshes if m.name != "still"]
    paths[1].write_text(write_asc(scene), newline="")
    out = tmp_path / "m.vue"
    r = subprocess.run(
        [sys.executable, "-m", "demokit", "convert", *map(str, paths), "-o", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert r.stderr.strip() == f'{paths[1]}: object "still" of {paths[0]} is missing from this frame'
    assert not out.exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_fit_prefers_rigid_and_reports_the_residual():
    v0 = box_mesh().vertices
    m = motion(3)
    fit = fit_motion(v0, v0 @ m[:3] + m[3], 1e-6)
    assert fit.kind == "rigid" and fit.residual < 1e-12
    np.testing.assert_allclose(fit.matrix, m, atol=1e-12)
    flat = v0.copy()
    flat[:, 2] = 0
    stretched = flat * [2.0, 1.0, 1.0] + [0, 0, 3]
    fit = fit_motion(flat, stretched, 1e-6)  # a flat object: its normal follows the plane
    assert fit.kind == "affine"
    np.testing.assert_allclose(fit.matrix, [[2, 0, 0], [0, 1, 0], [0, 0, math.sqrt(2)], [0, 0, 3]], atol=1e-12)
    line = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    assert fit_motion(line, line * 2, 1e-6) is None  # a line cannot tell a stretch from a turn
