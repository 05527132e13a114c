"""Named colour ramps and the rule for putting them into a clip's palette range.

A clip owns indices ``lo..hi``; :func:`write` spreads a ramp over exactly that range and
touches nothing else, so several effects can share one 256-colour palette.
:func:`fit_image` squeezes an RGB image into a range (the formats' quantiser), for loaded pictures.
"""

from __future__ import annotations

import numpy as np

from demokit import palette as pal
from demokit.formats.quantise import quantise
from demokit.palette import Colour

#: Ramps as (position 0..1, colour) stops, dark to bright.
RAMPS: dict[str, list[tuple[float, Colour]]] = {
    "grey": [(0.0, (0, 0, 0)), (1.0, (255, 255, 255))],
    "fire": [
        (0.0, (0, 0, 0)),
        (0.3, (140, 10, 0)),
        (0.6, (250, 130, 0)),
        (0.85, (255, 230, 60)),
        (1.0, (255, 255, 255)),
    ],
    "ice": [(0.0, (0, 0, 16)), (0.45, (20, 60, 160)), (0.8, (120, 200, 255)), (1.0, (255, 255, 255))],
    "copper": [(0.0, (10, 2, 0)), (0.4, (110, 45, 20)), (0.75, (220, 140, 80)), (1.0, (255, 235, 200))],
    "gold": [(0.0, (20, 10, 0)), (0.5, (170, 120, 20)), (0.85, (250, 220, 110)), (1.0, (255, 255, 230))],
    "marble": [(0.0, (40, 30, 40)), (0.35, (150, 140, 150)), (0.7, (225, 220, 215)), (1.0, (255, 255, 250))],
    "wood": [(0.0, (70, 35, 10)), (0.5, (150, 85, 35)), (1.0, (215, 160, 90))],
    "sky": [
        (0.0, (10, 10, 40)),
        (0.35, (40, 50, 120)),
        (0.6, (120, 150, 210)),
        (0.85, (230, 230, 255)),
        (1.0, (255, 255, 255)),
    ],
    "chrome": [
        (0.0, (5, 5, 15)),
        (0.3, (60, 40, 50)),
        (0.55, (140, 140, 170)),
        (0.8, (220, 230, 255)),
        (1.0, (255, 255, 255)),
    ],
    "toxic": [(0.0, (0, 10, 0)), (0.5, (40, 160, 20)), (0.8, (190, 255, 60)), (1.0, (255, 255, 220))],
    "sunset": [
        (0.0, (20, 0, 40)),
        (0.35, (140, 20, 90)),
        (0.65, (250, 90, 40)),
        (0.9, (255, 210, 80)),
        (1.0, (255, 255, 200)),
    ],
    "ocean": [(0.0, (0, 10, 30)), (0.5, (0, 80, 140)), (0.8, (40, 170, 200)), (1.0, (200, 250, 255))],
    "rainbow": [
        (0.0, (255, 0, 0)),
        (0.17, (255, 160, 0)),
        (0.33, (255, 255, 0)),
        (0.5, (0, 220, 0)),
        (0.67, (0, 120, 255)),
        (0.83, (120, 0, 255)),
        (1.0, (255, 0, 200)),
    ],
}


def names() -> tuple[str, ...]:
    return tuple(RAMPS)


def write(palette: np.ndarray, name: str, lo: int, hi: int) -> np.ndarray:
    """Write ramp ``name`` over ``palette[lo..hi]`` in place and return the palette."""
    try:
        stops = RAMPS[name]
    except KeyError:
        raise KeyError(f"unknown palette {name!r}; expected one of {', '.join(RAMPS)}") from None
    return pal.gradient(palette, lo, hi, stops)


def colours(name: str, n: int) -> np.ndarray:
    """The ramp ``name`` sampled at ``n`` colours, (n, 3) uint8."""
    if not 1 <= n <= 256:
        raise ValueError(f"a ramp has 1..256 colours, got {n}")
    out = np.zeros((256, 3), dtype=np.uint8)
    write(out, name, 0, n - 1)
    return out[:n]


def fit_image(rgb: np.ndarray, lo: int, hi: int) -> tuple[np.ndarray, np.ndarray]:
    """Quantise an (H, W, 3) uint8 image to the ``hi - lo + 1`` colours of a range.

    Returns ``(indices (H, W) uint8 in lo..hi, colours (hi-lo+1, 3) uint8)``; write the
    colours to ``palette[lo:hi+1]``. Exact when the image has few enough colours.
    """
    if not 0 <= lo <= hi <= 255:
        raise ValueError(f"palette range {lo}..{hi} outside 0..255")
    n = hi - lo + 1
    indices, palette = quantise(np.ascontiguousarray(rgb, dtype=np.uint8), n)
    return (indices.astype(np.int64) + lo).astype(np.uint8), palette[:n].copy()
