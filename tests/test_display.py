"""The presenter: integer layouts, exact scaled pixels, letterbox, overlay, key names."""

import numpy as np
import pygame
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from demokit.bench import parts
from demokit.player import display as dsp
from demokit.player.display import Display, NoDisplayError, fit


def expected_screen(pixels, palette, layout, size):
    """The screen as it must look: black, with ``palette[pixels]`` scaled into the layout."""
    w, h = size
    out = np.zeros((h, w, 3), np.uint8)
    big = np.repeat(np.repeat(palette[pixels], layout.sy, axis=0), layout.sx, axis=1)
    ys, xs = (
        slice(max(layout.y, 0), min(layout.y + layout.height, h)),
        slice(max(layout.x, 0), min(layout.x + layout.width, w)),
    )
    out[ys, xs] = big[ys.start - layout.y : ys.stop - layout.y, xs.start - layout.x : xs.stop - layout.x]
    return out


@pytest.fixture
def frame():
    rng = np.random.default_rng(7)
    return rng.integers(0, 256, (20, 32), dtype=np.uint8), rng.integers(0, 256, (256, 3), dtype=np.uint8)


def test_fit_picks_the_largest_integer_scale_and_centres_it():
    assert fit(320, 200, 1.0, 1920, 1080) == dsp.Layout(5, 5, 160, 40, 1600, 1000)
    assert fit(320, 200, 1.0, 1024, 768) == dsp.Layout(3, 3, 32, 84, 960, 600)
    assert fit(320, 200, 1.0, 1280, 800) == dsp.Layout(4, 4, 0, 0, 1280, 800)


def test_fit_honours_the_pixel_aspect_with_whole_factors():
    # 320x200 meant for a 4:3 screen: pixels are 5/6 as wide as tall.
    lay = fit(320, 200, 5 / 6, 1920, 1080)
    assert (lay.sx, lay.sy) == (4, 5)
    assert abs(lay.width / lay.height / (4 / 3) - 1) < 0.1
    wide = fit(320, 200, 2.0, 1920, 1080)
    assert (wide.sx, wide.sy) == (6, 3)


def test_fit_with_a_scale_uses_it_and_a_too_big_picture_is_shown_one_to_one():
    assert fit(320, 200, 1.0, 1920, 1080, scale=2) == dsp.Layout(2, 2, 640, 340, 640, 400)
    assert fit(640, 480, 1.0, 320, 200) == dsp.Layout(1, 1, -160, -140, 640, 480)


@settings(max_examples=200, deadline=None)
@given(
    st.integers(1, 400),
    st.integers(1, 300),
    st.sampled_from([0.5, 5 / 6, 1.0, 1.2, 2.0]),
    st.integers(1, 2000),
    st.integers(1, 1200),
)
def test_fit_always_fits_when_one_to_one_fits(w, h, aspect, sw, sh):
    lay = fit(w, h, aspect, sw, sh)
    assert lay.sx >= 1 and lay.sy >= 1 and (lay.width, lay.height) == (w * lay.sx, h * lay.sy)
    if w <= sw and h <= sh:
        assert 0 <= lay.x and 0 <= lay.y and lay.x + lay.width <= sw and lay.y + lay.height <= sh
    assert abs((sw - lay.width) - 2 * lay.x) <= 1 and abs((sh - lay.height) - 2 * lay.y) <= 1


@pytest.mark.parametrize("direct", [True, False], ids=["numba", "pygame"])
@pytest.mark.parametrize("window, aspect", [((200, 150), 1.0), ((130, 90), 0.5), ((20, 10), 1.0)])
def test_present_shows_exact_scaled_pixels_in_black_bars(frame, direct, window, aspect):
    pixels, palette = frame
    d = Display(32, 20, pixel_aspect=aspect, fullscreen=False, window_size=window)
    try:
        d._direct = direct
        d.present(pixels, palette)
        assert np.array_equal(d.screenshot(), expected_screen(pixels, palette, d.layout, window))
    finally:
        d.close()


def test_overlay_and_error_are_drawn_and_bars_are_cleared_afterwards(frame):
    pixels, palette = frame
    d = Display(32, 20, fullscreen=False, window_size=(400, 300))
    try:
        plain = expected_screen(pixels, palette, d.layout, (400, 300))
        d.present(pixels, palette, overlay_lines=["1.000s bar 0:2.00"], error_lines=["demo.yaml:3:5: bad"])
        shot = d.screenshot()
        assert not np.array_equal(shot[:20], plain[:20])  # text box at the top
        assert not np.array_equal(shot[-20:], plain[-20:])  # error box at the bottom
        assert shot[-5:, :5, 0].mean() > shot[-5:, :5, 2].mean()  # it is red
        d.present(pixels, palette)
        assert np.array_equal(d.screenshot(), plain)
    finally:
        d.close()


def test_present_rejects_a_frame_of_the_wrong_size(frame):
    d = Display(32, 20, fullscreen=False, window_size=(64, 40))
    try:
        with pytest.raises(ValueError, match="32x20"):
            d.present(np.zeros((10, 10), np.uint8), frame[1])
    finally:
        d.close()


def test_fullscreen_toggle_and_new_picture_size_recompute_the_layout(frame):
    d = Display(32, 20, fullscreen=False, scale=2)
    try:
        assert d.size == (64, 40) and (d.layout.sx, d.layout.sy) == (2, 2)
        d.toggle_fullscreen()
        assert d.fullscreen and d.size == d.desktop
        d.present(*frame)
        d.set_picture(16, 10, 1.0)
        d.present(frame[0][:10, :16], frame[1])
        assert (d.layout.width, d.layout.height) == (16 * d.layout.sx, 10 * d.layout.sy)
        d.toggle_fullscreen()
        assert not d.fullscreen and d.size == (32, 20)
    finally:
        d.close()


def test_poll_names_keys_with_their_modifiers():
    d = Display(32, 20, fullscreen=False, window_size=(64, 40))
    try:
        pygame.event.clear()
        for key, mod in [
            (pygame.K_SPACE, 0),
            (pygame.K_LEFT, pygame.KMOD_LSHIFT),
            (pygame.K_RETURN, pygame.KMOD_LALT),
            (pygame.K_F11, 0),
            (pygame.K_COMMA, 0),
            (pygame.K_PERIOD, 0),
        ]:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key, mod=mod))
        pygame.event.post(pygame.event.Event(pygame.QUIT))
        assert d.poll() == ["space", "shift+left", "alt+return", "f11", ",", ".", "quit"]
    finally:
        d.close()


def test_no_screen_is_a_clear_error(monkeypatch):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(dsp.sys, "platform", "linux")
    with pytest.raises(NoDisplayError, match="DISPLAY"):
        Display(32, 20)


def test_bad_requests_are_refused():
    with pytest.raises(ValueError):
        Display(0, 20)
    with pytest.raises(ValueError):
        Display(32, 20, scale=0)


def test_bench_present_reports_both_paths():
    result = parts.bench_present(32, 20, screen=(160, 100), frames=3)
    assert result["scale"] == 5 and result["direct_ms"] > 0 and result["sdl_ms"] > 0
