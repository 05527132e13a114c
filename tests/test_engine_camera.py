"""Camera basis, projection and frustum."""

import math

import numpy as np
import pytest

from demokit.engine.camera import Camera, pixel_aspect_for


def project(cam: Camera, p, w=640, h=480, pixel_aspect=1.0):
    r, t = cam.world_to_camera()
    x, y, z = r @ np.asarray(p, float) + t
    fx, fy, cx, cy = cam.projection_params(w, h, pixel_aspect)
    return cx + fx * x / z, cy - fy * y / z, z


@pytest.mark.parametrize(
    "pos,target,roll",
    [
        ((10, -5, 3), (0, 0, 0), 0),
        ((1, 2, 3), (-4, 7, -2), 33),
        ((0, 0, 10), (0, 0, 0), 0),
        ((0, 0, -10), (0, 0, 0), 80),
        ((3, 3, 3), (3, 3, 9), -15),
    ],
)
def test_basis_is_orthonormal(pos, target, roll):
    b = Camera(pos, target, roll).basis()
    assert np.allclose(b @ b.T, np.eye(3), atol=1e-12)
    r, t = Camera(pos, target, roll).world_to_camera()
    assert np.array_equal(r, b) and np.allclose(r @ np.asarray(pos, float) + t, 0.0, atol=1e-12)  # eye at the origin
    assert np.all(np.isfinite(b))
    fwd = np.subtract(target, pos) / np.linalg.norm(np.subtract(target, pos))
    assert np.allclose(b[2], fwd)


def test_target_projects_to_image_centre_in_front():
    cam = Camera((12, -30, 7), (1, 2, -3), roll=25, fov=60)
    sx, sy, z = project(cam, (1, 2, -3))
    assert (sx, sy) == pytest.approx((320, 240))
    assert z == pytest.approx(np.linalg.norm([11, -32, 10]))


def test_world_up_is_screen_up_and_x_right_not_mirrored():
    # Looking along +Y with Z up: +X is to the right, +Z above the centre.
    cam = Camera((0, -10, 0), (0, 0, 0))
    sx, _, _ = project(cam, (1, 0, 0))
    _, sy, _ = project(cam, (0, 0, 1))
    assert sx > 320 and sy < 240


def test_roll_follows_the_article_up_is_minus_sin_cos():
    # Looking down +Y (camera z) with Z up: the article turns the camera's up vector to
    # (-sin roll, cos roll, 0) in camera space, so positive roll tilts the camera's top left.
    for roll in (30.0, -75.0, 90.0):
        right, up, _ = Camera((0, -10, 0), (0, 0, 0), roll=roll).basis()
        a = math.radians(roll)
        flat_right, flat_up = np.array([1.0, 0, 0]), np.array([0.0, 0, 1])
        assert np.allclose(up, -math.sin(a) * flat_right + math.cos(a) * flat_up)
        assert np.allclose(right, math.cos(a) * flat_right + math.sin(a) * flat_up)


def test_positive_roll_turns_the_picture_clockwise():
    p = (1, 0, 0)
    flat = Camera((0, -10, 0), (0, 0, 0), roll=0)
    rolled = Camera((0, -10, 0), (0, 0, 0), roll=90)
    sx0, sy0, _ = project(flat, p)
    sx1, sy1, _ = project(rolled, p)
    assert sx0 > 320 and sy0 == pytest.approx(240)
    # a quarter turn clockwise: the point that was on the right is now below the centre
    assert sx1 == pytest.approx(320) and sy1 > 240
    assert math.hypot(sx1 - 320, sy1 - 240) == pytest.approx(sx0 - 320)


@pytest.mark.parametrize("z", [10.0, -10.0])
def test_straight_up_and_down_have_a_stable_basis(z):
    cam = Camera((0, 0, z), (0, 0, 0))
    b = cam.basis()
    assert np.allclose(b @ b.T, np.eye(3)) and np.all(np.isfinite(b))
    # a camera facing +Y tilted almost to the pole sees (almost) the same picture: no flip
    assert np.allclose(b, Camera((0, -1e-5, z), (0, 0, 0)).basis(), atol=1e-4)
    sx, sy, depth = project(cam, (0, 0, 0))
    assert (sx, sy) == pytest.approx((320, 240)) and depth == pytest.approx(10)


def test_top_view_shows_plus_y_up():
    cam = Camera((0, 0, 10), (0, 0, 0))
    _, sy, _ = project(cam, (0, 1, 0))
    sx, _, _ = project(cam, (1, 0, 0))
    assert sy < 240 and sx > 320


def test_horizontal_fov_spans_the_width_and_pixel_aspect_keeps_circles_round():
    cam = Camera((0, -10, 0), (0, 0, 0), fov=90)
    sx, _, _ = project(cam, (10, 0, 0), 640, 480)
    assert sx == pytest.approx(640)
    pa = pixel_aspect_for(320, 200)
    assert pa == pytest.approx(5 / 6)
    x_edge, _, _ = project(cam, (1, 0, 0), 320, 200, pa)
    _, y_edge, _ = project(cam, (0, 0, 1), 320, 200, pa)
    # same world length: horizontal pixels × pixel width = vertical pixels × pixel height
    assert (x_edge - 160) * pa == pytest.approx(100 - y_edge)


def test_frustum_skips_spheres_outside_and_keeps_those_touching():
    cam = Camera((0, -10, 0), (0, 0, 0), fov=90, near=1, far=100)
    fr = cam.frustum(640, 480)
    r, t = cam.world_to_camera()

    def to_cam(p):
        return r @ np.asarray(p, float) + t

    assert fr.sphere_visible(to_cam((0, 0, 0)), 1)
    assert not fr.sphere_visible(to_cam((0, -20, 0)), 1)  # behind
    assert not fr.sphere_visible(to_cam((0, 200, 0)), 1)  # past far
    assert not fr.sphere_visible(to_cam((30, 0, 0)), 1)  # far right of a 90° view at depth 10
    assert fr.sphere_visible(to_cam((10.5, 0, 0)), 1)  # straddles the right plane
    assert fr.contains(np.array([to_cam((0, 0, 0)), to_cam((0, -20, 0))])).tolist() == [True, False]


def test_bad_camera_values_are_refused():
    with pytest.raises(ValueError, match="expected two different, finite points"):
        Camera((0, 0, 0), (0, 0, 0)).basis()
    with pytest.raises(ValueError, match="expected two different, finite points"):
        Camera((math.nan, 0, 0), (1, 0, 0)).basis()
    with pytest.raises(ValueError, match="up vector"):
        Camera((0, 0, 0), (1, 0, 0), up=(0, 0, 0)).basis()
    with pytest.raises(ValueError):
        Camera((0, 0, 0), (1, 0, 0), fov=180)
    with pytest.raises(ValueError):
        Camera((0, 0, 0), (1, 0, 0), near=0)
