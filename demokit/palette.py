"""Palette helpers: a palette is a (256, 3) uint8 array of RGB.

Fades, flashes and colour cycling are palette operations in the 8-bit model, so they
cost 256 entries instead of a pass over every pixel.
"""

from __future__ import annotations

import numpy as np

Colour = tuple[int, int, int]


def grey() -> np.ndarray:
    """Index i is grey level i: a neutral default."""
    return np.repeat(np.arange(256, dtype=np.uint8)[:, None], 3, axis=1)


def parse_colour(text: str) -> Colour:
    """``#rrggbb`` (or ``rrggbb``) to an RGB tuple; ValueError naming the value otherwise."""
    s = text.strip().lstrip("#")
    if len(s) != 6 or any(c not in "0123456789abcdefABCDEF" for c in s):
        raise ValueError(f"colour {text!r}: expected #rrggbb")
    return int(s[0:2], 16), int(s[2:4], 16), int(s[4:6], 16)


def ramp(pal: np.ndarray, start: int, end: int, c0: Colour, c1: Colour) -> np.ndarray:
    """Write a linear ramp from ``c0`` at index ``start`` to ``c1`` at ``end`` (inclusive)."""
    return gradient(pal, start, end, [(0.0, c0), (1.0, c1)])


def gradient(pal: np.ndarray, start: int, end: int, stops: list[tuple[float, Colour]]) -> np.ndarray:
    """Write a multi-stop gradient over indices ``start..end`` (inclusive), in place.

    ``stops`` are (position 0..1, colour) pairs in increasing position.
    """
    if not 0 <= start <= end <= 255:
        raise ValueError(f"palette range {start}..{end} outside 0..255")
    n = end - start + 1
    pos = np.linspace(0.0, 1.0, n) if n > 1 else np.zeros(1)
    where = np.array([p for p, _ in stops], dtype=np.float64)
    cols = np.array([c for _, c in stops], dtype=np.float64)
    for ch in range(3):
        pal[start : end + 1, ch] = np.rint(np.interp(pos, where, cols[:, ch])).astype(np.uint8)
    return pal


def fade(pal: np.ndarray, colour: Colour, amount: float, start: int = 0, end: int = 255) -> np.ndarray:
    """A copy of ``pal`` moved ``amount`` (0..1) of the way towards ``colour`` in a range."""
    amount = float(np.clip(amount, 0.0, 1.0))
    out = pal.copy()
    seg = out[start : end + 1].astype(np.float64)
    seg += (np.asarray(colour, dtype=np.float64) - seg) * amount
    out[start : end + 1] = np.rint(seg).astype(np.uint8)
    return out


def flash(
    pal: np.ndarray, amount: float, colour: Colour = (255, 255, 255), start: int = 0, end: int = 255
) -> np.ndarray:
    """A flash is a fade towards (by default) white that the caller lets decay."""
    return fade(pal, colour, amount, start, end)


def rotate(pal: np.ndarray, start: int, end: int, steps: int) -> np.ndarray:
    """A copy with entries ``start..end`` rotated by ``steps`` (colour cycling)."""
    out = pal.copy()
    out[start : end + 1] = np.roll(pal[start : end + 1], steps, axis=0)
    return out
