"""Wipes and dissolves: cover the screen with one colour, growing with the clip's progress.

Every mode is a per-pixel threshold map in 0..1 built once per screen size; a pixel is
covered when its threshold is below ``amount``. So every mode covers nothing at 0 and
everything at 1, and coverage only grows with ``amount``.
"""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param

from ._common import colour, require_range, setting

MODES = ("fill", "wipe_right", "wipe_left", "wipe_down", "wipe_up", "circle", "dissolve", "blinds", "diamond")

#: 4×4 ordered-dither (Bayer) matrix, thresholds (k + 0.5) / 16.
_BAYER = (np.array([[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]]) + 0.5) / 16.0


def threshold_map(mode: str, width: int, height: int) -> np.ndarray:
    """(H, W) float thresholds in [0, 1) for a transition mode."""
    y = (np.arange(height)[:, None] + 0.5) / height
    x = (np.arange(width)[None, :] + 0.5) / width
    ones = np.ones((height, width))
    if mode == "fill":
        return ones * 0.0
    if mode == "wipe_right":
        return ones * x
    if mode == "wipe_left":
        return ones * (1.0 - x)
    if mode == "wipe_down":
        return ones * y
    if mode == "wipe_up":
        return ones * (1.0 - y)
    if mode == "circle":
        aspect = width / height
        r = np.hypot((x - 0.5) * aspect, y - 0.5)
        return r / (np.hypot(0.5 * aspect, 0.5) + 1e-9)
    if mode == "dissolve":
        return np.tile(_BAYER, (height // 4 + 1, width // 4 + 1))[:height, :width]
    if mode == "blinds":
        bands = 10
        return ones * np.mod(y * bands, 1.0)
    if mode == "diamond":
        cell = 16.0
        px, py = np.mod(x * width, cell) / cell - 0.5, np.mod(y * height, cell) / cell - 0.5
        return (np.abs(px) + np.abs(py)) * ones
    raise ValueError(f"unknown transition mode {mode!r}; expected one of {', '.join(MODES)}")


class Transition(Effect):
    """A wipe, iris, dissolve or blinds in one colour; ``reverse`` uncovers instead.

    Palette: one entry (``lo``), written from ``colour``.
    """

    name = "transition"
    params = {
        "mode": Param("choice", "wipe_right", choices=MODES, doc="the shape of the transition"),
        "amount": Param(
            float, -1.0, min=-1.0, max=1.0, doc="coverage 0..1; a negative value follows the clip's progress"
        ),
        "reverse": Param(bool, False, doc="start covered and uncover (1 - amount)"),
        "colour": Param("colour", "#000000", doc="the covering colour"),
    }
    MIN_RANGE = 1

    def setup(self, ctx: Context) -> None:
        self.lo, _ = require_range(self, ctx.palette_range, self.MIN_RANGE)
        self.mode = setting(ctx, self, "mode")
        self.reverse = bool(setting(ctx, self, "reverse"))
        self.colour = colour(setting(ctx, self, "colour"), "colour")
        self._map: np.ndarray | None = None

    def coverage(self, frame: Frame) -> float:
        amount = float(frame.params["amount"])
        amount = frame.progress if amount < 0 else amount
        return 1.0 - amount if self.reverse else amount

    def draw(self, frame: Frame) -> None:
        fb = frame.fb
        if self._map is None or self._map.shape != fb.pixels.shape:
            self._map = threshold_map(self.mode, fb.width, fb.height)
        amount = self.coverage(frame)
        fb.palette[self.lo] = self.colour
        if amount >= 1.0:
            fb.pixels[:] = self.lo
        elif amount > 0.0:
            fb.pixels[self._map < amount] = self.lo


EFFECTS = [Transition]
