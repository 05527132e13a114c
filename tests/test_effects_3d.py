"""The 3D effects: envmap, phong and scene3d (golden frames, palette ranges, properties)."""

import hashlib
from pathlib import Path

import numpy as np
import pytest
from demokit_effects import _common, _object
from demokit_effects.envmap import EnvMap
from demokit_effects.phong import Phong
from demokit_effects.scene3d import Scene3D, parse_texture_list

from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.procedural import textures

DEMOS = Path(__file__).resolve().parents[1] / "demos"
HALL = {
    "scene": "hall.asc",
    "animation": "hall.keys",
    "textures": "MARBLE=hall_marble.png, FLOOR=hall_floor.png, GOLD=hall_gold.png, BEAM=hall_beam.png",
}
RANGE = (16, 143)
STILL = {"spin": (0.0, 0.0, 0.0), "rotation": (0.0, 0.0, 0.0)}


def digest(fb: Framebuffer) -> str:
    return hashlib.sha256(fb.pixels.tobytes() + fb.palette.tobytes()).hexdigest()[:16]


def draw_effect(cls, params=None, **kw):
    kw.setdefault("palette_range", RANGE)
    return _common.draw_once(cls, params, **kw)


GOLDEN = {
    ("envmap", "plain"): "f7b07a0c652deae8",
    ("envmap", "textured"): "79b8f9baa79c168a",
    ("phong", "env"): "8b84e78c482a2759",
    ("phong", "true"): "7840806b8710aef9",
    ("scene3d", "hall"): "5c30dcd71db41d07",
}
CASES = {
    ("envmap", "plain"): (EnvMap, {}),
    ("envmap", "textured"): (EnvMap, {"shape": "sphere", "texture": "checker"}),
    ("phong", "env"): (Phong, {"mode": "env"}),
    ("phong", "true"): (Phong, {"mode": "true"}),
    ("scene3d", "hall"): (Scene3D, HALL),
}


@pytest.mark.parametrize("case", list(CASES), ids=lambda c: "-".join(c))
def test_golden_frame_and_palette_range(case):
    cls, params = CASES[case]

    def draw():
        fb = Framebuffer(160, 100)
        fb.clear(3)
        return draw_effect(cls, params, fb=fb, base_dir=DEMOS, size=(160, 100), t=2.5)[1]

    before = Framebuffer(160, 100).palette
    fb = draw()
    assert digest(fb) == GOLDEN[case]
    assert digest(draw()) == GOLDEN[case], "deterministic"
    lo, hi = RANGE
    drawn = fb.pixels[fb.pixels != 3]
    assert drawn.size > 500 and drawn.min() >= lo and drawn.max() <= hi
    assert np.array_equal(fb.palette[:lo], before[:lo]) and np.array_equal(fb.palette[hi + 1 :], before[hi + 1 :])


@pytest.mark.parametrize("cls", [EnvMap, Phong, Scene3D], ids=lambda c: c.name)
def test_parameters_are_documented_with_limits(cls):
    assert cls.__doc__
    for name, p in cls.params.items():
        assert p.doc, name
        if p.type in ("float", "int", "vec3"):
            assert p.min is not None and p.max is not None, name


@pytest.mark.parametrize("cls", [EnvMap, Phong], ids=lambda c: c.name)
@pytest.mark.parametrize("end", ["min", "max"])
def test_extreme_declared_values_give_a_sane_picture(cls, end):
    values = {}
    for k, p in cls.params.items():
        if p.type in ("float", "int"):
            values[k] = getattr(p, end)
        elif p.type == "vec3":
            values[k] = (getattr(p, end),) * 3
    for t in (0.0, 1e5):
        fb = Framebuffer(64, 40)
        fb.clear(RANGE[0])
        draw_effect(cls, values, fb=fb, size=(64, 40), t=t)
        assert fb.pixels.min() >= RANGE[0] and fb.pixels.max() <= RANGE[1]


def test_scale_zero_and_object_behind_the_eye_draw_nothing():
    for params in ({"scale": 0.0}, {"position": (0.0, 0.0, -5.0)}):
        fb = Framebuffer(80, 50)
        draw_effect(EnvMap, params, fb=fb, size=(80, 50))
        assert not fb.pixels.any()


@pytest.mark.parametrize("cls,minimum", [(EnvMap, 8), (Phong, 16), (Scene3D, 9)], ids=lambda c: getattr(c, "name", c))
def test_too_small_a_palette_range_is_a_clear_error(cls, minimum):
    with pytest.raises(InputError, match=f"at least {minimum} entries"):
        draw_effect(cls, HALL if cls is Scene3D else {}, palette_range=(10, 10 + minimum - 2), base_dir=DEMOS)


def test_a_sphere_facing_the_viewer_is_symmetric_and_reflects_the_map_centre():
    sphere = {**STILL, "shape": "sphere", "position": (0.0, 0.0, 3.0), "env": "blob"}
    effect, fb = draw_effect(EnvMap, sphere, size=(200, 200))
    px = fb.pixels.astype(int)
    assert np.array_equal(px > 0, px[:, ::-1] > 0), "the silhouette is mirror symmetric"
    # shading too, but for the quads' diagonals, which all lean one way
    assert np.mean(np.abs(px - px[:, ::-1]) <= 1) > 0.99
    # the centre normal faces the eye: it picks the env map's centre (blob: its brightest)
    assert px[100, 100] == effect.env_map[128, 128]
    # nearest point in the depth buffer: 1/z of the sphere's front (radius 1 at distance 3)
    assert fb.zbuf[100, 100] == pytest.approx(1 / 2.0, rel=0.02)


def test_phong_env_approximates_true_phong():
    a = draw_effect(Phong, {**STILL, "shape": "sphere", "mode": "env"}, size=(160, 160))[1].pixels.astype(int)
    b = draw_effect(Phong, {**STILL, "shape": "sphere", "mode": "true"}, size=(160, 160))[1].pixels.astype(int)
    assert np.array_equal(a > 0, b > 0), "same silhouette"
    inside = a > 0
    assert np.median(np.abs(a - b)[inside]) <= 4, "levels agree within a few ramp entries"


def test_phong_highlight_follows_the_light():
    def brightest_x(light):
        fb = draw_effect(Phong, {**STILL, "shape": "sphere", "mode": "true", "light": light}, size=(160, 160))[1]
        return np.argwhere(fb.pixels == fb.pixels.max())[:, 1].mean()

    assert brightest_x((-1.0, 0.0, 1.0)) < 70 < 90 < brightest_x((1.0, 0.0, 1.0))


def test_phong_spot_size_widens_the_highlight():
    def bright(spot):
        fb = draw_effect(Phong, {**STILL, "shape": "sphere", "spot": spot, "light": (0, 0, 1)}, size=(160, 160))[1]
        return (fb.pixels >= RANGE[1] - 8).sum()

    assert bright(0.6) > bright(0.15) > 0


def test_phong_map_levels_and_spot():
    small, big = textures.phong_map(64, spot=0.1), textures.phong_map(64, spot=0.6)
    assert small.dtype == np.uint8 and small.max() <= 63 and small[128, 128] == small.max()
    assert (big > 48).sum() > (small > 48).sum()
    with pytest.raises(ValueError):
        textures.phong_map(64, spot=0.0)


def test_rotation_helper_is_orthonormal_and_turns_the_right_way():
    r = _object.rotation((30.0, -50.0, 70.0))
    assert np.allclose(r @ r.T, np.eye(3)) and np.linalg.det(r) == pytest.approx(1.0)
    assert np.allclose(_object.rotation((0, 0, 90)) @ [1, 0, 0], [0, 1, 0])


def test_a_mesh_from_a_file_and_a_missing_object(tmp_path):
    from demokit.convert.asc_writer import write_asc
    from demokit.formats.model import Scene
    from demokit.procedural import meshes

    (tmp_path / "one.asc").write_bytes(write_asc(Scene(meshes=[meshes.sphere()])).encode("latin-1"))
    effect, fb = draw_effect(EnvMap, {"mesh": "one.asc"}, base_dir=tmp_path, size=(80, 50))
    assert (fb.pixels > 0).sum() > 200
    assert np.allclose(np.linalg.norm(effect.shape.vertices, axis=1).max(), 1.0)
    with pytest.raises(InputError, match="'nope' not found.*sphere"):
        draw_effect(EnvMap, {"mesh": "one.asc", "object": "nope"}, base_dir=tmp_path)


def test_scene3d_frame_track_equals_the_clock():
    by_clock = draw_effect(Scene3D, HALL, base_dir=DEMOS, t=2.0, size=(96, 60))[1]
    by_track = draw_effect(Scene3D, {**HALL, "frame": 60.0}, base_dir=DEMOS, t=7.0, size=(96, 60))[1]
    assert digest(by_clock) == digest(by_track)
    other = draw_effect(Scene3D, {**HALL, "fps": 15.0}, base_dir=DEMOS, t=2.0, size=(96, 60))[1]
    assert digest(other) != digest(by_clock)


def test_scene3d_loops_or_holds_at_the_end():
    effect, _ = draw_effect(Scene3D, HALL, base_dir=DEMOS, size=(32, 20))
    p = {k: v.default for k, v in Scene3D.params.items()} | HALL
    frame = _common.Frame(None, 0.0, local=481 / 30.0, params=p)
    assert effect.frame_at(frame) == pytest.approx(0.0, abs=1e-9)
    effect.loop = False
    assert effect.frame_at(frame) == 480


def test_scene3d_camera_by_name_and_override():
    asc_cam = draw_effect(Scene3D, {**HALL, "animation": None, "camera": "Camera01"}, base_dir=DEMOS, size=(96, 60))[1]
    no_anim = draw_effect(Scene3D, {**HALL, "animation": None}, base_dir=DEMOS, size=(96, 60))[1]
    assert digest(asc_cam) == digest(no_anim), "without animation the ASC camera is used"
    eye = draw_effect(
        Scene3D,
        {**HALL, "eye": (0.0, -400.0, 300.0), "look_at": (0.0, 0.0, 0.0), "fov": 40.0},
        base_dir=DEMOS,
        size=(96, 60),
    )[1]
    assert digest(eye) != digest(asc_cam)
    with pytest.raises(InputError, match="Camera01"):
        draw_effect(Scene3D, {**HALL, "camera": "Nope"}, base_dir=DEMOS)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "texture_affine", "envmap", "phong_env", "phong"])
def test_scene3d_every_shading_draws_inside_the_range(shading):
    fb = draw_effect(Scene3D, {**HALL, "shading": shading}, base_dir=DEMOS, size=(96, 60))[1]
    assert fb.pixels.min() >= RANGE[0] and fb.pixels.max() <= RANGE[1]
    assert len(np.unique(fb.pixels)) > 4


def test_scene3d_needs_a_scene_and_parses_texture_lists():
    with pytest.raises(InputError, match="needs a scene file"):
        draw_effect(Scene3D, {})
    assert parse_texture_list("A B=x.png; y.bmp ,") == ({"A B": "x.png"}, ["y.bmp"])
    with pytest.raises(InputError, match="MATERIAL=FILE"):
        parse_texture_list("=x.png")


def test_scene3d_plays_the_articles_scenes(shared_data):
    d = shared_data / "pcu_199809"
    params = {
        "scene": str(d / "derived" / "PCMAG.ASC"),
        "animation": str(d / "PCMAG.VUE"),
        "textures": ", ".join(str(d / f) for f in ("SAND.BMP", "SKY.BMP", "METAL7.BMP", "BENEDETI.BMP")),
    }
    effect, fb = draw_effect(Scene3D, params, t=5.0, size=(160, 100), palette_range=(1, 239))
    assert effect.drawer.frame_range == (0, 500)
    assert len(np.unique(fb.pixels)) > 40, "textured and shaded"
