"""Where to cut a batch into bands so that every band costs about the same.

Bands of equal height are not equal work: a bust in the middle of the screen puts most of
its triangles into the middle bands, and the thread that draws the last of them finishes
late while the other waits (LUDWIG at 640×480: four equal bands cost 0.08, 0.26, 0.31
and 0.28 ms). What a band costs is its rows of triangles (each row of each triangle is
set up and walked, then its pixels drawn), a set-up per triangle, and clearing its rows
when a clear is pending. :func:`cuts` estimates that per row from the projected vertices
(a triangle's pixels per row from its area and height) over about :data:`SAMPLE` of the
triangles, and cuts where the running sum crosses each share. Which rows a band holds
never changes a pixel (see :mod:`.bands`), so the estimate only moves time.
"""

from __future__ import annotations

import numpy as np

from demokit.jit import kernel

#: Bands per thread: more than one, so a late thread leaves work for the others; few, since
#: a triangle crossing a band boundary is set up once per band (8 bands: 4 % more CPU time
#: than 4 bands at 640x480; both within 7 % of one thread's).
BANDS_PER_THREAD = 2
#: Tallest band, in rows, before a thread gets more bands: a band's rows cost more in a
#: larger frame and the set-up a band repeats does not, so tall frames are cut finer and
#: the band that ends last is shorter (LUDWIG at 1920×1080: 3 % faster with 6 bands than
#: 4; at 3840×2160 5 % with 12).
BAND_ROWS = 180


@kernel
def count(rows, threads):
    """How many bands ``rows`` rows are cut into for ``threads`` threads (a multiple of it)."""
    return threads * max(BANDS_PER_THREAD, -(-rows // (threads * BAND_ROWS)))


#: The unit is the work of one row of one triangle without its pixels (~30 ns here).
#: A triangle's set-up (~80 ns).
SETUP_ROWS = 3.0
#: A pixel drawn (~1.3 ns).
PIXEL = 1.0 / 23.0
#: A pixel of a row cleared, palette index and 1/z (5 bytes at ~10 bytes a nanosecond).
CLEAR_PER_PIXEL = 1.0 / 60.0
#: Triangles looked at, about (every k-th of a larger batch): the estimate runs on the
#: calling thread before any band starts, and a pass over all 5000 triangles of the
#: benchmark scene cost more than its even bands could gain.
SAMPLE = 1024


@kernel
def band_cuts(xy, tris, height, width, threads, clearing):
    """The bands a batch is drawn in, for ``threads`` threads: ``[0, height]`` for one;
    else :func:`count` bands of about equal cost (:func:`cuts`) over the rows the geometry
    spans, or over every row while ``clearing`` (each band clears its rows)."""
    if threads <= 1:
        return np.array([0, height], dtype=np.int64)
    lo, hi = (0, height) if clearing else rows_spanned(xy, height)
    return cuts(xy, tris, lo, hi, count(hi - lo, threads), width, clearing)


@kernel
def rows_spanned(xy, height):
    """The rows ``lo..hi`` the finite vertices span, within ``0..height`` (a triangle with
    any other vertex draws nothing): bands split these, not the empty rows above and below
    a model. (0, 0) when no vertex is finite."""
    top = np.inf
    bottom = -np.inf
    for i in range(xy.shape[0]):
        y = xy[i, 1]
        if np.isfinite(y):
            top = min(top, y)
            bottom = max(bottom, y)
    if not top <= bottom:
        return 0, 0
    lo = int(np.floor(min(max(top, 0.0), float(height))))  # clamped first: no int overflow
    hi = int(np.ceil(min(max(bottom, lo - 1.0), float(height)))) + 1
    return lo, min(hi, height)


@kernel
def cuts(xy, tris, lo, hi, n, width, clearing):
    """Bounds (n + 1,) of ``n`` bands over rows ``lo..hi`` of about equal estimated cost,
    for the triangles ``tris`` over the screen positions ``xy``; ``clearing``: the rows
    are cleared as they are drawn. Equal heights where nothing is drawn."""
    rows = hi - lo
    cost = np.zeros(rows + 1)
    nv = xy.shape[0]
    for t in range(0, tris.shape[0], max(1, tris.shape[0] // SAMPLE)):
        i0, i1, i2 = tris[t, 0], tris[t, 1], tris[t, 2]
        if min(i0, min(i1, i2)) < 0 or max(i0, max(i1, i2)) >= nv:
            continue
        y0, y1, y2 = xy[i0, 1], xy[i1, 1], xy[i2, 1]
        top = min(y0, min(y1, y2))
        bottom = max(y0, max(y1, y2))
        area = abs((xy[i1, 0] - xy[i0, 0]) * (y2 - y0) - (xy[i2, 0] - xy[i0, 0]) * (y1 - y0)) / 2.0
        if not (top <= bottom and area < 1e12):  # NaN or beyond the guard band: nothing drawn
            continue
        r0 = int(max(min(np.floor(top), hi), lo)) - lo
        r1 = int(max(min(np.ceil(bottom) + 1.0, hi), lo)) - lo
        if r0 >= r1:
            continue
        row = 1.0 + PIXEL * area / max(bottom - top, 1.0)
        cost[r0] += row + SETUP_ROWS  # from here on one more triangle row per row ...
        cost[r1] -= row  # ... until its last row
        cost[r0 + 1] -= SETUP_ROWS
    per_row = width * CLEAR_PER_PIXEL if clearing else 0.0
    total = 0.0
    active = 0.0
    for r in range(rows):
        active += cost[r]
        cost[r] = active + per_row
        total += cost[r]
    out = np.empty(n + 1, dtype=np.int64)
    out[0] = lo
    out[n] = hi
    if not (total > 0.0):
        for k in range(1, n):
            out[k] = lo + (rows * k * 2 + n) // (2 * n)
        return out
    k = 1
    run = 0.0
    for r in range(rows):
        run += cost[r]
        while k < n and run >= total * k / n:
            out[k] = lo + r + 1
            k += 1
    while k < n:
        out[k] = hi
        k += 1
    return out
