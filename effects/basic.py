"""Two small palette effects: a solid fill and a sine plasma over the clip's palette range."""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param


class Solid(Effect):
    """Fill the screen (or a band of rows) with one palette index."""

    name = "solid"
    params = {
        "index": Param(int, default=0, min=0, max=255, doc="palette index to fill with"),
        "top": Param(float, default=0.0, min=0.0, max=1.0, doc="first row, as a fraction of the height"),
        "bottom": Param(float, default=1.0, min=0.0, max=1.0, doc="end row, as a fraction of the height"),
    }

    def draw(self, frame: Frame) -> None:
        h = frame.fb.height
        y0, y1 = (int(round(frame.params[k] * h)) for k in ("top", "bottom"))
        frame.fb.pixels[y0:y1] = frame.params["index"]


class Plasma(Effect):
    """The classic sine plasma: four waves summed, mapped onto the clip's palette range."""

    name = "plasma"
    params = {
        "speed": Param(float, default=1.0, min=0.0, max=100.0, doc="wave phase change per beat"),
        "scale": Param(float, default=1.0, min=0.01, max=100.0, doc="wave size; larger is smoother"),
        "shift": Param(float, default=0.0, doc="palette offset, in fractions of the range (cycling)"),
    }

    def setup(self, ctx: Context) -> None:
        y, x = np.mgrid[0 : ctx.height, 0 : ctx.width].astype(np.float64)
        # About three wave periods across the screen at scale 1, whatever its size.
        self._x, self._y = x / ctx.width * 20.0, y / ctx.height * 12.5
        self._r = np.hypot(x - ctx.width / 2, y - ctx.height / 2) / max(ctx.width, ctx.height) * 40.0

    def draw(self, frame: Frame) -> None:
        p = frame.params
        phase = frame.beat * p["speed"]
        s = 1.0 / p["scale"]
        v = (
            np.sin(self._x * s + phase)
            + np.sin(self._y * s - phase * 0.7)
            + np.sin((self._x + self._y) * s * 0.5 + phase * 1.3)
            + np.sin(self._r * s - phase * 1.9)
        )
        lo, hi = frame.palette_range
        n = hi - lo + 1
        idx = np.floor(((v + 4.0) / 8.0 + p["shift"]) * n).astype(np.int64) % n
        frame.fb.pixels[:] = idx + lo


EFFECTS = [Solid, Plasma]
