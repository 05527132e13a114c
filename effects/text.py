"""Titles, credits and scrollers in demokit's own bitmap font, or in a font file.

The text is rendered once to a mask (per visible length) and blitted by a kernel that
scales it by any factor (nearest texel) and can bend it along a sine wave, the
demoscene's sine scroller. Sizes are in 320-pixel-wide units, so a title looks the same
at every output size. With ``font: FILE.ttf`` (OTF, BDF …) FreeType rasterises the text
at the output's own pixel size, kerned, and its anti-aliasing levels become a ramp of
palette entries from ``paper`` to ``ink``.
"""

from __future__ import annotations

import math

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.jit import kernel
from demokit.procedural import font

from ._common import colour, require_range, setting
from ._truetype import FONT_SUFFIXES, line_levels, native_size, open_font

MODES = ("static", "typewriter", "scroll_up", "scroll_left")
ALIGN = ("left", "centre", "right")


@kernel
def _blit(out, mask, x0, y0, scale, index, ramp, amp, freq, phase):
    """Set ``out`` to ``index`` where the scaled, wave-bent ``mask`` has ink (with ``ramp``,
    to ``index + level - 1`` for a mask of anti-aliasing levels); clipped."""
    h, w = out.shape
    mh, mw = mask.shape
    xa = max(int(math.floor(x0)), 0)
    xb = min(int(math.ceil(x0 + mw * scale)), w)
    for x in range(xa, xb):
        mx = int(math.floor((x + 0.5 - x0) / scale))
        if mx < 0 or mx >= mw:
            continue
        top = y0 + amp * math.sin(freq * x + phase)
        ya = max(int(math.floor(top)), 0)
        yb = min(int(math.ceil(top + mh * scale)), h)
        for y in range(ya, yb):
            my = int(math.floor((y + 0.5 - top) / scale))
            if 0 <= my < mh and mask[my, mx]:
                out[y, x] = index + mask[my, mx] - 1 if ramp else index


class Text(Effect):
    """Text in the project's bitmap font or a TTF/OTF/BDF font: static, typed out, or
    scrolling, optionally on a sine wave.

    Palette: entry ``lo + colour`` is the ink (written from ``ink``), entry ``lo + colour + 1``
    the drop shadow when ``shadow`` is on. Needs ``colour + 1`` entries (``colour + 2``
    with a shadow). With a font file the ink is a ramp of ``levels`` entries from
    ``lo + colour`` (faintest, near ``paper``) to ``lo + colour + levels - 1`` (``ink``),
    the shadow entry after it.
    """

    name = "text"
    params = {
        "text": Param(str, "DEMOKIT", doc="the text; \\n starts a new line"),
        "x": Param(float, 0.5, min=-10.0, max=10.0, doc="anchor x as a fraction of the width"),
        "y": Param(
            float, 0.5, min=-10.0, max=10.0, doc="anchor y (the block's vertical centre) as a fraction of the height"
        ),
        "scale": Param(float, 2.0, min=0.25, max=64.0, doc="font pixel size in pixels of a 320-wide screen"),
        "align": Param("choice", "centre", choices=ALIGN, doc="which side of each line sits on the anchor"),
        "colour": Param(int, 0, min=0, max=254, doc="ink index as an offset into the clip's palette range"),
        "ink": Param("colour", "#ffffff", doc="colour written to the ink entry"),
        "shadow": Param(bool, True, doc="draw a drop shadow one font pixel down-right"),
        "shadow_ink": Param("colour", "#000000", doc="colour of the shadow entry"),
        "mode": Param(
            "choice", "static", choices=MODES, doc="static, typewriter, scroll_up (credits) or scroll_left (scroller)"
        ),
        "cps": Param(float, 12.0, min=0.1, max=1000.0, doc="typewriter: characters per second"),
        "speed": Param(float, 30.0, min=-2000.0, max=2000.0, doc="scroll modes: pixels per second (320-wide units)"),
        "line_gap": Param(
            int, 3, min=0, max=64, doc="gap between lines: bitmap-font pixels (with a font file: 320-wide pixels)"
        ),
        "wave": Param(float, 0.0, min=-200.0, max=200.0, doc="sine wave amplitude in pixels (320-wide units)"),
        "wavelength": Param(float, 80.0, min=1.0, max=10000.0, doc="sine wave length in pixels"),
        "wave_speed": Param(float, 1.0, min=-100.0, max=100.0, doc="sine waves per second"),
        "font": Param(
            "path", None, doc="a TTF, OTF or BDF font file (none: the built-in bitmap font)", suffixes=FONT_SUFFIXES
        ),
        "size": Param(float, 16.0, min=2.0, max=1000.0, doc="font file: pixel size on a 320-wide screen"),
        "levels": Param(int, 8, min=2, max=64, doc="font file: anti-aliasing levels (palette entries of the ramp)"),
        "paper": Param("colour", "#000000", doc="font file: colour the ramp fades from (what the text is over)"),
    }

    def setup(self, ctx: Context) -> None:
        self.shadow = bool(setting(ctx, self, "shadow"))
        offset = int(setting(ctx, self, "colour"))
        font_path = setting(ctx, self, "font")
        self.font = open_font(str(ctx.asset(font_path))) if font_path else None
        self.levels = int(setting(ctx, self, "levels")) if self.font else 1
        lo, _ = require_range(self, ctx.palette_range, offset + self.levels + self.shadow)
        self.ink_index = lo + offset
        self.ink = colour(setting(ctx, self, "ink"), "ink")
        self.ramp = _ramp(colour(setting(ctx, self, "paper"), "paper"), self.ink, self.levels)
        self.shadow_ink = colour(setting(ctx, self, "shadow_ink"), "shadow_ink")
        self.text = str(setting(ctx, self, "text")).replace("\\n", "\n")
        self.mode = setting(ctx, self, "mode")
        self.align = setting(ctx, self, "align")
        # alignment uses the finished lines, so typed text does not slide sideways
        self.widths = [font.text_width(line) for line in self.text.split("\n")]
        self._masks: dict[tuple, list[np.ndarray]] = {}
        self._font_layout: dict[float, tuple[list[int], int]] = {}

    def _lines(self, visible: int, size: float = 0.0) -> list[np.ndarray]:
        if (visible, size) not in self._masks:
            text = self.text[:visible]
            masks = line_levels(self.font, text.split("\n"), size, self.levels)[0] if self.font else None
            self._masks = {(visible, size): masks if masks is not None else font.line_masks(text)}
        return self._masks[visible, size]

    def _layout(self, px: float) -> tuple[list[int], float, float, float]:
        """(finished line widths, line height, draw scale, font size): alignment uses the whole
        text, measured from its masks (which :meth:`_lines` then reuses when all is shown)."""
        if self.font is None:
            return self.widths, float(font.HEIGHT), px, 0.0
        size, scale = native_size(self.font, px)
        if size not in self._font_layout:
            masks = self._lines(len(self.text), size)
            self._font_layout = {size: ([m.shape[1] for m in masks], masks[0].shape[0])}
        widths, height = self._font_layout[size]
        return widths, float(height), scale, size

    def draw(self, frame: Frame) -> None:
        p, fb = frame.params, frame.fb
        unit = fb.width / 320.0
        px = float(p["size"] if self.font else p["scale"]) * unit
        widths, height, scale, size = self._layout(px)
        gap = int(p["line_gap"]) * (unit if self.font else scale)
        visible = len(self.text)
        if self.mode == "typewriter":
            visible = min(int(frame.local * float(p["cps"])), visible)
        lines = self._lines(visible, size)
        pitch = height * scale + gap
        block = pitch * len(self.text.split("\n")) - gap
        ax, ay = float(p["x"]) * fb.width, float(p["y"]) * fb.height - block / 2.0
        moved = float(p["speed"]) * unit * frame.local
        if self.mode == "scroll_up":
            ay -= moved
        elif self.mode == "scroll_left":
            ax -= moved
        amp = float(p["wave"]) * unit
        freq = 2 * math.pi / (float(p["wavelength"]) * unit)
        phase = 2 * math.pi * float(p["wave_speed"]) * frame.local
        fb.palette[self.ink_index : self.ink_index + self.levels] = self.ramp
        shadow_index = self.ink_index + self.levels
        if self.shadow:
            fb.palette[shadow_index] = self.shadow_ink
        drop = max(1.0, round(px / 12.0)) if self.font else scale
        for i, mask in enumerate(lines):
            x = ax - {"left": 0.0, "centre": 0.5, "right": 1.0}[self.align] * widths[i] * scale
            y = ay + i * pitch
            if self.shadow:
                _blit(fb.pixels, mask, x + drop, y + drop, scale, shadow_index, False, amp, freq, phase - freq * drop)
            _blit(fb.pixels, mask, x, y, scale, self.ink_index, self.font is not None, amp, freq, phase)


def _ramp(paper: tuple[int, int, int], ink: tuple[int, int, int], levels: int) -> np.ndarray:
    """``levels`` colours from just above ``paper`` up to ``ink`` (entry k: (k+1)/levels)."""
    k = (np.arange(1, levels + 1) / levels)[:, None]
    return np.rint(np.array(paper) + k * (np.array(ink) - np.array(paper))).astype(np.uint8)


EFFECTS = [Text]
