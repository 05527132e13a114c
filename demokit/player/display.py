"""Show an 8-bit framebuffer in a pygame window: crisp integer scaling, letterbox, overlay.

The only module that presents with pygame. A frame is scaled by whole numbers only
(``sx`` × ``sy`` screen pixels per framebuffer pixel, chosen so ``sx / sy`` matches the
pixel aspect), centred, with black bars around it. On a 32-bit screen one numba pass does
the palette lookup and the scaling straight into the window surface; other screens take
pygame's 8-bit ``Surface`` + ``set_palette`` + ``transform.scale`` path. Both give the
same pixels. Keys come back as short names (``"space"``, ``"shift+left"``, ``"alt+return"``)
so the player can be driven by plain strings in tests.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402

from demokit.jit import kernel

#: Largest tolerated mismatch between the chosen ``sx / sy`` and the pixel aspect (10 %).
ASPECT_TOLERANCE = math.log(1.1)
#: SDL drivers that show nothing: used only when SDL_VIDEODRIVER asks for them (tests).
HEADLESS_DRIVERS = ("dummy", "offscreen")
#: A window (not fullscreen) without ``scale`` uses at most this share of the desktop.
WINDOW_SHARE = 0.9


class NoDisplayError(RuntimeError):
    """No screen to open a window on (no X11/Wayland session, or SDL found no video driver)."""


def _check_for_screen() -> None:
    """On Linux, no DISPLAY, no WAYLAND_DISPLAY and no chosen SDL driver means no screen."""
    env = os.environ
    if sys.platform.startswith("linux") and not (
        env.get("DISPLAY") or env.get("WAYLAND_DISPLAY") or env.get("SDL_VIDEODRIVER")
    ):
        raise NoDisplayError("no screen found (neither DISPLAY nor WAYLAND_DISPLAY is set)")


@dataclass(frozen=True)
class Layout:
    """Where the picture goes on the screen: integer factors and the centred rectangle."""

    sx: int
    sy: int
    x: int
    y: int
    width: int
    height: int

    @property
    def rect(self) -> tuple[int, int, int, int]:
        return self.x, self.y, self.width, self.height


def factors(pixel_aspect: float, scale: int) -> tuple[int, int]:
    """Integer (sx, sy) for a vertical factor ``scale``: ``sx ≈ scale × pixel_aspect``."""
    return max(1, round(scale * pixel_aspect)), scale


def fit(width: int, height: int, pixel_aspect: float, screen_w: int, screen_h: int, scale: int | None = None) -> Layout:
    """The largest integer scaling of a ``width``×``height`` picture that fits the screen.

    ``pixel_aspect`` is one pixel's width over its height (320×200 shown 4:3 has 5/6).
    Candidates whose ``sx / sy`` is within 10 % of it win over bigger ones that are not;
    with ``scale`` the vertical factor is given (and ``sx`` follows the aspect). A picture
    larger than the screen is shown 1:1, centred and cropped.
    """
    if scale is not None:
        sx, sy = factors(pixel_aspect, scale)
    else:
        # Per vertical factor only two horizontal ones matter: the widest within the
        # tolerance (most area) and the nearest to the aspect (least error).
        max_sx, stretch = max(1, screen_w // width), math.exp(ASPECT_TOLERANCE)
        options = [
            (min(max_sx, max(1, x)), y)
            for y in range(1, max(1, screen_h // height) + 1)
            for x in (math.floor(y * pixel_aspect * stretch), round(y * pixel_aspect))
        ]

        def error(c: tuple[int, int]) -> float:
            return abs(math.log(c[0] / c[1] / pixel_aspect))

        good = [c for c in options if error(c) <= ASPECT_TOLERANCE]
        if good:
            sx, sy = max(good, key=lambda c: (c[0] * c[1], -error(c)))
        else:
            sx, sy = min(options, key=lambda c: (error(c), -c[0] * c[1]))
    w, h = width * sx, height * sy
    return Layout(sx, sy, (screen_w - w) // 2, (screen_h - h) // 2, w, h)


@kernel
def _scale_into(pixels, lut, out, x0, y0, sx, sy):
    """Write ``lut[pixels]`` scaled by (sx, sy) into ``out`` at (x0, y0), clipped to ``out``."""
    h, w = pixels.shape
    oh, ow = out.shape
    xa = max(x0, 0)
    xb = min(x0 + w * sx, ow)
    ya = max(y0, 0)
    yb = min(y0 + h * sy, oh)
    if xa >= xb or ya >= yb:
        return
    last = -1
    for oy in range(ya, yb):
        src = (oy - y0) // sy
        if src == last:
            out[oy, xa:xb] = out[oy - 1, xa:xb]
            continue
        last = src
        row = pixels[src]
        for x in range((xa - x0) // sx, (xb - 1 - x0) // sx + 1):
            c = lut[row[x]]
            for ox in range(max(x0 + x * sx, xa), min(x0 + x * sx + sx, xb)):
                out[oy, ox] = c


def _warm_up() -> None:
    """Compile (or load) the kernel on scratch arrays: a compiling call keeps its arguments
    alive for a while, and the screen's buffer must not stay locked (pygame refuses blits)."""
    _scale_into(np.zeros((1, 1), np.uint8), np.zeros(256, np.uint32), np.zeros((1, 1), np.uint32), 0, 0, 1, 1)


def key_name(event: pygame.event.Event) -> str:
    """A key press as ``[ctrl+][alt+][shift+]name`` with pygame's key names (``"f11"``, ``","``)."""
    mods = [
        m
        for m, bit in (("ctrl", pygame.KMOD_CTRL), ("alt", pygame.KMOD_ALT), ("shift", pygame.KMOD_SHIFT))
        if event.mod & bit
    ]
    return "+".join(mods + [pygame.key.name(event.key)])


class Display:
    """A window (fullscreen by default) showing ``width``×``height`` 8-bit frames.

    ``present(pixels, palette)`` shows a frame; ``overlay_lines`` are drawn top-left in a
    dark box, ``error_lines`` bottom-left in a red one (the player's hot-reload errors).
    ``poll()`` returns key names and ``"quit"`` for the window's close button.
    ``window_size`` asks for a window of exactly that size instead (picture letterboxed).
    """

    def __init__(
        self,
        width: int,
        height: int,
        pixel_aspect: float = 1.0,
        fullscreen: bool = True,
        scale: int | None = None,
        title: str = "",
        window_size: tuple[int, int] | None = None,
    ) -> None:
        if width < 1 or height < 1 or pixel_aspect <= 0 or (scale is not None and scale < 1):
            raise ValueError(f"bad display request {width}x{height}, pixel aspect {pixel_aspect}, scale {scale}")
        self.width, self.height, self.pixel_aspect, self.scale = width, height, pixel_aspect, scale
        self.window_size = window_size
        _check_for_screen()
        try:
            pygame.display.init()
            pygame.font.init()
            desktop = pygame.display.get_desktop_sizes()
        except pygame.error as e:
            raise NoDisplayError(f"no display available ({e})") from e
        driver = pygame.display.get_driver()
        if driver in HEADLESS_DRIVERS and os.environ.get("SDL_VIDEODRIVER", "").lower() != driver:
            pygame.display.quit()
            raise NoDisplayError(f"no screen found (SDL fell back to its {driver!r} driver)")
        if not desktop:
            raise NoDisplayError("no display available (SDL reports no screens)")
        self.desktop = desktop[0]
        self.title = title or "demokit"
        self._new_picture_surface()
        self._font: pygame.font.Font | None = None
        _warm_up()
        self.fullscreen = fullscreen
        self._set_mode()

    # -- window management --------------------------------------------------------
    def _set_mode(self) -> None:
        try:
            if self.fullscreen:
                self.screen = pygame.display.set_mode((0, 0), pygame.FULLSCREEN)
            elif self.window_size is not None:
                self.screen = pygame.display.set_mode(self.window_size)
            else:
                sw, sh = self.desktop
                lay = fit(
                    self.width,
                    self.height,
                    self.pixel_aspect,
                    int(sw * WINDOW_SHARE),
                    int(sh * WINDOW_SHARE),
                    self.scale,
                )
                self.screen = pygame.display.set_mode((lay.width, lay.height))
        except pygame.error as e:
            raise NoDisplayError(f"cannot open a window ({e})") from e
        pygame.display.set_caption(self.title)
        sw, sh = self.screen.get_size()
        self.layout = fit(self.width, self.height, self.pixel_aspect, sw, sh, self._scale_that_fits(sw, sh))
        self._direct = self.screen.get_bytesize() == 4
        self._dirty = True
        self._font = None
        pygame.mouse.set_visible(not self.fullscreen)

    def _scale_that_fits(self, sw: int, sh: int) -> int | None:
        """``--scale`` if its picture fits the screen, else None (the best fit is chosen)."""
        if self.scale is None:
            return None
        sx, sy = factors(self.pixel_aspect, self.scale)
        return self.scale if sx * self.width <= sw and sy * self.height <= sh else None

    def set_picture(self, width: int, height: int, pixel_aspect: float = 1.0) -> None:
        """Show frames of another size or pixel aspect from now on (a reloaded script)."""
        if (width, height, pixel_aspect) == (self.width, self.height, self.pixel_aspect):
            return
        self.width, self.height, self.pixel_aspect = width, height, pixel_aspect
        self._new_picture_surface()
        self._set_mode()

    def _new_picture_surface(self) -> None:
        """The 8-bit surface of the pygame path; it shares memory with ``_pixels8``."""
        self._pixels8 = np.zeros((self.height, self.width), dtype=np.uint8)
        # an ndarray exports the buffer protocol; pygame's stub asks for the 3.12 Buffer type
        self._surface8 = pygame.image.frombuffer(self._pixels8, (self.width, self.height), "P")  # type: ignore[arg-type]

    @property
    def refresh_rate(self) -> int:
        """The screen's refresh rate in Hz (60 when SDL does not know)."""
        rate = pygame.display.get_current_refresh_rate()
        return rate if rate > 0 else 60

    def toggle_fullscreen(self) -> None:
        """Switch between fullscreen and a window (a new mode; the layout is recomputed)."""
        self.fullscreen = not self.fullscreen
        self._set_mode()

    @property
    def size(self) -> tuple[int, int]:
        """The screen (or window) size in pixels."""
        return self.screen.get_size()

    # -- drawing ----------------------------------------------------------------
    def present(
        self,
        pixels: np.ndarray,
        palette: np.ndarray,
        overlay_lines: list[str] | None = None,
        error_lines: list[str] | None = None,
        decorate: Callable[[pygame.Surface], None] | None = None,
    ) -> None:
        """Scale ``pixels`` ((H, W) uint8 indices) with ``palette`` ((256, 3)) to the screen;
        ``decorate`` may draw more overlay onto the screen (the audio bars)."""
        if pixels.shape != (self.height, self.width):
            raise ValueError(f"frame is {pixels.shape[1]}x{pixels.shape[0]}, display is {self.width}x{self.height}")
        if self._dirty:
            self.screen.fill((0, 0, 0))
        self._blit(np.ascontiguousarray(pixels, dtype=np.uint8), np.asarray(palette, dtype=np.uint8))
        self._dirty = bool(overlay_lines or error_lines)
        if overlay_lines:
            self._text_box(overlay_lines, top=True, fg=(255, 255, 255), bg=(0, 0, 0, 170))
        if decorate is not None:
            decorate(self.screen)
            self._dirty = True
        if error_lines:
            self._text_box(error_lines, top=False, fg=(255, 255, 255), bg=(150, 0, 0, 210))
        pygame.display.flip()

    def _blit(self, pixels: np.ndarray, palette: np.ndarray) -> None:
        lay = self.layout
        if self._direct:
            lut = self._lut(palette)
            buf = self.screen.get_buffer()
            try:
                # a BufferProxy exports the buffer protocol; numpy's stub does not know the type
                out = np.frombuffer(buf, dtype=np.uint32).reshape(  # type: ignore[call-overload]
                    self.screen.get_height(), self.screen.get_pitch() // 4
                )
                _scale_into(pixels, lut, out, lay.x, lay.y, lay.sx, lay.sy)
                del out
            finally:
                del buf
        else:
            self._surface8.set_palette(palette)
            self._pixels8[:] = pixels
            big = pygame.transform.scale(self._surface8, (lay.width, lay.height))
            self.screen.blit(big, (lay.x, lay.y))

    def _lut(self, palette: np.ndarray) -> np.ndarray:
        """Palette entries as the screen's 32-bit pixel values (its masks and shifts)."""
        (rl, gl, bl, _), (rs, gs, bs, _) = self.screen.get_losses(), self.screen.get_shifts()
        p = palette.astype(np.uint32)
        return ((p[:, 0] >> rl) << rs) | ((p[:, 1] >> gl) << gs) | ((p[:, 2] >> bl) << bs)

    def _text_box(self, lines: list[str], top: bool, fg: tuple[int, int, int], bg: tuple[int, int, int, int]) -> None:
        if self._font is None:
            self._font = pygame.font.Font(None, max(16, self.screen.get_height() // 36))
        rendered = [self._font.render(line, True, fg) for line in lines]
        pad = 6
        w = min(self.screen.get_width(), max(r.get_width() for r in rendered) + 2 * pad)
        h = sum(r.get_height() for r in rendered) + 2 * pad
        box = pygame.Surface((w, h), pygame.SRCALPHA)
        box.fill(bg)
        y = pad
        for r in rendered:
            box.blit(r, (pad, y))
            y += r.get_height()
        self.screen.blit(box, (0, 0 if top else self.screen.get_height() - h))

    # -- input and teardown --------------------------------------------------------
    def poll(self) -> list[str]:
        """Key presses since the last call, as names; ``"quit"`` when the window is closed."""
        names: list[str] = []
        for event in pygame.event.get():
            if event.type == pygame.QUIT:
                names.append("quit")
            elif event.type == pygame.KEYDOWN:
                names.append(key_name(event))
            elif event.type in (pygame.WINDOWEXPOSED, pygame.WINDOWSIZECHANGED):
                self._dirty = True
        return names

    def screenshot(self) -> np.ndarray:
        """What the screen shows now, as an (H, W, 3) uint8 RGB array."""
        return pygame.surfarray.array3d(self.screen).transpose(1, 0, 2).copy()

    def close(self) -> None:
        pygame.display.quit()
