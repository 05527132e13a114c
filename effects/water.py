"""Water: rain drops ripple over a picture, refracting and lighting it.

The classic two-buffer height field: each step the new height is half the sum of the
four neighbours' old heights minus the new buffer's previous value, then damped by a
shift. A frame shows the slope of the field as a texture offset (refraction) and as a
shading level (light from the top left).

The field is *state*, but a frame still depends only on its time: the simulation runs at
a fixed 60 steps per second from the clip's start, with drops placed by a hash of the step
number. Playing forward steps on; seeking back starts again from step 0 (cheap: a step is
one pass over the screen). Keyframing ``drops``, ``damping`` or ``size`` restarts the
simulation whenever their value changes, so keep them constant within a clip.
"""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.jit import kernel

from ._common import RangeTexture, range_texture, require_range, texture_params

STEPS_PER_SECOND = 60
LIGHT_LEVELS = 32
FLAT_LEVEL = 22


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
        height = self.field(fb.width, fb.height, frame.local, p)
        scale = float(p["scale"]) * 320.0 / fb.width
        self.texture.write_palette(fb.palette)
        _show(fb.pixels, height, self.texture.pixels, self.shading, scale, float(p["refraction"]), float(p["light"]))


EFFECTS = [Water]
