"""The compiled per-vertex stage computes what the engine's formulas say, NaN included."""

import numpy as np
import pytest

from demokit.engine import vertex_kernels
from demokit.engine.camera import Camera
from demokit.engine.lighting import LightSet, Surface, intensities
from demokit.engine.pipeline import PreparedMesh, View, posed
from demokit.engine.transform import Pose
from demokit.formats.model import Light
from demokit.procedural.meshes import sphere

RNG = np.random.default_rng(11)


def test_transform_is_the_affine_map():
    points = RNG.normal(size=(500, 3)) * 50
    m = RNG.normal(size=(3, 3))
    t = RNG.normal(size=3) * 10
    got = vertex_kernels.transform(points, m, t)
    assert got.shape == (500, 3)
    assert np.allclose(got, points @ m.T + t, rtol=1e-13, atol=1e-11)


def test_front_faces_keep_order_and_dtype():
    planes = np.column_stack([RNG.normal(size=(200, 3)), RNG.normal(size=200)])
    tris = RNG.integers(0, 1000, size=(200, 3)).astype(np.int64)
    eye = np.array([0.3, -2.0, 1.5])
    shown, mask = vertex_kernels.front_faces(planes, eye, tris)
    expected = planes[:, :3] @ eye + planes[:, 3] > 0
    assert np.array_equal(mask, expected)
    assert shown.dtype == np.int64 and np.array_equal(shown, tris[expected])


def test_a_nan_eye_shows_no_face():
    planes = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 2.0]])
    shown, mask = vertex_kernels.front_faces(planes, np.array([np.nan, 0.0, 1.0]), np.zeros((2, 3), np.int64))
    assert not mask.any() and shown.shape == (0, 3)


def _by_formula(points, normals, lights: LightSet) -> np.ndarray:
    """The intensity formula, written out per light with numpy."""
    total = np.full(len(points), lights.ambient)
    for k in range(len(lights.strength)):
        to_light = lights.positions[k] - points
        dist = np.linalg.norm(to_light, axis=1)
        lambert = np.maximum(np.einsum("ij,ij->i", normals, to_light), 0.0) / dist
        if lights.cos_fall[k] > -2.0:
            cos_a = -(to_light @ lights.axis[k]) / dist
            s = np.clip((cos_a - lights.cos_fall[k]) / (lights.cos_hot[k] - lights.cos_fall[k]), 0, 1)
            lambert *= s * s * (3 - 2 * s)
        total += lights.strength[k] * lambert
    return np.clip(total, 0.0, 1.0)


def test_intensities_follow_the_formula_for_omni_and_spot_lights():
    points = RNG.normal(size=(300, 3))
    normals = RNG.normal(size=(300, 3))
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    lights = LightSet.from_lights(
        [
            Light("omni", np.array([4.0, 1.0, 2.0]), np.array([0.6, 0.5, 0.4])),
            Light("spot", np.array([-3.0, 2.0, 5.0]), np.ones(3), target=np.zeros(3), hotspot=20, falloff=70),
        ],
        ambient=0.05,
    )
    got = intensities(Surface.of(points, normals), lights)
    assert np.allclose(got, _by_formula(points, normals, lights), rtol=1e-12, atol=1e-14)
    assert 0.05 <= got.min() and got.max() <= 1.0 and got.max() > 0.3


def test_a_nan_point_gives_a_nan_intensity_and_spares_the_others():
    points = np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]])
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    lights = LightSet.from_lights([Light("l", np.array([0.0, 0.0, 2.0]))], ambient=0.1)
    got = intensities(Surface.of(points, normals), lights)
    assert got[0] == pytest.approx(1.0) and np.isnan(got[1])


@pytest.mark.parametrize(("cos_hot", "cos_fall"), [(0.9, 0.5), (0.5, 0.5)])
def test_cone_factor_edges(cos_hot, cos_fall):
    assert vertex_kernels.cone_factor(1.0, cos_hot, cos_fall) == 1.0
    assert vertex_kernels.cone_factor(0.2, cos_hot, cos_fall) == 0.0
    if cos_hot > cos_fall:
        assert 0.0 < vertex_kernels.cone_factor(0.7, cos_hot, cos_fall) < 1.0


def test_front_faces_refuses_a_triangle_list_of_another_length():
    planes = np.zeros((4, 4))
    with pytest.raises(ValueError, match="one plane per triangle"):
        vertex_kernels.front_faces(planes, np.zeros(3), np.zeros((3, 3), np.int64))


def _rotation(rng) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q


def _posed(mesh, pose: Pose, view: View, lights: LightSet, light=True):
    return posed(mesh, pose, view, lights, "texture_gouraud" if light else "envmap")


LIGHTS = LightSet.from_lights(
    [
        Light("omni", np.array([30.0, -40.0, 20.0]), np.array([0.9, 0.8, 0.7])),
        Light("spot", np.array([-20.0, -30.0, 40.0]), np.ones(3), target=np.zeros(3), hotspot=25, falloff=60),
    ],
    ambient=0.1,
)


@pytest.mark.parametrize("seed", range(6))
def test_the_posed_mesh_in_one_call_is_the_step_by_step_pipeline(seed):
    """What the engine computed in numpy, one step at a time: compose, back faces from the
    eye in object space, camera-space vertices, lights moved into object space."""
    rng = np.random.default_rng(seed)
    mesh = PreparedMesh.from_mesh(sphere(1.0, 24, 12))
    a = _rotation(rng) * rng.uniform(0.5, 3.0) * (-1 if seed % 2 else 1)  # mirrored every other time
    pose = Pose(a, rng.normal(size=3))
    view = View.of(Camera(rng.normal(size=3) * 2 + (0, -12, 0), (0, 0, 0), fov=50), 320, 240)
    status, front, shown, cam, centre, packed = _posed(mesh, pose, view, LIGHTS)
    assert status == vertex_kernels.LIT
    inv = pose.inverse()
    m, t = view.rotation @ pose.matrix, view.rotation @ pose.translation + view.translation
    want_front, want_shown = vertex_kernels.front_faces(
        mesh.planes, inv.apply(view.camera.position[None])[0], mesh.faces
    )
    assert np.array_equal(shown, want_shown) and np.array_equal(front, want_front)
    assert np.allclose(cam, mesh.vertices @ m.T + t, rtol=1e-13, atol=1e-12)
    assert np.allclose(centre, m @ mesh.centre + t, rtol=1e-13, atol=1e-12)
    want = intensities(mesh.surface, LIGHTS.moved(inv), mesh.uv)
    assert np.allclose(packed, want, rtol=1e-12, atol=1e-13)
    assert packed[:, 0].max() > 0.5 and packed[:, 0].min() < 0.2  # lit and unlit sides both there


def test_the_posed_mesh_says_why_it_stopped():
    mesh = PreparedMesh.from_mesh(sphere(1.0, 16, 8))
    view = View.of(Camera((0, -10, 0), (0, 0, 0), fov=50), 320, 240)
    behind = Pose(np.eye(3), np.array([0.0, -30.0, 0.0]))
    assert _posed(mesh, behind, view, LIGHTS)[0] == vertex_kernels.CULLED
    nan = Pose(np.full((3, 3), np.nan), np.zeros(3))
    assert _posed(mesh, nan, view, LIGHTS)[0] == vertex_kernels.CULLED
    flat = Pose(np.diag([1.0, 1.0, 0.0]), np.zeros(3))  # scaled to nothing along one axis: no inverse
    assert _posed(mesh, flat, view, LIGHTS)[0] == vertex_kernels.CULLED
    inside = Pose(np.eye(3) * 20.0, np.zeros(3))  # the eye inside the ball: every face turns away
    status, front, *_ = _posed(mesh, inside, view, LIGHTS)
    assert status == vertex_kernels.BACK and front.shape == (0, 3)
    squashed = Pose(np.diag([2.0, 1.0, 0.5]), np.zeros(3))  # angles change: the caller lights it
    status, front, _, cam, _, packed = _posed(mesh, squashed, view, LIGHTS)
    assert status == vertex_kernels.UNLIT and len(front) and cam.shape == mesh.vertices.shape and packed.shape[0] == 0
    assert _posed(mesh, Pose.identity(), view, LIGHTS, light=False)[0] == vertex_kernels.UNLIT
