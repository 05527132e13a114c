"""Size-like and index arguments of the rasterizer are refused before anything is allocated."""

import warnings

import numpy as np
import pytest

from demokit.framebuffer import Framebuffer
from demokit.raster import Projection, draw_mesh, draw_triangles
from demokit.raster.api import MAX_SPAN

XY = np.array([[2.0, 2.0], [30.0, 4.0], [10.0, 25.0]])
TRI = [[0, 1, 2]]


def _draw(**kw) -> tuple[int, Framebuffer]:
    fb = Framebuffer(32, 32)
    return draw_triangles(fb, XY, np.ones(3), TRI, "flat", **kw), fb


@pytest.mark.parametrize("span", [0, -1, MAX_SPAN + 1, 2**31, 10**9, 2.5, np.float64(8.0), "16"])
def test_span_outside_its_range_is_refused(span):
    with pytest.raises(ValueError, match=f"span must be a whole number of pixels from 1 to {MAX_SPAN}"):
        _draw(span=span)


def test_span_limits_themselves_draw():
    drawn = [_draw(span=s, color=7)[0] for s in (1, np.int64(8), MAX_SPAN)]
    assert drawn[0] > 0 and drawn.count(drawn[0]) == 3


@pytest.mark.parametrize(
    "color", [np.array([np.nan]), np.nan, np.array([3.5]), np.array([-1.0]), np.array([np.inf]), 256, "7"]
)
def test_colours_must_be_whole_palette_indices(color):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the old path cast nan with a RuntimeWarning
        with pytest.raises(ValueError, match="color must be palette indices, whole numbers 0..255"):
            _draw(color=color)


def test_whole_float_and_integer_colours_still_draw():
    for color in (np.array([9.0]), 9, np.array([9], np.int64)):
        _, fb = _draw(color=color)
        assert set(np.unique(fb.pixels)) == {0, 9}


def test_draw_mesh_checks_span_too():
    fb = Framebuffer(32, 32)
    xyz = np.array([[-1.0, -1.0, 5.0], [1.0, -1.0, 5.0], [0.0, 1.0, 5.0]])
    with pytest.raises(ValueError, match="span"):
        draw_mesh(fb, xyz, TRI, "flat", Projection.for_screen(32, 32), span=2**31)
