"""Two small palette effects: a solid fill and a sine plasma over the clip's palette range."""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.jit import kernel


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


@kernel
def plasma_kernel(out, wave_x, wave_y, sin_dx, cos_dx, sin_dy, cos_dy, sin_r, cos_r, sin_p, cos_p, lo, n, shift):
    """Sum the four waves per pixel and map them onto ``lo .. lo+n-1``.

    No sine per pixel: the diagonal wave ``sin(a + b)`` is expanded into per-column and
    per-row tables, the radial one ``sin(r·s − p)`` into per-pixel tables of ``sin(r·s)``
    and ``cos(r·s)`` that are rebuilt only when the scale changes.
    """
    h, w = out.shape
    for y in range(h):
        for x in range(w):
            v = (
                wave_x[x]
                + wave_y[y]
                + sin_dx[x] * cos_dy[y]
                + cos_dx[x] * sin_dy[y]
                + sin_r[y, x] * cos_p
                - cos_r[y, x] * sin_p
            )
            k = np.int64(np.floor(((v + 4.0) / 8.0 + shift) * n)) % n
            out[y, x] = lo + k


class Plasma(Effect):
    """The classic sine plasma: four waves summed, mapped onto the clip's palette range."""

    name = "plasma"
    params = {
        "speed": Param(float, default=1.0, min=0.0, max=100.0, doc="wave phase change per beat"),
        "scale": Param(float, default=1.0, min=0.01, max=100.0, doc="wave size; larger is smoother"),
        "shift": Param(float, default=0.0, doc="palette offset, in fractions of the range (cycling)"),
    }

    def setup(self, ctx: Context) -> None:
        # About three wave periods across the screen at scale 1, whatever its size.
        self._x = np.arange(ctx.width) / ctx.width * 20.0
        self._y = np.arange(ctx.height) / ctx.height * 12.5
        y, x = np.mgrid[0 : ctx.height, 0 : ctx.width].astype(np.float64)
        self._r = np.hypot(x - ctx.width / 2, y - ctx.height / 2) / max(ctx.width, ctx.height) * 40.0
        self._radial_scale: float | None = None

    def _radial(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        if self._radial_scale != s:
            self._sin_r, self._cos_r = np.sin(self._r * s), np.cos(self._r * s)
            self._radial_scale = s
        return self._sin_r, self._cos_r

    def draw(self, frame: Frame) -> None:
        p = frame.params
        phase = frame.beat * p["speed"]
        s = 1.0 / p["scale"]
        dx = self._x * s * 0.5 + phase * 1.3
        dy = self._y * s * 0.5
        sin_r, cos_r = self._radial(s)
        lo, hi = frame.palette_range
        plasma_kernel(
            frame.fb.pixels,
            np.sin(self._x * s + phase),
            np.sin(self._y * s - phase * 0.7),
            np.sin(dx),
            np.cos(dx),
            np.sin(dy),
            np.cos(dy),
            sin_r,
            cos_r,
            np.sin(phase * 1.9),
            np.cos(phase * 1.9),
            lo,
            hi - lo + 1,
            float(p["shift"]),
        )


EFFECTS = [Solid, Plasma]
