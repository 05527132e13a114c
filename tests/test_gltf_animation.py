"""glTF animations: STEP, LINEAR (slerp) and CUBICSPLINE samplers played at any time,
through `demokit scene --time`, the scene3d effect and `demokit convert -o .vue`."""

from __future__ import annotations

import math

import numpy as np
import pytest
from demokit_effects import _common
from demokit_effects.scene3d import Scene3D
from test_gltf_files import QUAD, Builder

from demokit.cli import main
from demokit.engine.playback import CLIP_FPS, Playback
from demokit.formats import load_scene
from demokit.formats.gltf import load_gltf
from demokit.pngio import read_indexed


def world_at(scene, t: float, mesh: int = 0) -> np.ndarray:
    state = Playback(scene).state(t * CLIP_FPS)
    obj = next(o for o in state.objects if o.mesh == mesh)
    return obj.pose.apply(scene.meshes[mesh].vertices)


def animated(tmp_path, interpolation: str, times, values, path: str = "translation"):
    b = Builder()
    b.mesh(QUAD, [0, 1, 2, 0, 2, 3])
    sampler = {"input": b.accessor(np.array(times, np.float32)), "output": b.accessor(np.array(values, np.float32))}
    sampler["interpolation"] = interpolation
    channel = {"sampler": 0, "target": {"node": 0, "path": path}}
    b.doc["animations"] = [{"samplers": [sampler], "channels": [channel]}]
    return load_gltf(b.gltf(tmp_path / "a.gltf"))


def test_linear_rotation_is_a_slerp(shared_data):
    tri = load_scene(shared_data / "gltf" / "AnimatedTriangle.gltf")
    # Keys every 0.25 s turn a quarter about glTF +Z (engine −Y); half-way between keys is 45°.
    v = world_at(tri, 0.125)
    c = math.cos(math.radians(45))
    assert np.allclose(v[1], [c, 0, c], atol=1e-6)  # glTF (1, 0, 0) turned 45° → (c, c, 0) → engine (c, 0, c)
    assert np.allclose(world_at(tri, 0.5)[1], [-1, 0, 0], atol=1e-6)
    assert Playback(tri).frame_range == (0, 30)


def test_step_holds_each_key(tmp_path):
    scene = animated(tmp_path, "STEP", [0.0, 1.0], [[0, 0, 0], [4, 0, 0]])
    assert np.allclose(world_at(scene, 0.99)[0], [0, 0, 0])
    assert np.allclose(world_at(scene, 1.0)[0], [4, 0, 0])
    assert np.allclose(world_at(scene, 5.0)[0], [4, 0, 0]), "after the last key the last value holds"


def test_linear_translation_and_glTF_y_is_engine_z(tmp_path):
    scene = animated(tmp_path, "LINEAR", [0.0, 2.0], [[0, 0, 0], [0, 4, 0]])
    assert np.allclose(world_at(scene, 0.5)[0], [0, 0, 1])


def test_cubicspline_is_the_hermite_curve_with_scaled_tangents(tmp_path):
    # (in-tangent, value, out-tangent) per key; keys 2 s apart, so tangents are scaled by 2.
    values = [[0, 0, 0], [0, 0, 0], [3, 0, 0], [0, 0, 0], [1, 0, 0], [0, 0, 0]]
    scene = animated(tmp_path, "CUBICSPLINE", [0.0, 2.0], values)
    s = 0.5
    expected = (s**3 - 2 * s**2 + s) * 3 * 2 + (-2 * s**3 + 3 * s**2) * 1
    assert world_at(scene, 1.0)[0][0] == pytest.approx(expected)
    assert world_at(scene, 2.0)[0][0] == pytest.approx(1.0)


def test_cubicspline_rotation_is_normalised(tmp_path):
    half = math.sqrt(0.5)
    values = [[0, 0, 0, 0], [0, 0, 0, 1], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, half, half], [0, 0, 0, 0]]
    scene = animated(tmp_path, "CUBICSPLINE", [0.0, 1.0], values, path="rotation")
    v = world_at(scene, 0.5)
    assert np.allclose(np.linalg.norm(v[1]), 1.0), "a rigid turn: lengths kept"


def test_scene_command_renders_any_time_and_checks_the_range(shared_data, tmp_path, capsys):
    box = shared_data / "gltf" / "BoxAnimated.gltf"
    pictures = []
    for t in ("0", "0.5", "3.3"):
        out = tmp_path / f"b{t}.png"
        assert main(["scene", str(box), "--time", t, "--size", "80x60", "-o", str(out)]) == 0
        pictures.append(read_indexed(out)[0])
    assert not np.array_equal(pictures[0], pictures[1]) and not np.array_equal(pictures[1], pictures[2])
    capsys.readouterr()
    assert main(["scene", str(box), "--time", "99", "-o", str(tmp_path / "x.png")]) == 2
    assert "--time 99" in capsys.readouterr().err


def test_scene3d_effect_plays_the_clip_with_the_clock(shared_data):
    params = {"scene": str(shared_data / "gltf" / "BoxAnimated.gltf")}
    by_clock = _common.draw_once(Scene3D, params, t=1.5, size=(64, 48), palette_range=(16, 143))[1]
    by_frame = _common.draw_once(Scene3D, {**params, "frame": 45.0}, t=0.0, size=(64, 48), palette_range=(16, 143))[1]
    start = _common.draw_once(Scene3D, params, t=0.0, size=(64, 48), palette_range=(16, 143))[1]
    assert np.array_equal(by_clock.pixels, by_frame.pixels)
    assert not np.array_equal(by_clock.pixels, start.pixels)
    assert by_clock.pixels.min() >= 16 and by_clock.pixels.max() <= 143


def test_convert_to_asc_and_vue_plays_like_the_gltf(shared_data, tmp_path, capsys):
    box = shared_data / "gltf" / "BoxAnimated.gltf"
    asc, vue = tmp_path / "box.asc", tmp_path / "box.vue"
    assert main(["convert", str(box), "-o", str(asc)]) == 0
    assert main(["convert", str(box), "-o", str(vue)]) == 0
    direct = tmp_path / "direct.png"
    via = tmp_path / "via.png"
    main(["scene", str(box), "--frame", "45", "--shading", "flat", "--size", "96x72", "-o", str(direct)])
    main(
        ["scene", str(asc), "--vue", str(vue), "--frame", "45", "--shading", "flat", "--size", "96x72", "-o", str(via)]
    )
    a, b = read_indexed(direct)[0] != 0, read_indexed(via)[0] != 0
    assert a.sum() > 500 and (a != b).sum() <= 0.01 * a.sum(), "same silhouette (VUE keeps 4 decimals)"
