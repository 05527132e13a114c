"""Held: a long render keeps its memory flat (the issue's 20,045-frame demo at 60 fps)."""

import gc
import os
import sys

import pytest

from demokit import export
from demokit.script import load_demo

FRAMES = 20_045
SCRIPT = """\
screen: {size: 64x40}
tempo: {bpm: 140}
clips:
  - {effect: solid, start: 0, end: 400, params: {index: {keys: [[0, 10], [64b, 250]], outside: loop}}}
  - {effect: solid, start: 0, end: 400, layer: 1, params: {index: 3, top: 0.3, bottom: 0.6}}
palette_events:
  - {flash: "#ffffff", start: 0, length: 64b}
"""


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class _CountingWriter:
    """Takes frames like a video file would, keeping none; notes RSS once warmed up."""

    def __init__(self) -> None:
        self.frames = 0
        self.rss_warm = 0
        self.checksum = 0

    def write(self, pixels, palette) -> None:
        self.frames += 1
        self.checksum += int(pixels[20, 32])
        if self.frames == 1000:
            gc.collect()
            self.rss_warm = rss_bytes()

    def close(self) -> None:
        pass

    def abort(self) -> None:
        pass


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_twenty_thousand_rendered_frames_keep_rss_flat(tmp_path, monkeypatch):
    script = tmp_path / "long.yaml"
    script.write_text(SCRIPT)
    writer = _CountingWriter()
    monkeypatch.setattr(export, "open_output", lambda *args: writer)
    n = export.render(load_demo(script), tmp_path / "long.mp4", fps=60, end=FRAMES / 60, progress=None)
    gc.collect()
    growth = rss_bytes() - writer.rss_warm
    assert n == writer.frames == FRAMES and writer.checksum > 0
    print(f"RSS growth over {FRAMES - 1000} frames: {growth / 1e6:.2f} MB")
    assert growth < 8e6, f"memory grew {growth / 1e6:.1f} MB over {FRAMES - 1000} frames"
