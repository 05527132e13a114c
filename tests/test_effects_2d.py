"""The 2D effects: tunnel, rotozoom, water, text, image and transition.

Each is checked for a golden frame (hash of a fixed render), for the palette-range rule
(indices and palette writes stay inside the clip's range), for extreme parameter values
and for a property of its picture.
"""

import hashlib
from itertools import pairwise

import numpy as np
import pytest
from demokit_effects import _common
from demokit_effects.image import Image
from demokit_effects.rotozoom import Rotozoom
from demokit_effects.text import Text
from demokit_effects.transition import MODES, Transition
from demokit_effects.tunnel import Tunnel
from demokit_effects.water import Water

from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.procedural import font

EFFECTS = [Tunnel, Rotozoom, Water, Text, Image, Transition]
RANGE = (64, 127)


def digest(fb: Framebuffer) -> str:
    return hashlib.sha256(fb.pixels.tobytes() + fb.palette.tobytes()).hexdigest()[:16]


def draw_effect(cls, params=None, **kw):
    return _common.draw_once(cls, params, **kw)[1]


GOLDEN = {
    "tunnel": "24f94acbbe58b472",
    "rotozoom": "ae2c7c86826a6d34",
    "water": "019649bef08aeb7e",
    "text": "9c929b1e17f5690c",
    "image": "3f9fa941c5a40446",
    "transition": "0cc77f9a7d9fcf5c",
}


@pytest.mark.parametrize("cls", EFFECTS, ids=lambda c: c.name)
def test_golden_frame(cls):
    fb = draw_effect(cls, size=(160, 100), t=1.5, palette_range=RANGE)
    assert digest(fb) == GOLDEN[cls.name]
    assert digest(draw_effect(cls, size=(160, 100), t=1.5, palette_range=RANGE)) == GOLDEN[cls.name], "deterministic"


@pytest.mark.parametrize("cls", EFFECTS, ids=lambda c: c.name)
def test_draws_and_writes_only_inside_its_palette_range(cls):
    fb = Framebuffer(160, 100)
    fb.clear(3)
    before = fb.palette.copy()
    _common.draw_once(cls, fb=fb, size=(160, 100), t=2.0, palette_range=RANGE)
    lo, hi = RANGE
    drawn = fb.pixels[fb.pixels != 3]
    assert drawn.size > 0, "something was drawn"
    assert drawn.min() >= lo and drawn.max() <= hi
    assert np.array_equal(fb.palette[:lo], before[:lo]) and np.array_equal(fb.palette[hi + 1 :], before[hi + 1 :])


@pytest.mark.parametrize("cls", EFFECTS, ids=lambda c: c.name)
def test_every_parameter_declares_a_doc_and_sane_limits(cls):
    assert cls.__doc__ and cls.name
    for name, p in cls.params.items():
        assert p.doc, f"{cls.name}.{name} has no doc"
        if p.type in ("float", "int"):
            assert p.min is not None and p.max is not None, f"{cls.name}.{name} needs a range"
            assert p.min <= p.default <= p.max


@pytest.mark.parametrize("cls", EFFECTS, ids=lambda c: c.name)
@pytest.mark.parametrize("end", ["min", "max"])
def test_extreme_declared_values_give_a_sane_picture(cls, end):
    """Every number at its declared minimum (or maximum) at once: no error, indices in range."""
    extreme = {k: getattr(p, end) for k, p in cls.params.items() if p.type in ("float", "int")}
    if cls is Text:
        extreme["colour"] = 0  # the ink offset must fit the range; checked separately
    for t in (0.0, 1e4):
        fb = Framebuffer(64, 40)
        fb.clear(RANGE[0])
        _common.draw_once(cls, extreme, fb=fb, size=(64, 40), t=t, palette_range=RANGE)
        assert fb.pixels.min() >= RANGE[0] and fb.pixels.max() <= RANGE[1]


@pytest.mark.parametrize("cls", [Tunnel, Rotozoom, Water, Image, Transition], ids=lambda c: c.name)
def test_a_too_small_palette_range_is_a_clear_error(cls):
    need = getattr(cls, "MIN_RANGE", 1)
    if need == 1:
        pytest.skip("one entry is enough")
    with pytest.raises(InputError, match=f"at least {need} entries"):
        draw_effect(cls, palette_range=(10, 10 + need - 2))


def test_tunnel_is_point_symmetric_about_its_centre():
    fb = draw_effect(Tunnel, {"spin": 0.0, "repeat": 2}, size=(160, 100), palette_range=RANGE)
    same = (fb.pixels == fb.pixels[::-1, ::-1]).mean()
    assert same > 0.98


def test_tunnel_centre_moves_the_dark_core():
    def darkest(cx):
        fb = draw_effect(Tunnel, {"centre_x": cx, "texture": "clouds"}, size=(160, 100), palette_range=RANGE)
        lum = fb.palette[fb.pixels].sum(axis=2)
        return np.mean(np.argwhere(lum == lum.min())[:, 1])

    assert darkest(-0.5) < 60 < 100 < darkest(0.5)


def test_rotozoom_without_motion_shows_the_texture_at_one_texel_per_pixel():
    still = {"spin": 0.0, "angle": 0.0, "pulse": 0.0, "pan_u": 0.0, "pan_v": 0.0, "zoom": 1.0}
    effect, fb = _common.draw_once(Rotozoom, still, size=(320, 200), palette_range=RANGE)
    tex = effect.texture.pixels
    # the texel under the centre pixel is texel (0, 0); steps are exactly one texel
    assert np.array_equal(fb.pixels[100, 160:256], tex[0, 0:96])
    assert np.array_equal(fb.pixels[100:196, 160], tex[0:96, 0])


def test_rotozoom_half_turn_mirrors_the_picture():
    base = {"spin": 0.0, "pulse": 0.0, "pan_u": 0.0, "pan_v": 0.0}
    a = draw_effect(Rotozoom, base | {"angle": 0.0}, size=(160, 100), palette_range=RANGE)
    b = draw_effect(Rotozoom, base | {"angle": 180.0}, size=(160, 100), palette_range=RANGE)
    assert (a.pixels == b.pixels[::-1, ::-1]).mean() > 0.95


def test_water_is_still_at_the_start_and_without_drops():
    effect, fb0 = _common.draw_once(Water, t=0.0, size=(160, 100), palette_range=RANGE)
    assert np.all(effect.field(160, 100, 0.0, {**{k: p.default for k, p in Water.params.items()}}) == 0)
    calm = draw_effect(Water, {"drops": 0.0}, t=5.0, size=(160, 100), palette_range=RANGE)
    assert np.array_equal(calm.pixels, fb0.pixels)
    rain = draw_effect(Water, t=5.0, size=(160, 100), palette_range=RANGE)
    assert not np.array_equal(rain.pixels, fb0.pixels)


def test_water_frames_depend_only_on_time_not_on_playback_order():
    fresh = digest(draw_effect(Water, t=3.0, size=(96, 60), palette_range=RANGE))
    effect, fb = _common.draw_once(Water, t=1.0, size=(96, 60), palette_range=RANGE)
    for t in (2.0, 3.0):  # playing forward
        _common.draw_once(Water, t=t, effect=effect, fb=fb, palette_range=RANGE)
    assert digest(fb) == fresh
    _common.draw_once(Water, t=4.0, effect=effect, fb=fb, palette_range=RANGE)
    _common.draw_once(Water, t=3.0, effect=effect, fb=fb, palette_range=RANGE)  # seeking back
    assert digest(fb) == fresh


def test_water_is_the_same_picture_at_any_size():
    """A 1280x800 frame is the 320x200 frame enlarged: its ripples are as large and in the
    same places (the field is simulated at the design width), and its texture is filtered,
    so shrunk 4x it matches the small frame, and it is not made of 4-pixel blocks."""
    params = {"drops": 6.0, "seed": 3}
    small = draw_effect(Water, params, t=3.0, size=(320, 200), palette_range=RANGE)
    big = draw_effect(Water, params, t=3.0, size=(1280, 800), palette_range=RANGE)
    rgb_small = small.palette[small.pixels].astype(float)
    rgb_big = big.palette[big.pixels].astype(float).reshape(200, 4, 320, 4, 3).mean(axis=(1, 3))
    assert np.abs(rgb_big - rgb_small).mean() < 6.0  # levels of 255
    blocks = big.pixels.reshape(200, 4, 320, 4)
    varied = (blocks != blocks[:, :1, :, :1]).any(axis=(1, 3))
    assert varied.mean() > 0.3  # nearest-neighbour enlargement: every block one colour
    assert np.isin(big.pixels, np.arange(RANGE[0], RANGE[1] + 1)).all()


def test_text_draws_exactly_the_glyph_pixels_scaled():
    params = {"text": "HI", "scale": 3.0, "shadow": False}
    fb = draw_effect(Text, params, size=(320, 200), palette_range=(200, 200))
    assert (fb.pixels == 200).sum() == font.bitmap("HI").sum() * 9
    assert tuple(fb.palette[200]) == (255, 255, 255)


@pytest.mark.parametrize("align,anchor", [("left", "min"), ("centre", "mid"), ("right", "max")])
def test_text_alignment(align, anchor):
    fb = draw_effect(Text, {"text": "ALIGN", "align": align, "x": 0.5, "shadow": False}, palette_range=(200, 200))
    cols = np.flatnonzero((fb.pixels == 200).any(axis=0))
    got = {"min": cols[0], "max": cols[-1] + 1, "mid": (cols[0] + cols[-1] + 1) / 2}[anchor]
    assert abs(got - 160) <= 2


def test_text_typewriter_types_and_scroll_moves():
    counts = [
        (
            draw_effect(
                Text, {"text": "TYPED OUT", "mode": "typewriter", "cps": 4.0}, t=t, palette_range=(200, 201)
            ).pixels
            == 200
        ).sum()
        for t in (0.0, 0.5, 1.0, 2.0, 5.0)
    ]
    assert counts[0] == 0 and counts == sorted(counts) and counts[-1] > counts[2]

    def top(t):
        fb = draw_effect(Text, {"mode": "scroll_up", "speed": 20.0}, t=t, palette_range=(200, 201))
        return np.flatnonzero((fb.pixels == 200).any(axis=1))[0]

    assert top(0.0) - top(1.0) == 20


def test_text_colour_offset_must_fit_the_range():
    with pytest.raises(InputError, match="at least 6 entries"):
        draw_effect(Text, {"colour": 4, "shadow": True}, palette_range=(10, 13))
    fb = draw_effect(Text, {"colour": 3, "shadow": False}, palette_range=(10, 13))
    assert set(np.unique(fb.pixels)) == {0, 13}


def test_text_bad_colour_is_an_input_error():
    with pytest.raises(InputError, match="ink"):
        draw_effect(Text, {"ink": "#12"}, palette_range=(10, 13))


@pytest.mark.parametrize("ink", [(255, 0), (255, 0, 0, 9)])
def test_text_colour_of_other_than_three_numbers_is_an_input_error(ink):
    with pytest.raises(InputError, match=f"parameter ink: .*got {len(ink)} numbers"):
        draw_effect(Text, {"ink": ink}, palette_range=(10, 13))


def test_image_stretch_shows_the_texture_exactly():
    effect, fb = _common.draw_once(Image, {"fit": "stretch"}, size=(256, 256), palette_range=RANGE)
    assert np.array_equal(fb.pixels, effect.pixels)


def test_image_contain_letterboxes_and_tile_fills():
    fb = Framebuffer(320, 200)
    fb.clear(5)
    _common.draw_once(Image, {"fit": "contain"}, fb=fb, size=(320, 200), palette_range=RANGE)
    assert np.all(fb.pixels[:, :30] == 5) and np.all(fb.pixels[:, 290:] == 5)
    assert np.all(fb.pixels[:, 60:260] != 5)
    fb.clear(5)
    _common.draw_once(Image, {"fit": "contain", "tile": True}, fb=fb, size=(320, 200), palette_range=RANGE)
    assert np.all(fb.pixels != 5)


def test_image_from_a_file(tmp_path):
    pygame = pytest.importorskip("pygame")
    rgb = np.zeros((20, 30, 3), dtype=np.uint8)
    rgb[:, :15] = (255, 0, 0)
    rgb[:, 15:] = (0, 0, 255)
    pygame.image.save(pygame.surfarray.make_surface(rgb.transpose(1, 0, 2)), str(tmp_path / "two.png"))
    effect, fb = _common.draw_once(
        Image, {"image": "two.png", "fit": "stretch"}, size=(60, 40), palette_range=RANGE, base_dir=tmp_path
    )
    rgb_out = fb.palette[fb.pixels]
    # the loader scales smoothly, so leave the seam between the halves out
    assert np.all(rgb_out[:, :26] == (255, 0, 0)) and np.all(rgb_out[:, 34:] == (0, 0, 255))


@pytest.mark.parametrize("mode", MODES)
def test_transition_coverage_grows_from_nothing_to_everything(mode):
    covered = []
    for amount in (0.0, 0.25, 0.5, 0.75, 1.0):
        fb = Framebuffer(80, 50)
        fb.clear(0)
        _common.draw_once(Transition, {"mode": mode, "amount": amount}, fb=fb, size=(80, 50), palette_range=(9, 9))
        covered.append(fb.pixels == 9)
    assert not covered[0].any() and covered[-1].all()
    for before, after in pairwise(covered):
        assert np.all(after | ~before), "a covered pixel stays covered"
    if mode.startswith("wipe") or mode in ("dissolve", "blinds"):
        assert covered[2].mean() == pytest.approx(0.5, abs=0.1 if mode == "blinds" else 0.03)


def test_transition_follows_progress_and_reverses():
    fb = draw_effect(Transition, {"mode": "wipe_right"}, t=1.0, duration=4.0, palette_range=(9, 9))
    assert (fb.pixels == 9).mean() == pytest.approx(0.25, abs=0.01)
    fb = draw_effect(Transition, {"mode": "wipe_right", "reverse": True}, t=1.0, duration=4.0, palette_range=(9, 9))
    assert (fb.pixels == 9).mean() == pytest.approx(0.75, abs=0.01)
