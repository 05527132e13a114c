"""The play loop driven headless: same frames as the renderer, keys, hot reload, the CLI."""

import os
import subprocess
import sys

import numpy as np
import pytest

from demokit import export, pngio
from demokit.errors import UsageError
from demokit.player import Player
from demokit.player.clock import FixedClock
from demokit.player.loop import grid_step
from demokit.script import load_demo
from demokit.scriptargs import demo_time
from demokit.tempo import TempoMap

SCRIPT = """\
title: player test
screen: {size: 64x40}
tempo: {bpm: 120, beats_per_bar: 4}
palette:
  - {range: [0, 255], gradient: ["#000000", "#ff0000", "#ffff00", "#0000ff"]}
clips:
  - {effect: plasma, name: sky, start: 0, end: 4:0, params: {speed: 1}}
  - {effect: solid, name: bar, start: 1:0, end: 2:0, layer: 1, params: {index: INDEX, top: 0.4, bottom: 0.6}}
palette_events:
  - {flash: "#ffffff", start: 2:0, length: 2b}
"""


def with_bar(index: int = 200, text: str = SCRIPT) -> str:
    """The test script with its bar drawn in palette index ``index``."""
    return text.replace("INDEX", str(index))


@pytest.fixture
def script(write_script):
    return write_script(with_bar())


def headless(script, fps=30.0, start=0.0, **kw):
    lines = []
    player = Player(
        load_demo(script),
        start=start,
        clock_for=lambda demo, t: FixedClock(fps, t),
        frame_step=1 / fps,
        watch_interval=0,
        log=lines.append,
        **kw,
    )
    return player, lines


def test_player_frames_equal_the_renderers(script, tmp_path):
    demo = load_demo(script)
    n = export.render(demo, tmp_path / "frames", fps=30, start=0.0, end=demo.duration, progress=None)
    player, _ = headless(script, fps=30)
    for k in range(n):
        assert player.step()
        pixels, palette = pngio.read_indexed(tmp_path / "frames" / export.FRAME_NAME.format(k))
        assert player.t == k / 30
        assert np.array_equal(player.fb.pixels, pixels) and np.array_equal(player.fb.palette, palette), k
        player.clock.tick()


def test_space_pauses_and_resumes(script):
    player, lines = headless(script)
    player.step()
    player.clock.tick()
    player.step(["space"])
    t = player.t
    assert player.paused and lines[-1].startswith("pause t=")
    for _ in range(5):
        player.clock.tick()
        player.step()
    assert player.t == t
    player.step(["space"])
    player.clock.tick()
    player.step()
    assert not player.paused and player.t > t


def test_arrows_seek_whole_beats_and_shift_arrows_bars(script):
    player, lines = headless(script, start=1.2)  # 120 bpm: beat 2.4, bar 0
    player.step(["right"])
    assert player.t == 1.5 and float(lines[-1].split("t=")[1].split()[0]) == 1.5
    player.step(["right"])
    assert player.t == 2.0
    player.step(["left", "left", "left"])
    assert player.t == 0.5
    player.step(["shift+right"])
    assert player.t == 2.0
    player.step(["shift+right", "shift+left", "shift+left"])
    assert player.t == 0.0
    player.step(["left"])
    assert player.t == 0.0  # never before the start


def test_grid_step_follows_tempo_changes():
    tempo = TempoMap(bpm=60, changes=[(4.0, 120.0)])
    assert grid_step(3.5, tempo, +1) == 4.0
    assert grid_step(4.0, tempo, +1) == 4.5
    assert grid_step(4.0, tempo, -1) == 3.0
    assert grid_step(0.0, tempo, +1, bar=True) == 4.0
    assert grid_step(4.25, tempo, +1, bar=True) == 6.0


def test_comma_and_period_step_one_frame_and_pause(script):
    player, lines = headless(script, fps=30, start=1.0)
    player.step(["."])
    assert player.paused and player.t == pytest.approx(1.0 + 1 / 30)
    player.step([",", ","])
    assert player.t == pytest.approx(1.0 - 1 / 30)
    assert lines[-1].startswith("frame t=")


def test_l_loops_the_top_clip_until_pressed_again(script):
    player, lines = headless(script, fps=10, start=2.5)  # clip "bar" (layer 1): 2.0 - 4.0 s
    player.step(["l"])
    assert player.loop.name == "bar" and lines[-1].startswith("loop bar")
    seen = []
    for _ in range(40):
        player.clock.tick()
        player.step()
        seen.append(player.t)
    assert min(seen) >= 2.0 and max(seen) < 4.0 and seen.count(2.0) >= 1
    player.step(["l"])
    assert player.loop is None
    for _ in range(25):
        player.clock.tick()
        player.step()
    assert player.t >= 4.0


def test_the_end_holds_the_last_frame(script):
    player, lines = headless(script, fps=10, start=7.8)
    for _ in range(5):
        player.clock.tick()
        player.step()
    assert player.paused and player.t == pytest.approx(8.0 - 0.1) and lines[-1].startswith("end")


def test_exit_at_end_quits_once_the_last_frame_is_drawn(script):
    player, lines = headless(script, fps=10, start=7.7, exit_at_end=True)
    going = []
    while len(going) < 10 and (not going or going[-1]):
        player.clock.tick()
        going.append(player.step())
    assert going == [True, True, False]
    assert player.t == pytest.approx(8.0 - 0.1) and lines[-1].startswith("end")


def test_play_exit_at_end_returns_by_itself(script):
    proc = subprocess.run(
        [sys.executable, "-m", "demokit", "play", str(script), "--window", "--start", "7.5", "--exit-at-end"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1].startswith("end t=")


def test_exit_at_end_is_not_for_a_rocket_session(script):
    from demokit.cli import main

    assert main(["play", str(script), "--exit-at-end", "--rocket"]) == 2


def test_tab_shows_time_bar_beat_and_active_clips(script):
    player, _ = headless(script, start=2.25)
    player.step(["tab"])
    assert player.overlay
    text = "\n".join(player.overlay_lines())
    assert "2.250s" in text and "bar 1:00.50" in text and "sky, bar" in text and "fps" in text
    player.step(["tab"])
    assert not player.overlay


def test_escape_and_window_close_quit(script):
    player, _ = headless(script)
    assert player.step(["f11", "x", "ctrl+q"])  # no display, unknown keys: ignored
    assert not player.step(["escape"])
    assert not player.step(["quit"])


def test_saving_the_script_reloads_it(script, write_script):
    player, lines = headless(script, start=2.5)
    player.step()
    assert (player.fb.pixels[20] == 200).all()
    write_script(with_bar(50))
    player.step()
    assert (player.fb.pixels[20] == 50).all() and lines[-1] == f"reloaded {script}"
    assert player.t == 2.5


def test_a_broken_save_keeps_the_last_good_version_and_shows_the_error(script, write_script):
    player, lines = headless(script, start=2.5)
    player.step()
    good = player.fb.pixels.copy()
    write_script(with_bar(text=SCRIPT.replace("effect: solid", "effect: sollid")))
    player.step()
    assert player.errors and any("demo.yaml:8:" in e and "solid" in e for e in player.errors)
    assert np.array_equal(player.fb.pixels, good)
    assert lines[-1].startswith("reload failed: ")
    player.step()  # not retried until the next save
    assert lines[-1].startswith("reload failed: ")
    write_script(with_bar(7))
    player.step()
    assert not player.errors and (player.fb.pixels[20] == 7).all()


def test_r_reloads_on_request(script):
    player, lines = headless(script)
    player.step(["r"])
    assert lines[-1] == f"reloaded {script}"


BOOM_PLUGIN = """
from demokit import Effect, Param, hookimpl

class Boom(Effect):
    name = "boom"
    params = {"after": Param(float, default=1.0)}

    def draw(self, frame):
        if frame.t >= frame.params["after"]:
            raise RuntimeError("boom at %.2f" % frame.t)
        frame.fb.pixels[:] = 9

@hookimpl
def register_effects(register):
    register(Boom)
"""


def test_an_effect_that_fails_to_draw_is_shown_not_fatal(tmp_path):
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "boom.py").write_text(BOOM_PLUGIN)
    script = tmp_path / "demo.yaml"
    script.write_text("screen: {size: 16x10}\nclips:\n  - {effect: boom, start: 0, end: 4, params: {after: 1.0}}\n")
    player, _ = headless(script, fps=2)
    assert player.step() and (player.fb.pixels == 9).all()
    player.clock.tick()
    player.clock.tick()
    assert player.step()
    assert len(player.errors) == 1
    assert "clip 'boom' (boom): effect draw failed at t=1.000s: RuntimeError: boom at 1.00" in player.errors[0]
    player.step([","])  # back before the failure: drawing works again, the error goes
    assert player.errors == [] and (player.fb.pixels == 9).all()


def test_with_a_display_the_frame_and_overlay_are_presented(script):
    from demokit.player.display import Display

    display = Display(64, 40, fullscreen=False, window_size=(128, 80))
    try:
        player, _ = headless(script, display=display, start=2.5)
        player.step(["tab"])
        shot = display.screenshot()
        big = np.repeat(np.repeat(player.fb.to_rgb(), 2, 0), 2, 1)
        assert np.array_equal(shot[-20:], big[-20:])  # below the overlay, the exact frame
        assert not np.array_equal(shot[:10], big[:10])  # the overlay
        player.step(["f11"])
        assert display.fullscreen
    finally:
        display.close()


def test_times_on_the_command_line_use_the_script_notation(script):
    demo = load_demo(script)
    assert demo_time("4:2", demo, "--start") == pytest.approx(9.0)
    assert demo_time("16b", demo, "--start") == pytest.approx(8.0)
    assert demo_time("2.5", demo, "--start") == 2.5
    with pytest.raises(UsageError, match="--start 4x"):
        demo_time("4x", demo, "--start")


def test_play_without_a_screen_names_demokit_render(script):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")}
    proc = subprocess.run(
        [sys.executable, "-m", "demokit", "play", str(script)], env=env, capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 1
    assert "demokit render" in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_play_of_a_broken_script_lists_its_errors(write_script):
    bad = write_script(with_bar(text=SCRIPT.replace("end: 4:0", "end: 4:9")), "bad.yaml")
    from demokit.cli import main

    assert main(["play", str(bad), "--window"]) == 1
