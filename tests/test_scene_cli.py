"""`demokit scene`: PNG output, benchmark line, preview loop, and one-line errors."""

import re
from pathlib import Path

import numpy as np
import pytest

from demokit.cli import main
from demokit.pngio import read_indexed

TINY_ASC = """Ambient light color: Red=0.3 Green=0.3 Blue=0.3

Named object: "Light01"
Direct light
Position:  X:0 Y:-50 Z:50
Light color: Red=1 Green=1 Blue=1

Named object: "Camera01"
Camera (50mm)
Position:  X:0 Y:-40 Z:0
Target:  X:0 Y:0 Z:0
Bank angle: 0 degrees

Named object: "tri"
Tri-mesh, Vertices: 3     Faces: 1
Vertex list:
Vertex 0:  X: -10     Y: 0     Z: -8
Vertex 1:  X: 10     Y: 0     Z: -8
Vertex 2:  X: 0     Y: 0     Z: 10
Face list:
Face 0:    A:0 B:1 C:2 AB:1 BC:1 CA:1
Material:"RED"
Smoothing:  1
"""


@pytest.fixture
def tiny(tmp_path) -> Path:
    p = tmp_path / "tiny.asc"
    p.write_text(TINY_ASC)
    return p


def run(capsys, *argv):
    code = main(["scene", *map(str, argv)])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_renders_a_frame_to_an_8bit_png(tiny, tmp_path, capsys):
    out = tmp_path / "t.png"
    code, _, err = run(capsys, tiny, "--size", "64x48", "--background", "#102030", "-o", out)
    assert code == 0, err
    pixels, palette = read_indexed(out)
    assert pixels.shape == (48, 64)
    assert palette[pixels[0, 0]].tolist() == [16, 32, 48]  # background where nothing is drawn
    assert (pixels != pixels[0, 0]).sum() > 200  # the triangle faces the camera and is lit


def test_bench_prints_the_median_last(tiny, capsys):
    code, out, _ = run(capsys, tiny, "--size", "64x48", "--bench", "3")
    assert code == 0
    assert re.fullmatch(r"ms/frame median \d+\.\d+", out.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "args,code,message",
    [
        (["--size", "64"], 2, "--size '64': expected WxH"),
        (["--size", "0x10"], 2, "1..8192"),
        (["--frame", "5"], 2, "expected a frame in 0..0"),
        (["--camera", "nope"], 2, "cameras: Camera01"),
        (["--background", "blue"], 2, "expected #rrggbb"),
        (["--texture", "GREEN=x.bmp"], 2, "materials: RED"),
        (["--fov", "0"], 2, "expected 0.025 to 174.7 degrees"),
        (["--fov", "1e-300"], 2, "--fov 1e-300: expected 0.025 to 174.7 degrees"),
        (["--bench", "0"], 2, "--bench 0"),
        (["--shading", "wireframe"], 2, "expected one of flat, gouraud"),
    ],
)
def test_bad_usage_exits_2_with_one_line(tiny, tmp_path, capsys, args, code, message):
    got, _, err = run(capsys, tiny, *args, "-o", tmp_path / "x.png")
    assert got == code and message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize(
    "mutate,where",
    [
        (lambda t: t[: t.index("Face list:")], ":"),  # truncated
        (lambda t: t.replace("C:2 AB", "C:7 AB"), ":21:"),  # face index out of range
        (lambda t: t.replace("X: 10 ", "X: ten "), ":18:"),  # not a number
        (lambda t: t.replace("Bank angle", "Bonk angle"), ":12:"),  # unknown line
    ],
)
def test_broken_scene_is_file_line_message_exit_1_and_no_output(tmp_path, capsys, mutate, where):
    bad = tmp_path / "bad.asc"
    bad.write_text(mutate(TINY_ASC))
    out = tmp_path / "x.png"
    code, _, err = run(capsys, bad, "-o", out)
    assert code == 1 and err.startswith(f"{bad}{where}") and len(err.strip().splitlines()) == 1
    assert not out.exists() and not list(tmp_path.glob(".x.png*"))


def test_broken_vue_reports_its_line(tiny, tmp_path, capsys):
    vue = tmp_path / "a.vue"
    vue.write_text('VERSION 201\n\nframe 0\ntransform "tri" 1 0 0 0 1 0 0 0 1 0 0\ncamera 0 -40 0 0 0 0 0 50\n')
    code, _, err = run(capsys, tiny, "--vue", vue, "-o", tmp_path / "x.png")
    assert code == 1 and err.startswith(f"{vue}:4") and "11" in err


def test_missing_files_are_named(tiny, tmp_path, capsys):
    code, _, err = run(capsys, tmp_path / "none.asc", "-o", tmp_path / "x.png")
    assert code == 1 and "none.asc" in err and "not found" in err
    code, _, err = run(capsys, tiny, "--texture", tmp_path / "none.bmp", "-o", tmp_path / "x.png")
    assert code == 1 and "none.bmp" in err


def test_never_overwrites_an_input(tmp_path, capsys):
    src = tmp_path / "scene.png"
    src.write_bytes(b"not really")
    code, _, err = run(capsys, src, "-o", src)
    assert code == 2 and "overwrite" in err and src.read_bytes() == b"not really"


def test_without_a_display_the_window_suggests_o(tiny, capsys, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    code, _, err = run(capsys, tiny)
    assert code == 1 and "-o" in err


def test_preview_loop_keys_pause_step_and_quit(tiny):
    import pygame

    from demokit.engine.scene_drawer import SceneDrawer
    from demokit.formats import load_scene
    from demokit.formats.model import Transform, Vue, VueFrame
    from demokit.framebuffer import Framebuffer
    from demokit.player import scene_preview
    from demokit.player.display import Display

    frames = [VueFrame(n, transforms=[Transform("tri", np.eye(3), np.array([n * 0.1, 0, 0]))]) for n in range(10)]
    r = SceneDrawer(load_scene(tiny), Vue(frames, version=201))
    fb = Framebuffer(32, 24)
    r.install_palette(fb)
    display = Display(32, 24, fullscreen=False, window_size=(64, 48))
    try:
        for key in (pygame.K_SPACE, pygame.K_RIGHT, pygame.K_RIGHT):
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key, mod=0, unicode="", scancode=0))
        assert scene_preview.play(r, fb, display, start=3, max_frames=2) == 5  # paused by Space, stepped twice
        shown = display.screenshot()  # 2x scaled; the overlay sits top-left, the bottom rows are the frame's
        assert np.array_equal(shown[-8::2, ::2], fb.palette[fb.pixels[-4:]])
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_ESCAPE, mod=0, unicode="", scancode=0))
        assert scene_preview.play(r, fb, display, start=7, max_frames=50) == 7
    finally:
        display.close()


def test_stepping_wraps_around_the_animation():
    from demokit.player.scene_preview import step_frame

    assert step_frame(9.4, 0, 9, 1) == 0 and step_frame(0.2, 0, 9, -1) == 9 and step_frame(3, 2, 5, 6) == 5


def test_real_scenes_render_with_textures_by_material_name(shared_data, tmp_path, capsys):
    d = shared_data / "pcu_199809"
    out = tmp_path / "temple.png"
    code, out_text, err = run(
        capsys,
        d / "derived" / "PCMAG.ASC",
        "--vue",
        d / "PCMAG.VUE",
        "--frame",
        "100",
        "--size",
        "160x120",
        "--texture",
        d / "SAND.BMP",
        "--texture",
        d / "BENEDETI.BMP",
        "--texture",
        d / "METAL7.BMP",
        "--texture",
        f"SKY TEXTURE={d / 'SKY.BMP'}",
        "-o",
        out,
    )
    assert code == 0, err
    pixels, palette = read_indexed(out)
    assert len(np.unique(pixels)) > 64  # four textures, shaded
    code, _, err = run(
        capsys,
        d / "derived" / "LUDWIG.ASC",
        "--vue",
        d / "LUDWIG.VUE",
        "--camera",
        "Camera01",
        "--shading",
        "phong",
        "--size",
        "80x60",
        "-o",
        tmp_path / "bust.png",
    )
    assert code == 0, err


def test_scene_plays_a_key_file_animation(tmp_path):
    """--vue also takes the converter's key files (a hand-made camera path)."""
    from demokit.cli import main
    from demokit.pngio import read_indexed

    scene = Path(__file__).resolve().parents[1] / "demos" / "hall.asc"
    keys = scene.with_suffix(".keys")
    out = tmp_path / "hall.png"
    assert main(["scene", str(scene), "--vue", str(keys), "--frame", "10", "--size", "160x100", "-o", str(out)]) == 0
    pixels, _ = read_indexed(out)
    assert len(np.unique(pixels)) > 8
