"""A real window: `demokit play` fullscreen under Xvfb + openbox, keys from xdotool.

The test starts its own X server (on a display number Xvfb picks itself) and window
manager, and stops both by PID. The player logs each key action with the exact time it
shows (``pause t=…``); the screenshot of the whole screen must equal the renderer's frame
at that time scaled by whole numbers and centred in black, pixel for pixel.
"""

import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from xserver import SCREEN, stop, wait_for

from demokit.framebuffer import Framebuffer
from demokit.player.display import fit
from demokit.player.loop import grid_step
from demokit.runner import Runner
from demokit.script import load_demo

TOOLS = ("Xvfb", "openbox", "xdotool", "import")
SCRIPT = """\
title: xvfb window test
screen: {size: 320x200}
tempo: {bpm: 120}
palette:
  - {range: [0, 255], gradient: ["#000000", "#ff0000", "#ffff00", "#0000ff"]}
clips:
  - {effect: plasma, name: sky, start: 0, end: 64:0, params: {speed: 1}}
  - {effect: solid, name: bar, start: 0, end: 64:0, layer: 1, params: {index: 200, top: 0.4, bottom: 0.5}}
"""

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        any(shutil.which(t) is None for t in TOOLS),
        reason=f"needs {', '.join(TOOLS)} (apt: xvfb openbox xdotool imagemagick; .ci/run installs them)",
    ),
]


class Player:
    """`demokit play` in a subprocess on the X display, its stdout lines in a queue."""

    def __init__(self, script: Path, display: str):
        self.env = dict(os.environ, DISPLAY=display, SDL_VIDEODRIVER="x11", SDL_AUDIODRIVER="dummy")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "demokit", "play", str(script)],
            env=self.env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.put(line.strip())

    def expect(self, prefix: str, timeout: float = 30.0) -> float:
        """Wait for the next log line starting with ``prefix``; its exact time ``t=``."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.1)
            except queue.Empty:
                assert self.proc.poll() is None, f"player exited: {self.proc.stderr.read()}"
                continue
            if line.startswith(prefix):
                return float(line.split("t=")[1].split()[0])
        raise AssertionError(f"no {prefix!r} line from the player")

    def key(self, name: str) -> None:
        subprocess.run(["xdotool", "key", "--clearmodifiers", name], env=self.env, check=True)

    def screenshot(self) -> np.ndarray:
        raw = subprocess.run(
            ["import", "-window", "root", "-depth", "8", "rgb:-"], env=self.env, capture_output=True, check=True
        ).stdout
        return np.frombuffer(raw, np.uint8).reshape(SCREEN[1], SCREEN[0], 3)


def expected_screen(script: Path, t: float) -> np.ndarray:
    demo = load_demo(script)
    fb = Framebuffer(demo.width, demo.height)
    Runner(demo).render(t, fb)
    lay = fit(demo.width, demo.height, demo.pixel_aspect, *SCREEN)
    screen = np.zeros((SCREEN[1], SCREEN[0], 3), np.uint8)
    screen[lay.y : lay.y + lay.height, lay.x : lay.x + lay.width] = np.repeat(
        np.repeat(fb.to_rgb(), lay.sy, 0), lay.sx, 1
    )
    return screen


def wait_for_screen(player: Player, expected: np.ndarray) -> None:
    """The screen settles on ``expected`` (the next present after a key); report the difference."""
    last = {}

    def matches():
        last["shot"] = player.screenshot()
        return np.array_equal(last["shot"], expected)

    try:
        wait_for(matches, "the screen to show the frame", timeout=10)
    except AssertionError:
        wrong = int((last["shot"] != expected).any(axis=2).sum())
        raise AssertionError(
            f"{wrong} of {expected.shape[0] * expected.shape[1]} screen pixels differ from the scaled framebuffer"
        ) from None


def test_fullscreen_play_shows_the_frame_crisply_and_keys_pause_and_seek(x_display, tmp_path):
    script = tmp_path / "demo.yaml"
    script.write_text(SCRIPT)
    tempo = load_demo(script).tempo
    player = Player(script, x_display)
    try:
        player.expect("start")
        search = ["xdotool", "search", "--onlyvisible", "--pid", str(player.proc.pid)]
        wid = wait_for(
            lambda: subprocess.run(search, env=player.env, capture_output=True, text=True).stdout.split(), "the window"
        )
        subprocess.run(["xdotool", "windowactivate", "--sync", wid[0]], env=player.env, capture_output=True)

        player.key("space")
        paused = player.expect("pause")
        wait_for_screen(player, expected_screen(script, paused))
        time.sleep(0.3)
        assert np.array_equal(player.screenshot(), expected_screen(script, paused))  # still paused

        player.key("Right")
        beat = player.expect("seek")
        assert beat == grid_step(paused, tempo, +1)
        wait_for_screen(player, expected_screen(script, beat))

        player.key("shift+Right")
        bar = player.expect("seek")
        assert bar == grid_step(beat, tempo, +1, bar=True)
        wait_for_screen(player, expected_screen(script, bar))

        player.key("Escape")
        assert player.proc.wait(timeout=20) == 0
    finally:
        stop(player.proc)


SLOW_PLUGIN = """
import time
from pathlib import Path

from numba import njit

from demokit import Effect, hookimpl


class Slow(Effect):
    \"\"\"Compiles a kernel of its own while preparing, then waits for the test's go-ahead.\"\"\"

    name = "slow"

    def prepare(self, frame):
        @njit(cache=False)
        def fresh(x):
            return x + 1

        fresh(1)
        go = Path(__file__).parent.parent / "go"
        deadline = time.monotonic() + 60
        while not go.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        self.draw(frame)

    def draw(self, frame):
        frame.fb.pixels[:] = 3


@hookimpl
def register_effects(register):
    register(Slow)
"""


def test_the_first_run_shows_a_progress_bar_in_the_window_before_the_demo_starts(x_display, tmp_path):
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "slow.py").write_text(SLOW_PLUGIN)
    script = tmp_path / "demo.yaml"
    script.write_text(SCRIPT.replace("effect: plasma", "effect: slow").replace(", params: {speed: 1}", ""))
    player = Player(script, x_display)
    try:
        frame = np.array([90, 90, 110], np.uint8)  # the bar's frame: still empty while its one clip prepares

        def shows_bar() -> bool:
            return (player.screenshot()[SCREEN[1] // 2] == frame).all(axis=1).sum() > SCREEN[0] // 2

        wait_for(shows_bar, "the progress bar in the window")
        assert player.lines.empty(), "the demo started before its kernels were ready"
        (tmp_path / "go").touch()
        player.expect("start")
        player.key("Escape")
        assert player.proc.wait(timeout=20) == 0
        assert "first run only: compiling kernels" in player.proc.stderr.read()
    finally:
        stop(player.proc)
