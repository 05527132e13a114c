"""Keyframe tracks: GNU Rocket's four modes to the bit, cubic keys with the right tangents."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from demokit.spline import Tcb
from demokit.tracks import MODES, Key, Track, VecTrack

ROCKET = ("step", "linear", "smooth", "ramp")


def rocket_get_val(keys: list[tuple[int, float, str]], row: float) -> float:
    """GNU Rocket's sync_get_val, transcribed (FIELD.md): keys are (row, value, type)."""
    if not keys:
        return 0.0
    irow = math.floor(row)
    idx = max((i for i, k in enumerate(keys) if k[0] <= irow), default=-1)
    if idx < 0:
        return keys[0][1]
    if idx > len(keys) - 2:
        return keys[-1][1]
    (r0, v0, kind), (r1, v1, _) = keys[idx], keys[idx + 1]
    if kind == "step":
        return v0
    t = (row - r0) / (r1 - r0)
    if kind == "smooth":
        t = t * t * (3 - 2 * t)
    elif kind == "ramp":
        t = math.pow(t, 2.0)
    return v0 + (v1 - v0) * t


rocket_keys = st.lists(
    st.tuples(st.integers(0, 500), st.floats(-1e4, 1e4, width=32), st.sampled_from(ROCKET)),
    min_size=1,
    max_size=12,
    unique_by=lambda k: k[0],
).map(lambda ks: sorted(ks))


@given(keys=rocket_keys, rows=st.lists(st.floats(-20, 520), min_size=1, max_size=20))
def test_equals_gnu_rocket_for_its_four_modes(keys, rows):
    track = Track([Key(r, v, m) for r, v, m in keys])
    for row in rows + [k[0] for k in keys] + [k[0] + 0.5 for k in keys]:
        assert track(row) == rocket_get_val(keys, row)


def test_rocket_mode_values_by_hand():
    keys = [(0, 0.0, "step"), (4, 8.0, "linear"), (8, 0.0, "smooth"), (12, 4.0, "ramp"), (16, 0.0, "linear")]
    track = Track([Key(r, v, m) for r, v, m in keys])
    assert track(2) == 0.0  # step holds
    assert track(5) == 6.0  # linear: 8 - 8 * 1/4
    assert track(10) == 2.0  # smooth at t=0.5 is 0.5
    assert track(9) == pytest.approx(4 * (0.25**2 * (3 - 0.5)))
    assert track(14) == pytest.approx(4 - 4 * 0.25)  # ramp: t² = 0.25
    assert track(-3) == 0.0 and track(99) == 0.0


def catmull_rom(times, values):
    return Track([Key(t, v, "cubic") for t, v in zip(times, values, strict=True)])


def slope(track, x, side, h=1e-6):
    return (track(x + h) - track(x)) / h if side > 0 else (track(x) - track(x - h)) / h


@given(st.lists(st.tuples(st.floats(0.1, 5), st.floats(-100, 100)), min_size=2, max_size=8))
def test_cubic_passes_through_its_keys(steps):
    times = np.cumsum([s for s, _ in steps]).tolist()
    values = [v for _, v in steps]
    track = catmull_rom(times, values)
    for t, v in zip(times, values, strict=True):
        assert track(t) == pytest.approx(v, abs=1e-9)


def test_catmull_rom_midpoint_on_even_keys():
    p = [1.0, 4.0, -2.0, 3.0]
    track = catmull_rom([0, 1, 2, 3], p)
    # the classic uniform Catmull-Rom midpoint: (-p0 + 9 p1 + 9 p2 - p3) / 16
    assert track(1.5) == pytest.approx((-p[0] + 9 * p[1] + 9 * p[2] - p[3]) / 16)


def test_catmull_rom_tangent_is_the_neighbour_chord_even_on_uneven_keys():
    times, values = [0.0, 1.0, 4.0, 5.0], [0.0, 2.0, 5.0, 1.0]
    track = catmull_rom(times, values)
    for i in (1, 2):
        expected = (values[i + 1] - values[i - 1]) / (times[i + 1] - times[i - 1])
        assert slope(track, times[i], -1) == pytest.approx(expected, rel=1e-4)
        assert slope(track, times[i], +1) == pytest.approx(expected, rel=1e-4)


def test_natural_ends_have_no_curvature():
    track = catmull_rom([0.0, 1.0, 3.0], [0.0, 3.0, 1.0])
    h = 1e-4
    for x in (0.0 + h, 3.0 - h):
        second = (track(x + h) - 2 * track(x) + track(x - h)) / h**2
        assert abs(second) < 1e-2


def tcb(t=0.0, c=0.0, b=0.0):
    keys = [Key(0.0, 0.0, "cubic"), Key(1.0, 1.0, "cubic", Tcb(t, c, b)), Key(2.0, 3.0, "cubic"), Key(3.0, 3.0)]
    return Track(keys)


def test_tension_one_stops_at_the_key():
    track = tcb(t=1.0)
    assert slope(track, 1.0, -1) == pytest.approx(0.0, abs=1e-4)
    assert slope(track, 1.0, +1) == pytest.approx(0.0, abs=1e-4)


def test_bias_and_continuity_follow_kochanek_bartels():
    # even keys, so the time adjustment is 1: with a = p1 - p0 = 1, b = p2 - p1 = 2
    a, b = 1.0, 2.0
    for tension, cont, bias in [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (0.0, 0.5, 0.0), (0.3, -0.4, 0.2)]:
        track = tcb(tension, cont, bias)
        incoming = (1 - tension) * ((1 - cont) * (1 + bias) * a + (1 + cont) * (1 - bias) * b) / 2
        outgoing = (1 - tension) * ((1 + cont) * (1 + bias) * a + (1 - cont) * (1 - bias) * b) / 2
        assert slope(track, 1.0, -1) == pytest.approx(incoming, rel=1e-4, abs=1e-5)
        assert slope(track, 1.0, +1) == pytest.approx(outgoing, rel=1e-4, abs=1e-5)
        assert track(1.0) == 1.0


def test_ease_from_starts_at_rest():
    track = Track([Key(0.0, 0.0, "cubic", Tcb(ease_from=1.0)), Key(1.0, 1.0, "cubic"), Key(2.0, 0.0)])
    assert slope(track, 0.0, +1) == pytest.approx(0.0, abs=1e-4)
    assert track(1.0) == pytest.approx(1.0)


def test_modes_mix_segment_by_segment():
    track = Track([Key(0, 0.0, "step"), Key(1, 1.0, "cubic"), Key(2, 2.0, "linear"), Key(3, 0.0)])
    assert track(0.5) == 0.0
    assert track(2.5) == 1.0
    assert track(1.0) == 1.0 and track(2.0) == 2.0


@pytest.mark.parametrize("x", [0.3, 1.7, 2.9])
def test_loop_and_pingpong_outside_the_keys(x):
    keys = [Key(1.0, 0.0, "smooth"), Key(2.0, 5.0, "linear"), Key(4.0, 1.0)]
    loop, pong, clamp = (Track(keys, o) for o in ("loop", "pingpong", "clamp"))
    span = 3.0
    assert loop(x + span) == pytest.approx(loop(x))
    assert loop(x + 7 * span) == pytest.approx(clamp(1.0 + (x - 1.0) % span))
    assert pong(4.0 + x) == pytest.approx(clamp(4.0 - x))
    assert pong(1.0 - x) == pytest.approx(clamp(1.0 + x))
    assert clamp(-x) == 0.0 and clamp(9 + x) == 1.0


def test_vec3_keys_per_component():
    track = VecTrack([Key(0.0, (0.0, 10.0, -1.0)), Key(2.0, (4.0, 10.0, 1.0), "smooth"), Key(3.0, (0.0, 0.0, 0.0))])
    assert track(1.0) == (2.0, 10.0, 0.0)
    assert track(2.5) == (2.0, 5.0, 0.5)
    with pytest.raises(ValueError, match=r"\[x, y, z\]"):
        VecTrack([Key(0.0, (1.0, 2.0))])


def test_single_key_is_constant():
    for outside in ("clamp", "loop", "pingpong"):
        assert Track([Key(3.0, 7.0, "cubic")], outside)(-5.0) == 7.0


@pytest.mark.parametrize(
    "keys, message",
    [
        ([], "at least one key"),
        ([Key(1, 0), Key(1, 1)], "increase"),
        ([Key(0, 0, "bezier")], "key mode"),
    ],
)
def test_bad_tracks(keys, message):
    with pytest.raises(ValueError, match=message):
        Track(keys)
    assert "cubic" in MODES
