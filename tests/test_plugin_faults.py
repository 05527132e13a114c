"""A plugin's fault (an exception or sys.exit()) is its error, named with the clip, in check, play and render."""

import subprocess
import sys

import numpy as np
import pytest

from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.player import Player
from demokit.player.clock import FixedClock
from demokit.runner import Runner
from demokit.script import load_demo

PLUGIN = """
import sys
from demokit import Effect, Param, hookimpl

IMPORT

class Flaky(Effect):
    name = "flaky"
    params = {"index": Param(int, default=9), "after": Param(float, default=1e9), "until": Param(float, default=1e9)}

    def draw(self, frame):
        if frame.params["after"] <= frame.t < frame.params["until"]:
            FAULT
        frame.fb.pixels[:] = frame.params["index"]

@hookimpl
def register_effects(register):
    register(Flaky)
"""


def write_demo(folder, params="{}", fault="raise RuntimeError('flaky at %.2f' % frame.t)", at_import="", end=4):
    (folder / "plugins").mkdir(exist_ok=True)
    (folder / "plugins" / "flaky.py").write_text(PLUGIN.replace("FAULT", fault).replace("IMPORT", at_import))
    script = folder / "demo.yaml"
    script.write_text(
        f"screen: {{size: 16x10}}\nclips:\n  - {{effect: flaky, name: f, start: 0, end: {end}, params: {params}}}\n"
    )
    return script


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "demokit", *args], capture_output=True, text=True, timeout=120, cwd=cwd
    )


@pytest.mark.parametrize("fault", ["raise RuntimeError('flaky at %.2f' % frame.t)", "sys.exit(3)"])
def test_a_draw_fault_names_the_clip_effect_and_time(tmp_path, fault):
    runner = Runner(load_demo(write_demo(tmp_path, "{after: 0.5}", fault)))
    fb = Framebuffer(16, 10)
    runner.render(0.25, fb)
    with pytest.raises(InputError, match=r"clip 'f' \(flaky\): effect draw failed at t=0\.750s: ") as info:
        runner.render(0.75, fb)
    assert ("SystemExit: 3" if "exit" in fault else "RuntimeError: flaky at 0.75") in str(info.value)
    assert str(info.value).startswith(f"{tmp_path / 'demo.yaml'}:3:5: ")


@pytest.mark.parametrize("fault", ["raise RuntimeError('flaky at %.2f' % frame.t)", "sys.exit(0)"])
def test_render_reports_a_draw_fault_in_one_line_and_exits_1(tmp_path, fault):
    script = write_demo(tmp_path, "{after: 2.0}", fault)
    done = cli("render", str(script), "-o", str(tmp_path / "frames"), "--fps", "4")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "Traceback" not in done.stderr and done.stderr.count("\n") == 1
    assert "clip 'f' (flaky): effect draw failed at t=2.000s" in done.stderr


def test_render_prepares_only_the_clips_it_shows(tmp_path):
    script = write_demo(tmp_path, "{after: 2.0}")
    done = cli("render", str(script), "-o", str(tmp_path / "frames"), "--fps", "4", "--end", "1.5")
    assert done.returncode == 0, done.stderr
    assert len(list((tmp_path / "frames").glob("*.png"))) == 6


def test_a_plugin_calling_sys_exit_at_import_is_a_plugin_error_in_check(tmp_path):
    script = write_demo(tmp_path, at_import="sys.exit(3)")
    done = cli("check", str(script))
    assert done.returncode == 1, done.stdout + done.stderr
    assert "plugin 'plugins/flaky.py'" in done.stderr and "SystemExit: 3" in done.stderr
    assert "Traceback" not in done.stderr


def headless(script):
    lines: list[str] = []
    player = Player(
        load_demo(script),
        clock_for=lambda demo, t: FixedClock(4.0, t),
        frame_step=0.25,
        watch_interval=0,
        log=lines.append,
    )
    return player, lines


def test_sys_exit_in_a_reloaded_draw_keeps_the_player_running(tmp_path, write_script):
    script = write_demo(tmp_path)
    player, lines = headless(script)
    assert player.step()
    write_script(script.read_text().replace("params: {}", "params: {index: 5, after: 0}"))
    (tmp_path / "plugins" / "flaky.py").write_text(PLUGIN.replace("FAULT", "sys.exit(0)").replace("IMPORT", ""))
    assert player.step()
    assert (player.fb.pixels == 9).all() and "SystemExit: 0" in player.errors[0]
    assert lines[-1].startswith("reload failed: ")


def test_a_reload_whose_draw_fails_later_does_not_replace_the_last_good_version(tmp_path, write_script):
    script = write_demo(tmp_path)
    player, lines = headless(script)
    player.step()
    write_script(script.read_text().replace("params: {}", "params: {index: 5, after: 0.5}"))
    player.step()  # at t=0.25 the new version draws, but its clip fails later: rejected
    assert "effect draw failed at t=" in player.errors[0] and (player.fb.pixels == 9).all()
    assert player.demo.clips[0].values(0)["index"] == 9


def test_a_failure_the_reload_check_missed_brings_the_last_good_version_back(tmp_path, write_script):
    script = write_demo(tmp_path)
    player, lines = headless(script)
    player.step()
    # fails only in [1.2, 1.3): none of the checked times (now, start, middle, end) is in it
    write_script(script.read_text().replace("params: {}", "params: {index: 5, after: 1.2, until: 1.3}"))
    player.step()
    assert lines[-1] == f"reloaded {script}" and (player.fb.pixels == 5).all()
    player.clock.seek(1.25)
    assert player.step()
    assert "effect draw failed at t=1.250s" in player.errors[0]
    assert (player.fb.pixels == 9).all() and any(line.startswith("reload failed: ") for line in lines[-3:])
    assert any(line.startswith("back to the last good version") for line in lines)
    player.clock.seek(2.0)
    player.step()  # the old version keeps playing, its error box stays until the next save
    assert (player.fb.pixels == 9).all() and player.errors
    write_script(script.read_text().replace("index: 5, after: 1.2, until: 1.3", "index: 6"))
    player.step()
    assert not player.errors and np.all(player.fb.pixels == 6)
