"""What the non-raster suites time: presenting a frame, video output, the timeline.

Kept out of the modules they measure (display, export, timeline), so those hold only what
a demo runs.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from demokit.effect import Param
from demokit.export import FrameWriter, VideoFile
from demokit.tempo import TempoMap
from demokit.timeline import Clip, Timeline
from demokit.tracks import Key, Track


def synthetic(
    clips: int = 200, keys: int = 5000, tempo: TempoMap | None = None, seed: int = 0
) -> tuple[Timeline, TempoMap, float]:
    """A timeline for benchmarks: ``clips`` overlapping clips sharing ``keys`` keys over
    two tracks each, modes mixed. Returns (timeline, tempo, duration in seconds)."""
    rng = np.random.default_rng(seed)
    tempo = tempo or TempoMap(125.0, 8, 4, 0.0, [(256.0, 140.0)])
    modes = ("step", "linear", "smooth", "ramp", "cubic")
    tracks = 2 * clips
    built = []
    for i in range(clips):
        start_beat = i * 2.0
        length = 16.0
        params: dict[str, Callable] = {}
        for n, name in enumerate(("a", "b")):
            per_track = max(keys // tracks + (2 * i + n < keys % tracks), 1)
            times = (np.arange(per_track) + rng.uniform(0.1, 0.9, per_track)) * (length / per_track)
            values = rng.normal(size=per_track)
            ks = [
                Key(float(tt), float(v), modes[(i + j) % 5])
                for j, (tt, v) in enumerate(zip(times, values, strict=True))
            ]
            params[name] = Track(ks, "loop" if i % 2 else "clamp")
        specs = {"a": Param(float), "b": Param(float, min=-1.0, max=1.0)}
        start = tempo.seconds(start_beat)
        built.append(
            Clip(
                f"c{i}", "bench", start, tempo.seconds(start_beat + length), i % 4, (0, 255), params, specs, start_beat
            )
        )
    duration = max(c.end for c in built)
    return Timeline(built), tempo, duration


def _ms_per_call(fn: Callable[[float], Any], times: list[float], repeats: int) -> list[float]:
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for t in times:
            fn(t)
        runs.append((time.perf_counter() - t0) / len(times) * 1e3)
    return runs


def bench_timeline(clips: int = 200, keys: int = 5000, frames: int = 5000, repeats: int = 5) -> dict[str, float]:
    """Time evaluating the synthetic timeline per frame: the active clips and their parameters.

    Reports the median and best of ``repeats`` runs over ``frames`` evenly spread times
    (ms per frame), the mean number of active clips, and a worst case: every clip's
    parameters evaluated every frame, as if all were active at once.
    """
    timeline, tempo, duration = synthetic(clips, keys)
    times = [duration * f / frames for f in range(frames)]

    def every_clip(t: float) -> None:
        beat = tempo.beats(t)
        for c in timeline.clips:
            c.values(beat)

    runs = _ms_per_call(lambda t: timeline.evaluate(t, tempo.beats(t)), times, repeats)
    worst = _ms_per_call(every_clip, times[:: max(frames // 500, 1)], repeats)
    return {
        "clips": clips,
        "keys": sum(len(tr.keys) for c in timeline.clips for tr in c.params.values()),
        "mean_active_clips": sum(len(timeline.active(t)) for t in times) / frames,
        "ms_per_frame": statistics.median(runs),
        "ms_per_frame_best": min(runs),
        "ms_per_frame_all_clips": statistics.median(worst),
        "ms_per_frame_all_clips_best": min(worst),
    }


def bench_video(width: int = 320, height: int = 200, frames: int = 300, suffix: str = ".mp4") -> dict[str, float]:
    """Milliseconds per frame that video output adds to drawing the frames.

    Each frame is drawn like a plasma (four sines over the screen, numpy), once without
    output and once into a video (pipe + encode, until the file is closed). Returns
    ``{"draw_ms", "with_video_ms", "added_ms"}`` per frame, wall time.
    """
    y, x = np.mgrid[0:height, 0:width] / 9.0
    palette = np.stack([np.arange(256), np.arange(256)[::-1], (np.arange(256) * 3) % 256], axis=1).astype(np.uint8)

    def draw(k: int) -> np.ndarray:
        p = k / 20.0
        v = np.sin(x + p) + np.sin(y - p) + np.sin((x + y) * 0.5 + p) + np.sin(np.hypot(x - 17, y - 11) - p)
        return ((v + 4.0) * 31.9).astype(np.uint8)

    def timed(writer: FrameWriter | None) -> float:
        t0 = time.perf_counter()
        for k in range(frames):
            pixels = draw(k)
            if writer is not None:
                writer.write(pixels, palette)
        if writer is not None:
            writer.close()
        return (time.perf_counter() - t0) / frames * 1000.0

    with tempfile.TemporaryDirectory() as tmp:
        draw_ms = timed(None)
        video_ms = timed(VideoFile(Path(tmp) / f"bench{suffix}", width, height, 60.0))
    return {"draw_ms": draw_ms, "with_video_ms": video_ms, "added_ms": video_ms - draw_ms}


def bench_present(
    width: int = 320, height: int = 200, screen: tuple[int, int] = (1920, 1080), frames: int = 200
) -> dict[str, float]:
    """Median milliseconds to present one frame on a ``screen``-sized window.

    Runs on whatever video driver SDL picks (set ``SDL_VIDEODRIVER=dummy`` for a headless
    figure). Returns ``{"direct_ms", "sdl_ms", "scale"}``: the numba path, pygame's
    8-bit surface path, and the vertical factor used.
    """
    from demokit.player.display import Display  # pygame: only when this suite runs

    disp = Display(width, height, fullscreen=False, window_size=screen, title="demokit bench")
    rng = np.random.default_rng(1)
    pixels = rng.integers(0, 256, (height, width), dtype=np.uint8)
    palette = rng.integers(0, 256, (256, 3), dtype=np.uint8)
    result: dict[str, float] = {"scale": float(disp.layout.sy)}
    for key, direct in (("direct_ms", True), ("sdl_ms", False)):
        disp._direct = direct
        disp.present(pixels, palette)
        times = []
        for _ in range(frames):
            t0 = time.perf_counter()
            disp.present(pixels, palette)
            times.append(time.perf_counter() - t0)
        result[key] = float(np.median(times) * 1000.0)
    disp.close()
    return result
