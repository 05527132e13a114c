"""The rotozoomer: a 256×256 texture rotated and scaled across the whole screen.

Per pixel the texture coordinate is an affine function of (x, y), so the kernel walks
u, v by two constant steps along a row and two along a column: no multiplies inside.
"""

from __future__ import annotations

import math

from demokit.effect import Context, Effect, Frame, Param
from demokit.jit import kernel

from ._common import RangeTexture, range_texture, require_range, texture_params


@kernel
def _rotozoom(out, tex, u0, v0, dux, dvx, duy, dvy):
    """out[y, x] = tex at (u0 + x·dux + y·duy, v0 + x·dvx + y·dvy), wrapping."""
    h, w = out.shape
    for y in range(h):
        u = u0 + y * duy
        v = v0 + y * dvy
        for x in range(w):
            out[y, x] = tex[int(math.floor(v)) & 255, int(math.floor(u)) & 255]
            u += dux
            v += dvx


class Rotozoom(Effect):
    """A rotating, zooming, panning texture plane filling the screen.

    Palette: the clip's range gets the texture's colours (at least 2 entries).
    """

    name = "rotozoom"
    params = {
        "angle": Param(float, 0.0, min=-1e6, max=1e6, doc="rotation in degrees (added to spin × time)"),
        "spin": Param(float, 30.0, min=-3600.0, max=3600.0, doc="rotation speed in degrees per second"),
        "zoom": Param(float, 1.0, min=0.01, max=100.0, doc="magnification: screen pixels per texel at 320 px width"),
        "pulse": Param(float, 0.5, min=0.0, max=0.99, doc="zoom breathing amplitude (fraction of zoom)"),
        "pulse_rate": Param(float, 0.25, min=0.0, max=100.0, doc="zoom breaths per second"),
        "pan_u": Param(float, 20.0, min=-1e4, max=1e4, doc="texels per second the centre moves along u"),
        "pan_v": Param(float, 10.0, min=-1e4, max=1e4, doc="texels per second the centre moves along v"),
        **texture_params("checker", "sunset"),
    }
    MIN_RANGE = 2

    def setup(self, ctx: Context) -> None:
        lo, hi = require_range(self, ctx.palette_range, self.MIN_RANGE)
        self.texture: RangeTexture = range_texture(ctx, self, lo, hi)

    def draw(self, frame: Frame) -> None:
        p, fb, t = frame.params, frame.fb, frame.local
        angle = math.radians(float(p["angle"]) + float(p["spin"]) * t)
        breath = 1.0 + float(p["pulse"]) * math.sin(2 * math.pi * float(p["pulse_rate"]) * t)
        # texels per screen pixel, independent of the output size
        step = 320.0 / fb.width / (float(p["zoom"]) * breath)
        c, s = math.cos(angle) * step, math.sin(angle) * step
        cu = math.fmod(float(p["pan_u"]) * t, 256.0)
        cv = math.fmod(float(p["pan_v"]) * t, 256.0)
        hx, hy = fb.width / 2.0 - 0.5, fb.height / 2.0 - 0.5
        u0 = cu - hx * c + hy * s
        v0 = cv - hx * s - hy * c
        self.texture.write_palette(fb.palette)
        _rotozoom(fb.pixels, self.texture.pixels, u0, v0, c, s, -s, c)


EFFECTS = [Rotozoom]
