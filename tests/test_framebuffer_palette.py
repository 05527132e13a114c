"""Framebuffer, palette helpers and the 8-bit PNG writer."""

import numpy as np
import pytest

from demokit import palette as pal
from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.pngio import encode_indexed, read_indexed, write_indexed


def test_framebuffer_defaults_and_rgb():
    fb = Framebuffer()
    assert fb.pixels.shape == (200, 320) and fb.pixels.dtype == np.uint8
    assert fb.zbuf.shape == (200, 320) and fb.zbuf.dtype == np.float32
    fb.palette[7] = (10, 20, 30)
    fb.clear(7)
    assert (fb.to_rgb() == (10, 20, 30)).all()


def test_framebuffer_rejects_empty_size():
    with pytest.raises(ValueError, match="0x5"):
        Framebuffer(0, 5)


def test_ramp_and_gradient_hit_their_stops():
    p = pal.grey()
    pal.ramp(p, 10, 20, (0, 0, 0), (200, 100, 50))
    assert tuple(p[10]) == (0, 0, 0) and tuple(p[20]) == (200, 100, 50)
    assert tuple(p[15]) == (100, 50, 25)
    assert tuple(p[9]) == (9, 9, 9) and tuple(p[21]) == (21, 21, 21)
    pal.gradient(p, 0, 4, [(0.0, (0, 0, 0)), (0.5, (255, 0, 0)), (1.0, (255, 255, 255))])
    assert tuple(p[2]) == (255, 0, 0)


def test_fade_flash_and_rotate_leave_input_untouched():
    p = pal.grey()
    before = p.copy()
    assert (pal.fade(p, (255, 0, 0), 1.0) == (255, 0, 0)).all()
    assert (pal.fade(p, (255, 0, 0), 0.0) == p).all()
    half = pal.flash(p, 0.5, start=0, end=0)
    assert tuple(half[0]) == (128, 128, 128) and (half[1:] == p[1:]).all()
    r = pal.rotate(p, 10, 12, 1)
    assert [r[i, 0] for i in (10, 11, 12)] == [12, 10, 11]
    assert (p == before).all()


def test_parse_colour():
    assert pal.parse_colour("#ff8000") == (255, 128, 0)
    with pytest.raises(ValueError, match="#rrggbb"):
        pal.parse_colour("#ff80")


def test_png_round_trip_keeps_indices_and_palette(tmp_path):
    rng = np.random.default_rng(1)
    pixels = rng.integers(0, 256, (13, 17), dtype=np.uint8)
    palette = rng.integers(0, 256, (256, 3), dtype=np.uint8)
    out = tmp_path / "f.png"
    write_indexed(out, pixels, palette)
    got_pixels, got_palette = read_indexed(out)
    assert (got_pixels == pixels).all() and (got_palette == palette).all()
    assert list(tmp_path.iterdir()) == [out]


def test_png_is_readable_by_pygame(tmp_path):
    pygame = pytest.importorskip("pygame")
    pixels = np.arange(6 * 4, dtype=np.uint8).reshape(4, 6)
    palette = pal.grey()
    palette[5] = (1, 2, 3)
    out = tmp_path / "f.png"
    out.write_bytes(encode_indexed(pixels, palette))
    surf = pygame.image.load(str(out))
    assert surf.get_size() == (6, 4)
    assert tuple(surf.get_at((5, 0)))[:3] == (1, 2, 3)


def test_read_rejects_non_png(tmp_path):
    bad = tmp_path / "x.png"
    bad.write_bytes(b"GIF89a")
    with pytest.raises(InputError, match="x.png.*signature"):
        read_indexed(bad)


def test_png_gets_ordinary_file_permissions(tmp_path):
    out = tmp_path / "f.png"
    write_indexed(out, np.zeros((2, 2), dtype=np.uint8), pal.grey())
    assert out.stat().st_mode & 0o777 == 0o666 & ~_umask()


def test_a_failed_write_leaves_nothing_and_keeps_the_old_file(tmp_path):
    from demokit import atomic

    out = tmp_path / "keep.txt"
    out.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic.replacing(out) as tmp:
            tmp.write_text("half")
            raise RuntimeError("disk full")
    assert out.read_text() == "old" and list(tmp_path.iterdir()) == [out]


def _umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


@pytest.mark.parametrize("n_threads", (1, 2))
def test_a_deferred_clear_reaches_every_row_a_draw_does_not_cover(n_threads, monkeypatch):
    """Clears are applied by the next batch, band by band: the rows the triangle misses are
    cleared too, and the frame equals clearing first."""
    from demokit.raster import api, draw_triangles, threads

    monkeypatch.setattr(api, "MIN_TRIANGLES_THREADED", 0)
    monkeypatch.setattr(api, "MIN_AREA_THREADED", 0)
    monkeypatch.setattr(threads, "_count", None)
    threads.configure(n_threads)
    frames = []
    for deferred in (True, False):
        fb = Framebuffer(64, 40)
        fb.pixels[:] = 200
        fb.zbuf[:] = 5.0  # nearer than the triangle: only a cleared depth lets it through
        fb.clear(7)
        fb.clear_z()
        if not deferred:
            assert (fb.pixels == 7).all() and (fb.zbuf == 0).all()  # reading applies the clears
        drawn = draw_triangles(fb, [[2, 2], [20, 2], [2, 12]], [1.0, 1.0, 1.0], [[0, 1, 2]], "flat", color=99)
        frames.append((drawn, fb.pixels.copy(), fb.zbuf.copy()))
    (drawn, pixels, zbuf), eager = frames
    assert drawn > 50
    assert drawn == eager[0] and np.array_equal(pixels, eager[1]) and np.array_equal(zbuf, eager[2])
    assert set(np.unique(pixels)) == {7, 99} and (pixels[20:] == 7).all() and (zbuf[20:] == 0).all()


def test_a_pending_clear_is_applied_when_read_or_when_nothing_is_drawn():
    from demokit.raster import draw_triangles

    fb = Framebuffer(8, 4)
    fb.pixels[:] = 1
    fb.clear(3)
    assert draw_triangles(fb, np.zeros((0, 2)), np.zeros(0), np.zeros((0, 3), int), "flat") == 0
    assert (fb.pixels == 3).all()
    fb.zbuf[:] = 2.0
    fb.clear_z()
    assert (fb.zbuf == 0).all()
    with pytest.raises(ValueError, match="palette index 0..255, got 300"):
        fb.clear(300)
