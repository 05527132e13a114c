"""Face normals, smoothing-group vertex normals (with splitting), back-face planes."""

import numpy as np

from demokit.engine.normals import face_normals, face_planes, smooth_normals
from demokit.engine.vertex_kernels import front_faces


def cube():
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    # outward CCW quads split into triangles
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v, np.array(f, np.int64)


def test_face_normals_point_outwards_and_are_unit():
    v, f = cube()
    n = face_normals(v, f)
    centre = v.mean(axis=0)
    assert np.allclose(np.linalg.norm(n, axis=1), 1)
    assert np.all(np.einsum("ij,ij->i", n, v[f].mean(axis=1) - centre) > 0)


def test_degenerate_face_gets_a_zero_normal():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])
    assert np.allclose(face_normals(v, np.array([[0, 1, 2]])), 0)


def test_one_smoothing_group_gives_averaged_corner_normals():
    v, f = cube()
    s = smooth_normals(v, f, np.ones(len(f), np.uint32))
    assert len(s.source) == 8  # nothing split
    corner = s.normals[np.nonzero(s.source == 7)[0][0]]
    assert np.allclose(corner, np.ones(3) / np.sqrt(3), atol=0.2)  # between the three faces
    assert np.allclose(np.linalg.norm(s.normals, axis=1), 1)


def test_group_zero_is_faceted_and_splits_every_corner():
    v, f = cube()
    s = smooth_normals(v, f, np.zeros(len(f), np.uint32))
    assert len(s.source) == 36
    assert np.allclose(s.normals[s.faces[:, 0]], face_normals(v, f))
    assert np.array_equal(s.source[s.faces], f)


def test_vertex_shared_by_faces_with_no_common_group_is_split():
    v, f = cube()
    groups = np.repeat(np.array([1, 2, 4, 8, 16, 32], np.uint32), 2)  # one group per side
    s = smooth_normals(v, f, groups)
    assert len(s.source) == 24  # every corner vertex × 3 sides
    # each split vertex carries exactly its side's normal
    assert np.allclose(s.normals[s.faces.reshape(-1)], np.repeat(face_normals(v, f), 3, axis=0))


def test_shared_group_bit_smooths_across_sides():
    v, f = cube()
    # sides 0 and 2 share group bit 1 (mask 1 and mask 3); side 2 also smooths with side 4 (bit 2)
    groups = np.repeat(np.array([1, 8, 3, 16, 2, 32], np.uint32), 2)
    s = smooth_normals(v, f, groups)
    fn = face_normals(v, f)
    v0_corner_in_side0 = s.faces[0, 0]  # face 0 = side 0, vertex 0
    touching = [i for i in (0, 1, 4, 5) if 0 in f[i]]  # sides 0 and 2 at vertex 0, not side 4
    expected = fn[touching].sum(axis=0)
    assert np.allclose(s.normals[v0_corner_in_side0], expected / np.linalg.norm(expected))
    assert np.array_equal(s.source[s.faces], f)


def test_back_faces_are_those_whose_plane_the_eye_is_behind():
    v, f = cube()
    planes = face_planes(v, f)
    eye = np.array([0.5, 0.5, 10.0])  # above: sees the top (z = 1) side only
    shown, vis = front_faces(planes, eye, f)
    top = np.all(v[f][:, :, 2] == 1, axis=1)
    assert np.array_equal(vis, top)
    assert np.array_equal(shown, f[top])
    # the same test in object space holds for a mirrored, scaled pose of the cube
    a = np.diag([2.0, -1.0, 0.5])
    world_eye = a @ eye + [1, 2, 3]
    assert np.array_equal(front_faces(planes, np.linalg.solve(a, world_eye - [1, 2, 3]), f)[1], top)
