"""The tunnel: flying down a textured tube, the classic of PC Underground's 2D issues.

Every screen pixel looks up an angle (texture u) and a depth (texture v = radius / distance
from the centre) in tables built once; a frame only shifts u and v and darkens with the
depth through a shading table. The tables are twice the screen in each direction, so
moving the tunnel's centre is just a different window into them.
"""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.jit import kernel

from ._common import RangeTexture, range_texture, require_range, texture_params

FOG_LEVELS = 32


@kernel
def _tunnel(out, angle, depth, fog, ox, oy, du, dv, tex, table):
    """out[y, x] = table[fog, tex[v, u]] with u, v in 8.8 fixed point from the tables."""
    h, w = out.shape
    for y in range(h):
        for x in range(w):
            u = ((angle[y + oy, x + ox] + du) >> 8) & 255
            v = ((depth[y + oy, x + ox] + dv) >> 8) & 255
            out[y, x] = table[fog[y + oy, x + ox], tex[v, u]]


def tables(width: int, height: int, radius: float, repeat: int, fog: float) -> tuple[np.ndarray, ...]:
    """Angle and depth (int32, 1/256 texel) and fog level (uint8) on a (2H, 2W) grid.

    The tunnel's axis is at grid point (H, W). ``radius`` is the tube radius in units of
    the screen height; ``fog`` is the fraction of the screen height at which the walls
    reach full brightness.
    """
    y = np.arange(2 * height, dtype=np.float64)[:, None] - height + 0.5
    x = np.arange(2 * width, dtype=np.float64)[None, :] - width + 0.5
    dist = np.maximum(np.hypot(x, y), 0.5)
    angle = (np.arctan2(y, x) / (2 * np.pi) * 256.0 * repeat * 256.0).astype(np.int64)
    depth = np.minimum(radius * height * 32.0 / dist * 256.0, 2.0**30).astype(np.int64)
    light = np.clip(dist / max(fog * height, 1e-6), 0.0, 1.0)
    level = np.rint(light * (FOG_LEVELS - 1)).astype(np.uint8)
    return angle.astype(np.int32), depth.astype(np.int32), level


class Tunnel(Effect):
    """A textured tunnel flying towards the viewer, its centre free to wander.

    Palette: the clip's range gets the texture's colours (at least 8 entries).
    """

    name = "tunnel"
    params = {
        "speed": Param(float, 1.0, min=-100.0, max=100.0, doc="texture lengths travelled per second"),
        "spin": Param(float, 0.1, min=-100.0, max=100.0, doc="turns per second around the axis"),
        "centre_x": Param(float, 0.0, min=-1.0, max=1.0, doc="axis position, -1 left edge .. 1 right edge"),
        "centre_y": Param(float, 0.0, min=-1.0, max=1.0, doc="axis position, -1 top .. 1 bottom"),
        "radius": Param(float, 1.0, min=0.05, max=20.0, doc="tube radius (texture depth scale)"),
        "fog": Param(
            float, 0.6, min=0.01, max=10.0, doc="distance from the axis (screen heights) where walls are fully lit"
        ),
        "repeat": Param(int, 2, min=1, max=16, doc="texture repeats around the tube"),
        **texture_params("marble", "ice"),
    }
    MIN_RANGE = 8

    def setup(self, ctx: Context) -> None:
        lo, hi = require_range(self, ctx.palette_range, self.MIN_RANGE)
        self.texture: RangeTexture = range_texture(ctx, self, lo, hi)
        self.shading = self.texture.shading(FOG_LEVELS)
        self._key: tuple | None = None

    def _tables(self, w: int, h: int, radius: float, repeat: int, fog: float) -> tuple[np.ndarray, ...]:
        key = (w, h, radius, repeat, fog)
        if key != self._key:
            self._tabs, self._key = tables(w, h, radius, repeat, fog), key
        return self._tabs

    def draw(self, frame: Frame) -> None:
        p, fb = frame.params, frame.fb
        angle, depth, fog = self._tables(fb.width, fb.height, float(p["radius"]), int(p["repeat"]), float(p["fog"]))
        ox = int(round((1.0 - float(p["centre_x"])) * fb.width / 2))
        oy = int(round((1.0 - float(p["centre_y"])) * fb.height / 2))
        du = int(np.fmod(float(p["spin"]) * frame.local, 1.0) * 256 * 256)
        dv = int(np.fmod(float(p["speed"]) * frame.local, 1.0) * 256 * 256)
        self.texture.write_palette(fb.palette)
        _tunnel(fb.pixels, angle, depth, fog, ox, oy, du, dv, self.texture.pixels, self.shading)


EFFECTS = [Tunnel]
