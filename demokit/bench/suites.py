"""Benchmarks beyond the rasterizer: timeline, presenting, video, and the default demo.

Each returns a dict of plain numbers (milliseconds unless the key says otherwise) so
``demokit bench --suite …`` can print them as a table or JSON. They measure; they never
judge: the targets live in the docs and the issue notes, not in code.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

SUITES = ("raster", "timeline", "present", "video", "demo", "player")


def timeline() -> dict[str, float]:
    """Evaluating 200 clips with 5000 keys per frame (see :func:`demokit.bench.parts.bench_timeline`)."""
    from demokit.bench.parts import bench_timeline

    return bench_timeline()


def _video_driver() -> dict[str, float]:
    """Without a screen, time the same work on SDL's dummy driver; say which it was."""
    env = os.environ
    headless = not (env.get("DISPLAY") or env.get("WAYLAND_DISPLAY") or env.get("SDL_VIDEODRIVER"))
    if headless:
        env["SDL_VIDEODRIVER"] = "dummy"
    return {"headless": float(headless or env.get("SDL_VIDEODRIVER") in ("dummy", "offscreen"))}


def present() -> dict[str, float]:
    """Presenting a 320×200 frame on a 1920×1080 window (numba path and pygame's path)."""
    driver = _video_driver()
    from demokit.bench.parts import bench_present

    return {**bench_present(), **driver}


def video() -> dict[str, float]:
    """What mp4 output adds per 320×200 frame (pipe and encode, wall time)."""
    from demokit.bench.parts import bench_video

    return bench_video()


def _default_demo():
    from demokit.script import load_demo
    from demokit.scriptargs import script_path

    return load_demo(script_path(None))


def _percentiles(ms: list[float]) -> dict[str, float]:
    a = np.asarray(ms)
    return {
        "ms_median": float(np.median(a)),
        "ms_p99": float(np.percentile(a, 99)),
        "ms_max": float(a.max()),
    }


def demo(fps: float = 60.0) -> dict[str, float]:
    """The default demo at its own size: every frame drawn once, as ``demokit render`` does.

    ``effect_fps`` is frames drawn per second of drawing (warm: a first pass compiles or
    loads every kernel); ``mp4_10s_seconds`` is the wall time to render its first 10 s at
    60 fps to mp4 with the music, the whole command's work but process start.
    """
    from demokit import export
    from demokit.framebuffer import Framebuffer
    from demokit.player.clock import FixedClock
    from demokit.runner import Runner

    d = _default_demo()
    runner = Runner(d)
    fb = Framebuffer(d.width, d.height)
    n = export.frame_count(0.0, d.duration, fps)
    for t in np.linspace(0.0, d.duration, 64, endpoint=False):
        runner.render(float(t), fb)
    clock, ms = FixedClock(fps), []
    for _ in range(n):
        t0 = time.perf_counter()
        runner.render(clock.time(), fb)
        ms.append((time.perf_counter() - t0) * 1000.0)
        clock.tick()
    out = {"frames": float(n), "effect_fps": 1000.0 * n / sum(ms), **_percentiles(ms)}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        export.render(d, Path(tmp) / "ten.mp4", fps=60.0, end=10.0, progress=None)
        out["mp4_10s_seconds"] = time.perf_counter() - t0
    return out


def player(
    window: tuple[int, int] = (640, 480), fps: float = 60.0, size: tuple[int, int] | None = None
) -> dict[str, float]:
    """One player iteration (files, keys, clock, draw, present) per frame of the default
    demo in a ``window``-sized window; ``holds_fps`` is 1 when the 99th percentile fits
    in one frame period. ``size`` draws the frames at that size (``play --size``; the
    window is then that size too), and adds each part's (marker to marker) median and
    99th percentile, wall and CPU time (all threads of the process: on a machine busy with
    other work, what the frames cost rather than how long they waited). Uses whatever SDL
    video driver is set (dummy: headless)."""
    driver = _video_driver()
    from demokit.player import Player
    from demokit.player.clock import FixedClock
    from demokit.player.display import Display
    from demokit.script import at_size

    d = at_size(_default_demo(), size)
    window = size or window
    display = Display(d.width, d.height, d.pixel_aspect, fullscreen=False, window_size=window, title="demokit bench")
    try:
        p = Player(d, display=display, clock_for=lambda demo, t: FixedClock(fps, t), log=lambda line: None)
        for t in np.linspace(0.0, d.duration, 64, endpoint=False):
            p.clock.seek(float(t))
            p.step()
        p.clock.seek(0.0)
        ms, cpu, times = [], [], []
        while p.t < d.duration - 1.0 / fps:
            times.append(p.t)
            t0, c0 = time.perf_counter(), time.process_time()
            p.step()
            ms.append((time.perf_counter() - t0) * 1000.0)
            cpu.append((time.process_time() - c0) * 1000.0)
            clock = p.clock
            assert isinstance(clock, FixedClock)  # the clock_for above makes every clock
            clock.tick()
        p.close()
    finally:
        display.close()
    out = {"frames": float(len(ms)), "window_w": float(window[0]), "window_h": float(window[1]), **_percentiles(ms)}
    out["holds_fps"] = float(out["ms_p99"] <= 1000.0 / fps)
    out["fps"] = fps
    out["cpu_ms_median"] = float(np.median(cpu))
    if size is not None:
        out.update(_parts(d, np.asarray(times), np.asarray(ms), "ms"))
        out.update(_parts(d, np.asarray(times), np.asarray(cpu), "cpu_ms"))
    return {**out, **driver}


def _parts(demo, times: np.ndarray, ms: np.ndarray, unit: str) -> dict[str, float]:
    """Median and 99th percentile frame time of each part of the demo (from one marker to the next)."""
    marks = sorted(demo.markers, key=lambda m: m[1]) + [("end", demo.duration)]
    out = {}
    for (name, start), (_, end) in zip(marks[:-1], marks[1:], strict=True):
        part = ms[(times >= start) & (times < end)]
        if len(part):
            out[f"{name}_{unit}_median"] = float(np.median(part))
            out[f"{name}_{unit}_p99"] = float(np.percentile(part, 99))
    return out


def run(suite: str, size: tuple[int, int] | None = None) -> dict[str, float]:
    """Run one suite by name (not ``raster``, which has its own table); ``size`` is the player's."""
    if suite == "player":
        return player(size=size)
    return {"timeline": timeline, "present": present, "video": video, "demo": demo}[suite]()


def median_of(runs: list[dict[str, float]]) -> dict[str, float]:
    """Key-wise median of several runs of one suite (noisy machines)."""
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}
