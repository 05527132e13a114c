"""The player's Tab overlay shows the analysed bands as bars (top right) when a script uses audio."""

import numpy as np
import pytest
from sound import write_wav

from demokit.audio import cache
from demokit.audio.decode import RATE
from demokit.audio.overlay import BAR_WIDTH, BARS, GAP, HEIGHT, PAD, painter
from demokit.player import Player
from demokit.player.clock import FixedClock
from demokit.script import load_demo


@pytest.fixture(autouse=True)
def audio_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_memory", {})


def demo(tmp_path, params: str):
    t = np.arange(3 * RATE) / RATE
    write_wav(tmp_path / "m.wav", 0.5 * np.sin(2 * np.pi * 100 * t) * np.clip((3 - t) / 0.5, 0, 1))
    (tmp_path / "d.yaml").write_text(
        f"music: m.wav\nscreen: {{size: 64x40}}\nclips:\n  - {{effect: solid, start: 0, end: 3, params: {params}}}\n"
    )
    return load_demo(tmp_path / "d.yaml")


def test_the_bars_show_the_band_that_sounds(tmp_path):
    import pygame

    d = demo(tmp_path, "{top: {audio: bass, range: [0, 0.5]}}")
    surface = pygame.Surface((200, 100))
    painter(d.audio, 1.0)(surface)
    rgb = pygame.surfarray.array3d(surface).transpose(1, 0, 2)
    height = ((rgb[:, :, 2] > 200) & (rgb[:, :, 0] < 120)).sum(axis=0)  # a bar's pixels per column
    tall = np.nonzero(height > HEIGHT // 2)[0]
    left = 200 - (BARS * (BAR_WIDTH + GAP) - GAP + 2 * PAD)  # the box sits in the top right corner
    bar_of = (tall - left - PAD) // (BAR_WIDTH + GAP)
    assert set(bar_of.tolist()) <= {2, 3, 4, 5}  # the bars around 100 Hz (16 bars over 20 Hz..11 kHz)
    assert len(tall) >= BAR_WIDTH
    assert height[: left + PAD + 7 * (BAR_WIDTH + GAP)].max() <= HEIGHT  # nothing outside the box
    assert height[left + PAD + 7 * (BAR_WIDTH + GAP) :].max() < HEIGHT // 4  # high bands stay low


def test_tab_draws_the_bars_only_for_scripts_with_audio(tmp_path):
    from demokit.player.display import Display

    display = Display(64, 40, fullscreen=False, window_size=(256, 160))
    try:
        for params, expect in (("{top: {audio: bass}}", True), ("{top: 0.5}", False)):
            player = Player(
                demo(tmp_path, params),
                display=display,
                start=1.0,
                clock_for=lambda demo, t: FixedClock(30, t),
                watch_interval=0,
                log=lambda line: None,
            )
            player.step(["tab"])
            corner = display.screenshot()[: HEIGHT + 2 * PAD, -(BARS * (BAR_WIDTH + GAP) + 2 * PAD) :]
            bars = (corner[:, :, 2] > 200) & (corner[:, :, 0] < 120)
            assert (bars.sum(axis=0).max() > HEIGHT // 2) == expect
    finally:
        display.close()
