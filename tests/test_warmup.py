"""Kernel preparation: every kernel a script needs before its clock starts, shown only when numba compiles."""

import io
import os
import subprocess
import sys

import numpy as np
import pytest
from numba import njit

from demokit import jit, warmup
from demokit.framebuffer import Framebuffer
from demokit.runner import Runner
from demokit.script import load_demo
from demokit.scriptargs import bundled


def fresh_kernel():
    """A kernel numba has never seen (no cache), so its first call really compiles."""

    @njit(cache=False)
    def twice(x):
        return x * 2

    return twice


def test_progress_shows_only_when_something_compiles():
    kernel, shown = fresh_kernel(), []
    steps = [warmup.Step("a", lambda: None), warmup.Step("b", lambda: kernel(2)), warmup.Step("c", lambda: None)]
    first = warmup.prepare(steps, lambda done, total, what: shown.append((done, total, what)))
    assert first.compiled == 1
    assert shown[0] == (1, 3, "b: twice") and shown[-1] == (3, 3, "c")
    shown.clear()
    again = warmup.prepare(steps, lambda done, total, what: shown.append((done, total, what)))
    assert again.compiled == 0 and shown == []


def test_terminal_progress_on_a_pipe_is_two_plain_lines():
    out = io.StringIO()
    bar = warmup.TerminalProgress(out, "demokit render")
    for done in range(4):
        bar(done, 3, "plasma 'sky'")
    bar.finish(warmup.Prepared(compiled=5, seconds=2.25))
    assert out.getvalue().splitlines() == [
        "demokit render: first run only: compiling kernels for 3 clips (cached for the next run)",
        "demokit render: compiled 5 kernels in 2.2 s",
    ]


def test_terminal_progress_on_a_terminal_redraws_one_bar():
    out = io.StringIO()
    out.isatty = lambda: True  # type: ignore[method-assign]  # pretend to be a terminal
    bar = warmup.TerminalProgress(out, "demokit play", width=10)
    bar(1, 2, "tunnel 't'")
    bar(2, 2, "tunnel 't'")
    bar.finish(warmup.Prepared(compiled=1, seconds=1.0))
    text = out.getvalue()
    assert "\rdemokit play: first run only: compiling kernels  50% |#####     | 1/2 tunnel 't'" in text
    assert "100% |##########| 2/2" in text and text.endswith("\ndemokit play: compiled 1 kernels in 1.0 s\n")


def test_nothing_is_written_when_nothing_compiles():
    out = io.StringIO()
    warmup.on_terminal([warmup.Step("a", lambda: None)], out, "demokit render")
    assert out.getvalue() == ""


def test_the_window_bar_fills_with_progress():
    empty, palette = warmup.progress_picture(320, 200, 0, 4)
    half, _ = warmup.progress_picture(320, 200, 2, 4)
    full, _ = warmup.progress_picture(320, 200, 4, 4)
    assert (empty == 2).sum() == 0 < (half == 2).sum() < (full == 2).sum()
    assert abs((half == 2).sum() * 2 - (full == 2).sum()) <= 2 * full.shape[0]
    assert tuple(palette[2]) != tuple(palette[0])


@pytest.mark.parametrize("name", ["default"])
def test_after_preparing_no_frame_of_a_bundled_demo_compiles_or_loads_a_kernel(name):
    demo = load_demo(bundled()[name])
    runner = Runner(demo)
    warmup.prepare(runner.prepare_steps(), lambda *a: None)
    fb = Framebuffer(demo.width, demo.height)
    with jit.watch_compiles_or_loads() as watch:
        for t in np.arange(0.0, demo.duration, 0.25):
            runner.render(float(t), fb)
    assert watch.count == 0


SCRIPT = """\
screen: {size: 32x20}
clips:
  - {effect: plasma, start: 0, end: 1}
"""


def test_render_with_an_empty_cache_says_first_run_only_and_a_cached_one_says_nothing(tmp_path):
    (tmp_path / "demo.yaml").write_text(SCRIPT)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))

    def render(out):
        cmd = [sys.executable, "-m", "demokit", "render", "demo.yaml", "-o", out, "--fps", "4"]
        return subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)

    cold, warm = render("a"), render("b")
    assert cold.returncode == 0 and warm.returncode == 0, cold.stderr + warm.stderr
    assert "demokit render: first run only: compiling kernels for 1 clip (cached for the next run)" in cold.stderr
    assert "demokit render: compiled " in cold.stderr
    assert "first run only" not in warm.stderr and "compiled" not in warm.stderr
