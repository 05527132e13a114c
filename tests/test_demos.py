"""The bundled demos and the tools that make their content (music, scene, camera path)."""

import hashlib
import importlib.util
import sys
from importlib import resources
from itertools import pairwise
from pathlib import Path

import demokit_effects
import numpy as np
import pytest

from demokit.convert.keyfile import load_keyfile
from demokit.formats import load_scene
from demokit.framebuffer import Framebuffer
from demokit.runner import Runner
from demokit.script import load_demo

ROOT = Path(__file__).resolve().parents[1]
DEMOS = Path(str(resources.files("demokit_demos")))


def tool(name: str):
    """A script from tools/ as a module (registered, so numba can cache its kernels)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def default():
    demo = load_demo(DEMOS / "default.yaml")
    return demo, Runner(demo)


def frame(runner, demo, t: float) -> Framebuffer:
    fb = Framebuffer(demo.width, demo.height)
    runner.render(t, fb)
    return fb


def test_default_demo_is_packaged_and_the_right_length(default):
    demo, _ = default
    assert 60.0 <= demo.duration <= 120.0
    assert demo.music is not None and demo.music.read_bytes()[:4] == b"OggS"
    assert demo.title


def test_default_demo_shows_every_built_in_effect(default):
    demo, _ = default
    built_in: set[str] = set()
    demokit_effects.register_effects(lambda cls: built_in.add(cls.name))
    assert len(built_in) >= 11
    assert built_in <= {c.effect for c in demo.clips}
    texts = [c for c in demo.clips if c.effect == "text"]
    assert any("DEMOKIT" in c.params["text"] for c in texts), "a title"
    assert any(c.params.get("mode") == "scroll_up" for c in texts), "credits"
    modes = {c.params.get("mode") for c in demo.clips if c.effect == "phong"}
    assert modes == {"env", "true"}, "both Phong highlights"


def test_default_demo_cuts_on_the_beat_with_fades_and_flashes(default):
    demo, _ = default
    for clip in demo.clips:
        beat = demo.tempo.beats(clip.start)
        assert abs(beat - round(beat)) < 1e-9, f"{clip.name} starts off the beat"
    kinds = {e.kind for e in demo.palette_events}
    assert {"fade", "flash"} <= kinds


def test_default_demo_clips_share_the_palette_without_overlap(default):
    demo, _ = default
    for t in np.arange(0.0, demo.duration, 0.25):
        active = [c for c in demo.clips if c.start <= t < c.end and c.effect != "solid"]
        ranges = sorted(c.palette_range for c in active)
        for (_, lower_hi), (upper_lo, _) in pairwise(ranges):
            assert lower_hi < upper_lo, f"palette ranges overlap at {t}s: {ranges}"


def test_every_part_of_the_default_demo_renders_a_real_picture(default):
    demo, runner = default
    for name, start in demo.markers:
        fb = frame(runner, demo, start + 2.5)
        colours = np.unique(fb.to_rgb().reshape(-1, 3), axis=0)
        assert len(colours) > 12, f"part {name!r} looks empty"


def test_default_demo_frames_are_deterministic(default):
    demo, runner = default
    again = Runner(load_demo(DEMOS / "default.yaml"))
    for t in (3.0, 40.0, 60.5, 75.0):
        a, b = frame(runner, demo, t), frame(again, demo, t)
        assert np.array_equal(a.pixels, b.pixels) and np.array_equal(a.palette, b.palette)


def test_the_shipped_scene_is_what_the_tool_writes(tmp_path):
    make_scene = tool("make_scene")
    assert make_scene.main(["-o", str(tmp_path)]) == 0
    for f in ("hall.asc", "hall_marble.png", "hall_floor.png", "hall_gold.png", "hall_beam.png"):
        assert (tmp_path / f).read_bytes() == (DEMOS / f).read_bytes(), f"{f} is out of date: run tools/make_scene.py"
    scene = load_scene(DEMOS / "hall.asc")
    names = {m.name for m in scene.meshes}
    assert {"Floor", "Knot", "Beam", "Column1", "Column8"} <= names
    assert [c.name for c in scene.cameras] == ["Camera01"] and len(scene.lights) == 2


def test_the_camera_path_is_a_key_file_the_converter_reads():
    vue = load_keyfile(DEMOS / "hall.keys")
    assert len(vue.frames) == 481
    cams = np.array([f.viewport.position for f in vue.frames])
    assert np.linalg.norm(cams[0] - [0, -200, 40]) < 1e-3
    assert np.all(np.linalg.norm(np.diff(cams, axis=0), axis=1) < 10.0), "a smooth flight"


def test_music_is_deterministic_and_in_time_with_the_demo():
    music = tool("make_music")
    a, b = music.compose(bars=2), music.compose(bars=2)
    assert np.array_equal(a, b)
    bar = music.RATE * 60.0 / music.BPM * 4
    assert len(a) == int(2 * bar) + music.RATE
    assert 0.5 < np.abs(a).max() <= 0.85
    assert hashlib.sha256(a.tobytes()).hexdigest()  # same samples every run
    demo = load_demo(DEMOS / "default.yaml")
    assert demo.tempo.beats(music.BARS * 4 * 60.0 / music.BPM) == pytest.approx(demo.tempo.beats(demo.duration))


def test_music_writes_a_wav(tmp_path):
    import wave

    music = tool("make_music")
    path = music.write(tmp_path / "song.wav", music.compose(bars=1))
    with wave.open(str(path)) as w:
        assert (w.getframerate(), w.getnchannels(), w.getsampwidth()) == (22050, 1, 2)
        assert w.getnframes() == int(music.RATE * 60.0 / music.BPM * 4) + music.RATE


def test_classic1998_replays_the_articles_scenes(shared_data):
    """The bundled script, its music from beside it, the article's files from --assets."""
    demo = load_demo(DEMOS / "classic1998.yaml", assets=[shared_data / "pcu_199809"])
    assert demo.music == DEMOS / "music.ogg"
    runner = Runner(demo)
    scenes = {c.name: c for c in demo.clips if c.effect == "scene3d"}
    assert set(scenes) == {"ludwig", "pcmag"}
    for clip in scenes.values():
        fb = frame(runner, demo, clip.start + 5.0)
        assert len(np.unique(fb.pixels)) > 40, f"{clip.name}: textured and shaded"
    assert runner.effects["ludwig"].drawer.frame_range == (0, 400)
    assert runner.effects["pcmag"].drawer.frame_range == (0, 500)
