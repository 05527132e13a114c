"""The runner: layer order, palette ranges and events, frames from time alone."""

import sys

import numpy as np
import pytest

from demokit.bench.parts import bench_timeline, synthetic
from demokit.errors import InputErrors
from demokit.framebuffer import Framebuffer
from demokit.runner import Runner
from demokit.script import load_demo
from demokit.timeline import Timeline

RECORDER = """
from demokit import Effect, Param, hookimpl

SEEN = []

class Recorder(Effect):
    name = "recorder"
    params = {"level": Param(float, default=0.0), "pos": Param("vec3", default=(0.0, 0.0, 0.0))}
    def setup(self, ctx):
        if ctx.params["level"] < 0:
            raise RuntimeError("negative level")
    def draw(self, frame):
        SEEN.append(frame)
        frame.fb.palette[:] = 7          # tries to write the whole palette
        frame.fb.pixels[0, 0] = frame.palette_range[0]

@hookimpl
def register_effects(register):
    register(Recorder)
"""


@pytest.fixture
def demo(tmp_path, write_script):
    """``demo(text)``: the script loaded next to a plugins/ folder with the 'recorder' effect."""
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "rec.py").write_text(RECORDER)
    return lambda text: load_demo(write_script(text))


def frame(runner, t):
    fb = Framebuffer(runner.demo.width, runner.demo.height)
    runner.render(t, fb)
    return fb


SHOW = """
    screen: {size: 64x40, background: 9}
    tempo: {bpm: 120, changes: [{at: 8b, bpm: 60}]}
    palette:
      - {range: [0, 63], gradient: ["#000000", "#ff0000", "#ffff00"]}
      - {range: 200, colour: "#00ff00"}
    clips:
      - {effect: solid, name: bar, start: 1, length: 2b, layer: 2, params: {index: 200, top: 0.25, bottom: 0.5}}
      - effect: plasma
        name: sky
        start: 0
        end: 8
        palette: [0, 63]
        params: {scale: {keys: [[0b, 1.0, cubic], [4b, 2.0, cubic], [8b, 0.5]]}, shift: {keys: [[0, 0], [2b, 1]], outside: loop}}
    palette_events:
      - {fade: "#000000", start: 0, length: 1, from: 1, to: 0}
      - {flash: "#ffffff", start: 2, length: 1, range: [0, 63]}
      - {cycle: [0, 63], start: 4, end: 6, speed: 3}
      - {fade: "#0000ff", start: 7, length: 0.5, range: [200, 200]}
"""


def test_same_time_same_frame(demo):
    d = demo(SHOW)
    a, b = Runner(d), Runner(load_demo(d.path))
    times = [0.0, 0.3, 1.25, 2.5, 4.1, 5.9, 7.2, 7.9, 9.0]
    first = [frame(a, t) for t in times]
    for t, fa in zip(reversed(times), reversed(first), strict=True):  # other order, other runner, reused framebuffer
        fb = Framebuffer(64, 40)
        fb.pixels[:] = 77
        b.render(t, fb)
        assert np.array_equal(fa.pixels, fb.pixels) and np.array_equal(fa.palette, fb.palette)


def test_layers_draw_in_order_and_active_reports_them(demo):
    r = Runner(demo(SHOW))
    assert r.active(0.99) == ["sky"]
    assert r.active(1.0) == ["sky", "bar"]  # layer 0 first although listed second
    assert r.active(2.0) == ["sky"]  # end is exclusive (2 beats at 120 bpm = 1 s)
    assert r.active(8.0) == []
    fb = frame(r, 1.5)
    assert (fb.pixels[10:20] == 200).all()
    assert fb.pixels[:10].max() <= 63 and fb.pixels[20:].max() <= 63
    assert (frame(r, 8.5).pixels == 9).all()  # nothing active: the background index


def test_palette_events(demo):
    r = Runner(demo(SHOW))
    base = r.demo.palette
    assert (frame(r, 0.0).palette == 0).all()  # faded in from black: fully black at the start
    half = frame(r, 0.5).palette
    assert np.array_equal(half, np.rint(base * 0.5).astype(np.uint8))
    assert np.array_equal(frame(r, 1.5).palette, base)
    flash = frame(r, 2.0).palette
    assert (flash[:64] == 255).all() and np.array_equal(flash[64:], base[64:])
    assert np.array_equal(
        frame(r, 2.75).palette[:64], np.rint(base[:64] + (255 - base[:64].astype(float)) * 0.25).astype(np.uint8)
    )
    beats = r.demo.tempo.beats(5.0) - r.demo.tempo.beats(4.0)
    assert np.array_equal(frame(r, 5.0).palette[:64], np.roll(base[:64], int(3 * beats), axis=0))
    assert np.array_equal(frame(r, 6.0).palette, base)  # cycling ends
    assert tuple(frame(r, 9.0).palette[200]) == (0, 0, 255)  # a fade holds after its end


def test_effect_gets_time_not_a_clock(demo):
    d = demo(
        """
        tempo: {bpm: 120}
        clips:
          - effect: recorder
            start: 2
            length: 4b
            palette: [16, 31]
            params:
              level: {keys: [[0b, 0.0], [4b, 8.0]]}
              pos: {keys: [[0b, [0, 0, 0]], [2b, [2, 4, 6]]]}
    """,
    )
    seen = d.registry.effects["recorder"].cls.__module__
    r = Runner(d)
    fb = frame(r, 3.0)
    (f,) = sys.modules[seen].SEEN
    assert (f.t, f.beat, f.local, f.duration, f.progress) == (3.0, 6.0, 1.0, 2.0, 0.5)
    assert f.params == {"level": 4.0, "pos": (2.0, 4.0, 6.0)}
    assert f.palette_range == (16, 31) and fb.pixels[0, 0] == 16
    # the effect wrote 7 everywhere; only its own range survives
    assert (fb.palette[16:32] == 7).all()
    assert np.array_equal(fb.palette[:16], d.palette[:16]) and np.array_equal(fb.palette[32:], d.palette[32:])


def test_setup_failure_names_the_clip(demo):
    d = demo("clips:\n  - {effect: recorder, name: r1, start: 0, length: 1, params: {level: -1}}\n")
    with pytest.raises(InputErrors) as e:
        Runner(d)
    (err,) = e.value.errors
    assert str(err) == f"{d.path}:2:5: clip 'r1' (recorder): effect setup failed: RuntimeError: negative level"


def test_framebuffer_must_match_the_screen(demo):
    r = Runner(demo(SHOW))
    with pytest.raises(ValueError, match="64x40"):
        r.render(0.0, Framebuffer(320, 200))


def test_timeline_interval_index_matches_a_scan():
    timeline, tempo, duration = synthetic(40, 400)
    for t in np.linspace(-1, duration + 1, 997):
        expected = sorted(
            (c for c in timeline.clips if c.start <= t < c.end), key=lambda c: (c.layer, timeline.clips.index(c))
        )
        assert timeline.active(t) == expected
    assert Timeline([]).active(3.0) == []


def test_bench_timeline_reports_its_measurement():
    report = bench_timeline(frames=50, repeats=1)
    assert report["clips"] == 200 and report["keys"] == 5000
    assert report["ms_per_frame"] > 0 and report["mean_active_clips"] > 1
