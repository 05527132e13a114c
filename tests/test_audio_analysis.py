"""Music analysis on signals with known content: band levels, onsets, tempo, caching."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from sound import clicks, write_click_mod, write_click_xm, write_wav

from demokit.audio import cache
from demokit.audio.analysis import FRAME_RATE
from demokit.audio.decode import RATE, DecodeError

FRAME = 1.0 / FRAME_RATE
DEMOS = Path(__file__).resolve().parents[1] / "demos"


@pytest.fixture(autouse=True)
def audio_cache(tmp_path, monkeypatch):
    """A fresh user cache folder and an empty in-memory cache for every test."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_memory", {})
    return tmp_path / "cache" / "demokit" / "audio"


def sine_switched_on(tmp_path: Path, hz: float = 1000.0, at: float = 2.0, seconds: float = 4.0) -> Path:
    t = np.arange(int(seconds * RATE)) / RATE
    # 10 ms raised-cosine switch-on and a slow fade-out: no broadband click at either end
    on = 0.5 - 0.5 * np.cos(np.pi * np.clip((t - at) / 0.01, 0.0, 1.0))
    fade_out = np.clip((seconds - t) / 0.5, 0.0, 1.0)
    return write_wav(tmp_path / "sine.wav", 0.5 * np.sin(2 * np.pi * hz * t) * on * fade_out)


def test_a_sine_switched_on_shows_in_its_band_only_from_then_on(tmp_path):
    a = cache.analysis(sine_switched_on(tmp_path))
    times = np.arange(a.frames) * FRAME
    own, above, bass = a.level(800, 1250), a.level(2000, 8000), a.level(20, 150)
    before, after = times < 2.0 - 2 * FRAME, (times > 2.0 + 2 * FRAME) & (times < 3.5)
    assert own[before].max() < 0.01
    assert own[after].min() > 0.95
    # other bands only see noise far below the floor (60 dB under the loudest frame = level 1)
    assert above.max() < 0.05 and bass.max() < 0.05
    first = times[np.argmax(own > 0.5)]
    assert abs(first - 2.0) <= FRAME
    assert np.allclose(a.rms()[after], 1.0, atol=0.05)


@pytest.mark.parametrize("bpm", [90, 100, 125, 140, 170])
def test_clicks_give_their_bpm_and_onsets_within_one_frame(tmp_path, bpm):
    samples, times = clicks(bpm)
    a = cache.analysis(write_wav(tmp_path / "clicks.wav", samples))
    assert a.bpm == pytest.approx(bpm, abs=0.1)
    assert len(a.onsets) == len(times)
    assert np.abs(a.onsets - times).max() <= FRAME
    assert np.abs(a.beats[: len(times)] - times[0] % (60 / bpm) - np.arange(len(times)) * 60 / bpm).max() < FRAME


def test_the_bundled_demo_music_is_125_bpm_with_beat_0_at_the_start():
    a = cache.analysis(DEMOS / "music.ogg")
    assert a.bpm == pytest.approx(125.0, abs=0.02)
    assert abs(a.offset) < FRAME


@pytest.mark.parametrize("write", [write_click_mod, write_click_xm], ids=["mod", "xm"])
def test_a_tracker_module_is_rendered_and_analysed(tmp_path, write):
    a = cache.analysis(write(tmp_path / f"clicks.{write.__name__[-3:]}"))
    assert a.duration == pytest.approx(2 * 64 * 0.12, abs=0.05)  # two patterns of 64 rows at 0.12 s
    assert a.bpm == pytest.approx(125.0, abs=0.1)
    assert np.abs(a.onsets - 0.48 * np.arange(len(a.onsets))).max() <= FRAME


def test_the_cache_round_trips_exactly_and_is_keyed_by_content(tmp_path, audio_cache):
    samples, _ = clicks(125, seconds=6)
    path = write_wav(tmp_path / "c.wav", samples)
    fresh = cache.analysis(path)
    files = list(audio_cache.glob("*.npz"))
    assert len(files) == 1
    cache._memory.clear()
    cached = cache.analysis(path)
    assert cached is not fresh
    for name in ("band_power", "band_edges", "onsets"):
        a, b = getattr(fresh, name), getattr(cached, name)
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert (cached.bpm, cached.offset, cached.duration) == (fresh.bpm, fresh.offset, fresh.duration)
    write_wav(path, samples * 0.5)
    cache.analysis(path)
    assert len(list(audio_cache.glob("*.npz"))) == 2


def test_a_damaged_cache_file_is_analysed_again(tmp_path, audio_cache):
    path = write_wav(tmp_path / "c.wav", clicks(125, seconds=4)[0])
    good = cache.analysis(path)
    (file,) = audio_cache.glob("*.npz")
    file.write_bytes(b"not a zip")
    cache._memory.clear()
    again = cache.analysis(path)
    assert np.array_equal(good.band_power, again.band_power)


def test_two_processes_write_byte_identical_analyses(tmp_path):
    path = write_wav(tmp_path / "c.wav", clicks(140, seconds=8)[0])
    outputs = []
    for run in ("one", "two"):
        env = {"XDG_CACHE_HOME": str(tmp_path / run), "SDL_AUDIODRIVER": "dummy", "PATH": ""}
        code = f"from demokit.audio import cache; from pathlib import Path; cache.analysis(Path({str(path)!r}))"
        subprocess.run([sys.executable, "-c", code], env=env, check=True)
        (file,) = (tmp_path / run / "demokit" / "audio").glob("*.npz")
        outputs.append(file.read_bytes())
    assert outputs[0] == outputs[1]


def test_a_file_that_is_not_music_is_a_decode_error(tmp_path):
    bad = tmp_path / "bad.ogg"
    bad.write_bytes(b"OggS but not really")
    with pytest.raises(DecodeError, match="bad.ogg"):
        cache.analysis(bad)


@pytest.mark.parametrize("seconds", [0.001, 3.0])
def test_silence_and_tiny_files_have_no_tempo_and_flat_levels(tmp_path, seconds, capsys):
    from demokit.cli import main

    path = write_wav(tmp_path / "quiet.wav", np.zeros(int(seconds * RATE)))
    a = cache.analysis(path)
    assert a.bpm == 0 and len(a.beats) == 0 and len(a.onsets) == 0
    assert not a.rms().any() and not a.level(20, 150).any()
    assert main(["analyse", str(path)]) == 0
    assert "tempo: no steady beat found" in capsys.readouterr().out


def test_music_longer_than_the_limit_is_refused(tmp_path, monkeypatch):
    from demokit.audio import decode

    monkeypatch.setattr(decode, "MAX_SECONDS", 1.0)
    with pytest.raises(DecodeError, match=r"long.wav is 2 s long; analysis takes at most 1"):
        cache.analysis(write_wav(tmp_path / "long.wav", np.zeros(2 * RATE)))


def test_decoding_borrows_the_dummy_driver_and_leaves_the_mixer_as_it_was(tmp_path, monkeypatch):
    import os

    import pygame

    monkeypatch.setenv("SDL_AUDIODRIVER", "no-such-driver")  # what the player would open later
    cache.analysis(write_wav(tmp_path / "a.wav", clicks(125, seconds=2)[0]))
    assert os.environ["SDL_AUDIODRIVER"] == "no-such-driver" and pygame.mixer.get_init() is None


def test_a_mixer_playing_in_another_format_sends_the_analysis_to_a_fresh_process(tmp_path, monkeypatch):
    import pygame

    path = write_wav(tmp_path / "a.wav", clicks(125, seconds=3)[0])
    alone = cache.analysis(path)
    for file in (tmp_path / "cache").rglob("*.npz"):
        file.unlink()
    cache._memory.clear()
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    pygame.mixer.init(48000, -16, 2, 1024, allowedchanges=0)  # a player on a 48 kHz sound card
    try:
        busy = cache.analysis(path)
        assert pygame.mixer.get_init() == (48000, -16, 2)  # the player's mixer is untouched
    finally:
        pygame.mixer.quit()
    assert np.array_equal(busy.band_power, alone.band_power) and np.array_equal(busy.onsets, alone.onsets)
    bad = tmp_path / "bad.ogg"
    bad.write_bytes(b"OggS but not really")
    pygame.mixer.init(48000, -16, 2, 1024, allowedchanges=0)
    try:
        with pytest.raises(DecodeError, match="cannot decode bad.ogg"):
            cache.analysis(bad)
    finally:
        pygame.mixer.quit()
