"""A picture or a generated texture as a background: fitted, zoomed, moved, tiled.

The picture is squeezed into the clip's palette range once (quantised); a frame maps
every screen pixel back to a source pixel (nearest neighbour) in one kernel pass.
"""

from __future__ import annotations

import math

from demokit.effect import Context, Effect, Frame, Param
from demokit.jit import kernel
from demokit.procedural import palettes, textures

from ._common import load_picture, require_range, setting, texture_params

FITS = ("cover", "contain", "stretch", "none")


@kernel
def _scaled(out, img, x0, y0, sx, sy, tile):
    """out[y, x] = img at ((x - x0)/sx, (y - y0)/sy); outside the picture kept unless tiling."""
    h, w = out.shape
    ih, iw = img.shape
    for y in range(h):
        iy = int(math.floor((y + 0.5 - y0) / sy))
        if tile:
            iy %= ih
        elif iy < 0 or iy >= ih:
            continue
        for x in range(w):
            ix = int(math.floor((x + 0.5 - x0) / sx))
            if tile:
                ix %= iw
            elif ix < 0 or ix >= iw:
                continue
            out[y, x] = img[iy, ix]


class Image(Effect):
    """A background picture (file) or generated texture, fitted to the screen, zoomed, moved.

    Palette: the clip's range holds the picture's colours (at least 2 entries; a picture
    with more colours than the range is quantised).
    """

    name = "image"
    params = {
        **texture_params("marble", "marble"),
        "fit": Param(
            "choice",
            "cover",
            choices=FITS,
            doc="cover: fill the screen; contain: show it all; stretch: exactly the screen; none: 1 pixel per pixel (320-wide units)",
        ),
        "zoom": Param(float, 1.0, min=0.01, max=100.0, doc="extra magnification after fitting"),
        "x": Param(float, 0.5, min=-10.0, max=10.0, doc="where the picture's centre sits, fraction of the width"),
        "y": Param(float, 0.5, min=-10.0, max=10.0, doc="where the picture's centre sits, fraction of the height"),
        "scroll_x": Param(
            float, 0.0, min=-1e4, max=1e4, doc="pixels per second the picture moves right (320-wide units)"
        ),
        "scroll_y": Param(float, 0.0, min=-1e4, max=1e4, doc="pixels per second the picture moves down"),
        "tile": Param(bool, False, doc="repeat the picture to fill the screen"),
    }
    MIN_RANGE = 2

    def setup(self, ctx: Context) -> None:
        lo, hi = require_range(self, ctx.palette_range, self.MIN_RANGE)
        image = setting(ctx, self, "image")
        if image:
            self.pixels, self.colours = palettes.fit_image(load_picture(ctx.asset(image)), lo, hi)
        else:
            self.pixels = textures.to_indices(textures.generate(setting(ctx, self, "texture")), lo, hi)
            self.colours = palettes.colours(setting(ctx, self, "palette"), hi - lo + 1)
        self.lo = lo
        self.fit = setting(ctx, self, "fit")
        self.tile = bool(setting(ctx, self, "tile"))

    def scale(self, width: int, height: int) -> tuple[float, float]:
        """Screen pixels per picture pixel along x and y for the fit mode."""
        ih, iw = self.pixels.shape
        fx, fy = width / iw, height / ih
        if self.fit == "stretch":
            return fx, fy
        s = {"cover": max(fx, fy), "contain": min(fx, fy), "none": width / 320.0}[self.fit]
        return s, s

    def draw(self, frame: Frame) -> None:
        p, fb = frame.params, frame.fb
        sx, sy = self.scale(fb.width, fb.height)
        zoom = float(p["zoom"])
        sx, sy = sx * zoom, sy * zoom
        unit = fb.width / 320.0
        ih, iw = self.pixels.shape
        cx = float(p["x"]) * fb.width + float(p["scroll_x"]) * unit * frame.local
        cy = float(p["y"]) * fb.height + float(p["scroll_y"]) * unit * frame.local
        fb.palette[self.lo : self.lo + len(self.colours)] = self.colours
        _scaled(fb.pixels, self.pixels, cx - iw * sx / 2.0, cy - ih * sy / 2.0, sx, sy, self.tile)


EFFECTS = [Image]
