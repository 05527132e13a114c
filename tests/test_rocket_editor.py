"""End to end with the REAL GNU Rocket editor under Xvfb: connect, seek, edit, save, render.

The editor is built from ``../shared/vendor/rocket`` by its ``build-editor.sh`` (or found
through ``DEMOKIT_ROCKET_EDITOR``); the test starts Xvfb + openbox on a display Xvfb picks,
the editor with a ``.rocket``, and ``demokit play --rocket`` with ``DEMOKIT_FRAME_LOG`` so it
reports each presented frame (time shown and framebuffer hash). xdotool moves the editor's
cursor and types a key; the frames shown must equal ``demokit render`` of the same time,
before and after saving and quitting both. Latencies from the key press to the first
changed frame are printed (never asserted: the machine is shared).
"""

import os
import shutil
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest
from xserver import stop, wait_for

from demokit import pngio
from demokit.sync.framelog import frame_hash
from demokit.tempo import TempoMap

pytestmark = pytest.mark.slow

HERE = Path(__file__).resolve().parents[1]
BUILD = HERE.parent / "shared" / "vendor" / "rocket" / "build-editor.sh"
TOOLS = ("Xvfb", "openbox", "xdotool")
SCRIPT = """\
title: rocket editor test
screen: {size: 160x100}
tempo: {bpm: 120, rows_per_beat: 4}
sync: demo.rocket
palette:
  - {range: [0, 255], gradient: ["#000000", "#ff0000", "#ffff00", "#0000ff"]}
clips:
  - {effect: plasma, name: sky, start: 0, end: 16:0, params: {speed: 1}}
  - {effect: solid, name: bar, start: 0, end: 16:0, layer: 1, params: {index: 200, top: 0.4, bottom: 0.6}}
"""
ROCKET = """\
<?xml version="1.0" encoding="utf-8"?>
<sync rows="256">
\t<tracks>
\t\t<track name="sky:shift">
\t\t\t<key row="0" value="0" interpolation="1"/>
\t\t\t<key row="64" value="1" interpolation="0"/>
\t\t</track>
\t\t<track name="bar:bottom">
\t\t\t<key row="0" value="0.5" interpolation="2"/>
\t\t\t<key row="32" value="0.9" interpolation="0"/>
\t\t</track>
\t</tracks>
</sync>
"""
TEMPO = TempoMap(120, 4)


def editor_binary() -> str:
    """The editor: $DEMOKIT_ROCKET_EDITOR, or built (once, reused) by build-editor.sh."""
    given = os.environ.get("DEMOKIT_ROCKET_EDITOR")
    if given:
        assert os.access(given, os.X_OK), f"DEMOKIT_ROCKET_EDITOR={given} is not an executable"
        return given
    if not BUILD.is_file():
        pytest.skip(f"GNU Rocket's editor sources are not at {BUILD.parent}")
    if shutil.which("qmake") is None and shutil.which("apt-get") is None:
        pytest.skip("Qt 5 (qmake) is not installed and apt-get is not available to install it")
    done = subprocess.run(["bash", str(BUILD)], capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, f"build-editor.sh failed: {done.stderr[-2000:]}"
    return done.stdout.strip().splitlines()[-1]


def frames(log: Path):
    """(monotonic, t, hash) per presented frame so far."""
    if not log.exists():
        return []
    out = []
    for line in log.read_text().splitlines():
        parts = line.split()
        if len(parts) == 3:
            out.append((float(parts[0]), float(parts[1]), parts[2]))
    return out


def rendered(folder: Path, t: float, env) -> str:
    """The hash of ``demokit render``'s frame at ``t`` (one PNG)."""
    out = folder / f"render-{t!r}"
    subprocess.run(
        [sys.executable, "-m", "demokit", "render", str(folder / "demo.yaml"), "-o", str(out)]
        + ["--start", repr(t), "--end", repr(t + 0.001), "--force"],  # the same time is rendered again after the save
        check=True,
        env=env,
        capture_output=True,
    )
    pixels, palette = pngio.read_indexed(out / "frame_000000.png")
    return frame_hash(pixels, palette)


@pytest.fixture
def desktop(request):
    """The environment for programs on a fresh Xvfb + openbox (stopped by PID afterwards)."""
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing:
        pytest.skip(f"needs {', '.join(missing)} (apt: xvfb openbox xdotool; .ci/run installs them)")
    env = dict(os.environ, DISPLAY=request.getfixturevalue("x_display"))
    env.pop("SDL_VIDEODRIVER", None)  # conftest's dummy driver: this player needs the real window
    return env


def xdo(env, *args):
    return subprocess.run(["xdotool", *args], env=env, capture_output=True, text=True).stdout.strip()


def port_free(port=1338):
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) != 0


def test_the_real_editor_drives_the_player(desktop, tmp_path, request):
    editor_path = editor_binary()
    if not port_free():
        pytest.skip("TCP port 1338 is taken (another Rocket editor is running); the editor cannot listen")
    env = desktop
    (tmp_path / "demo.yaml").write_text(SCRIPT)
    (tmp_path / "demo.rocket").write_text(ROCKET)
    editor = subprocess.Popen([editor_path, "demo.rocket"], cwd=tmp_path, env=env, stderr=subprocess.DEVNULL)
    request.addfinalizer(lambda: stop(editor))
    window = wait_for(lambda: xdo(env, "search", "--name", "^demo.rocket$").split()[:1], "the editor's window")[0]
    wait_for(lambda: not port_free(), "the editor to listen on 1338")
    xdo(env, "windowsize", window, "560", "680")
    log, out = tmp_path / "frames.log", tmp_path / "play.log"
    play_env = dict(env, DEMOKIT_FRAME_LOG=str(log))
    with open(out, "w") as stdout:
        player = subprocess.Popen(
            [sys.executable, "-m", "demokit", "play", "demo.yaml", "--window", "--scale", "2", "--rocket"],
            cwd=tmp_path,
            env=play_env,
            stdout=stdout,
            stderr=subprocess.STDOUT,
        )
    request.addfinalizer(lambda: stop(player))
    wait_for(lambda: "rocket: connected" in out.read_text(), "the player to connect", timeout=120)
    # On connect the editor pauses the demo at its cursor (row 0).
    wait_for(lambda: frames(log) and frames(log)[-1][1] == 0.0, "the player at row 0")

    xdo(env, "windowactivate", "--sync", window)
    xdo(env, "mousemove", "--window", window, "94", "38", "click", "1")  # the "sky" tab
    for _ in range(8):
        xdo(env, "key", "Down")
    t8 = TEMPO.seconds_at_row(8)
    wait_for(lambda: frames(log)[-1][1] == t8, "the player to follow the cursor to row 8")
    shown = frames(log)[-1][2]
    assert shown == rendered(tmp_path, t8, env), "the frame at row 8 differs from demokit render's"

    # Type keys into sky:shift at row 8; each Return sends SET_KEY and changes the next frame.
    latencies = []
    for value in ("0.5", "0.25", "0.75", "0.125", "0.625"):
        xdo(env, "type", value)
        before = frames(log)[-1][2]
        pressed = time.monotonic()
        xdo(env, "key", "Return")
        changed = wait_for(
            lambda p=pressed, b=before: next((f for f in frames(log) if f[0] > p and f[2] != b), None),
            "the edited frame",
        )
        latencies.append((changed[0] - pressed) * 1000)
    print(
        f"\nkey press -> changed frame: {', '.join(f'{ms:.1f}' for ms in latencies)} ms; "
        f"median {statistics.median(latencies):.1f} ms"
    )
    shown_at = [f[0] for f in frames(log)[-100:]]
    period = statistics.median(b - a for a, b in zip(shown_at, shown_at[1:], strict=False)) * 1000
    print(f"median frame period meanwhile: {period:.1f} ms")
    edited = frames(log)[-1][2]

    xdo(env, "key", "ctrl+e")  # Remote Export: SAVE_TRACKS
    wait_for(lambda: "rocket: saved" in out.read_text(), "the player to save")
    shown_window = xdo(env, "search", "--pid", str(player.pid)).split()[0]
    xdo(env, "windowactivate", "--sync", shown_window)
    xdo(env, "key", "Escape")  # quit the player as a user does
    assert player.wait(timeout=30) == 0
    stop(editor)
    assert 'row="8" value="0.625"' in (tmp_path / "demo.rocket").read_text()
    assert "sky:shift" not in (tmp_path / "demo.yaml").read_text()  # the YAML is never rewritten
    assert (tmp_path / "demo.yaml").read_text() == SCRIPT
    assert rendered(tmp_path, t8, env) == edited, "after saving, render differs from what the session showed"
