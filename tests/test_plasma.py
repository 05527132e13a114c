"""The plasma kernel against the plain per-pixel formula."""

import numpy as np
from demokit_effects.basic import Plasma

from demokit.effect import Context, Frame
from demokit.framebuffer import Framebuffer


def reference(w, h, beat, speed, scale, shift, lo, hi):
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    xs, ys = x / w * 20.0, y / h * 12.5
    r = np.hypot(x - w / 2, y - h / 2) / max(w, h) * 40.0
    p, s = beat * speed, 1.0 / scale
    v = np.sin(xs * s + p) + np.sin(ys * s - p * 0.7) + np.sin((xs + ys) * s * 0.5 + p * 1.3) + np.sin(r * s - p * 1.9)
    n = hi - lo + 1
    return np.floor(((v + 4.0) / 8.0 + shift) * n).astype(np.int64) % n + lo


def test_plasma_matches_the_formula_and_stays_in_its_range():
    w, h, lo, hi = 160, 100, 32, 95
    effect = Plasma()
    effect.setup(Context(w, h, (lo, hi)))
    fb = Framebuffer(w, h)
    for beat, scale, shift in [(0.0, 1.0, 0.0), (3.7, 0.5, 0.25), (12.0, 7.0, -1.5)]:
        params = {"speed": 1.3, "scale": scale, "shift": shift}
        effect.draw(Frame(fb, t=0.0, beat=beat, params=params, palette_range=(lo, hi)))
        want = reference(w, h, beat, 1.3, scale, shift, lo, hi)
        assert fb.pixels.min() >= lo and fb.pixels.max() <= hi
        # Rounding may move a value across a band edge: allow a handful of neighbours.
        diff = (fb.pixels.astype(np.int64) - want) % (hi - lo + 1)
        off = np.minimum(diff, (hi - lo + 1) - diff)
        assert off.max() <= 1 and (off > 0).mean() < 1e-3
