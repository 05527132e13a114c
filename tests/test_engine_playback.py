"""ASC + VUE → scene state at any frame."""

import math

import numpy as np
import pytest

from demokit.engine.playback import Playback
from demokit.formats.model import Light, Mesh, Morph, Scene, Transform, Viewport, Vue, VueFrame


def rot_rows_z(deg):
    """Rows of a VUE 3×3 for a rotation about Z (row-vector convention)."""
    a = math.radians(deg)
    return np.array([[math.cos(a), math.sin(a), 0], [-math.sin(a), math.cos(a), 0], [0, 0, 1.0]])


def scene_with(*names):
    verts = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    return Scene(meshes=[Mesh(n, verts + i * 10, np.array([[0, 1, 2]], np.int32)) for i, n in enumerate(names)])


def frame(n, *lines, viewport=None, lights=()):
    f = VueFrame(n, viewport=viewport or Viewport("camera", np.array([0.0, -50, 0]), np.zeros(3), 0.0, 50.0))
    for name, rot, t in lines:
        f.transforms.append(Transform(name, np.asarray(rot, float), np.asarray(t, float)))
    f.lights.extend(lights)
    return f


def world(pb, frame_no, k=0):
    st = pb.state(frame_no)
    obj = st.objects[k]
    return obj.pose.apply(pb.scene.meshes[obj.mesh].vertices)


def test_version_201_frame_0_reproduces_the_editor_vertices_and_then_moves_them():
    sc = scene_with("o")
    m0 = (rot_rows_z(30), [5, 0, 2])
    m1 = (rot_rows_z(120), [5, 3, 2])
    pb = Playback(sc, Vue([frame(0, ("o", *m0)), frame(1, ("o", *m1))], version=201))
    assert np.allclose(world(pb, 0), sc.meshes[0].vertices)
    # world(t) = v · M0⁻¹ · M(t): a 90° turn about Z through the local origin (5, 0, 2), then up 3 in Y
    v = sc.meshes[0].vertices
    local = (v - [5, 0, 2]) @ np.linalg.inv(m0[0])
    assert np.allclose(world(pb, 1), local @ m1[0] + [5, 3, 2])


def test_no_version_applies_the_transform_to_world_vertices():
    sc = scene_with("o")
    pb = Playback(sc, Vue([frame(0, ("o", rot_rows_z(90), [1, 2, 3]))], version=None))
    assert np.allclose(world(pb, 0), sc.meshes[0].vertices @ rot_rows_z(90) + [1, 2, 3])


def test_the_1998_switch_transposes_the_rotation():
    sc = scene_with("o")
    vue = Vue([frame(0, ("o", rot_rows_z(90), [0, 0, 0]))])
    assert np.allclose(world(Playback(sc, vue, transpose_1998=True), 0), sc.meshes[0].vertices @ rot_rows_z(-90))


def test_fractional_frames_interpolate_rotation_and_translation():
    sc = scene_with("o")
    pb = Playback(sc, Vue([frame(0, ("o", rot_rows_z(0), [0, 0, 0])), frame(10, ("o", rot_rows_z(90), [10, 0, 0]))]))
    mid = world(pb, 5)
    assert np.allclose(mid, sc.meshes[0].vertices @ rot_rows_z(45) + [5, 0, 0])
    # still rigid in between: edge lengths kept
    assert np.allclose(np.linalg.norm(mid[0] - mid[1]), np.sqrt(2))
    cam = pb.state(5).camera
    assert cam is not None and np.allclose(cam.position, [0, -50, 0])


def test_poses_do_not_depend_on_the_frames_drawn_before():
    """Key poses are split and rested once and kept: a frame drawn after others must get
    exactly the pose a fresh player gives it, in whatever order frames are drawn."""
    sc = scene_with("o", "p")
    keys = [
        frame(0, ("o", rot_rows_z(0), [0, 0, 0]), ("p", rot_rows_z(30), [1, 2, 3])),
        frame(10, ("o", rot_rows_z(90), [10, 0, 0]), ("p", rot_rows_z(-60), [0, 5, 0])),
        frame(20, ("o", rot_rows_z(200), [0, 10, 0]), ("p", rot_rows_z(10), [4, 0, 1])),
    ]
    used = Playback(sc, Vue(keys, version=201))
    for f in (20, 15.5, 0, 10, 3.25, 10, 12.0, 20):
        used.state(f)
    for f in (0, 3.25, 10, 12.0, 15.5, 20):
        fresh = Playback(sc, Vue(keys, version=201)).state(f)
        for a, b in zip(used.state(f).objects, fresh.objects, strict=True):
            assert np.array_equal(a.pose.matrix, b.pose.matrix) and np.array_equal(
                a.pose.translation, b.pose.translation
            )


def test_frames_outside_the_range_clamp():
    sc = scene_with("o")
    pb = Playback(sc, Vue([frame(3, ("o", np.eye(3), [1, 0, 0])), frame(4, ("o", np.eye(3), [2, 0, 0]))]))
    assert pb.frame_range == (3, 4)
    assert np.allclose(world(pb, -10), sc.meshes[0].vertices + [1, 0, 0])
    assert np.allclose(world(pb, 99), sc.meshes[0].vertices + [2, 0, 0])


def test_instances_repeat_a_name_and_each_gets_its_own_pose():
    sc = scene_with("o")
    f = frame(0, ("o", np.eye(3), [0, 0, 0]), ("o", np.eye(3), [100, 0, 0]))
    pb = Playback(sc, Vue([f], version=201))
    st = pb.state(0)
    assert [o.mesh for o in st.objects] == [0, 0]
    assert np.allclose(world(pb, 0, 1), sc.meshes[0].vertices + [100, 0, 0])


def test_meshes_absent_from_the_vue_stay_put_and_unknown_names_are_ignored():
    sc = scene_with("a", "b")
    pb = Playback(sc, Vue([frame(0, ("a", np.eye(3), [1, 0, 0]), ("ghost", np.eye(3), [0, 0, 0]))]))
    st = pb.state(0)
    assert sorted(o.mesh for o in st.objects) == [0, 1]
    b = next(o for o in st.objects if o.mesh == 1)
    assert np.allclose(b.pose.apply(sc.meshes[1].vertices), sc.meshes[1].vertices)


def test_vue_lights_override_asc_lights_by_name_and_interpolate():
    sc = scene_with("o")
    sc.lights = [Light("L", np.zeros(3), np.ones(3)), Light("keep", np.ones(3))]
    f0 = frame(
        0,
        lights=[
            Light("L", np.array([0.0, 0, 10]), np.full(3, 0.5)),
            Light("new", np.array([1.0, 1, 1]), np.ones(3), np.zeros(3), 10, 20),
        ],
    )
    f1 = frame(2, lights=[Light("L", np.array([0.0, 0, 20]), np.full(3, 0.5))])
    st = Playback(sc, Vue([f0, f1])).state(1)
    by = {light.name: light for light in st.lights}
    assert np.allclose(by["L"].position, [0, 0, 15]) and np.allclose(by["keep"].position, 1)
    assert by["new"].is_spot and by["new"].falloff == 20


def test_orthographic_viewports_become_distant_cameras_looking_the_right_way():
    sc = scene_with("o")
    top = frame(0, viewport=Viewport("top", np.array([1.0, 2, 0]), width=50.0))
    cam = Playback(sc, Vue([top])).state(0).camera
    assert cam.position[2] > 1000 and np.allclose(cam.target, [1, 2, 0])
    assert np.allclose(cam.basis()[1], [0, 1, 0])  # +Y up on screen
    half_width = math.tan(math.radians(cam.fov) / 2) * np.linalg.norm(cam.position - cam.target)
    assert half_width == pytest.approx(25.0)


def test_morph_blends_target_vertices():
    sc = scene_with("base", "target")
    f = frame(0)
    f.morphs.append(Morph("base", [("base", 0.5), ("target", 0.5)], np.eye(3), np.zeros(3)))
    st = Playback(sc, Vue([f])).state(0)
    obj = next(o for o in st.objects if o.vertices is not None)
    assert np.allclose(obj.vertices, sc.meshes[0].vertices + 5)


def test_real_vue_frame_0_reproduces_the_asc(shared_data):
    from demokit.formats.asc import parse_asc
    from demokit.formats.vue import parse_vue

    d = shared_data / "pcu_199809"
    for name, count in (("LUDWIG", 1), ("PCMAG", 4)):
        sc = parse_asc((d / "derived" / f"{name}.ASC").read_text())
        vue = parse_vue((d / f"{name}.VUE").read_text())
        pb = Playback(sc, vue)
        st = pb.state(0)
        assert len(st.objects) == count
        for obj in st.objects:
            v = sc.meshes[obj.mesh].vertices
            assert np.abs(obj.pose.apply(v) - v).max() < 1e-3
        # the VUE camera at frame 0 is the ASC camera
        assert np.allclose(st.camera.position, sc.cameras[0].position, atol=1e-3)
        assert np.allclose(st.camera.target, sc.cameras[0].target, atol=1e-3)
        assert pb.frame_range == (0, len(vue.frames) - 1)
        # later frames move something, and stay finite
        later = pb.state(250.5)
        assert all(np.all(np.isfinite(o.pose.matrix)) for o in later.objects)
