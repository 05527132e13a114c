"""A slow, obviously correct rasterizer to test the kernels against (numpy, per pixel).

Every pixel centre is tested against the three integer edge functions on the same 1/16
grid with the top-left rule, and attributes are evaluated exactly on their planes; no
stepping, no spans, no clipping tricks. Used by the tests only.
"""

from __future__ import annotations

import numpy as np

from demokit.raster.edges import GUARD, SUB


def snapped(xy: np.ndarray) -> np.ndarray:
    """Vertices on the 1/16 grid, as int64 grid units."""
    return np.floor(np.asarray(xy, dtype=np.float64) * SUB + 0.5).astype(np.int64)


def oriented(tri_xy: np.ndarray, cull: bool = False) -> np.ndarray | None:
    """The snapped triangle ordered so E > 0 inside, or None if it draws nothing."""
    xy = np.asarray(tri_xy, dtype=np.float64)
    if not (np.all(np.abs(xy) <= GUARD)):
        return None
    p = snapped(xy)
    area2 = (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1])
    if area2 == 0 or (cull and area2 > 0):
        return None
    return p if area2 > 0 else p[[0, 2, 1]]


def coverage(tri_xy: np.ndarray, width: int, height: int, cull: bool = False) -> np.ndarray:
    """(H, W) bool: which pixel centres the triangle covers."""
    p = oriented(tri_xy, cull)
    if p is None:
        return np.zeros((height, width), dtype=bool)
    cy, cx = np.mgrid[0:height, 0:width].astype(np.int64) * SUB + SUB // 2
    inside = np.ones((height, width), dtype=bool)
    for a, b in ((p[0], p[1]), (p[1], p[2]), (p[2], p[0])):
        dx, dy = b[0] - a[0], b[1] - a[1]
        e = dx * (cy - a[1]) - dy * (cx - a[0])
        top_left = dy < 0 or (dy == 0 and dx > 0)
        inside &= e >= 0 if top_left else e > 0
    return inside


def plane(tri_xy: np.ndarray, values: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W) float64: the plane through three vertex values at every pixel centre."""
    p = snapped(tri_xy) / SUB
    a = np.column_stack([p, np.ones(3)])
    coef = np.linalg.solve(a, np.asarray(values, dtype=np.float64))
    cy, cx = np.mgrid[0:height, 0:width] + 0.5
    return coef[0] * cx + coef[1] * cy + coef[2]
