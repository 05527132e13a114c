"""The one slerp and the quaternion maths that the keyframer and pose interpolation share."""

import math

import numpy as np
import pytest

from demokit import quaternion


def about_z(angle: float) -> np.ndarray:
    return quaternion.from_axis_angle([0, 0, 1], angle)


@pytest.mark.parametrize("angle", [1e-9, 1e-6, 1e-3, 0.03, 1.0, 3.0])
@pytest.mark.parametrize("s", [0.0, 0.25, 0.5, 0.9, 1.0])
def test_slerp_turns_a_fraction_of_the_angle_even_between_nearly_equal_rotations(angle, s):
    got = quaternion.slerp(about_z(0.2), about_z(0.2 + angle), s)
    assert got == pytest.approx(about_z(0.2 + s * angle), abs=1e-15)


def test_slerp_takes_the_short_way_round():
    q0, q1 = about_z(0.0), -about_z(math.radians(90))  # -q is the same rotation
    assert quaternion.slerp(q0, q1, 0.5) == pytest.approx(about_z(math.radians(45)), abs=1e-15)


def test_matrix_round_trip():
    q = quaternion.from_axis_angle([1, 2, 3], 2.5)
    assert quaternion.from_matrix(quaternion.to_matrix(q)) == pytest.approx(q, abs=1e-12)
    v = np.array([0.3, -1.0, 2.0])
    assert quaternion.rotate(q, v) == pytest.approx(quaternion.to_matrix(q) @ v, abs=1e-12)
