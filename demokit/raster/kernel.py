"""Stage 2, the batch kernel: every triangle of a mesh in one numba call.

Per triangle: reject what cannot draw (bad index, non-finite or beyond-guard vertex, zero
area on the grid, back face when culling, off-screen), orient it (E > 0 inside), rotate its
vertices to a canonical start (top-most, then left-most) so any vertex order gives the
same bits, and set up every attribute as a screen-space plane ``a0 + gx dx + gy dy``
relative to that start vertex. The rows are walked in two segments, above and below the
middle vertex, each bounded by one left and one right edge (:mod:`.edges`).

Per row, every attribute is evaluated exactly at the span's first pixel centre: this is
the sub-pixel prestep (``ceil(y) - y`` from the vertex to the row centre) and the
sub-texel prestep (``ceil(x) - x`` from the edge to the pixel centre) in one step, with
no accumulated error between rows. Then the inner loop for the mode runs over the span.

Inner loops step 1/z as float64 (stored as float32) and everything else in 16.16 fixed
point: texture coordinates wrap with ``& 255`` so no texel index can leave 0..255, and
a shade level ``g >> 16`` is clamped at both ends of the run so it stays in range in
between. The only data-dependent branch is the z-test (pass when 1/z >= stored, so a
second pass over the same geometry draws); ``ztest``/``zwrite``/``textured`` are
loop-invariant. Perspective modes interpolate (u - u0)/z, (v - v0)/z and 1/z; every
``span`` pixels they divide and step u, v linearly in between (the last, shorter sub-span
ends on its own last pixel, so every division is inside the triangle). Subtracting the
start vertex's u0 keeps a constant coordinate exactly constant.

The inner loops are written out in this one function on purpose: a numba call per row
costs more than a small triangle's row of pixels.
"""

from __future__ import annotations

import numpy as np

from demokit.jit import kernel
from demokit.raster.edges import GUARD, HALF, SUB, edge_init, first_row, snap
from demokit.raster.prefetch import prefetch

# Mode numbers: positions in SHADINGS.
FLAT, GOURAUD, TEX_AFFINE, TEX_PERSP, TEX_GOURAUD, ENVMAP, PHONG_ENV, PHONG = range(8)

# Interpolated planes per triangle.
S_W, S_G, S_U, S_V, S_EU, S_EV, S_NX, S_NY, S_NZ = range(9)
N_SLOTS = 9
# Columns of the per-vertex attribute array ``attr`` (V, 8).
A_I, A_U, A_V, A_EU, A_EV, A_NX, A_NY, A_NZ = range(8)
N_ATTR = 8

#: Size of the specular lookup table (n·h in 0..1 → specular term in levels).
SPEC_STEPS = 1024
#: Largest texture-coordinate offset within one triangle kept in fixed point (texels).
FIX_LIMIT = float(1 << 20)
ONE = 65536.0
#: Rows ahead whose first cache lines are prefetched.
AHEAD = 3


@kernel
def fix(a: float) -> int:
    """16.16 fixed point of a texel coordinate, NaN/inf safe (clamped to ±FIX_LIMIT)."""
    a = a if a > -FIX_LIMIT else -FIX_LIMIT
    a = a if a < FIX_LIMIT else FIX_LIMIT
    return np.int64(a * ONE)


@kernel
def clampf(a: float, lo: float, hi: float) -> float:
    """``a`` limited to [lo, hi]; NaN becomes lo."""
    a = a if a > lo else lo
    return a if a < hi else hi


@kernel
def wrap_base(a: float) -> int:
    """A per-triangle texture origin reduced to 0..256 texels, in fixed point."""
    return fix(a - 256.0 * np.floor(a / 256.0))


@kernel
def persp_uv(val, gx, ub, vb, o):
    """Exact perspective u, v (fixed point) at pixel ``o`` of the current row."""
    w = val[S_W] + gx[S_W] * o
    w = w if w > 1e-300 else 1e-300
    inv = 1.0 / w
    return ub + fix((val[S_U] + gx[S_U] * o) * inv), vb + fix((val[S_V] + gx[S_V] * o) * inv)


@kernel
def active_slots(mode, shaded, uses_uv):
    """The planes a mode interpolates per row (1/z always)."""
    slots = [S_W]
    if shaded:
        slots.append(S_G)
    if uses_uv:
        slots += [S_U, S_V]
    if mode == PHONG_ENV:
        slots += [S_EU, S_EV]
    if mode == PHONG:
        slots += [S_NX, S_NY, S_NZ]
    return np.array(slots, dtype=np.int64)


@kernel
def raster_batch(
    pixels, zbuf, xy, inv_z, tris, colors, attr, mode, textured, tex, env, table,
    light, spec, ztest, zwrite, cull, span,
):
    """Draw every triangle of ``tris`` into ``pixels``/``zbuf``; returns pixels written.

    ``tex``, ``env``: (256, 256) uint8; ``table``: (L, 256) shade table; ``light`` (8,) and
    ``spec`` (SPEC_STEPS,) the Phong terms in levels (see ``PhongLight.arrays``).
    """
    height, width = pixels.shape
    pix = pixels.reshape(-1)
    zb = zbuf.reshape(-1)
    texf = tex.reshape(-1)
    envf = env.reshape(-1)
    tabf = table.reshape(-1)
    nv = xy.shape[0]
    levels = table.shape[0]
    top = levels - 0.5
    tex_on = mode == TEX_GOURAUD or ((mode == PHONG_ENV or mode == PHONG) and textured)
    uses_uv = mode == TEX_AFFINE or mode == TEX_PERSP or mode == ENVMAP or tex_on
    persp = mode == TEX_PERSP or tex_on
    shaded = mode == GOURAUD or mode == TEX_GOURAUD
    lx, ly, lz, hx, hy, hz, amb, dif = light[0], light[1], light[2], light[3], light[4], light[5], light[6], light[7]
    spec_last = SPEC_STEPS - 1
    active = active_slots(mode, shaded, uses_uv)
    span = max(span, 1)
    # 1/k for run lengths k: a multiply instead of a 64-bit divide (~40 cycles) per run.
    recip = np.zeros(max(span, width) + 1)
    recip[1:] = 1.0 / np.arange(1, len(recip))
    idx = np.empty(3, dtype=np.int64)
    pv = np.zeros((3, N_SLOTS))
    a0 = np.zeros(N_SLOTS)
    gx = np.zeros(N_SLOTS)
    gy = np.zeros(N_SLOTS)
    val = np.zeros(N_SLOTS)
    drawn = 0
    for t in range(tris.shape[0]):
        i0 = tris[t, 0]
        i1 = tris[t, 1]
        i2 = tris[t, 2]
        if min(i0, min(i1, i2)) < 0 or max(i0, max(i1, i2)) >= nv:
            continue
        ok = True
        for i in (i0, i1, i2):
            if not (abs(xy[i, 0]) <= GUARD and abs(xy[i, 1]) <= GUARD and np.isfinite(inv_z[i])):
                ok = False
            elif persp and not inv_z[i] > 0.0:
                ok = False
        if not ok:
            continue
        x0 = snap(xy[i0, 0])
        y0 = snap(xy[i0, 1])
        x1 = snap(xy[i1, 0])
        y1 = snap(xy[i1, 1])
        x2 = snap(xy[i2, 0])
        y2 = snap(xy[i2, 1])
        area2 = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if area2 == 0 or (cull and area2 > 0):
            continue
        if area2 < 0:  # front face: counter-clockwise on screen; orient it E > 0 inside
            i1, i2 = i2, i1
            x1, y1, x2, y2 = x2, y2, x1, y1
            area2 = -area2
        # Canonical start: the top-most vertex, left-most among equals (rotation keeps winding).
        if (y1 < y0 or (y1 == y0 and x1 < x0)) and (y1 < y2 or (y1 == y2 and x1 < x2)):
            i0, i1, i2 = i1, i2, i0
            x0, y0, x1, y1, x2, y2 = x1, y1, x2, y2, x0, y0
        elif y2 < y0 or (y2 == y0 and x2 < x0):
            i0, i1, i2 = i2, i0, i1
            x0, y0, x1, y1, x2, y2 = x2, y2, x0, y0, x1, y1
        if max(x0, max(x1, x2)) < HALF or first_row(min(x0, min(x1, x2))) >= width:
            continue
        y_mid = min(y1, y2)
        lo = max(first_row(y0), 0)
        hi = min(first_row(max(y1, y2) + 1), height)
        mid = first_row(y_mid)
        if lo >= hi:
            continue
        # Attribute planes, in pixels relative to the start vertex.
        idx[0] = i0
        idx[1] = i1
        idx[2] = i2
        for c in range(3):
            i = idx[c]
            w = inv_z[i]
            k = w if persp else 1.0
            pv[c, S_W] = w
            pv[c, S_G] = attr[i, A_I] * (levels - 1) + 0.5
            pv[c, S_U] = (attr[i, A_U] - attr[i0, A_U]) * k
            pv[c, S_V] = (attr[i, A_V] - attr[i0, A_V]) * k
            pv[c, S_EU] = attr[i, A_EU] - attr[i0, A_EU]
            pv[c, S_EV] = attr[i, A_EV] - attr[i0, A_EV]
            pv[c, S_NX] = attr[i, A_NX]
            pv[c, S_NY] = attr[i, A_NY]
            pv[c, S_NZ] = attr[i, A_NZ]
        ex1 = (x1 - x0) / SUB
        ey1 = (y1 - y0) / SUB
        ex2 = (x2 - x0) / SUB
        ey2 = (y2 - y0) / SUB
        inv_area = (SUB * SUB) / area2
        for s in range(N_SLOTS):
            p0 = pv[0, s]
            d1 = pv[1, s] - p0
            d2 = pv[2, s] - p0
            a0[s] = p0
            gx[s] = (d1 * ey2 - d2 * ey1) * inv_area
            gy[s] = (d2 * ex1 - d1 * ex2) * inv_area
        ub = wrap_base(attr[i0, A_U])
        vb = wrap_base(attr[i0, A_V])
        eub = wrap_base(attr[i0, A_EU])
        evb = wrap_base(attr[i0, A_EV])
        color = colors[t]
        for seg in range(2):
            # Above the middle vertex: left edge 2→0, right edge 0→1. Below it the edge
            # 1→2 replaces whichever of them ends at the middle vertex.
            lax, lay, lbx, lby = x2, y2, x0, y0
            rax, ray, rbx, rby = x0, y0, x1, y1
            if seg == 0:
                r0 = lo
                r1 = min(mid, hi)
            else:
                r0 = max(mid, lo)
                r1 = hi
                if y2 > y1:
                    rax, ray, rbx, rby = x1, y1, x2, y2
                elif y1 > y2:
                    lax, lay, lbx, lby = x1, y1, x2, y2
                else:
                    r1 = r0  # flat bottom: its row is not top-left
            if r0 >= r1:
                continue
            ql, rl, qsl, rsl, dl = edge_init(lax, lay, lbx, lby, r0 * SUB + HALF)
            qr, rr, qsr, rsr, dr = edge_init(rax, ray, rbx, rby, r0 * SUB + HALF)
            for py in range(r0, r1):
                xl = max(-ql, 0)
                xr = min(qr + 1, width)
                if py + AHEAD < r1:
                    ahead = (py + AHEAD) * width + min(max(-ql - AHEAD * qsl, 0), width - 1)
                    prefetch(zb, ahead)
                    prefetch(zb, min(ahead + 16, len(zb) - 1))
                    prefetch(pix, ahead)
                if xl < xr:
                    dyc = (py * SUB + HALF - y0) / SUB
                    dxc = (xl * SUB + HALF - x0) / SUB
                    for s in active:
                        val[s] = a0[s] + gx[s] * dxc + gy[s] * dyc
                    n = xr - xl
                    row = py * width + xl
                    z = val[S_W]
                    dz = gx[S_W]
                    g = np.int64(0)
                    dg = np.int64(0)
                    if shaded:
                        g0 = clampf(val[S_G], 0.0, top)
                        g1 = clampf(val[S_G] + gx[S_G] * (n - 1), 0.0, top)
                        g = np.int64(g0 * ONE)
                        if n > 1:
                            dg = np.int64((g1 - g0) * ONE * recip[n - 1])
                            last = g + dg * (n - 1)
                            if last < 0 or last >= np.int64(top * ONE):  # rounding overshoot: exact step
                                dg = (np.int64(g1 * ONE) - g) // (n - 1)
                    eu = deu = ev = dev = u = du = v = dv = np.int64(0)
                    if mode == PHONG_ENV:
                        eu = eub + fix(val[S_EU])
                        deu = fix(gx[S_EU])
                        ev = evb + fix(val[S_EV])
                        dev = fix(gx[S_EV])
                    if uses_uv and not persp:
                        u = ub + fix(val[S_U])
                        du = fix(gx[S_U])
                        v = vb + fix(val[S_V])
                        dv = fix(gx[S_V])
                    nx, ny, nz = val[S_NX], val[S_NY], val[S_NZ]
                    dnx, dny, dnz = gx[S_NX], gx[S_NY], gx[S_NZ]
                    step = span if persp else n
                    us, vs = u, v
                    if persp:
                        us, vs = persp_uv(val, gx, ub, vb, 0)
                    o = 0
                    while o < n:
                        m = min(step, n - o)
                        if persp:
                            u, v = us, vs
                            if o + m < n:
                                us, vs = persp_uv(val, gx, ub, vb, o + m)
                                du = np.int64((us - u) * recip[m])
                                dv = np.int64((vs - v) * recip[m])
                            elif m > 1:
                                ue, ve = persp_uv(val, gx, ub, vb, o + m - 1)
                                du = np.int64((ue - u) * recip[m - 1])
                                dv = np.int64((ve - v) * recip[m - 1])
                        xa = row + o
                        xb = xa + m
                        o += m
                        if mode == FLAT:
                            for x in range(xa, xb):
                                zf = np.float32(z)
                                if not ztest or zf >= zb[x]:
                                    if zwrite:
                                        zb[x] = zf
                                    pix[x] = color
                                    drawn += 1
                                z += dz
                        elif shaded:
                            for x in range(xa, xb):
                                zf = np.float32(z)
                                if not ztest or zf >= zb[x]:
                                    if zwrite:
                                        zb[x] = zf
                                    c = texf[((v >> 8) & 0xFF00) | ((u >> 16) & 0xFF)] if tex_on else color
                                    pix[x] = tabf[((g >> 8) & -256) | c]
                                    drawn += 1
                                z += dz
                                g += dg
                                u += du
                                v += dv
                        elif mode == PHONG_ENV:
                            for x in range(xa, xb):
                                zf = np.float32(z)
                                if not ztest or zf >= zb[x]:
                                    if zwrite:
                                        zb[x] = zf
                                    c = texf[((v >> 8) & 0xFF00) | ((u >> 16) & 0xFF)] if tex_on else color
                                    level = np.int64(envf[((ev >> 8) & 0xFF00) | ((eu >> 16) & 0xFF)])
                                    pix[x] = tabf[(level << 8) | c]
                                    drawn += 1
                                z += dz
                                eu += deu
                                ev += dev
                                u += du
                                v += dv
                        elif mode == PHONG:
                            for x in range(xa, xb):
                                zf = np.float32(z)
                                if not ztest or zf >= zb[x]:
                                    if zwrite:
                                        zb[x] = zf
                                    inv = 1.0 / np.sqrt(nx * nx + ny * ny + nz * nz)
                                    d = (nx * lx + ny * ly + nz * lz) * inv
                                    sp = (nx * hx + ny * hy + nz * hz) * inv
                                    d = d if d > 0.0 else 0.0
                                    sp = sp if sp > 0.0 else 0.0
                                    sp = sp if sp < 1.0 else 1.0
                                    lev = amb + dif * d + spec[np.int64(sp * spec_last + 0.5)]
                                    lev = lev if lev > 0.0 else 0.0
                                    lev = lev if lev < top else top
                                    c = texf[((v >> 8) & 0xFF00) | ((u >> 16) & 0xFF)] if tex_on else color
                                    pix[x] = tabf[(np.int64(lev) << 8) | c]
                                    drawn += 1
                                z += dz
                                nx += dnx
                                ny += dny
                                nz += dnz
                                u += du
                                v += dv
                        else:
                            for x in range(xa, xb):
                                zf = np.float32(z)
                                if not ztest or zf >= zb[x]:
                                    if zwrite:
                                        zb[x] = zf
                                    pix[x] = texf[((v >> 8) & 0xFF00) | ((u >> 16) & 0xFF)]
                                    drawn += 1
                                z += dz
                                u += du
                                v += dv
                # Branch-free DDA step (a carry is as likely as not: no prediction).
                rl += rsl
                cl = np.int64(rl >= dl)
                rl -= cl * dl
                ql += qsl + cl
                rr += rsr
                cr = np.int64(rr >= dr)
                rr -= cr * dr
                qr += qsr + cr
    return drawn
