"""Scene palette, shade table and per-material looks."""

from pathlib import Path

import numpy as np
import pytest

from demokit.engine.materials import build, match_textures


def texture(colours, seed=0):
    rng = np.random.default_rng(seed)
    pal = np.zeros((256, 3), np.uint8)
    pal[: len(colours)] = colours
    return rng.integers(0, len(colours), (256, 256)).astype(np.uint8), pal


def test_textured_palette_keeps_texture_colours_exact_and_adds_dark_tones():
    tex = texture([(250, 10, 10), (10, 250, 10), (10, 10, 250), (200, 200, 200)])
    m = build(["A"], {"A": tex}, None, "texture_gouraud")
    look = m.look("A")
    # the remapped texture shows the same colours as the original
    assert np.array_equal(m.palette[look.texture], tex[1][tex[0]])
    # the darkest shade of red is dark and reddish, not the background slot by accident
    dark = m.palette[m.shade_table[8, look.texture[tex[0] == 0][0]]].astype(int)
    assert dark.sum() < 250 and dark[0] >= dark[1]
    assert m.shade_table.shape == (64, 256) and m.shade_table[-1, look.texture[0, 0]] == look.texture[0, 0]


def test_many_colours_are_quantised_into_the_palette_range():
    rng = np.random.default_rng(5)
    tex_a = (rng.integers(0, 256, (256, 256)).astype(np.uint8), rng.integers(0, 256, (256, 3)).astype(np.uint8))
    tex_b = (rng.integers(0, 256, (256, 256)).astype(np.uint8), rng.integers(0, 256, (256, 3)).astype(np.uint8))
    m = build(["A", "B"], {"A": tex_a, "B": tex_b}, None, "texture_persp", palette_range=(64, 127))
    for name, tex in (("A", tex_a), ("B", tex_b)):
        t = m.look(name).texture
        assert t.min() >= 64 and t.max() <= 127
        err = np.abs(m.palette[t].astype(int) - tex[1][tex[0]].astype(int)).mean()
        assert err < 40  # 512 random colours in 63 slots: close, not exact
    assert m.shade_table.min() >= 64 and m.shade_table.max() <= 127
    pal = np.zeros((256, 3), np.uint8)
    m.install(pal)
    assert not pal[:64].any() and not pal[128:].any()


def test_untextured_modes_get_a_ramp_per_material():
    m = build(["red", "blue"], {}, None, "gouraud")
    red, blue = m.look("red").color, m.look("blue").color
    assert red != blue
    for c in (red, blue):
        full = m.palette[m.shade_table[-1, c]].astype(int)
        half = m.palette[m.shade_table[32, c]].astype(int)
        assert np.allclose(half, full / 2, atol=12)  # a ramp: half intensity ≈ half colour
    assert m.palette[m.background].tolist() == [0, 0, 0]


def test_background_slot_has_the_requested_colour():
    m = build(["x"], {}, None, "flat", background=(10, 20, 30))
    assert m.palette[m.background].tolist() == [10, 20, 30]


def test_untextured_material_in_a_texture_mode_gets_a_solid_texture():
    tex = texture([(250, 250, 0), (0, 0, 0)])
    m = build(["T", "plain"], {"T": tex}, None, "texture_affine")
    solid = m.look("plain").texture
    assert solid is not None and len(np.unique(solid)) == 1


def test_unknown_material_uses_the_default_look():
    m = build(["a"], {}, None, "gouraud")
    assert m.look("nope") == m.default and m.look(None) == m.default


def test_bad_palette_range_is_refused():
    with pytest.raises(ValueError):
        build(["a"], {}, None, "gouraud", palette_range=(10, 12))


def test_images_match_materials_by_name():
    mats = ["SAND TEXTURE", "MARBLE- BENEDITI", "BRUSHED METAL", "SKY TEXTURE"]
    named, default = match_textures(
        mats,
        {"sky texture": Path("clouds.png")},
        [Path("SAND.BMP"), Path("BENEDETI.BMP"), Path("METAL7.BMP"), Path("other.bmp")],
    )
    assert named == {
        "SKY TEXTURE": Path("clouds.png"),
        "SAND TEXTURE": Path("SAND.BMP"),
        "MARBLE- BENEDITI": Path("BENEDETI.BMP"),
        "BRUSHED METAL": Path("METAL7.BMP"),
    }
    assert default == Path("other.bmp")
