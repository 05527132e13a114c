"""Shading tables: (intensity level, colour index) → the palette index that looks closest.

The 1998 inner loop reads ``table[(g & 0xff00) + texel]``: the high byte of the Gouraud
value picks a row, the texel picks a column. Building the table is a nearest-colour
search over the palette (or over the range a clip owns), so its quality depends on how
well the palette covers the shades; :func:`table_error` measures that.
"""

from __future__ import annotations

import numpy as np

from demokit.jit import kernel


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
    cand = np.ascontiguousarray(palette[lo : hi + 1], dtype=np.float32)
    flat = np.ascontiguousarray(colours.reshape(-1, 3), dtype=np.float32)
    return (nearest_rows(flat, cand) + lo).astype(np.uint8).reshape(colours.shape[:-1])


@kernel
def nearest_rows(points: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """For each row of ``points`` (n, 3) the index of the nearest row of ``centres`` (m, 3):
    squared distance summed left to right in the arrays' own float type, the first index on
    ties, so it picks exactly what numpy's broadcast-subtract-square-sum-argmin picks, without
    its (n, m, 3) temporaries (the start-up cost of every shading table and texture palette)."""
    out = np.empty(points.shape[0], dtype=np.int64)
    for i in range(points.shape[0]):
        best = np.inf
        at = 0
        for j in range(centres.shape[0]):
            d0 = points[i, 0] - centres[j, 0]
            d1 = points[i, 1] - centres[j, 1]
            d2 = points[i, 2] - centres[j, 2]
            d = d0 * d0 + d1 * d1 + d2 * d2
            if d < best:
                best = d
                at = j
        out[i] = at
    return out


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
