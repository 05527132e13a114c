"""The VUE writer: 3D Studio's layout, and parse(write(x)) == x."""

import numpy as np
import pytest

from demokit.convert.vue_writer import number, write_vue
from demokit.errors import InputError
from demokit.formats.model import Light, Morph, Transform, Viewport, Vue, VueFrame
from demokit.formats.vue import parse_vue


def assert_same_vue(a: Vue, b: Vue) -> None:
    """Field-by-field equality (the dataclasses hold numpy arrays, so == is not enough)."""
    assert a.version == b.version
    assert len(a.frames) == len(b.frames)
    for fa, fb in zip(a.frames, b.frames, strict=True):
        assert fa.number == fb.number
        for xs, ys in ((fa.transforms, fb.transforms), (fa.morphs, fb.morphs), (fa.lights, fb.lights)):
            assert len(xs) == len(ys)
            for x, y in zip(xs, ys, strict=True):
                for k, v in vars(x).items():
                    w = getattr(y, k)
                    if isinstance(v, np.ndarray) or isinstance(w, np.ndarray):
                        np.testing.assert_array_equal(v, w, err_msg=f"{x.name} {k}")
                    else:
                        assert v == w, (x.name, k)
        for k, v in vars(fa.viewport).items():
            w = getattr(fb.viewport, k)
            if v is None or w is None:
                assert v is w, k
            else:
                np.testing.assert_array_equal(v, w, err_msg=k)


def test_numbers_have_at_most_four_decimals_and_no_trailing_zeros():
    assert [number(x) for x in (1.0, -5.99771, 0.5, 120.0, 1e-6, -1e-6, -0.0, 72.02874)] == [
        "1",
        "-5.9977",
        "0.5",
        "120",
        "0",
        "0",
        "0",
        "72.0287",
    ]


@pytest.mark.parametrize("name", ["PCMAG", "LUDWIG"])
def test_real_files_round_trip(shared_data, name):
    real = parse_vue((shared_data / "pcu_199809" / f"{name}.VUE").read_text(encoding="latin-1"))
    text = write_vue(real)
    assert_same_vue(parse_vue(text), real)
    assert write_vue(parse_vue(text)) == text


def every_kind() -> Vue:
    rot = np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 2.5]])
    frames = []
    for n, view in enumerate(
        [
            Viewport("camera", np.array([1.0, 2, 3]), np.array([0.0, 0, -0.5]), 12.5, 35.0),
            Viewport("top", np.array([0.0, 0, 100]), width=250.0),
            Viewport("user", np.array([5.0, 5, 5]), horiz=30.0, vert=-15.0, roll=2.0, width=80.0),
            Viewport("back", np.array([-1.0, 0, 0]), width=1.0),
        ]
    ):
        frames.append(
            VueFrame(
                n * 10,
                [
                    Transform("box", rot, np.array([n, -1.25, 0])),
                    Transform("box", np.eye(3), np.zeros(3)),
                    Transform("name with spaces", np.eye(3) * 0.5, np.array([1e3, 2e3, -3e3])),
                ],
                [Morph("blob", [("blob2", 0.25), ("blob 3", 0.75)], np.eye(3), np.array([0.0, 1, 2]))],
                [
                    Light("omni", np.array([1.0, 2, 3]), np.array([1.0, 0.5, 0])),
                    Light("spot", np.array([0.0, 0, 9]), np.array([0.2, 0.2, 0.2]), np.array([0.0, 0, 0]), 20.0, 40.0),
                ],
                view,
            )
        )
    return Vue(frames, version=201)


@pytest.mark.parametrize("version", [201, None])
def test_every_command_and_viewport_round_trips(version):
    vue = every_kind()
    vue.version = version
    text = write_vue(vue)
    assert_same_vue(parse_vue(text), vue)


def test_layout_is_3d_studios():
    text = write_vue(every_kind())
    assert text.startswith('VERSION 201\r\n\r\nframe 0\r\ntransform "box" 0 1 0 -1 0 0 0 0 2.5 0 -1.25 0\r\n')
    assert "\n" not in text.replace("\r\n", "")
    blocks = text.split("\r\n\r\n")
    assert len(blocks) == 1 + 4 and blocks[-1].endswith("back -1 0 0 1\r\n")
    assert 'morph "blob" 2 "blob2" 0.25 "blob 3" 0.75 1 0 0 0 1 0 0 0 1 0 1 2' in text
    assert 'spotlight "spot" 0 0 9 0 0 0 0.2 0.2 0.2 20 40' in text


def test_unwritable_values_are_input_errors():
    vue = every_kind()
    vue.frames[0].transforms[0].translation[0] = np.nan
    with pytest.raises(InputError, match="finite"):
        write_vue(vue)
    vue = every_kind()
    vue.frames[1].lights[0].name = 'say "hi"'
    with pytest.raises(InputError, match="quote"):
        write_vue(vue)
