"""Clocks: exact fixed steps, a pausable wall clock, and a music clock that follows the music."""

import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pygame
import pytest
from sound import write_tone

from demokit.player import clock as clk
from demokit.player.clock import FixedClock, MusicClock, WallClock, open_clock
from demokit.tempo import TempoMap


class FakeTime:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class FakeMusic:
    """Music whose position runs at ``rate`` × real time, reported in ``step``-second steps."""

    def __init__(self, now, rate=1.0, step=0.0232, length=1e9):
        self.now, self.rate, self.step, self.length = now, rate, step, length
        self.started_at, self.start, self.paused_for, self.paused_at = now(), 0.0, 0.0, None
        self.plays = []

    def play(self, start):
        self.plays.append(start)
        self.started_at, self.start, self.paused_for, self.paused_at = self.now(), start, 0.0, None
        return start

    def position(self):
        end = self.paused_at if self.paused_at is not None else self.now()
        played = (end - self.started_at - self.paused_for) * self.rate
        if self.start + played >= self.length:
            return None
        return (played // self.step) * self.step

    def pause(self):
        self.paused_at = self.now()

    def unpause(self):
        self.paused_for += self.now() - self.paused_at
        self.paused_at = None

    def stop(self):
        self.plays.append("stop")


def test_fixed_clock_is_start_plus_k_over_fps_exactly():
    c = FixedClock(60, start=1.5)
    times = []
    for _ in range(1000):
        times.append(c.time())
        c.tick()
    assert times == [1.5 + k / 60 for k in range(1000)]
    c.pause()
    c.tick()
    assert c.time() == 1.5 + 1000 / 60
    assert c.seek(3.0) == 3.0 and c.time() == 3.0
    with pytest.raises(ValueError):
        FixedClock(0)


def test_wall_clock_runs_stops_and_seeks():
    now = FakeTime()
    c = WallClock(2.0, now=now)
    now.t += 1.25
    assert c.time() == pytest.approx(3.25)
    c.pause()
    now.t += 5
    assert c.time() == pytest.approx(3.25)
    c.resume()
    now.t += 0.5
    assert c.time() == pytest.approx(3.75)
    c.seek(10.0)
    now.t += 1
    assert c.time() == pytest.approx(11.0)


def run(clock, now, seconds, fps=60):
    out = []
    for _ in range(int(seconds * fps)):
        now.t += 1 / fps
        out.append(clock.time())
    return np.array(out)


@pytest.mark.parametrize("rate", [1.0, 1.02, 0.97])
def test_music_clock_follows_drifting_music_smoothly(rate):
    now = FakeTime()
    music = FakeMusic(now, rate=rate)
    c = MusicClock(music, start=4.0, now=now)
    times = run(c, now, 20)
    truth = 4.0 + (np.arange(1, len(times) + 1) / 60) * rate
    assert abs(times[-1] - truth[-1]) < 0.03  # locked to the music, not to the wall
    steps = np.diff(times)
    assert (steps >= 0).all()  # never backwards
    assert steps.max() < 2.5 / 60  # no visible jumps


def test_music_clock_takes_a_big_error_at_once():
    now = FakeTime()
    music = FakeMusic(now)
    c = MusicClock(music, now=now)
    run(c, now, 1)
    music.started_at -= 2.0  # the music is suddenly 2 s further (a stall on our side)
    now.t += 1 / 60
    assert c.time() == pytest.approx(music.position(), abs=0.03)


def test_music_clock_seek_plays_from_the_new_time_and_pause_holds():
    now = FakeTime()
    music = FakeMusic(now)
    c = MusicClock(music, start=1.0, now=now)
    run(c, now, 1)
    assert c.seek(30.0) == 30.0 and music.plays[-1] == 30.0
    run(c, now, 2)
    assert c.time() == pytest.approx(32.0, abs=0.03)
    c.pause()
    held = c.time()
    now.t += 3
    assert c.time() == held
    c.resume()
    times = run(c, now, 1)
    assert times[0] == pytest.approx(held, abs=0.02) and times[-1] == pytest.approx(held + 1, abs=0.03)
    c.pause()
    c.seek(5.0)
    now.t += 1
    assert c.time() == 5.0 and c.paused
    c.close()
    assert music.plays[-1] == "stop"


def test_music_clock_goes_on_after_the_music_ends():
    now = FakeTime()
    c = MusicClock(FakeMusic(now, length=1.0), now=now)
    times = run(c, now, 3)
    assert times[-1] == pytest.approx(3.0, abs=0.05)
    assert (np.diff(times) > 0).all()


def test_pattern_seeker_snaps_to_the_start_of_a_64_row_pattern():
    at = clk.pattern_seeker(TempoMap(bpm=125, rows_per_beat=4))
    pattern = 64 / 4 * 60 / 125  # 7.68 s
    assert at(0.0) == (0, 0.0)
    index, start = at(2.5 * pattern)
    assert index == 2 and start == pytest.approx(2 * pattern)


def test_open_clock_plays_a_wav_through_the_mixer(tmp_path):
    c = open_clock(write_tone(tmp_path / "m.wav"), start=0.5)
    try:
        assert isinstance(c, MusicClock)
        first = c.time()
        assert first >= 0.5
        assert c.time() >= first
        assert c.seek(1.0) == 1.0
    finally:
        c.close()


def test_open_clock_without_music_is_a_wall_clock():
    assert isinstance(open_clock(None, 2.0), WallClock)


def test_no_audio_device_plays_silent_with_a_warning(tmp_path, monkeypatch):
    pygame.mixer.quit()
    monkeypatch.setenv("SDL_AUDIODRIVER", "no-such-driver")
    warnings = []
    c = open_clock(write_tone(tmp_path / "m.wav"), 1.0, warn=warnings.append)
    assert isinstance(c, WallClock) and c.time() >= 1.0
    assert len(warnings) == 1 and "no audio device" in warnings[0] and "silent" in warnings[0]


def test_unplayable_music_plays_silent_with_a_warning(tmp_path):
    bad = tmp_path / "song.ogg"
    bad.write_bytes(b"this is not an ogg file" * 10)
    warnings = []
    c = open_clock(bad, warn=warnings.append)
    assert isinstance(c, WallClock)
    assert "song.ogg" in warnings[0] and "silent" in warnings[0]


def write_mod(path: Path, patterns: list[list[int]]):
    """A 4-channel ProTracker MOD; ``patterns[i]`` lists the rows of pattern i that play a note."""
    square = (np.where((np.arange(256) // 16) % 2 == 0, 100, -100)).astype(np.int8).tobytes()
    header = b"probe".ljust(20, b"\0") + b"square".ljust(22, b"\0") + struct.pack(">HBBHH", 128, 0, 64, 0, 128)
    header += (b"\0" * 22 + struct.pack(">HBBHH", 0, 0, 0, 0, 1)) * 30
    header += bytes([len(patterns), 127]) + bytes(range(len(patterns))).ljust(128, b"\0") + b"M.K."
    body = b""
    for rows in patterns:
        grid = bytearray(64 * 16)
        for row in rows:
            grid[row * 16 : row * 16 + 4] = bytes([428 >> 8, 428 & 0xFF, 0x10, 0])  # C-2, sample 1
        body += bytes(grid)
    path.write_bytes(header + body + square)
    return path


PROBE = """
import os, sys, time
import pygame
pygame.mixer.init(44100, -16, 2, 1024)
pygame.mixer.music.load(sys.argv[1])
pygame.mixer.music.play(start=float(sys.argv[2]))
time.sleep(0.4)
pygame.mixer.quit()
"""


def loudness_after_play(song: Path, start: float, tmp_path: Path) -> int:
    raw = tmp_path / f"out-{start}.raw"
    env = dict(os.environ, SDL_AUDIODRIVER="disk", SDL_DISKAUDIOFILE=str(raw), PYGAME_HIDE_SUPPORT_PROMPT="1")
    subprocess.run(
        [sys.executable, "-c", PROBE, str(song), str(start)], env=env, check=True, capture_output=True, timeout=30
    )
    samples = np.fromfile(raw, dtype=np.int16)
    return int(np.abs(samples[: 44100 // 4]).max()) if samples.size else 0


@pytest.mark.skipif(
    pygame.mixer.get_sdl_mixer_version() < (2, 6, 0), reason="SDL_mixer before 2.6 seeks tracker music by pattern"
)
def test_tracker_music_seeks_in_seconds_on_this_sdl_mixer(tmp_path):
    """The fact the clock relies on: play(start=s) of a MOD starts s seconds in, not at pattern s.

    Pattern 0 is silent, pattern 1 (from 7.68 s at speed 6 / 125 BPM) sounds a note.
    """
    song = write_mod(tmp_path / "probe.mod", [[], [0, 16, 32, 48], []])
    assert loudness_after_play(song, 8.0, tmp_path) > 1000
    assert loudness_after_play(song, 1.0, tmp_path) == 0
