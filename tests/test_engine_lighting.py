"""Ambient, omni and spot lights; env-map coordinates."""

import numpy as np
import pytest

from demokit.engine.lighting import LightSet, Surface, env_uv, intensities, unit_rows
from demokit.engine.transform import Pose
from demokit.engine.vertex_kernels import cone_factor
from demokit.formats.model import Light

UP = np.array([[0.0, 0.0, 1.0]])


def test_omni_light_is_lambert_plus_ambient():
    lights = LightSet.from_lights(
        [Light("l", np.array([0.0, 0, 10]), np.array([0.5, 0.5, 0.5]))], ambient=[0.1, 0.1, 0.1]
    )
    pts = np.array([[0.0, 0, 0], [10.0, 0, 0], [0.0, 0, 20]])
    normals = np.repeat(UP, 3, axis=0)
    got = intensities(Surface.of(pts, normals), lights)
    assert got[0] == pytest.approx(0.6)  # light straight above
    assert got[1] == pytest.approx(0.1 + 0.5 * np.cos(np.radians(45)))
    assert got[2] == pytest.approx(0.1)  # light below the surface: ambient only


def test_intensity_is_clipped_to_one():
    lights = LightSet.from_lights(
        [Light("a", np.array([0.0, 0, 5])), Light("b", np.array([0.0, 0, 9]))], ambient=[0.5] * 3
    )
    assert intensities(Surface.of(np.zeros((1, 3)), UP), lights)[0] == 1.0


def test_spot_cone_hotspot_falloff():
    spot = Light("s", np.array([0.0, 0, 10]), np.ones(3), target=np.zeros(3), hotspot=20.0, falloff=40.0)
    lights = LightSet.from_lights([spot], ambient=[0, 0, 0])
    # points on the floor at angles 5° (inside hotspot), 15° (between), 25° (outside falloff/2)
    xs = 10 * np.tan(np.radians([5.0, 15.0, 25.0]))
    pts = np.column_stack([xs, np.zeros(3), np.zeros(3)])
    got = intensities(Surface.of(pts, np.repeat(UP, 3, axis=0)), lights)
    assert got[0] == pytest.approx(np.cos(np.radians(5)))
    assert 0 < got[1] < np.cos(np.radians(15))
    assert got[2] == 0.0


def test_cone_factor_is_monotonic_and_bounded():
    c = np.cos(np.radians(np.linspace(0, 60, 61)))
    f = np.array([cone_factor(x, np.cos(np.radians(10)), np.cos(np.radians(30))) for x in c])
    assert f[0] == 1 and f[-1] == 0 and np.all(np.diff(f) <= 0)


def test_lights_moved_into_object_space_give_the_same_light():
    lights = LightSet.from_lights(
        [Light("s", np.array([3.0, -4, 8]), np.ones(3), target=np.array([0.0, 0, 0]), hotspot=30, falloff=60)],
        ambient=[0.1] * 3,
    )
    a = np.radians(40)
    pose = Pose(
        2.0 * np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]), np.array([1.0, 2, 0])
    )
    pts = np.random.default_rng(3).normal(size=(20, 3))
    n = np.random.default_rng(4).normal(size=(20, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    world = intensities(Surface.of(pose.apply(pts), unit_rows(n @ pose.normal_matrix().T)), lights)
    local = intensities(Surface.of(pts, n), lights.moved(pose.inverse()))
    assert np.allclose(world, local)


def test_env_uv_maps_facing_normal_to_the_centre_and_stays_inside():
    n = np.array([[0.0, 0, -1], [1.0, 0, 0], [-1.0, 0, 0], [0.0, 1, 0], [0.0, -1, 0]])
    uv = env_uv(n)
    assert np.allclose(uv[0], [128, 128])
    assert uv[1, 0] > 250 and uv[2, 0] < 6 and uv[3, 1] < 6 and uv[4, 1] > 250
    assert np.all((uv >= 0) & (uv < 256))
