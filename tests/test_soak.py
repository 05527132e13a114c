"""Soak: 20 000 frames through the whole play loop (render, overlay, present) keep memory flat."""

import gc
import os
import sys

import pytest

from demokit.player import Player
from demokit.player.clock import FixedClock
from demokit.player.display import Display
from demokit.script import load_demo

pytestmark = pytest.mark.slow

FRAMES = 20_000
SCRIPT = """\
screen: {size: 320x200}
tempo: {bpm: 140}
clips:
  - {effect: solid, name: floor, start: 0, end: 64b, params: {index: 40}}
  - {effect: solid, name: band, start: 0, end: 64b, layer: 1, params: {index: {keys: [[0, 10], [64b, 250]]}, top: 0.3, bottom: 0.6}}
palette_events:
  - {flash: "#ffffff", start: 0, length: 64b}
"""


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_twenty_thousand_frames_keep_rss_flat(tmp_path):
    script = tmp_path / "soak.yaml"
    script.write_text(SCRIPT)
    display = Display(320, 200, fullscreen=False, window_size=(640, 400))
    try:
        player = Player(
            load_demo(script),
            display=display,
            clock_for=lambda demo, t: FixedClock(60, t),
            watch_interval=0.5,
            log=lambda line: None,
        )
        player.step(["tab", "l"])  # overlay text every frame; loop the ~27 s demo over and over

        def run(n):
            for _ in range(n):
                player.clock.tick()
                assert player.step()

        run(1000)
        gc.collect()
        before = rss_bytes()
        run(FRAMES)
        gc.collect()
        growth = rss_bytes() - before
    finally:
        display.close()
    assert player.loop is not None and not player.paused and not player.errors
    print(f"RSS growth over {FRAMES} frames: {growth / 1e6:.2f} MB")
    assert growth <= 5 * 1024 * 1024, f"RSS grew {growth / 1e6:.1f} MB over {FRAMES} frames"
