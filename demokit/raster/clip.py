"""Stage 0 for ``draw_mesh``: frustum rejection and clipping in 3D, then projection.

When every vertex is inside every clip plane (the common case), the mesh is only
projected: triangles off the screen draw nothing in the rasterizer anyway. Otherwise
triangles wholly outside one frustum plane (near, far, or a screen edge) are dropped
before anything else. Triangles crossing the near or far plane, or reaching beyond the
2D guard band (±``BAND`` pixels, well inside the rasterizer's ``GUARD``), are clipped
in camera space (Sutherland–Hodgman, every attribute interpolated linearly in 3D, which is
what perspective-correct interpolation needs), so nothing behind the camera is ever divided
by its depth and nothing wraps around. Triangles inside every clip plane pass through
untouched, sharing their original vertices. An intersection is always computed from the
inside vertex towards the outside one, so an edge shared by two clipped triangles gets the
same new vertex in both (no cracks).

A plane is ``(a, b, c, d)``: a point is inside when ``a x + b y + c z + d >= 0``. Screen
planes come from ``sx = cx + fx x / z``: ``sx >= s0`` ⇔ ``fx x + (cx - s0) z >= 0`` for z > 0.
"""

from __future__ import annotations

import numpy as np

from demokit.jit import kernel
from demokit.raster.balance import band_cuts

#: Screen-space guard band in pixels: triangles reaching beyond it are clipped in 3D.
BAND = float(1 << 22)
#: Clipping a triangle by P planes leaves at most 3 + P vertices.
MAX_POLY = 3 + 6


def frustum_planes(fx, fy, cx, cy, near, far, x0, x1, y0, y1) -> np.ndarray:
    """Planes for near, far and the screen box ``x0 <= sx <= x1``, ``y0 <= sy <= y1`` (sy down)."""
    return np.array(
        [
            [0.0, 0.0, 1.0, -near],
            [0.0, 0.0, -1.0, far],
            [fx, 0.0, cx - x0, 0.0],
            [-fx, 0.0, x1 - cx, 0.0],
            [0.0, -fy, cy - y0, 0.0],
            [0.0, fy, y1 - cy, 0.0],
        ]
    )


@kernel
def _outside(vert, planes, out, bit) -> None:
    """Or ``bit << p`` into ``out[i]`` for every vertex outside plane p (NaN counts as outside)."""
    for i in range(vert.shape[0]):
        x, y, z = vert[i, 0], vert[i, 1], vert[i, 2]
        m = np.int32(0)
        for p in range(planes.shape[0]):
            d = planes[p, 0] * x + planes[p, 1] * y + planes[p, 2] * z + planes[p, 3]
            m |= np.int32(not d >= 0.0) << p
        out[i] |= m * bit


@kernel
def _clip_polygon(poly, count, plane, out):
    """Clip ``poly[:count]`` by one plane into ``out``; returns the new vertex count."""
    m = 0
    cols = poly.shape[1]
    for k in range(count):
        a = poly[k]
        b = poly[(k + 1) % count]
        da = plane[0] * a[0] + plane[1] * a[1] + plane[2] * a[2] + plane[3]
        db = plane[0] * b[0] + plane[1] * b[1] + plane[2] * b[2] + plane[3]
        if da >= 0.0:
            out[m, :] = a
            m += 1
        if (da >= 0.0) != (db >= 0.0):
            if da >= 0.0:
                src, dst, ds, dd = a, b, da, db
            else:
                src, dst, ds, dd = b, a, db, da
            t = ds / (ds - dd)
            for c in range(cols):
                out[m, c] = src[c] + t * (dst[c] - src[c])
            m += 1
    return m


@kernel
def _project(src, k, fx, fy, cx, cy, xy, inv_z, j) -> None:
    """Project point ``k`` of ``src`` (x, y, z first) into output vertex ``j``."""
    iz = 1.0 / src[k, 2]
    xy[j, 0] = cx + fx * src[k, 0] * iz
    xy[j, 1] = cy - fy * src[k, 1] * iz
    inv_z[j] = iz


@kernel
def _project_inside(xyz, clip, fx, fy, cx, cy, xy, inv_z) -> bool:
    """Project every vertex; True when all of them are inside the six ``clip`` planes (the
    common case: nothing to clip, and triangles outside the screen draw nothing in the
    rasterizer). The planes are read into locals first: read from the array inside the
    loop, beside the stores to ``xy``, they were loaded again for every vertex (LUDWIG's
    2843 vertices: 20.8 µs then, 15.9 µs now)."""
    a0, b0, c0, d0 = clip[0, 0], clip[0, 1], clip[0, 2], clip[0, 3]
    a1, b1, c1, d1 = clip[1, 0], clip[1, 1], clip[1, 2], clip[1, 3]
    a2, b2, c2, d2 = clip[2, 0], clip[2, 1], clip[2, 2], clip[2, 3]
    a3, b3, c3, d3 = clip[3, 0], clip[3, 1], clip[3, 2], clip[3, 3]
    a4, b4, c4, d4 = clip[4, 0], clip[4, 1], clip[4, 2], clip[4, 3]
    a5, b5, c5, d5 = clip[5, 0], clip[5, 1], clip[5, 2], clip[5, 3]
    inside = True
    for i in range(xyz.shape[0]):
        x, y, z = xyz[i, 0], xyz[i, 1], xyz[i, 2]
        inside &= (
            (a0 * x + b0 * y + c0 * z + d0 >= 0.0)
            & (a1 * x + b1 * y + c1 * z + d1 >= 0.0)
            & (a2 * x + b2 * y + c2 * z + d2 >= 0.0)
            & (a3 * x + b3 * y + c3 * z + d3 >= 0.0)
            & (a4 * x + b4 * y + c4 * z + d4 >= 0.0)
            & (a5 * x + b5 * y + c5 * z + d5 >= 0.0)
        )
        _project(xyz, i, fx, fy, cx, cy, xy, inv_z, i)
    return inside


@kernel
def clip_project(xyz, attr, tris, colors, reject, clip, fx, fy, cx, cy):
    """Reject, clip and project a mesh.

    ``xyz`` (V, 3): camera-space positions; ``attr`` (V, K): their attributes. Returns
    screen ``xy``, ``inv_z``, attributes, triangles and their face colours, ready for the
    raster kernel: the inputs themselves when no vertex needs clipping.
    """
    nv = xyz.shape[0]
    nt = tris.shape[0]
    k = attr.shape[1]
    xy = np.empty((nv, 2))
    inv_z = np.empty(nv)
    if _project_inside(xyz, clip, fx, fy, cx, cy, xy, inv_z):
        return xy, inv_z, attr, tris, colors
    # Per vertex: bit p set when outside reject plane p, bit 8 + p when outside clip plane p.
    outside = np.zeros(nv, dtype=np.int32)
    _outside(xyz, reject, outside, 1)
    _outside(xyz, clip, outside, 256)
    status = np.zeros(nt, dtype=np.int8)  # 0 drop, 1 keep, 2 clip
    n_clip = 0
    n_keep = 0
    for t in range(nt):
        i0, i1, i2 = tris[t, 0], tris[t, 1], tris[t, 2]
        if min(i0, min(i1, i2)) < 0 or max(i0, max(i1, i2)) >= nv:
            continue
        o0, o1, o2 = outside[i0], outside[i1], outside[i2]
        if o0 & o1 & o2 & 255:  # all three outside one reject plane
            continue
        if (o0 | o1 | o2) >> 8:  # some vertex outside a clip plane
            status[t] = 2
            n_clip += 1
        else:
            status[t] = 1
            n_keep += 1
    total_v = nv + n_clip * MAX_POLY
    out_xy = np.zeros((total_v, 2))
    out_iz = np.zeros(total_v)
    out_attr = np.zeros((total_v, k))
    out_tris = np.empty((n_keep + n_clip * (MAX_POLY - 2), 3), dtype=np.int64)
    out_col = np.empty(out_tris.shape[0], dtype=np.uint8)
    for i in range(nv):
        if not outside[i] & 256:  # in front of the near plane
            out_xy[i] = xy[i]
            out_iz[i] = inv_z[i]
            out_attr[i] = attr[i]
    poly = np.empty((MAX_POLY + 1, 3 + k))
    tmp = np.empty_like(poly)
    nvo = nv
    nto = 0
    for t in range(nt):
        if status[t] == 1:
            out_tris[nto, 0] = tris[t, 0]
            out_tris[nto, 1] = tris[t, 1]
            out_tris[nto, 2] = tris[t, 2]
            out_col[nto] = colors[t]
            nto += 1
        elif status[t] == 2:
            for c in range(3):
                poly[c, :3] = xyz[tris[t, c]]
                poly[c, 3:] = attr[tris[t, c]]
            count = 3
            for p in range(clip.shape[0]):
                count = _clip_polygon(poly, count, clip[p], tmp)
                poly, tmp = tmp, poly
                if count < 3:
                    break
            if count < 3:
                continue
            for c in range(count):
                _project(poly, c, fx, fy, cx, cy, out_xy, out_iz, nvo + c)
                out_attr[nvo + c] = poly[c, 3:]
            for c in range(1, count - 1):
                out_tris[nto, 0] = nvo
                out_tris[nto, 1] = nvo + c
                out_tris[nto, 2] = nvo + c + 1
                out_col[nto] = colors[t]
                nto += 1
            nvo += count
    return out_xy[:nvo], out_iz[:nvo], out_attr[:nvo], out_tris[:nto], out_col[:nto]


@kernel
def clip_and_cut(xyz, attr, tris, colors, reject, clip, fx, fy, cx, cy, height, width, threads, clearing):
    """:func:`clip_project`, then the bands the result is drawn in
    (:func:`demokit.raster.balance.band_cuts`): one compiled call instead of two, each of
    which costs tens of microseconds when the caches are cold."""
    xy, inv_z, attr, tris, colors = clip_project(xyz, attr, tris, colors, reject, clip, fx, fy, cx, cy)
    return xy, inv_z, attr, tris, colors, band_cuts(xy, tris, height, width, threads, clearing)
