"""Scene state + camera → raster calls: clipping, culling, orientation, every shading mode."""

import math

import numpy as np
import pytest

from demokit.engine import materials as mat
from demokit.engine.camera import Camera
from demokit.engine.lighting import LightSet
from demokit.engine.pipeline import PreparedMesh, View, draw_object
from demokit.engine.scene_drawer import SceneDrawer, draw_posed_mesh
from demokit.engine.transform import Pose
from demokit.formats.model import Light, Mesh, Scene
from demokit.framebuffer import Framebuffer
from demokit.raster import SHADINGS


def sphere(n=16, radius=1.0, centre=(0, 0, 0)):
    """UV sphere, outward counter-clockwise faces, one smoothing group, mapped."""
    verts, uv, faces = [], [], []
    for i in range(n + 1):
        th = math.pi * i / n
        for j in range(2 * n + 1):
            ph = 2 * math.pi * j / (2 * n)
            verts.append((math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)))
            uv.append((j / (2 * n), i / n))
    row = 2 * n + 1
    for i in range(n):
        for j in range(2 * n):
            a, b, c, d = i * row + j, i * row + j + 1, (i + 1) * row + j, (i + 1) * row + j + 1
            if i > 0:
                faces.append((a, c, b))
            if i < n - 1:
                faces.append((b, c, d))
    v = np.array(verts) * radius + centre
    f = np.array(faces, np.int32)
    return Mesh("ball", v, f, np.array(uv), ["M"], np.zeros(len(f), np.int32), np.ones(len(f), np.uint32))


def quad(name, corners, material="M"):
    v = np.array(corners, float)
    return Mesh(
        name,
        v,
        np.array([[0, 1, 2], [0, 2, 3]], np.int32),
        np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]),
        [material],
        np.zeros(2, np.int32),
    )


def drawn_mask(fb, background):
    return fb.pixels != background


def draw_scene(scene, camera, shading="gouraud", size=(160, 120), **kw):
    r = SceneDrawer(scene, shading=shading, **kw)
    fb = Framebuffer(*size)
    r.install_palette(fb)
    n = r.draw(fb, 0, camera=camera)
    return fb, r, n


def test_target_projects_to_the_centre_of_the_picture():
    cam = Camera((7, -9, 4), (1, 2, 0.5), fov=40)
    fb, r, n = draw_scene(Scene(meshes=[sphere(radius=0.5, centre=(1, 2, 0.5))]), cam)
    ys, xs = np.nonzero(drawn_mask(fb, r.materials.background))
    assert n > 0 and abs(xs.mean() + 0.5 - 80) < 1.0 and abs(ys.mean() + 0.5 - 60) < 1.0


def test_picture_is_upright_and_not_mirrored():
    # looking along +Y with Z up: a quad at +X shows on the right, one at +Z at the top
    # (x then z increasing winds them counter-clockwise seen from −Y, where the camera is)
    right = quad("right", [(2, 0, -0.5), (3, 0, -0.5), (3, 0, 0.5), (2, 0, 0.5)])
    top = quad("top", [(-0.5, 0, 2), (0.5, 0, 2), (0.5, 0, 3), (-0.5, 0, 3)])
    cam = Camera((0, -10, 0), (0, 0, 0), fov=60)
    fb, r, _ = draw_scene(Scene(meshes=[right, top], lights=[Light("l", np.array([0.0, -10, 0]))]), cam)
    ys, xs = np.nonzero(drawn_mask(fb, r.materials.background))
    right_px = xs > 100
    assert right_px.any() and np.all(np.abs(ys[right_px] - 60) < 12)
    top_px = ys < 40
    assert top_px.any() and np.all(np.abs(xs[top_px] - 80) < 12)


def test_roll_turns_the_picture():
    bar = Scene(meshes=[quad("bar", [(-0.1, 0, -2), (0.1, 0, -2), (0.1, 0, 2), (-0.1, 0, 2)])])
    upright, r, _ = draw_scene(bar, Camera((0, -10, 0), (0, 0, 0), fov=60))
    rolled, _, _ = draw_scene(bar, Camera((0, -10, 0), (0, 0, 0), roll=90, fov=60))
    ys, xs = np.nonzero(drawn_mask(upright, r.materials.background))
    assert np.ptp(ys) > 3 * np.ptp(xs)
    ys, xs = np.nonzero(drawn_mask(rolled, r.materials.background))
    assert np.ptp(xs) > 3 * np.ptp(ys)


def test_positive_roll_moves_a_marker_above_the_centre_to_the_upper_right():
    # the picture turns clockwise: a marker straight above the target moves right (and stays up)
    marker = quad("marker", [(-0.3, 0, 2.2), (0.3, 0, 2.2), (0.3, 0, 2.8), (-0.3, 0, 2.8)])
    scene = Scene(meshes=[marker], lights=[Light("l", np.array([0.0, -10, 0]))])
    for roll, side in ((30.0, 1), (-30.0, -1)):
        fb, r, _ = draw_scene(scene, Camera((0, -10, 0), (0, 0, 0), roll=roll, fov=60))
        ys, xs = np.nonzero(drawn_mask(fb, r.materials.background))
        width, height = fb.width, fb.height
        assert xs.size and np.all(ys < height / 2)
        assert np.all((xs - width / 2) * side > 0), f"roll {roll}: marker at x {xs.min()}..{xs.max()} of {width}"


def test_geometry_behind_the_camera_or_across_the_near_plane_is_clipped_not_wrapped():
    # a floor below the eye running from far in front to far behind the camera
    floor = quad("floor", [(-50, -50, -1), (50, -50, -1), (50, 50, -1), (-50, 50, -1)])
    behind = sphere(radius=1, centre=(0, -20, 0))
    cam = Camera((0, 0, 0), (0, 1, 0), fov=90, near=0.5)
    fb, r, n = draw_scene(Scene(meshes=[floor, behind], lights=[Light("l", np.array([0.0, 0, 5]))]), cam)
    mask = drawn_mask(fb, r.materials.background)
    assert n > 0
    assert not mask[:58].any()  # nothing above the horizon (a wrapped triangle would be)
    assert mask[70:].all()  # the floor reaches the bottom edge: clipped at near, not dropped
    _, _, n_behind = draw_scene(Scene(meshes=[behind]), cam)
    assert n_behind == 0


def test_objects_outside_the_frustum_are_skipped_before_the_raster(monkeypatch):
    import demokit.engine.pipeline as pipeline

    calls = []
    monkeypatch.setattr(pipeline, "draw_lit_mesh", lambda *a, **k: calls.append(1) or 0)
    mesh = PreparedMesh.from_mesh(sphere(radius=1, centre=(100, 0, 0)))
    cam = Camera((0, -10, 0), (0, 0, 0), fov=60)
    m = mat.build(["M"], {}, None, "gouraud")
    fb = Framebuffer(64, 48)
    lights = LightSet.from_lights([Light("l", np.zeros(3))], [0.1] * 3)
    assert draw_object(fb, mesh, Pose.identity(), View.of(cam, 64, 48), "gouraud", m, lights) == 0
    assert calls == []
    draw_object(fb, mesh, Pose(np.eye(3), np.array([-100.0, 0, 0])), View.of(cam, 64, 48), "gouraud", m, lights)
    assert calls == [1]


def test_back_faces_are_culled_and_mirrored_poses_stay_visible():
    tri = quad("q", [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)])  # faces −Y
    cam_front = Camera((0, -5, 0), (0, 0, 0), fov=60)
    cam_back = Camera((0, 5, 0), (0, 0, 0), fov=60)
    m = mat.build(["M"], {}, None, "gouraud")
    lights = LightSet.from_lights([], [1, 1, 1])
    mesh = PreparedMesh.from_mesh(tri)
    fb = Framebuffer(64, 48)
    assert draw_object(fb, mesh, Pose.identity(), View.of(cam_front, 64, 48), "flat", m, lights) > 0
    fb.clear_z()
    assert draw_object(fb, mesh, Pose.identity(), View.of(cam_back, 64, 48), "flat", m, lights) == 0
    mirror = Pose(np.diag([1.0, -1.0, 1.0]), np.zeros(3))  # now faces +Y, winding flipped too
    assert draw_object(fb, mesh, mirror, View.of(cam_back, 64, 48), "flat", m, lights) > 0


@pytest.mark.parametrize("textured", [True, False])
@pytest.mark.parametrize("shading", SHADINGS)
def test_every_shading_mode_draws_a_lit_sphere_inside_its_palette_range(shading, textured):
    rng = np.random.default_rng(0)
    pal = rng.integers(0, 256, (256, 3)).astype(np.uint8)
    tex = (rng.integers(0, 256, (256, 256)).astype(np.uint8), pal) if textured else None
    scene = Scene(meshes=[sphere()], lights=[Light("l", np.array([-5.0, -10, 8]))], ambient=np.full(3, 0.1))
    fb, r, n = draw_scene(
        scene, Camera((0, -6, 0), (0, 0, 0), fov=40), shading, default_texture=tex, palette_range=(100, 199)
    )
    mask = drawn_mask(fb, r.materials.background)
    assert n > 0 and mask.sum() > 0.15 * mask.size
    assert fb.pixels.min() >= 100 and fb.pixels.max() <= 199
    assert len(np.unique(fb.pixels[mask])) > 3  # shaded or textured, not one flat blob


def test_lit_side_is_brighter_than_the_far_side():
    scene = Scene(meshes=[sphere()], lights=[Light("l", np.array([-20.0, -5, 0]))])
    fb, r, _ = draw_scene(scene, Camera((0, -6, 0), (0, 0, 0), fov=40), "gouraud")
    lum = fb.palette[fb.pixels].astype(float).sum(axis=2)
    mask = drawn_mask(fb, r.materials.background)
    left = lum[:, :80][mask[:, :80]].mean()
    right = lum[:, 80:][mask[:, 80:]].mean()
    assert left > 2 * right  # light at −X: the left of the picture


def test_background_fills_uncovered_pixels():
    fb, r, _ = draw_scene(Scene(meshes=[sphere()]), Camera((0, -6, 0), (0, 0, 0), fov=40), background=(0, 40, 80))
    assert fb.palette[fb.pixels[0, 0]].tolist() == [0, 40, 80]


def test_draw_posed_mesh_for_effects():
    m = mat.build(["M"], {}, None, "phong")
    fb = Framebuffer(80, 60)
    m.install(fb.palette)
    fb.clear(m.background)
    cam = Camera((0, -6, 0), (0, 0, 0), fov=40)
    a = math.radians(30)
    pose = Pose(
        np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]]) * 0.5,
        np.array([0.5, 0, 0]),
    )
    n = draw_posed_mesh(fb, PreparedMesh.from_mesh(sphere()), pose, cam, m, "phong")
    ys, xs = np.nonzero(fb.pixels != m.background)
    assert n > 0 and xs.mean() > 40  # moved right by the pose


def test_real_bust_frames_are_upright(shared_data):
    from demokit.formats import load_scene, load_texture, load_vue

    d = shared_data / "pcu_199809"
    r = SceneDrawer(
        load_scene(d / "derived" / "LUDWIG.ASC"),
        load_vue(d / "LUDWIG.VUE"),
        default_texture=load_texture(d / "TEXTURE.BMP"),
        shading="texture_gouraud",
    )
    fb = Framebuffer(160, 120)
    r.install_palette(fb)
    for frame in (0, 400):
        r.draw(fb, frame)
        rows = np.nonzero((fb.pixels != r.materials.background).any(axis=1))[0]
        widths = [(fb.pixels[y] != r.materials.background).sum() for y in rows]
        third = len(rows) // 3
        assert np.mean(widths[-third:]) > 1.25 * np.mean(widths[:third])  # shoulders below the head


def test_non_uniform_scale_lights_the_true_surface_normals():
    from demokit.engine.pipeline import _lit

    mesh = PreparedMesh.from_mesh(sphere(24))
    a = np.diag([3.0, 1.0, 0.3])
    pose = Pose(a, np.array([1.0, 2.0, 0.0]))
    light_pos = np.array([1.0, 2.0, 0.0]) + np.array([1e4, -2e4, 3e4])  # far: a direction
    lights = LightSet.from_lights([Light("l", light_pos)], [0, 0, 0])
    got = _lit(mesh.surface, pose, pose.inverse(), lights)
    p = mesh.vertices
    true_n = p / np.diag(a)  # ellipsoid normal ∝ (x/a², …) at world point a·p
    true_n /= np.linalg.norm(true_n, axis=1)[:, None]
    to_light = light_pos - pose.apply(p)
    to_light /= np.linalg.norm(to_light, axis=1)[:, None]
    expected = np.clip(np.einsum("ij,ij->i", true_n, to_light), 0, 1)
    err = np.abs(got - expected)
    assert np.median(err) < 0.005 and err.max() < 0.1  # the mesh's normals only approximate a sphere's
    naive_n = mesh.normals @ a.T
    naive_n /= np.linalg.norm(naive_n, axis=1)[:, None]
    naive = np.clip(np.einsum("ij,ij->i", naive_n, to_light), 0, 1)
    assert np.abs(naive - expected).max() > 0.3  # transforming normals like points would be wrong


@pytest.mark.parametrize("shading", ["flat", "gouraud", "texture_gouraud"])
def test_a_mesh_of_several_materials_draws_each_of_them_where_its_faces_are(shading):
    # Three quads side by side in one mesh, materials A, B, A: group B's faces are the
    # middle of the face list, so the back-face test must keep the face order of the mesh.
    quads = [
        quad(f"q{k}", [(x, 0, -1), (x + 1, 0, -1), (x + 1, 0, 1), (x, 0, 1)]) for k, x in enumerate((-1.5, -0.5, 0.5))
    ]
    v = np.concatenate([q.vertices for q in quads])
    f = np.concatenate([q.faces + 4 * k for k, q in enumerate(quads)]).astype(np.int32)
    uv = np.concatenate([q.uv for q in quads])
    mesh = Mesh("m", v, f, uv, ["A", "B"], np.array([0, 0, 1, 1, 0, 0], np.int32))
    back = quad("back", [(-1.5, 0, -1), (-1.5, 0, 1), (1.5, 0, 1), (1.5, 0, -1)])  # facing away: culled
    cam = Camera((0, -6, 0), (0, 0, 0), fov=50)
    textures = {"A": (np.full((256, 256), 1, np.uint8), np.array([[0, 0, 0], [255, 0, 0]], np.uint8))}
    textures["B"] = (np.full((256, 256), 1, np.uint8), np.array([[0, 0, 0], [0, 0, 255]], np.uint8))
    fb, r, n = draw_scene(
        Scene(meshes=[mesh, back], lights=[Light("l", np.array([0.0, -6, 0]))]),
        cam,
        shading,
        textures=textures if shading == "texture_gouraud" else None,
    )
    rgb = fb.to_rgb().astype(int)
    row = rgb[60]
    drawn = np.nonzero(fb.pixels[60] != r.materials.background)[0]
    assert n > 0 and len(drawn) > 60
    thirds = np.array_split(drawn, 3)
    colours = [row[t].mean(axis=0) for t in thirds]
    assert np.allclose(colours[0], colours[2], atol=8), "the outer quads share material A"
    assert np.abs(colours[1] - colours[0]).max() > 20, "the middle quad has material B"


@pytest.mark.parametrize("shading", ["flat", "gouraud", "texture_gouraud", "envmap", "phong"])
def test_an_object_scaled_to_nothing_draws_nothing(shading):
    # A glTF or keyframed object that scales in from zero passes through a singular pose.
    mesh = PreparedMesh.from_mesh(sphere())
    cam = Camera((0, -10, 0), (0, 0, 0), fov=60)
    m = mat.build(["M"], {}, None, shading)
    fb = Framebuffer(64, 48)
    lights = LightSet.from_lights([Light("l", np.array([0.0, -10.0, 0.0]))], [0.1] * 3)
    view = View.of(cam, 64, 48)
    assert draw_object(fb, mesh, Pose(np.zeros((3, 3)), np.zeros(3)), view, shading, m, lights) == 0
    assert draw_object(fb, mesh, Pose(np.eye(3) * 1e-3, np.zeros(3)), view, shading, m, lights) >= 0
