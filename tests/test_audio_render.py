"""The default demo's music-driven part: visible, and rendered byte-identically every time."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from demokit.audio import cache
from demokit.cli import main
from demokit.script import load_demo

DEFAULT = Path(__file__).resolve().parents[1] / "demos" / "default.yaml"
PART = ["--fps", "3", "--start", "16:0", "--end", "17:2"]  # rotozoom: bass zoom, treble title wave, beat flashes


@pytest.fixture(autouse=True)
def audio_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_memory", {})


def frames(folder: Path) -> list[bytes]:
    return [p.read_bytes() for p in sorted(folder.glob("frame_*.png"))]


def test_the_rotozoom_part_follows_the_music():
    demo = load_demo(DEFAULT)
    clip = next(c for c in demo.clips if c.name == "rotozoom")
    beats = [b for b in demo.audio.beats if clip.start + 1 <= b < clip.end - 1]
    on = np.array([clip.values(demo.tempo.beats(b + 0.03))["zoom"] for b in beats])
    off = np.array([clip.values(demo.tempo.beats(b + 0.3))["zoom"] for b in beats])
    assert len(beats) > 20
    assert (on > off).mean() > 0.9 and (on - off).mean() > 0.2  # the kick pushes the zoom up to 0.8
    flashes = [e for e in demo.palette_events if e.kind == "flash" and (e.lo, e.hi) == (1, 127)]
    assert len(flashes) == 10  # one on each detected beat from 17:0 to 19:2


@pytest.mark.slow  # a second process analysing the music afresh
def test_renders_are_byte_identical_in_one_process_and_across_processes(tmp_path, capsys):
    assert main(["render", str(DEFAULT), "-o", str(tmp_path / "a"), *PART]) == 0
    assert main(["render", str(DEFAULT), "-o", str(tmp_path / "b"), *PART]) == 0  # analysis from memory
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / "fresh-cache"))  # a new process analysing afresh
    subprocess.run(
        [sys.executable, "-m", "demokit", "render", str(DEFAULT), "-o", str(tmp_path / "c"), *PART],
        env=env,
        check=True,
        capture_output=True,
    )
    a, b, c = (frames(tmp_path / x) for x in "abc")
    assert len(a) == 9 and a == b == c
    assert len(set(a)) == len(a)  # and the frames do move


@pytest.mark.slow  # starts a Dask cluster
def test_render_jobs_gives_the_serial_frames(tmp_path):
    """Workers analyse the music from the archive they are sent: the same numbers, the same pixels."""
    assert main(["render", str(DEFAULT), "-o", str(tmp_path / "serial"), *PART]) == 0
    assert main(["render", str(DEFAULT), "-o", str(tmp_path / "farmed"), *PART, "--jobs", "2"]) == 0
    serial = frames(tmp_path / "serial")
    assert len(serial) == 9 and frames(tmp_path / "farmed") == serial
