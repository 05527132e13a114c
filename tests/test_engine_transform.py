"""Poses from VUE lines: composition, inverse, normals under scale, interpolation."""

import math

import numpy as np
import pytest

from demokit.engine.transform import PolarPose, Pose, blend, interpolate, polar
from demokit.formats.model import Transform
from demokit.quaternion import from_matrix as quat_from_matrix
from demokit.quaternion import to_matrix as quat_to_matrix


def rot_z(deg):
    a = math.radians(deg)
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


def test_vue_numbers_follow_the_row_vector_convention():
    # rows = local axes in world space: local X → world Y here.
    tr = Transform("o", np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1.0]]), np.array([5, 6, 7.0]))
    p = Pose.from_transform(tr)
    assert np.allclose(p.apply(np.array([[1.0, 0, 0]])), [[5, 7, 7]])
    # x' = x·T1 + y·T4 + z·T7 + T10 literally
    v = np.array([0.3, -2.0, 4.0])
    m = np.vstack([tr.rotation, tr.translation])
    assert np.allclose(p.apply(v[None])[0], np.append(v, 1) @ m)
    assert np.allclose(Pose.from_transform(tr, transpose_1998=True).matrix, tr.rotation)


def test_then_and_inverse_compose():
    a = Pose(rot_z(30) * 2.0, np.array([1.0, 2, 3]))
    b = Pose(np.diag([1.0, 3, 0.5]) @ rot_z(-70), np.array([-4.0, 0, 1]))
    pts = np.random.default_rng(1).normal(size=(5, 3))
    assert np.allclose(a.then(b).apply(pts), b.apply(a.apply(pts)))
    assert np.allclose(a.inverse().apply(a.apply(pts)), pts)


def test_normal_matrix_keeps_normals_perpendicular_under_non_uniform_scale():
    pose = Pose(np.diag([4.0, 1.0, 0.25]) @ rot_z(20), np.zeros(3))
    tangent = np.array([1.0, 1.0, 0.0])
    normal = np.array([1.0, -1.0, 0.0])
    t2 = pose.matrix @ tangent
    n2 = pose.normal_matrix() @ normal
    assert abs(np.dot(t2, n2)) < 1e-12
    assert abs(np.dot(t2, pose.matrix @ normal)) > 0.1  # the naive way would be wrong
    assert not pose.is_similarity() and Pose(rot_z(40) * 3, np.zeros(3)).is_similarity()


def test_polar_splits_rotation_and_scale_even_when_mirrored():
    a = rot_z(35) @ np.diag([2.0, 0.5, 1.5])
    q, s = polar(a)
    assert np.allclose(q @ s, a) and np.allclose(q, rot_z(35)) and np.allclose(s, s.T)
    mirrored = a @ np.diag([1, 1, -1.0])
    q2, s2 = polar(mirrored)
    assert np.linalg.det(q2) == pytest.approx(1) and np.allclose(q2 @ s2, mirrored)


def test_quaternion_round_trip():
    for axis_angle in [(0, 0, 1, 10), (1, 1, 0, 170), (0.2, -1, 0.5, 179.9), (1, 0, 0, 180)]:
        ax = np.array(axis_angle[:3], float)
        ax /= np.linalg.norm(ax)
        k = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
        th = math.radians(axis_angle[3])
        r = np.eye(3) + math.sin(th) * k + (1 - math.cos(th)) * k @ k
        assert np.allclose(quat_to_matrix(quat_from_matrix(r)), r, atol=1e-9)


def test_interpolation_slerps_rotation_and_lerps_scale_and_translation():
    p0 = Pose(rot_z(0) * 1.0, np.array([0.0, 0, 0]))
    p1 = Pose(rot_z(90) * 3.0, np.array([10.0, 0, 0]))
    mid = blend(PolarPose.of(p0), PolarPose.of(p1), 0.5)
    q, s = polar(mid.matrix)
    assert np.allclose(q, rot_z(45)) and np.allclose(s, 2.0 * np.eye(3))
    assert np.allclose(mid.translation, [5, 0, 0])
    assert interpolate(p0, p1, 0.0) is p0 and interpolate(p0, p1, 1.0) is p1
    for s in (0.25, 0.5, 0.9):  # interpolate is blend of the split poses
        a, b = interpolate(p0, p1, s), blend(PolarPose.of(p0), PolarPose.of(p1), s)
        assert np.array_equal(a.matrix, b.matrix) and np.array_equal(a.translation, b.translation)
    # a rotation stays a rotation in between (a plain matrix lerp would shrink it)
    turned = blend(PolarPose.of(Pose(rot_z(0), np.zeros(3))), PolarPose.of(Pose(rot_z(170), np.zeros(3))), 0.5)
    assert np.linalg.det(turned.matrix) == pytest.approx(1)
