"""Audio in scripts: {audio: ...} parameters, flashes and markers on onsets and beats, errors."""

import re
from pathlib import Path

import numpy as np
import pytest
from sound import clicks, write_wav

from demokit.audio import cache
from demokit.audio.analysis import FRAME_RATE
from demokit.audio.decode import RATE
from demokit.cli import main
from demokit.script import load_demo

FRAME = 1.0 / FRAME_RATE


@pytest.fixture(autouse=True)
def audio_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_memory", {})


@pytest.fixture
def sine(tmp_path) -> Path:
    """1 kHz from 2 s on (10 ms switch-on), 4 s long, fading out over the last 0.5 s."""
    t = np.arange(4 * RATE) / RATE
    on = 0.5 - 0.5 * np.cos(np.pi * np.clip((t - 2.0) / 0.01, 0.0, 1.0))
    return write_wav(tmp_path / "music.wav", 0.5 * np.sin(2 * np.pi * 1000 * t) * on * np.clip((4 - t) / 0.5, 0, 1))


@pytest.fixture
def click_track(tmp_path) -> tuple[Path, np.ndarray]:
    samples, times = clicks(125, seconds=10)
    return write_wav(tmp_path / "music.wav", samples), times


def script(body: str, music: str = "music: music.wav\n") -> str:
    """A script at 120 bpm with ``music`` and ``body``."""
    return music + "tempo: {bpm: 120}\n" + body


def plasma(params: str, end: str = "4") -> str:
    return f"clips:\n  - {{effect: plasma, start: 0, end: {end}, params: {params}}}\n"


def values(demo, t: float) -> dict:
    clip = demo.clips[0]
    return clip.values(demo.tempo.beats(t))


def test_a_band_source_follows_the_sine_mapped_onto_its_range(sine, write_script):
    demo = load_demo(write_script(script(plasma("{speed: {audio: band, from: 800, to: 1250, range: [2, 6]}}"))))
    assert values(demo, 1.0)["speed"] == pytest.approx(2.0, abs=0.04)
    assert values(demo, 3.0)["speed"] == pytest.approx(6.0, abs=0.2)
    assert values(demo, 2.0 - 3 * FRAME)["speed"] < 2.1 < values(demo, 2.0 + 3 * FRAME)["speed"]
    assert demo.audio is not None


def test_values_between_frames_are_interpolated(sine, write_script):
    demo = load_demo(write_script(script(plasma("{speed: {audio: rms}}"))))
    k = int(2.0 * FRAME_RATE)
    a, b = (values(demo, i * FRAME)["speed"] for i in (k, k + 1))
    assert values(demo, (k + 0.25) * FRAME)["speed"] == pytest.approx(a + 0.25 * (b - a), rel=1e-9)


def test_gain_is_clipped_and_release_smooths(sine, write_script):
    demo = load_demo(
        write_script(
            script(
                "clips:\n"
                "  - {effect: plasma, start: 0, end: 4, params: {speed: {audio: treble, gain: 1000}, "
                "scale: {audio: band, from: 800, to: 1250, attack: 0.5}}}\n",
            )
        )
    )
    assert values(demo, 3.0)["speed"] <= 1.0
    # attack 0.5 s: 0.5 s after the switch-on, 1 - 1/e of the way up
    assert values(demo, 2.5)["scale"] == pytest.approx(1 - np.exp(-1), abs=0.05)


def test_keys_are_added_on_top(sine, write_script):
    demo = load_demo(
        write_script(
            script(plasma("{speed: {audio: band, from: 800, to: 1250, range: [0, 1], keys: [[0b, 10], [8b, 20]]}}"))
        )
    )
    assert values(demo, 1.0)["speed"] == pytest.approx(10 + 1.0 * 10 / 4 * 2 / 2, abs=0.05)
    assert values(demo, 3.0)["speed"] == pytest.approx(10 + 3.0 * 2 * 10 / 8 + 1.0, abs=0.05)


def test_a_vec3_parameter_lerps_between_two_points(sine, write_script):
    path = write_script(
        script(
            "clips:\n  - effect: envmap\n    start: 0\n    end: 4\n    params:\n"
            "      position: {audio: band, from: 800, to: 1250, range: [[0, 0, 4], [1, 2, 6]]}\n",
        )
    )
    demo = load_demo(path)
    assert values(demo, 1.0)["position"] == pytest.approx((0, 0, 4), abs=0.02)
    assert values(demo, 3.0)["position"] == pytest.approx((1, 2, 6), abs=0.05)


def test_onset_pulses_decay_with_their_release(click_track, write_script):
    path, times = click_track
    demo = load_demo(write_script(script(plasma("{speed: {audio: onset, release: 0.1}}", end="10"))))
    before, onset = demo.audio.onsets[2:4].tolist()
    assert values(demo, onset)["speed"] == pytest.approx(1.0)
    assert values(demo, onset + 0.1)["speed"] == pytest.approx(np.exp(-1), abs=0.05)
    assert values(demo, onset - 0.1)["speed"] == pytest.approx(np.exp(-(onset - 0.1 - before) / 0.1), abs=0.01)


def test_flashes_on_onsets_and_markers_on_beats(click_track, write_script):
    path, times = click_track
    demo = load_demo(
        write_script(
            script(
                plasma("{}", end="10")
                + 'palette_events:\n  - {flash: "#ffffff", on: onsets, start: 2, end: 6, decay: 1b, range: [0, 127]}\n'
                + "markers:\n  intro: 0\n  beat: {on: beats, start: 4, length: 2}\n",
            )
        )
    )
    inside = times[(times >= 2) & (times < 6)]
    starts = [e.start for e in demo.palette_events]
    assert len(starts) == len(inside) and np.abs(np.array(starts) - inside).max() <= FRAME
    assert all(e.end - e.start == pytest.approx(0.5) and (e.lo, e.hi) == (0, 127) for e in demo.palette_events)
    beats = [(name, t) for name, t in demo.markers if name.startswith("beat")]
    assert [name for name, _ in beats] == [f"beat {i + 1}" for i in range(len(beats))]
    assert len(beats) == 4 and all(4 <= t < 6 for _, t in beats)  # 125 BPM: a beat every 0.48 s
    assert ("intro", 0.0) in demo.markers


def test_a_script_without_audio_never_analyses(sine, monkeypatch, write_script):
    monkeypatch.setattr(cache, "analysis", lambda path: pytest.fail("analysed"))
    assert load_demo(write_script(script(plasma("{speed: 2}")))).audio is None


@pytest.mark.parametrize(
    ("body", "music", "expected"),
    [
        (
            plasma("{speed: {audio: bass}}"),
            "",
            "demo.yaml:3:64: clip 1 (plasma) param 'speed': audio needs music; add 'music: FILE' to the script",
        ),
        (
            plasma("{speed: {audio: bas}}"),
            None,
            "demo.yaml:4:64: clip 1 (plasma) param 'speed' audio: unknown value 'bas' (did you mean 'bass'?); "
            "valid choices: bass, mid, treble, band, rms, onset, beat",
        ),
        (
            plasma("{speed: {audio: band, from: 100}}"),
            None,
            "demo.yaml:4:56: clip 1 (plasma) param 'speed': 'audio: band' needs 'from' and 'to' (Hz)",
        ),
        (
            plasma("{speed: {audio: band, from: 900, to: 100}}"),
            None,
            "demo.yaml:4:85: clip 1 (plasma) param 'speed': band to 100 Hz is not above from 900 Hz",
        ),
        (
            plasma("{speed: {audio: rms, from: 100}}"),
            None,
            "demo.yaml:4:75: clip 1 (plasma) param 'speed': 'from' applies only to 'audio: band'",
        ),
        (
            plasma("{speed: {audio: rms, range: [0, 500]}}"),
            None,
            "demo.yaml:4:80: clip 1 (plasma) param 'speed' range: 500 is out of range; expected a number between 0 and 100",
        ),
        (
            plasma("{speed: {audio: rms, range: [1]}}"),
            None,
            "demo.yaml:4:76: clip 1 (plasma) param 'speed' range: expected [low, high], got 1 values",
        ),
        (
            plasma("{speed: {audio: rms, outside: loop}}"),
            None,
            "demo.yaml:4:78: clip 1 (plasma) param 'speed': 'outside' applies to 'keys', which is missing",
        ),
        (
            plasma("{speed: {audio: rms, release: -1}}"),
            None,
            "demo.yaml:4:78: clip 1 (plasma) param 'speed' release: -1 is out of range; expected a number between 0 and 60",
        ),
        (
            "clips:\n  - {effect: rotozoom, start: 0, end: 4, params: {texture: {audio: rms}}}\n",
            None,
            "demo.yaml:4:60: clip 1 (rotozoom) param 'texture': a choice parameter cannot follow audio; only float, int and vec3 can",
        ),
        (
            'palette_events:\n  - {flash: "#ffffff", on: onset, start: 0, end: 2}\n',
            None,
            "demo.yaml:4:28: palette event 1 on: unknown value 'onset' (did you mean 'onsets'?); valid choices: onsets, beats",
        ),
        (
            'palette_events:\n  - {flash: "#ffffff", start: 0, end: 2, decay: 1b}\n',
            None,
            "demo.yaml:4:49: palette event 1: 'decay' applies to flashes 'on: onsets' or 'on: beats'",
        ),
        (
            'palette_events:\n  - {fade: "#ffffff", on: beats, start: 0, end: 2}\n',
            None,
            "demo.yaml:4:27: palette event 1: key 'on' does not apply to a fade event",
        ),
        (
            "markers:\n  hits: {on: onsets, end: 2}\n",
            None,
            "demo.yaml:4:9: marker 'hits': missing key 'start'",
        ),
    ],
)
def test_audio_mistakes_are_one_line_each(tmp_path, sine, capsys, body, music, expected, write_script):
    path = write_script(script(body, "music: music.wav\n" if music is None else music))
    assert main(["check", str(path)]) == 1
    assert capsys.readouterr().err.strip().splitlines() == [f"{tmp_path}/{expected}"]


def test_music_that_cannot_be_analysed_is_reported_at_the_music_line(tmp_path, capsys, write_script):
    (tmp_path / "music.wav").write_bytes(b"RIFF....WAVEjunk")
    path = write_script(script(plasma("{speed: {audio: bass}, scale: {audio: rms}}")))
    assert main(["check", str(path)]) == 1
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"{path}:1:8: music: cannot analyse it for audio tracks: cannot decode music.wav")


def test_analyse_prints_the_tempo_and_first_beats(click_track, capsys):
    path, times = click_track  # 125 BPM from 0.5 s: the grid's first beat is at 0.02 s
    assert main(["analyse", str(path), "--beats", "3"]) == 0
    out = capsys.readouterr().out.splitlines()
    bpm, first = re.fullmatch(r"tempo: ([\d.]+) BPM, first beat at ([\d.-]+) s", out[1]).groups()
    assert float(bpm) == pytest.approx(125, abs=0.05) and float(first) == pytest.approx(0.02, abs=FRAME)
    beats = [float(b) for b in out[2].removeprefix("beats: ").split()]
    assert np.allclose(beats, 0.02 + 0.48 * np.arange(3), atol=FRAME)
    assert out[3] == f"script: tempo: {{bpm: 125, offset: {first}}}"


def test_analyse_reports_a_missing_file_in_one_line(tmp_path, capsys):
    assert main(["analyse", str(tmp_path / "none.ogg")]) == 1
    assert capsys.readouterr().err.strip() == f"{tmp_path / 'none.ogg'}: music file not found"


def test_the_documented_audio_example_loads(tmp_path):
    doc = (Path(__file__).resolve().parents[1] / "docs" / "script-format.md").read_text()
    example = re.search(r"## Audio tracks\n.*?```yaml\n(.*?)```", doc, re.S).group(1)
    write_wav(tmp_path / "music.ogg", clicks(125, seconds=50)[0])  # the mixer goes by content, not name
    (tmp_path / "doc.yaml").write_text("tempo: {bpm: 125}\n" + example)
    demo = load_demo(tmp_path / "doc.yaml")
    assert [c.effect for c in demo.clips] == ["rotozoom", "envmap"]
    assert len(demo.palette_events) > 10 and any(name == "hit 1" for name, _ in demo.markers)


def test_an_audio_track_pickles_for_worker_processes(sine, write_script):
    import pickle

    demo = load_demo(
        write_script(script(plasma("{speed: {audio: band, from: 800, to: 1250, keys: [[0b, 1], [4b, 2]]}}")))
    )
    track = demo.clips[0].params["speed"]
    copy = pickle.loads(pickle.dumps(track))
    assert [copy(b) for b in (1.0, 4.5, 6.0)] == [track(b) for b in (1.0, 4.5, 6.0)]
