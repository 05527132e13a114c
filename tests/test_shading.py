"""Shading tables: nearest colour within a range, and their error against exact shading."""

import numpy as np
import pytest

from demokit import palette as pal
from demokit import shading
from demokit.shading import nearest_indices, shade_table, shaded_colours, table_error


def ramps_palette(steps: int = 32) -> np.ndarray:
    """Eight hue ramps of 32 shades each: a palette built for shading."""
    p = np.zeros((256, 3), dtype=np.uint8)
    hues = [
        (255, 0, 0),
        (0, 255, 0),
        (0, 0, 255),
        (255, 255, 0),
        (0, 255, 255),
        (255, 0, 255),
        (255, 128, 0),
        (255, 255, 255),
    ]
    for i, c in enumerate(hues):
        pal.ramp(p, i * steps, i * steps + steps - 1, (0, 0, 0), c)
    return p


def test_full_intensity_row_maps_each_colour_to_itself():
    p = ramps_palette()
    table = shade_table(p, levels=32)
    assert table.shape == (32, 256) and table.dtype == np.uint8
    same = (p[table[-1]] == p).all(axis=1)
    assert same.all()


def test_zero_level_is_black():
    p = ramps_palette()
    table = shade_table(p, levels=16)
    assert (p[table[0]] == 0).all()


def test_range_restriction_is_respected():
    p = ramps_palette()
    table = shade_table(p, levels=8, lo=64, hi=95)
    assert table.min() >= 64 and table.max() <= 95


def test_error_is_low_on_a_shading_palette_and_high_on_a_poor_one():
    good = ramps_palette()
    err_good = table_error(good, shade_table(good, levels=32), columns=np.arange(0, 256, 32) + 31)
    poor = np.zeros((256, 3), dtype=np.uint8)
    poor[:, 0] = 255
    poor[0] = 0
    err_poor = table_error(poor, shade_table(poor, levels=32), columns=[1])
    assert err_good < 6.0
    assert err_poor > 40.0


def test_overbright_moves_towards_white():
    p = ramps_palette()
    exact = shaded_colours(p, 3, max_intensity=2.0)
    assert tuple(exact[-1, 31]) == (255.0, 255.0, 255.0)


def test_nearest_indices_rejects_bad_range():
    with pytest.raises(ValueError, match="300"):
        nearest_indices(pal.grey(), np.zeros((1, 3)), 0, 300)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_nearest_rows_picks_what_the_numpy_formula_picks(dtype):
    """The kernel replaced broadcast-subtract-square-sum-argmin: same index, ties included."""
    rng = np.random.default_rng(7)
    centres = rng.integers(0, 256, (97, 3)).astype(dtype)
    centres[50] = centres[10]  # a tie: the first one wins
    points = np.concatenate([rng.uniform(0, 255, (3000, 3)), centres[:20] + 0.5, centres[:20]]).astype(dtype)
    expected = np.argmin(((points[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2), axis=1)
    assert np.array_equal(shading.nearest_rows(points, centres), expected)
