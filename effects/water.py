"""Water: rain drops ripple over a picture, refracting and lighting it.

The classic two-buffer height field: each step the new height is half the sum of the
four neighbours' old heights minus the new buffer's previous value, then damped by a
shift. A frame shows the slope of the field as a texture offset (refraction) and as a
shading level (light from the top left).

The field is *state*, but a frame still depends only on its time: the simulation runs at
a fixed 60 steps per second from the clip's start, with drops placed by a hash of the step
number. Playing forward steps on; seeking back starts again from step 0 (cheap: a step is
one pass over the screen). Keyframing ``drops``, ``damping`` or ``size`` restarts the
simulation whenever their value changes, so keep them constant within a clip. Frames
much wider than 320 pixels simulate a field of about that width and enlarge it
(:data:`DESIGN_WIDTH`).
"""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.jit import kernel

from ._common import RangeTexture, range_texture, require_range, texture_params

STEPS_PER_SECOND = 60
LIGHT_LEVELS = 32
FLAT_LEVEL = 22
#: The frame width the effect's pixel sizes mean (drop size, ripple speed, texture scale).
#: A frame twice as wide or more simulates the field at about this width and enlarges it
#: smoothly: ripples then look the same at 1920×1080 or 3840×2160 as at 320×200 (in the
#: full-size field they were a twelfth as large and crawled), the texture is filtered
#: instead of showing 15-pixel texels, and the simulation stays cheap.
DESIGN_WIDTH = 320


@kernel
def _hash(n, seed):
    """splitmix64 finaliser: deterministic pseudo-random bits per (n, seed), wrapping uint64."""
    z = np.uint64(n) * np.uint64(0x9E3779B97F4A7C15) + np.uint64(seed) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@kernel
def _drop(buf, cx, cy, radius, strength):
    """Push a round dent of ``radius`` pixels into the field, clipped to the buffer."""
    h, w = buf.shape
    for y in range(max(cy - radius, 1), min(cy + radius + 1, h - 1)):
        for x in range(max(cx - radius, 1), min(cx + radius + 1, w - 1)):
            d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy)
            if d2 <= radius * radius:
                buf[y, x] -= strength * (radius * radius - d2) // (radius * radius)


@kernel
def _advance(cur, prev, first, count, per_step, damping, seed, radius, strength):
    """Run steps ``first .. first+count-1``; returns the buffers as (current, previous)."""
    h, w = cur.shape
    for s in range(first, first + count):
        if int((s + 1) * per_step) > int(s * per_step):
            r = _hash(s, seed)
            cx = 1 + int(r & np.uint64(0xFFFF)) * (w - 2) // 65536
            cy = 1 + int((r >> np.uint64(16)) & np.uint64(0xFFFF)) * (h - 2) // 65536
            _drop(cur, cx, cy, radius, strength)
        for y in range(1, h - 1):
            for x in range(1, w - 1):
                v = ((cur[y - 1, x] + cur[y + 1, x] + cur[y, x - 1] + cur[y, x + 1]) >> 1) - prev[y, x]
                prev[y, x] = v - (v >> damping)
        cur, prev = prev, cur
    return cur, prev


@kernel
def _show(out, height, tex, table, scale, refraction, light):
    """Refract the texture by the field's slope and shade it by the slope."""
    h, w = out.shape
    for y in range(h):
        ya, yb = max(y - 1, 0), min(y + 1, h - 1)
        for x in range(w):
            dx = height[y, max(x - 1, 0)] - height[y, min(x + 1, w - 1)]
            dy = height[ya, x] - height[yb, x]
            u = int((x + dx * refraction) * scale) & 255
            v = int((y + dy * refraction) * scale) & 255
            level = FLAT_LEVEL + int((dx + dy) * light)
            level = min(max(level, 0), LIGHT_LEVELS - 1)
            out[y, x] = table[level, tex[v, u]]


def field_factor(width: int) -> int:
    """Frame pixels per field cell across: 1 up to twice :data:`DESIGN_WIDTH`, then more."""
    return max(1, width // DESIGN_WIDTH)


@kernel
def _cells(n, k, cells):
    """Per frame pixel 0..n-1 along one axis: the field cell before it, the one after it and
    the weight of the one after (0..1), for a field ``k`` times coarser of ``cells`` cells."""
    c0 = np.empty(n, dtype=np.int64)
    c1 = np.empty(n, dtype=np.int64)
    t = np.empty(n)
    for i in range(n):
        f = min(max((i + 0.5) / k - 0.5, 0.0), cells - 1.0)
        c0[i] = int(f)
        c1[i] = min(c0[i] + 1, cells - 1)
        t[i] = f - c0[i]
    return c0, c1, t


@kernel
def _show_enlarged(out, height, k, tex, ramp, table, scale, refraction, light):
    """:func:`_show` of a field ``k`` times smaller than ``out``: its slopes are
    interpolated per frame pixel, ``scale`` is in texels per field cell, and the texture
    is filtered between its four nearest texels when its indices run along a ramp."""
    h, w = height.shape
    dxs = np.empty((h, w))
    dys = np.empty((h, w))
    for y in range(h):
        ya, yb = max(y - 1, 0), min(y + 1, h - 1)
        for x in range(w):
            dxs[y, x] = height[y, max(x - 1, 0)] - height[y, min(x + 1, w - 1)]
            dys[y, x] = height[ya, x] - height[yb, x]
    oh, ow = out.shape
    x0s, x1s, txs = _cells(ow, k, w)
    y0s, y1s, tys = _cells(oh, k, h)
    # Texture coordinates in 24.8 fixed point, offset by 2**20 texels so that they stay
    # positive (truncation is then the floor); the offset is a whole number of the texture's
    # 256-texel repeats, so it moves no texel.
    bias = float(1 << 20)
    texel_bias = (bias - 0.5) * 256.0  # filtered: texel centres at .5
    scale256 = scale * 256.0
    columns = (np.arange(ow) + 0.5) / k
    row_dx = np.empty(w)
    row_dy = np.empty(w)
    for y in range(oh):
        y0, y1, ty = y0s[y], y1s[y], tys[y]
        fy = (y + 0.5) / k
        for x in range(w):  # the slopes between two field rows, once per frame row
            row_dx[x] = dxs[y0, x] + (dxs[y1, x] - dxs[y0, x]) * ty
            row_dy[x] = dys[y0, x] + (dys[y1, x] - dys[y0, x]) * ty
        for x in range(ow):
            x0, x1, tx = x0s[x], x1s[x], txs[x]
            dx = row_dx[x0] + (row_dx[x1] - row_dx[x0]) * tx
            dy = row_dy[x0] + (row_dy[x1] - row_dy[x0]) * tx
            u = columns[x] + dx * refraction
            v = fy + dy * refraction
            if ramp:
                ui = int(u * scale256 + texel_bias)
                vi = int(v * scale256 + texel_bias)
                u0, v0 = (ui >> 8) & 255, (vi >> 8) & 255
                u1, v1 = (u0 + 1) & 255, (v0 + 1) & 255
                fu, fv = ui & 255, vi & 255
                top = np.int64(tex[v0, u0]) * (256 - fu) + np.int64(tex[v0, u1]) * fu
                bottom = np.int64(tex[v1, u0]) * (256 - fu) + np.int64(tex[v1, u1]) * fu
                texel = (top * (256 - fv) + bottom * fv + 32768) >> 16
            else:
                texel = tex[int(v * scale + bias) & 255, int(u * scale + bias) & 255]
            level = int((dx + dy) * light + (FLAT_LEVEL + bias)) - int(bias)  # floor, for either sign
            level = min(max(level, 0), LIGHT_LEVELS - 1)
            out[y, x] = table[level, texel]


class Water(Effect):
    """Rain on a pond: ripples refract and light a texture or picture.

    Palette: the clip's range gets the texture's colours plus their darker and brighter
    shades (at least 16 entries).
    """

    name = "water"
    params = {
        "drops": Param(float, 3.0, min=0.0, max=60.0, doc="rain drops per second (0: still water)"),
        "size": Param(int, 5, min=1, max=64, doc="drop radius in pixels"),
        "strength": Param(int, 600, min=0, max=5000, doc="drop depth"),
        "damping": Param(int, 5, min=1, max=12, doc="ripples lose 1/2**damping of their height per step"),
        "refraction": Param(float, 0.4, min=-10.0, max=10.0, doc="texture offset in pixels per unit of slope"),
        "light": Param(float, 0.25, min=-10.0, max=10.0, doc="shading levels per unit of slope"),
        "scale": Param(float, 0.8, min=0.01, max=100.0, doc="texels per screen pixel (at 320 px width)"),
        "seed": Param(int, 1, min=0, max=2**31 - 1, doc="where the drops fall"),
        **texture_params("clouds", "ocean"),
    }
    MIN_RANGE = 16

    def setup(self, ctx: Context) -> None:
        lo, hi = require_range(self, ctx.palette_range, self.MIN_RANGE)
        self.texture: RangeTexture = range_texture(ctx, self, lo, hi)
        # level FLAT_LEVEL is the texture as it is; the levels above brighten towards white
        self.shading = self.texture.shading(LIGHT_LEVELS, (LIGHT_LEVELS - 1) / FLAT_LEVEL)
        self._key: tuple | None = None
        self._step = 0

    def field(self, width: int, height: int, local: float, p: dict) -> np.ndarray:
        """The height field at clip time ``local`` (stepping on from the last call when it can)."""
        key = (width, height, float(p["drops"]), int(p["size"]), int(p["strength"]), int(p["damping"]), int(p["seed"]))
        step = max(int(np.floor(local * STEPS_PER_SECOND + 1e-9)), 0)
        if key != self._key or step < self._step:
            self._cur = np.zeros((height, width), dtype=np.int32)
            self._prev = np.zeros((height, width), dtype=np.int32)
            self._key, self._step = key, 0
        if step > self._step:
            self._cur, self._prev = _advance(
                self._cur,
                self._prev,
                self._step,
                step - self._step,
                key[2] / STEPS_PER_SECOND,
                key[5],
                key[6],
                key[3],
                key[4],
            )
            self._step = step
        return self._cur

    def draw(self, frame: Frame) -> None:
        p, fb = frame.params, frame.fb
        k = field_factor(fb.width)
        height = self.field(-(-fb.width // k), -(-fb.height // k), frame.local, p)
        self.texture.write_palette(fb.palette)
        refraction, light = float(p["refraction"]), float(p["light"])
        if k == 1:
            scale = float(p["scale"]) * 320.0 / fb.width
            _show(fb.pixels, height, self.texture.pixels, self.shading, scale, refraction, light)
            return
        scale = float(p["scale"]) * 320.0 / height.shape[1]
        tex = self.texture
        _show_enlarged(fb.pixels, height, k, tex.pixels, tex.ramp, self.shading, scale, refraction, light)


EFFECTS = [Water]
