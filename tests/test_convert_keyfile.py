"""Key files: hand-made paths evaluated by the same spline code as the .3DS keyframer."""

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import demos
from demokit.convert.keyfile import parse_keyfile
from demokit.errors import InputErrors
from demokit.spline import Tcb, TcbKey, TcbTrack

DEMOS = Path(demos.__file__).parent
EXAMPLE = textwrap.dedent("""\
    fps: 25
    frames: [0, 50]
    camera:
      position:
        - {frame: 0, value: [0, -300, 80]}
        - {time: 1, value: [300, 0, 80], ease_to: 0.5}
        - {frame: 50, value: [0, 300, 80], tension: 0.3}
      target: [0, 0, 20]
      lens: 35
    objects:
      Ding:
        pivot: [0, 0, 70]
        position: [{frame: 0, value: [0, 0, 0]}, {frame: 50, value: [10, 0, 0]}]
        rotation:
          - {frame: 0, axis: [0, 0, 1], angle: 0}
          - {frame: 50, axis: [0, 0, 1], angle: 720}
    lights:
      Light01: {position: [0, 0, 200], colour: [1, 0.5, 0.25]}
    """)


def test_example_evaluates_with_the_spline_module():
    vue = parse_keyfile(EXAMPLE, "fly.keys")
    assert vue.version == 201 and [f.number for f in vue.frames] == list(range(51))
    ref = TcbTrack(
        [
            TcbKey(0, np.array([0, -300, 80.0])),
            TcbKey(25, np.array([300, 0, 80.0]), Tcb(ease_to=0.5)),
            TcbKey(50, np.array([0, 300, 80.0]), Tcb(tension=0.3)),
        ]
    )
    for f in vue.frames:
        np.testing.assert_allclose(f.viewport.position, ref(f.number))
        np.testing.assert_allclose(f.viewport.target, [0, 0, 20])
        assert f.viewport.lens == 35
    np.testing.assert_allclose(vue.frames[7].lights[0].colour, [1, 0.5, 0.25])


def test_object_spins_about_its_pivot():
    vue = parse_keyfile(EXAMPLE)
    np.testing.assert_allclose(vue.frames[25].transforms[0].rotation, np.eye(3), atol=1e-9)  # one full turn
    t = vue.frames[5].transforms[0]  # 720° in 50 frames: 72°, right-handed about z
    a = np.radians(72)
    np.testing.assert_allclose(t.rotation[0], [np.cos(a), np.sin(a), 0], atol=1e-9)
    pivot = np.array([0, 0, 70.0])
    np.testing.assert_allclose(pivot @ t.rotation + t.translation, pivot + [1, 0, 0], atol=1e-9)


@pytest.mark.parametrize(
    "typo, line, words",
    [
        ("tension: 0.3", 7, "unknown key 'tensoin'"),
        ("lens: 35", 9, "unknown key 'lnes'"),
        ("angle: 720", 16, "'abc'"),
        ("[0, 0, 20]", 8, "expected [x, y, z], got 2 values"),
    ],
)
def test_a_typo_names_line_and_column(typo, line, words):
    bad = {"tension: 0.3": "tensoin: 0.3", "lens: 35": "lnes: 35", "angle: 720": "angle: abc", "[0, 0, 20]": "[0, 0]"}[
        typo
    ]
    with pytest.raises(InputErrors) as e:
        parse_keyfile(EXAMPLE.replace(typo, bad), "fly.keys")
    (error,) = e.value.errors
    assert error.file == "fly.keys" and error.line == line and error.column is not None
    assert words in str(error)


def test_broken_yaml_and_bad_key_order_are_errors():
    with pytest.raises(InputErrors) as e:
        parse_keyfile("camera: {position: [1, 2\n", "x.keys")
    assert e.value.errors[0].line is not None and "YAML" in str(e.value)
    with pytest.raises(InputErrors, match="does not come after"):
        parse_keyfile(
            "camera:\n  target: [0,0,0]\n  position:\n    - {frame: 5, value: [0,0,0]}\n"
            "    - {frame: 5, value: [1,0,0]}\n"
        )
    with pytest.raises(InputErrors, match="needs fps"):
        parse_keyfile("camera:\n  target: [0,0,0]\n  position: [{time: 1, value: [0,0,0]}]\n")


def test_three_mistakes_are_reported_together_with_their_positions():
    bad = (
        EXAMPLE.replace("tension: 0.3", "tensoin: 0.3")
        .replace("lens: 35", "lens: far")
        .replace("angle: 720", "angle: [1]")
    )
    with pytest.raises(InputErrors) as e:
        parse_keyfile(bad, "fly.keys")
    found = [(err.line, err.column, err.message) for err in e.value.errors]
    assert [(line, column) for line, column, _ in found] == [(7, 40), (9, 9), (16, 45)]
    assert "'tensoin'" in found[0][2] and "camera lens: expected a number, got 'far'" in found[1][2]
    assert 'object "Ding" rotation angle: expected a number, got a list' in found[2][2]


def test_cli_typo_exits_1_without_output(tmp_path):
    src = tmp_path / "fly.keys"
    src.write_text(EXAMPLE.replace("ease_to", "ease_too"))
    out = tmp_path / "fly.vue"
    r = subprocess.run(
        [sys.executable, "-m", "demokit", "convert", str(src), "-o", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 1 and r.stderr.startswith(f"{src}:6:")
    assert "ease_too" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_cli_fps_changes_time_keys(tmp_path):
    src = tmp_path / "fly.keys"
    src.write_text(EXAMPLE.replace("frames: [0, 50]\n", ""))
    out = tmp_path / "fly.vue"
    r = subprocess.run(
        [sys.executable, "-m", "demokit", "convert", str(src), "-o", str(out), "--fps", "20"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    text = out.read_bytes().decode()
    assert "\r\nframe 20\r\n" in text and "camera 300 0 80 0 0 20 0 35\r\n\r\nframe 21" in text  # time 1 s


def test_a_scene_clip_names_every_mistake_of_its_key_file(tmp_path):
    (tmp_path / "fly.keys").write_text(EXAMPLE.replace("ease_to", "ease_too").replace("lens: 35", "lens: far"))
    (tmp_path / "demo.yaml").write_text(
        "clips:\n  - effect: scene3d\n    start: 0\n    end: 2\n"
        f"    params: {{scene: {DEMOS / 'hall.asc'}, animation: fly.keys}}\n"
    )
    r = subprocess.run(
        [sys.executable, "-m", "demokit", "check", str(tmp_path / "demo.yaml"), "--setup"],
        capture_output=True,
        text=True,
    )
    lines = r.stderr.splitlines()
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert [line.split(": ", 1)[0] for line in lines] == [
        f"{tmp_path / 'fly.keys'}:6:38",
        f"{tmp_path / 'fly.keys'}:9:9",
    ]
    assert "'ease_too'" in lines[0] and "camera lens" in lines[1]
