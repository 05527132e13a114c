"""Stage 1, edges: snap to the sub-pixel grid and step each row's exact span bounds.

Positions are snapped to a fixed grid of 1/16 pixel: ``X = floor(16 x + 0.5)``. A pixel
``(px, py)`` is covered when its centre ``(16 px + 8, 16 py + 8)`` lies inside all three
edges, tested with exact integer edge functions

    E_ab(p) = (bx - ax) (py - ay) - (by - ay) (px - ax)

on a triangle oriented so that ``E > 0`` inside (clockwise on the y-down screen). A centre
exactly on an edge (``E == 0``) belongs to the triangle only for a *top* edge (horizontal,
interior below) or a *left* edge (interior to its right): the top-left rule, so two
triangles sharing an edge never both draw, and never both miss, a pixel.

Along one row E is linear in px, so an edge bounds the row's span by ``floor(N / D)`` with
``D = 16 |dy|``; the next row adds ``16 dx`` to N. The quotient and remainder are stepped
exactly (a Bresenham DDA): a row costs a few integer adds and no division, and the span is
bit-identical to testing every centre. ``|x|, |y| <= GUARD`` keeps every product in int64.
"""

from __future__ import annotations

import numpy as np

from demokit.jit import kernel

#: Sub-pixel grid steps per pixel (positions are multiples of 1/16 px).
SUB = 16
HALF = SUB // 2
#: Largest |coordinate| in pixels a triangle may have; beyond it the triangle is dropped
#: (``draw_mesh`` clips to a smaller guard band in 3D first, so it never loses anything).
GUARD = float(1 << 24)


@kernel
def snap(c: float) -> int:
    """A pixel coordinate on the 1/16 grid (round half up)."""
    return np.int64(np.floor(c * SUB + 0.5))


@kernel
def edge_init(ax: int, ay: int, bx: int, by: int, yf0: int):
    """DDA state ``(q, r, q_step, r_step, den)`` of the sloped edge a→b at row centre ``yf0``.

    ``q = floor(N / den)``: for a left edge (dy < 0) the first covered pixel is ``-q``, for a
    right edge (dy > 0) the last covered pixel is ``q``. The top-left rule is the ``- t``:
    a centre on a left edge counts (E >= 0), on a right edge it does not (E >= 1).
    """
    dx = bx - ax
    dy = by - ay
    t = 0 if dy < 0 else 1
    den = SUB * abs(dy)
    n = dx * (yf0 - ay) - dy * (HALF - ax) - t
    q = n // den
    step = SUB * dx
    qs = step // den
    return q, n - q * den, qs, step - qs * den, den


@kernel
def first_row(yf: int) -> int:
    """The first row whose centre is at or below grid y ``yf``: ``ceil((yf - 8) / 16)``."""
    return -((HALF - yf) // SUB)
