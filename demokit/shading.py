"""Shading tables: (intensity level, colour index) → the palette index that looks closest.

The 1998 inner loop reads ``table[(g & 0xff00) + texel]``: the high byte of the Gouraud
value picks a row, the texel picks a column. Building the table is a nearest-colour
search over the palette (or over the range a clip owns), so its quality depends on how
well the palette covers the shades; :func:`table_error` measures that.
"""

from __future__ import annotations

import numpy as np


def shaded_colours(palette: np.ndarray, levels: int, max_intensity: float = 1.0) -> np.ndarray:
    """Exact RGB shading: (levels, 256, 3) float, row l = colour × l/(levels-1) × max_intensity.

    Above 1.0 a colour brightens towards white instead of clipping per channel, so
    highlights keep their hue.
    """
    if levels < 2:
        raise ValueError(f"a shading table needs at least 2 levels, got {levels}")
    k = np.linspace(0.0, max_intensity, levels)[:, None, None]
    base = palette.astype(np.float64)[None, :, :]
    dark = base * np.minimum(k, 1.0)
    over = np.clip(k - 1.0, 0.0, None)
    return np.clip(dark + (255.0 - dark) * np.minimum(over, 1.0), 0.0, 255.0)


def nearest_indices(palette: np.ndarray, colours: np.ndarray, lo: int = 0, hi: int = 255) -> np.ndarray:
    """For each RGB in ``colours`` (..., 3) the index in ``lo..hi`` of the nearest palette colour."""
    if not 0 <= lo <= hi <= 255:
        raise ValueError(f"palette range {lo}..{hi} outside 0..255")
    cand = palette[lo : hi + 1].astype(np.float32)
    flat = colours.reshape(-1, 3).astype(np.float32)
    out = np.empty(len(flat), dtype=np.uint8)
    step = 4096
    for i in range(0, len(flat), step):
        chunk = flat[i : i + step]
        d = ((chunk[:, None, :] - cand[None, :, :]) ** 2).sum(axis=2)
        out[i : i + step] = np.argmin(d, axis=1) + lo
    return out.reshape(colours.shape[:-1])


def shade_table(
    palette: np.ndarray, levels: int = 64, lo: int = 0, hi: int = 255, max_intensity: float = 1.0
) -> np.ndarray:
    """The (levels, 256) uint8 table mapping (level, colour index) to a palette index in lo..hi."""
    return nearest_indices(palette, shaded_colours(palette, levels, max_intensity), lo, hi)


def table_error(palette: np.ndarray, table: np.ndarray, max_intensity: float = 1.0, columns=None) -> float:
    """Mean RGB distance (0..441) between the table's colours and exact shading.

    ``columns`` limits the measure to the colour indices actually used (e.g. a texture's).
    """
    exact = shaded_colours(palette, table.shape[0], max_intensity)
    got = palette[table].astype(np.float64)
    if columns is not None:
        cols = np.asarray(columns)
        exact, got = exact[:, cols], got[:, cols]
    return float(np.sqrt(((exact - got) ** 2).sum(axis=-1)).mean())
