"""VUE parsing: the real animations, every command, and broken input with line and column."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from test_fuzz_formats import EXAMPLE_SECONDS, deadline

from demokit.errors import InputError
from demokit.formats import load, load_vue
from demokit.formats.vue import parse_vue


@pytest.mark.parametrize(
    "name, frames, objects", [("LUDWIG.VUE", 401, ["tie"]), ("PCMAG.VUE", 501, ["Boden", "Tempel", "Ding", "Kuppel"])]
)
def test_real_files(shared_data: Path, name: str, frames: int, objects: list[str]) -> None:
    path = shared_data / "pcu_199809" / name
    text = path.read_bytes().decode("latin-1")
    assert len(re.findall(r"^frame \d+", text, re.M)) == frames  # counted independently
    vue = load(path)
    assert vue.version == 201 and vue.source == path
    assert [f.number for f in vue.frames] == list(range(frames))
    for frame in vue.frames:
        assert [t.name for t in frame.transforms] == objects
        assert frame.viewport.kind == "camera" and frame.viewport.lens == 50.0
    assert sum(len(f.transforms) for f in vue.frames) == len(re.findall(r"^transform ", text, re.M))


def test_pcmag_frame_250_as_in_formats_md(shared_data: Path) -> None:
    frame = load_vue(shared_data / "pcu_199809/PCMAG.VUE").frames[250]
    ding = frame.transforms[2]
    np.testing.assert_array_equal(
        ding.numbers, [0.78, -0.0596, 0.623, 0.5469, -0.419, -0.7248, 0.3042, 0.906, -0.2942, -2.2933, -0.2404, 72.0287]
    )
    np.testing.assert_array_equal(ding.rotation[1], [0.5469, -0.419, -0.7248])  # row 2 = local Y axis
    (light,) = frame.lights
    assert light.name == "Light01" and not light.is_spot
    np.testing.assert_array_equal(light.position, [-25.3749, 0, 117.6471])
    np.testing.assert_array_equal(light.colour, [0.7059] * 3)
    vp = frame.viewport
    np.testing.assert_array_equal(vp.position, [-15.5709, 37.6023, 49.4148])
    np.testing.assert_array_equal(vp.target, [-8.6505, 7.9238, 65.6974])
    assert (vp.roll, vp.lens) == (0.0, 50.0)


EVERY_COMMAND = """frame 0
transform "Box 01" 1 0 0 0 1 0 0 0 1 1 2 3
transform "Box 01" 2 0 0 0 2 0 0 0 2 -1e1 0 -0
morph "Blob" 2 "Blob A" 0.25 "Blob B" 0.75 1 0 0 0 1 0 0 0 1 0 0 5
light "Omni" 1 2 3 0.5 0.5 0.5 1
light "Plain" 1 2 3 1 1 1
spotlight "Spot" 0 0 10 0 0 0 1 0.9 0.8 30 45 0
spotlight "Spot2" 0 0 10 0 0 0 1 1 1 20 40
camera 10 0 0 0 0 0 12.5 35

frame 1
top 0 0 100 250

FRAME 2
USER 1 2 3 45 30 10 200
frame 3
bottom 0 0 0 1
frame 4
left 0 0 0 2
frame 5
right 0 0 0 3
frame 6
front 0 0 0 4
frame 7
back 0 0 0 5
"""


def test_every_command() -> None:
    vue = parse_vue(EVERY_COMMAND.replace("\n", "\r\n"))
    assert vue.version is None  # no VERSION line: older semantics
    f0 = vue.frames[0]
    assert [t.name for t in f0.transforms] == ["Box 01", "Box 01"]  # instances: same name, file order
    np.testing.assert_array_equal(f0.transforms[0].translation, [1, 2, 3])
    np.testing.assert_array_equal(f0.transforms[1].rotation, 2 * np.eye(3))
    np.testing.assert_array_equal(f0.transforms[1].translation, [-10, 0, 0])
    (morph,) = f0.morphs
    assert morph.name == "Blob" and morph.targets == [("Blob A", 0.25), ("Blob B", 0.75)]
    np.testing.assert_array_equal(morph.translation, [0, 0, 5])
    omni, plain, spot, spot2 = f0.lights
    assert (omni.name, omni.is_spot, plain.is_spot) == ("Omni", False, False)
    assert spot.is_spot and (spot.hotspot, spot.falloff) == (30, 45) and (spot2.hotspot, spot2.falloff) == (20, 40)
    np.testing.assert_array_equal(spot.colour, [1, 0.9, 0.8])
    np.testing.assert_array_equal(spot.target, [0, 0, 0])
    cam = f0.viewport
    assert (cam.kind, cam.roll, cam.lens) == ("camera", 12.5, 35)
    np.testing.assert_array_equal(cam.target, [0, 0, 0])
    top = vue.frames[1].viewport
    assert (top.kind, top.width) == ("top", 250)
    user = vue.frames[2].viewport
    assert (user.kind, user.horiz, user.vert, user.roll, user.width) == ("user", 45, 30, 10, 200)
    assert [f.viewport.kind for f in vue.frames[3:]] == ["bottom", "left", "right", "front", "back"]
    assert [f.viewport.width for f in vue.frames[3:]] == [1, 2, 3, 4, 5]


def test_version_line() -> None:
    vue = parse_vue("VERSION 201\n\nframe 5\ncamera 1 2 3 4 5 6 0 50\n")
    assert vue.version == 201 and vue.frames[0].number == 5


def _error(text: str) -> InputError:
    with pytest.raises(InputError) as info:
        parse_vue(text)
    assert info.value.file is None
    return info.value


def test_transform_with_11_numbers() -> None:
    e = _error('frame 0\ntransform "a" 1 0 0 0 1 0 0 0 1 0 0\ncamera 1 2 3 4 5 6 0 50\n')
    assert (e.line, e.column) == (2, 36)
    assert 'transform "a" takes 12 numbers' in e.message and "got 11" in e.message


def test_transform_with_13_numbers_points_at_the_extra_one() -> None:
    e = _error('frame 0\ntransform "a" 1 0 0 0 1 0 0 0 1 0 0 0 99\ncamera 1 2 3 4 5 6 0 50\n')
    assert (e.line, e.column) == (2, 39)


def test_non_number() -> None:
    e = _error('frame 0\ntransform "a" 1 0 0 0 1 0 0 O 1 0 0 0\ncamera 1 2 3 4 5 6 0 50\n')
    assert (e.line, e.column) == (2, 29) and "'O'" in e.message


def test_long_numbers_on_a_broken_line_are_one_error_not_a_hang() -> None:
    """Twelve 400-digit numbers and a stray character: a number pattern that matched a run of
    digits in many ways made the regex engine try 400**12 splittings. Bounded like the fuzz
    tests, which found it in an ASC smoothing line."""
    numbers = " ".join(["9" * 400] * 12)
    with deadline(EXAMPLE_SECONDS):
        e = _error(f'frame 0\ntransform "a" {numbers})\ncamera 1 2 3 4 5 6 0 50\n')
    assert e.line == 2 and 'transform "a", number 12: expected a number' in e.message


@pytest.mark.parametrize(
    "text, line, words",
    [
        ("frame 0\nteleport 1 2 3\ncamera 1 2 3 4 5 6 0 50\n", 2, "unknown command 'teleport'"),
        (
            'frame 0\ntransform "a" 1 0 0 0 1 0 0 0 1 0 0 0\nframe 1\ncamera 1 2 3 4 5 6 0 50\n',
            3,
            "frame 0 (line 1) has no viewport line",
        ),
        ('frame 0\ntransform "a" 1 0 0 0 1 0 0 0 1 0 0 0\n', 2, "no viewport line"),
        ("frame 0\ncamera 1 2 3 4 5 6 0 50\ntop 1 2 3 4\n", 3, "after the viewport line"),
        ('transform "a" 1 0 0 0 1 0 0 0 1 0 0 0\n', 1, "before the first frame"),
        ("frame 0\ncamera 1 2 3 4 5 6 0 50\nVERSION 201\n", 3, "VERSION must be the first line"),
        ("frame 0\ntransform a 1 0 0 0 1 0 0 0 1 0 0 0\ncamera 1 2 3 4 5 6 0 50\n", 2, "quoted name"),
        ('frame 0\ntransform "a 1 0 0 0 1 0 0 0 1 0 0 0\ncamera 1 2 3 4 5 6 0 50\n', 2, "no closing quote"),
        ("frame 0\ncamera 1 2 3 4 5 6 0\n", 2, "x y z tx ty tz roll lens"),
        ("frame 0\nuser 1 2 3 4 5 6\n", 2, "x y z horiz vert roll width"),
        ('frame 0\nlight "l" 1 2 3 1 1\ncamera 1 2 3 4 5 6 0 50\n', 2, "x y z r g b"),
        ('frame 0\nmorph "m" 1 "t" 1 0 0 0 1 0 0 0 1 0 0\ncamera 1 2 3 4 5 6 0 50\n', 2, "12 numbers"),
        ('frame 0\nmorph "m" 2 "t" 1 0 0 0 1 0 0 0 1 0 0 0\ncamera 1 2 3 4 5 6 0 50\n', 2, "quoted name"),
        ("frame x\ncamera 1 2 3 4 5 6 0 50\n", 1, "expected a number, got 'x'"),
        ("frame 1.5\ncamera 1 2 3 4 5 6 0 50\n", 1, "whole number"),
        ("\n\n", 1, "no frames"),
        ('frame 0\ncamera 1 2 3 4 5 6 0 50\nframe 1\ntransform "a" 1 0 0', 4, "truncated"),
    ],
)
def test_broken_input(text: str, line: int, words: str) -> None:
    e = _error(text)
    assert e.line == line and words in e.message


def test_load_attributes_errors_to_the_file(tmp_path: Path) -> None:
    path = tmp_path / "short.vue"
    path.write_text(
        'VERSION 201\r\n\r\nframe 0\r\ntransform "tie" 1 0 0 0 1 0 0 0 1 1.188 0\r\ncamera 1 2 3 4 5 6 0 50\r\n'
    )
    with pytest.raises(InputError) as info:
        load(path)
    assert str(info.value) == (f'{path}:4:42: transform "tie" takes 12 numbers T1..T12, got 11 numbers')
