"""Loading valid demo scripts: the documented example, time notations, tracks, plugins folder."""

import re
import textwrap
from pathlib import Path

import numpy as np
import pytest

from demokit import palette as pal
from demokit.cli import main
from demokit.script import load_demo
from demokit.tracks import Key, Track

DOC = Path(__file__).resolve().parents[1] / "docs" / "script-format.md"


def doc_example() -> str:
    return re.search(r"```yaml\n(.*?)```", DOC.read_text(), re.S).group(1)


@pytest.fixture
def example(tmp_path, write_script):
    (tmp_path / "sunrise.ogg").write_bytes(b"OggS")
    return load_demo(write_script(doc_example()))


def test_documented_example_loads(example):
    d = example
    assert d.title == "Sunrise"
    assert (d.width, d.height) == (320, 200)
    assert d.pixel_aspect == pytest.approx(5 / 6)
    assert d.music == d.path.parent.resolve() / "sunrise.ogg"
    assert d.tempo.bpm == 125 and d.tempo.rows_per_beat == 8 and d.tempo.changes == [(128.0, 140.0)]
    assert [c.name for c in d.clips] == ["sky", "horizon"]
    assert d.clips[0].start == 0.0 and d.clips[0].end == pytest.approx(0.12 + 64 * 60 / 125)
    assert d.clips[1].start == pytest.approx(0.12 + 16 * 60 / 125)
    assert d.clips[1].duration == pytest.approx(8 * 60 / 125)
    assert d.clips[1].layer == 1 and d.clips[0].palette_range == (0, 127)
    assert [m[0] for m in d.markers] == ["intro", "drop", "outro"]
    assert d.duration == pytest.approx(d.clips[0].end)
    assert [e.kind for e in d.palette_events] == ["fade", "flash", "cycle", "fade"]
    assert d.watch_files[:2] == [d.path, d.music]


def test_example_palette_is_built_from_its_entries(example):
    expected = pal.grey()
    pal.gradient(expected, 0, 127, [(0.0, (0, 0, 0x20)), (0.5, (0xFF, 0x60, 0)), (1.0, (0xFF, 0xFF, 0x80))])
    pal.gradient(expected, 128, 191, [(0.0, (0, 0x10, 0x30)), (1.0, (0x40, 0xA0, 0xFF))])
    expected[255] = (255, 255, 255)
    assert np.array_equal(example.palette, expected)


def test_check_command_reports_ok(tmp_path, capsys, write_script):
    (tmp_path / "sunrise.ogg").write_bytes(b"OggS")
    path = write_script(doc_example())
    assert main(["check", str(path), "--setup"]) == 0
    out = capsys.readouterr().out
    assert "ok: 2 clips, 4 palette events, 3 markers" in out


def test_bar_beat_is_not_read_as_base_60(write_script):
    # YAML 1.1 reads an unquoted 4:2 as the integer 242; the script must not.
    d = load_demo(
        write_script(
            """
        tempo: {bpm: 60, beats_per_bar: 4}
        clips:
          - {effect: solid, start: 4:2, end: 10:0}
          - {effect: solid, start: "1:0", length: 1:1.5}
    """,
        )
    )
    assert d.clips[0].start == 18.0 and d.clips[0].end == 40.0
    assert d.clips[1].start == 4.0 and d.clips[1].end == 9.5


def test_time_units_agree(write_script):
    d = load_demo(
        write_script(
            """
        tempo: {bpm: 90, rows_per_beat: 6, beats_per_bar: 3, offset: 1.5}
        clips:
          - {effect: solid, start: 6b, end: 12.5}
          - {effect: solid, start: 2:0, end: 12.5s}
          - {effect: solid, start: 36r, length: 3s}
    """,
        )
    )
    assert [c.start for c in d.clips] == pytest.approx([1.5 + 6 * 60 / 90] * 3)
    assert [c.end for c in d.clips] == pytest.approx([12.5, 12.5, 1.5 + 4 + 3])
    assert [c.name for c in d.clips] == ["solid", "solid-2", "solid-3"]


def test_row_keys_give_rockets_values(write_script):
    d = load_demo(
        write_script(
            """
        tempo: {bpm: 125, rows_per_beat: 8}
        clips:
          - effect: plasma
            start: 16r
            length: 64r
            params:
              shift: {keys: [[0r, 0.0, ramp], [8r, 2.0, smooth], [24r, -1.0, step], [32r, 4.0]]}
    """,
        )
    )
    clip = d.clips[0]
    rocket = Track(
        [Key(r, v, m) for r, v, m in [(0, 0.0, "ramp"), (8, 2.0, "smooth"), (24, -1.0, "step"), (32, 4.0, "linear")]]
    )
    for row in (0, 3, 8, 13.5, 24, 30, 40):
        t = d.tempo.seconds_at_row(16 + row)
        assert clip.values(d.tempo.beats(t))["shift"] == pytest.approx(rocket(row), abs=1e-12)


def test_params_get_defaults_and_int_tracks_round(write_script):
    d = load_demo(
        write_script(
            """
        clips:
          - effect: solid
            start: 0
            length: 4b
            params:
              index: {keys: [[0b, 10], [1b, 11]]}
    """,
        )
    )
    clip = d.clips[0]
    assert clip.values(0.0) == {"index": 10, "top": 0.0, "bottom": 1.0}
    assert clip.values(0.4)["index"] == 10 and clip.values(0.6)["index"] == 11
    assert isinstance(clip.values(0.6)["index"], int)


def test_keys_in_seconds_are_placed_on_the_beat_clock(write_script):
    d = load_demo(
        write_script(
            """
        tempo: {bpm: 120, changes: [{at: 4b, bpm: 60}]}
        clips:
          - effect: plasma
            start: 1s
            length: 8b
            params:
              shift: {keys: [[0s, 0.0], [3s, 3.0]]}
    """,
        )
    )
    clip = d.clips[0]
    for t in (1.0, 2.0, 3.0, 4.0):
        # 1..2 s runs at 120 bpm, 2..4 s at 60 bpm: linear in beats, not seconds
        beat = d.tempo.beats(t)
        assert clip.values(beat)["shift"] == pytest.approx(3.0 * (beat - 2.0) / 4.0)
    assert clip.values(d.tempo.beats(2.0))["shift"] == 1.5  # linear in seconds would give 1.0


def test_plugins_folder_next_to_the_script(tmp_path, capsys, write_script):
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "stars.py").write_text(
        textwrap.dedent("""
        from demokit import Effect, Param, hookimpl

        class Stars(Effect):
            name = "stars"
            params = {"count": Param(int, default=10, min=0, max=100)}
            def draw(self, frame):
                frame.fb.pixels[0, : frame.params["count"]] = 1

        @hookimpl
        def register_effects(register):
            register(Stars)
    """)
    )
    path = write_script("clips: [{effect: stars, start: 0, length: 1, params: {count: 5}}]")
    d = load_demo(path)
    assert d.clips[0].effect == "stars"
    assert d.registry.effects["stars"].origin == str(tmp_path / "plugins" / "stars.py")
    assert tmp_path / "plugins" / "stars.py" in d.watch_files
    assert main(["effects", "--script", str(path)]) == 0
    assert "stars  (plugin plugins/stars.py: " in capsys.readouterr().out
