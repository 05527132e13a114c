"""The tempo map: seconds, beats, rows and bar:beat convert both ways, tempo changes included."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from demokit.tempo import TempoMap, TimeSpec, parse_time


def test_rows_per_second_is_rockets_formula():
    tempo = TempoMap(bpm=125, rows_per_beat=8)
    # GNU Rocket: rows_per_second = bpm / 60 * rows_per_beat
    assert tempo.rows(1.0) == pytest.approx(125 / 60 * 8)
    assert tempo.seconds_at_row(125 / 60 * 8 * 3) == pytest.approx(3.0)


def test_offset_places_beat_zero():
    tempo = TempoMap(bpm=120, offset=0.75)
    assert tempo.beats(0.75) == 0.0
    assert tempo.beats(1.25) == pytest.approx(1.0)
    assert tempo.beats(0.25) == pytest.approx(-1.0)  # the lead-in counts backwards
    assert tempo.seconds(4) == pytest.approx(2.75)


def test_tempo_change_splits_time_at_its_beat():
    tempo = TempoMap(bpm=120, changes=[(8.0, 60.0)])  # 8 beats at 0.5 s, then 1 s per beat
    assert tempo.seconds(8) == pytest.approx(4.0)
    assert tempo.seconds(10) == pytest.approx(6.0)
    assert tempo.beats(5.0) == pytest.approx(9.0)
    assert tempo.bpm_at(3.9) == 120 and tempo.bpm_at(4.0) == 60


def test_bar_beat_counts_from_zero_and_matches_the_notation():
    tempo = TempoMap(bpm=120, beats_per_bar=3)
    assert tempo.bar_beat(0.0) == (0, 0.0)
    bar, beat = tempo.bar_beat(tempo.at(parse_time("4:2")))
    assert bar == 4 and beat == pytest.approx(2.0)
    assert tempo.bar_beat(-0.25) == (-1, pytest.approx(2.5))


@pytest.mark.parametrize(
    "text, spec",
    [
        ("12.5", TimeSpec("s", 12.5)),
        ("12.5s", TimeSpec("s", 12.5)),
        (12, TimeSpec("s", 12.0)),
        ("16b", TimeSpec("b", 16.0)),
        ("0.5b", TimeSpec("b", 0.5)),
        ("4:2", TimeSpec("bar", 4.0, 2.0)),
        ("4:2.5", TimeSpec("bar", 4.0, 2.5)),
        ("128r", TimeSpec("r", 128.0)),
        (" 3 b ", TimeSpec("b", 3.0)),
    ],
)
def test_parse_time_notations(text, spec):
    assert parse_time(text) == spec


@pytest.mark.parametrize("text", ["", "x", "16x", "-1", "-2b", "4:", ":2", "1:2:3", "nan", True, float("inf"), -0.5])
def test_parse_time_rejects(text):
    with pytest.raises(ValueError, match="time"):
        parse_time(text)


def test_units_resolve_to_the_same_moment():
    tempo = TempoMap(bpm=140, rows_per_beat=6, beats_per_bar=4, offset=0.2, changes=[(16.0, 70.0)])
    moments = [tempo.at(parse_time(s)) for s in ("20b", "5:0", "120r")]
    assert moments == pytest.approx([moments[0]] * 3)
    assert moments[0] == pytest.approx(0.2 + 16 * 60 / 140 + 4 * 60 / 70)


def test_lengths_are_counted_from_their_start():
    tempo = TempoMap(bpm=120, changes=[(4.0, 60.0)])
    assert tempo.after(1.0, parse_time("2s")) == pytest.approx(3.0)
    assert tempo.after(1.0, parse_time("4b")) == pytest.approx(4.0)  # 2 beats at 120 (1 s), then 2 at 60 (2 s)
    assert tempo.after(0.0, parse_time("1:0")) == pytest.approx(2.0)


def test_beat_must_fit_in_the_bar():
    with pytest.raises(ValueError, match="below beats_per_bar"):
        TempoMap(beats_per_bar=3).at(parse_time("2:3"))


def test_changes_must_increase():
    with pytest.raises(ValueError, match="after the one before"):
        TempoMap(changes=[(8.0, 100.0), (4.0, 90.0)])
    with pytest.raises(ValueError, match="bpm"):
        TempoMap(bpm=0)


def test_change_written_in_seconds_uses_the_map_so_far():
    tempo = TempoMap(bpm=120)
    tempo.add_change_at(parse_time("2s"), 60)  # 2 s at 120 bpm = beat 4
    tempo.add_change_at(parse_time("6s"), 240)  # then 4 s at 60 bpm = beat 8
    assert tempo.changes == [(4.0, 60.0), (8.0, 240.0)]


@given(
    bpm=st.floats(20, 400),
    offset=st.floats(-2, 5),
    changes=st.lists(st.tuples(st.floats(0.25, 64), st.floats(20, 400)), max_size=5),
    t=st.floats(-10, 600),
)
def test_seconds_and_beats_round_trip(bpm, offset, changes, t):
    beat = 0.0
    absolute = []
    for step, new_bpm in changes:
        beat += step
        absolute.append((beat, new_bpm))
    tempo = TempoMap(bpm, 8, 4, offset, absolute)
    assert tempo.seconds(tempo.beats(t)) == pytest.approx(t, abs=1e-9)
    b = tempo.beats(t)
    assert tempo.beats(tempo.seconds(b)) == pytest.approx(b, abs=1e-9)
    assert tempo.seconds_at_row(tempo.rows(t)) == pytest.approx(t, abs=1e-9)
    bar, in_bar = tempo.bar_beat(t)
    assert 0 <= in_bar < 4 + 1e-9 and bar * 4 + in_bar == pytest.approx(b, abs=1e-9)
