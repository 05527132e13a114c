"""Markers: --start/--end take their names, PgUp/PgDn jump between them, Tab shows the current one."""

import subprocess
import sys

import pytest

from demokit.errors import UsageError
from demokit.player import Player
from demokit.player.clock import FixedClock
from demokit.script import load_demo
from demokit.scriptargs import demo_time

SCRIPT = """\
title: markers
screen: {size: 32x20}
tempo: {bpm: 120}
clips:
  - {effect: solid, name: floor, start: 0, end: 8:0, params: {index: 3}}
markers:
  intro: 0
  drop: 2:0
  outro: 6:0
"""


@pytest.fixture
def demo(write_script):
    return load_demo(write_script(SCRIPT))


def test_a_marker_name_is_a_time(demo):
    assert demo_time("drop", demo, "--start") == pytest.approx(4.0)
    assert demo_time("outro", demo, "--end") == pytest.approx(12.0)
    assert demo_time("1:0", demo, "--start") == pytest.approx(2.0)


def test_an_unknown_marker_suggests_the_nearest_name(demo):
    with pytest.raises(UsageError) as info:
        demo_time("dorp", demo, "--start")
    message = str(info.value)
    assert "--start 'dorp'" in message and "did you mean 'drop'?" in message
    assert "markers: intro, drop, outro" in message and "\n" not in message


def test_a_malformed_number_still_explains_the_time_notation(demo):
    with pytest.raises(UsageError, match=r"--start 4x: time '4x': expected seconds"):
        demo_time("4x", demo, "--start")


def player_at(demo, t):
    lines: list[str] = []
    player = Player(
        demo, start=t, clock_for=lambda d, start: FixedClock(30.0, start), watch_interval=1e9, log=lines.append
    )
    player.step()
    return player, lines


def test_page_down_and_page_up_jump_between_markers(demo):
    player, lines = player_at(demo, 1.0)
    player.step(["page down"])
    assert player.t == pytest.approx(4.0) and lines[-1].startswith("marker drop t=4.0")
    player.step(["page down"])
    assert player.t == pytest.approx(12.0)
    player.step(["page down"])
    assert player.t == pytest.approx(12.0) and lines[-1].startswith("marker: none after")
    player.step(["page up"])
    assert player.t == pytest.approx(4.0)
    player.clock.tick()
    player.step(["page up"])  # just after a marker, PgUp goes on to the one before it
    assert player.t == pytest.approx(0.0)


def test_the_overlay_names_the_current_marker(demo):
    player, _ = player_at(demo, 5.0)
    assert "marker: drop (4.00s)" in player.overlay_lines()
    player, _ = player_at(demo, 12.5)
    assert "marker: outro (12.00s)" in player.overlay_lines()


def run(*args):
    return subprocess.run([sys.executable, "-m", "demokit", *args], capture_output=True, text=True, timeout=120)


def test_render_takes_marker_names_for_start_and_end(demo, tmp_path):
    out = tmp_path / "frames"
    done = run("render", str(demo.path), "-o", str(out), "--fps", "2", "--start", "drop", "--end", "outro")
    assert done.returncode == 0, done.stderr
    assert len(list(out.glob("*.png"))) == 16  # 4 s .. 12 s at 2 fps


def test_play_with_an_unknown_marker_is_one_line_and_exit_2(demo):
    done = run("play", str(demo.path), "--window", "--start", "outr")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "did you mean 'outro'?" in done.stderr
