"""TCB splines and rotation tracks (demokit.spline) against closed-form references."""

import math

import numpy as np
import pytest

from demokit import quaternion, spline
from demokit.spline import RotationTrack, Tcb, TcbKey, TcbTrack


def catmull_rom(p0, p1, p2, p3, u):
    """The textbook uniform Catmull-Rom segment between p1 and p2."""
    return 0.5 * (
        (2 * p1) + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u**2 + (-p0 + 3 * p1 - 3 * p2 + p3) * u**3
    )


def test_zero_tcb_on_uniform_keys_is_catmull_rom():
    values = np.array([0.0, 2.0, -1.0, 3.0, 5.0])
    track = TcbTrack([TcbKey(10 * i, v) for i, v in enumerate(values)])
    for i in (1, 2):
        for u in (0.1, 0.5, 0.8):
            assert track(10 * (i + u)) == pytest.approx(catmull_rom(*values[i - 1 : i + 3], u), abs=1e-12)


def test_track_passes_through_keys_and_holds_outside():
    track = TcbTrack([TcbKey(0, [0.0, 1.0]), TcbKey(7, [4.0, -2.0]), TcbKey(20, [1.0, 1.0])])
    np.testing.assert_allclose(track(7), [4.0, -2.0])
    np.testing.assert_allclose(track(-5), [0.0, 1.0])
    np.testing.assert_allclose(track(99), [1.0, 1.0])


def test_two_keys_are_a_straight_line():
    track = TcbTrack([TcbKey(0, 1.0), TcbKey(10, 3.0)])
    assert [track(t) for t in (2.5, 5, 7.5)] == pytest.approx([1.5, 2.0, 2.5])


def test_time_adjusted_tangents_keep_speed_continuous_over_uneven_keys():
    track = TcbTrack([TcbKey(0, 0.0), TcbKey(5, 4.0), TcbKey(30, 6.0), TcbKey(40, 0.0)])
    h = 1e-5
    for k in (5, 30):
        left = (track(k) - track(k - h)) / h
        right = (track(k + h) - track(k)) / h
        assert left == pytest.approx(right, rel=1e-3)


def test_natural_ends_have_zero_curvature():
    track = TcbTrack([TcbKey(0, 0.0), TcbKey(10, 5.0), TcbKey(20, 0.0)])
    h = 1e-3
    second = (track(2 * h) - 2 * track(h) + track(0)) / h**2
    assert abs(second) < 1e-4  # O(h) from the third derivative; curvature elsewhere ~0.1


def test_full_tension_stops_at_a_key():
    track = TcbTrack([TcbKey(0, 0.0), TcbKey(10, 5.0, Tcb(tension=1.0)), TcbKey(20, 0.0)])
    assert track(10) - track(10 - 1e-4) == pytest.approx(0.0, abs=1e-6)


def test_continuity_and_bias_change_the_curve_but_not_the_keys():
    plain = TcbTrack([TcbKey(0, 0.0), TcbKey(10, 5.0), TcbKey(20, 1.0)])
    biased = TcbTrack([TcbKey(0, 0.0), TcbKey(10, 5.0, Tcb(continuity=0.5, bias=-0.5)), TcbKey(20, 1.0)])
    assert biased(10) == plain(10) == 5.0
    assert biased(14) != pytest.approx(plain(14))


def test_ease_is_monotone_and_keeps_the_ends():
    us = np.linspace(0, 1, 101)
    eased = [spline.ease(u, 0.3, 0.5) for u in us]
    assert eased[0] == 0.0 and eased[-1] == pytest.approx(1.0)
    assert np.all(np.diff(eased) >= 0)
    assert spline.ease(0.37, 0.0, 0.0) == 0.37
    assert spline.ease(0.01, 1.0, 0.0) < 0.01  # ease from: a slow start


def test_ease_to_slows_the_arrival_at_the_key():
    fast = TcbTrack([TcbKey(0, 0.0), TcbKey(10, 10.0)])
    eased = TcbTrack([TcbKey(0, 0.0), TcbKey(10, 10.0, Tcb(ease_to=1.0))])
    assert (eased(10) - eased(9.9)) < 0.1 * (fast(10) - fast(9.9))
    assert eased(10) == 10.0


def test_closed_track_is_smooth_across_the_seam():
    track = TcbTrack([TcbKey(0, 0.0), TcbKey(10, 4.0), TcbKey(20, -2.0), TcbKey(30, 0.0)], closed=True)
    h = 1e-5
    assert (track(h) - track(0)) / h == pytest.approx((track(30) - track(30 - h)) / h, rel=1e-3)
    assert track(35) == pytest.approx(track(5))


def angle_about_z(q):
    r = quaternion.to_matrix(q)
    return math.degrees(math.atan2(r[1, 0], r[0, 0]))


def test_relative_rotation_keys_compose_on_the_previous_key():
    q, _ = spline.compose_relative([math.pi / 2, math.pi / 2], [[0, 0, 1], [1, 0, 0]])
    r = quaternion.to_matrix(q[1])
    # first 90° about z, then 90° about world x: local x ends on world y... then z
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 0, 1], atol=1e-12)


def test_rotation_track_hits_keys_and_stays_unit():
    keys = [TcbKey(0, 0.0), TcbKey(10, 1.0), TcbKey(25, 0.7), TcbKey(40, -0.4)]
    axes = [[1, 0, 0], [0, 0, 1], [0, 1, 1], [1, 1, 0]]
    track = RotationTrack(keys, axes)
    for i, k in enumerate(keys):
        d = abs(float(np.dot(track(k.time), track.quats[i])))
        assert d == pytest.approx(1.0, abs=1e-12)
    for t in np.linspace(0, 40, 81):
        assert np.linalg.norm(track(t)) == pytest.approx(1.0)


def test_rotation_keys_of_several_turns_spin():
    track = RotationTrack([TcbKey(0, 0.0), TcbKey(100, math.radians(720))], [[0, 0, 1], [0, 0, 1]])
    assert angle_about_z(track(25)) == pytest.approx(180.0, abs=1e-6) or angle_about_z(track(25)) == pytest.approx(
        -180.0, abs=1e-6
    )
    assert angle_about_z(track(12.5)) == pytest.approx(90.0, abs=1e-6)
    assert angle_about_z(track(62.5)) == pytest.approx(90.0, abs=1e-6)


def test_single_axis_rotation_matches_the_scalar_spline_of_its_angle_between_inner_keys():
    angles = [0.0, 0.5, 0.3, 1.0]
    times = [0, 10, 20, 30]
    rel = np.diff([0.0] + angles)
    track = RotationTrack([TcbKey(t, a) for t, a in zip(times, rel, strict=True)], [[0, 0, 1]] * 4)
    scalar = TcbTrack([TcbKey(t, a) for t, a in zip(times, angles, strict=True)])
    for t in (12, 14, 17):  # squad about one axis is the Hermite cubic of the angle
        assert math.radians(angle_about_z(track(t))) == pytest.approx(scalar(t), abs=1e-9)


def test_two_rotation_keys_turn_at_constant_speed():
    """End keys are their own squad control points (3D Studio's rule, checked against
    PCMAG.VUE in test_convert_3ds), so two keys give a plain slerp."""
    track = RotationTrack([TcbKey(0, 0.0), TcbKey(10, 1.0)], [[0, 0, 1], [0, 0, 1]])
    assert math.radians(angle_about_z(track(5))) == pytest.approx(0.5, abs=1e-12)
