"""The raster kernel: every triangle of a batch in one numba call, one kernel per shading.

:func:`compiled` builds it for one shading mode from one source (the mode's flags are
closure constants, so numba compiles away what the mode does not use). How a triangle is
set up, walked and shaded, and why the loops are written as they are: docs/rasterizer.md,
"The kernel".
"""

from __future__ import annotations

from functools import cache

import numpy as np

from demokit.jit import kernel
from demokit.raster.atomic import fetch_add
from demokit.raster.edges import GUARD, HALF, SUB, edge_init, first_row, snap
from demokit.raster.prefetch import prefetch

# Mode numbers: positions in SHADINGS.
FLAT, GOURAUD, TEX_AFFINE, TEX_PERSP, TEX_GOURAUD, ENVMAP, PHONG_ENV, PHONG = range(8)

#: Size of the specular lookup table (n·h in 0..1 → specular term in levels).
SPEC_STEPS = 1024
#: Largest texture-coordinate offset within one triangle kept in fixed point (texels).
FIX_LIMIT = float(1 << 20)
ONE = 65536.0
#: Rows ahead whose first cache lines are prefetched.
AHEAD = 3
#: 1/z buffers of more pixels than this (2 MB) are prefetched.
PREFETCH_ABOVE = 1 << 19
#: Rows of triangles set up before their pixels are drawn (~40 kB of row state, in L1/L2).
CHUNK = 256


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
def gradients(p0: float, p1: float, p2: float, ex1: float, ey1: float, ex2: float, ey2: float, inv_area: float):
    """d/dx and d/dy of the plane through three vertex values (edges e1, e2 from vertex 0)."""
    d1 = p1 - p0
    d2 = p2 - p0
    return (d1 * ey2 - d2 * ey1) * inv_area, (d2 * ex1 - d1 * ex2) * inv_area


@kernel
def persp_uv(w: float, dw: float, pu: float, dpu: float, pv: float, dpv: float, ub: int, vb: int, o: int):
    """Exact perspective u, v (fixed point) at pixel ``o`` of a row whose first pixel has
    1/z ``w``, u/z ``pu``, v/z ``pv`` (with their steps ``d*``)."""
    w = w + dw * o
    w = w if w > 1e-300 else 1e-300
    inv = 1.0 / w
    return ub + fix((pu + dpu * o) * inv), vb + fix((pv + dpv * o) * inv)


@kernel
def perspective_rows(nr, span, rn, rw, rpu, rpv, rwg, rug, rvg, rub, rvb, ru, rv, rdu, rdv, rus, rvs):
    """Exact u, v at the first pixel of rows ``0..nr`` and at the end of their first runs,
    with the steps in between: one branch-free loop over 1-D arrays, so it is vectorised
    (the divisions of eight rows at once). It is a function of its own because LLVM does
    not vectorise it inline in the kernel, and a table lookup of 1/run length (a gather)
    would stop it too."""
    for s in range(nr):
        e = min(span, max(rn[s] - 1, 0))
        u, v = persp_uv(rw[s], rwg[s], rpu[s], rug[s], rpv[s], rvg[s], rub[s], rvb[s], 0)
        us, vs = persp_uv(rw[s], rwg[s], rpu[s], rug[s], rpv[s], rvg[s], rub[s], rvb[s], e)
        inv_e = 1.0 / e if e > 0 else 0.0  # 1/run length, computed, not looked up: no gather
        ru[s] = u
        rv[s] = v
        rdu[s] = np.int64((us - u) * inv_e)
        rdv[s] = np.int64((vs - v) * inv_e)
        rus[s] = us
        rvs[s] = vs


@cache
def attributes(mode: int, textured: bool) -> tuple[str, ...]:
    """The per-vertex inputs (``draw_*`` keyword names) a kernel reads, in column order of
    its ``attr`` array; envmap reads its ``env_uv`` where the others read ``uv``."""
    cols = {
        GOURAUD: ("intensity",),
        TEX_AFFINE: ("uv",),
        TEX_PERSP: ("uv",),
        TEX_GOURAUD: ("intensity", "uv"),
        ENVMAP: ("env_uv",),
        PHONG_ENV: ("env_uv",),
        PHONG: ("normals",),
    }.get(mode, ())
    return (("uv",) if textured and mode in (PHONG_ENV, PHONG) else ()) + cols


@cache
def compiled(mode: int, textured: bool, ztest: bool = True, zwrite: bool = True):
    """The kernel for one shading ``mode`` (texel as the colour when ``textured``), with
    or without the depth test and depth writes (compiled in: they are tested per pixel)."""
    texel = mode == TEX_GOURAUD or (textured and mode in (PHONG_ENV, PHONG))  # colour = texel
    shaded = mode in (GOURAUD, TEX_GOURAUD)  # linear shade level
    fetch = mode in (TEX_AFFINE, TEX_PERSP, ENVMAP) or texel  # reads tex[v, u]
    persp = mode == TEX_PERSP or texel
    env_level = mode == PHONG_ENV
    phong = mode == PHONG
    # The pixel: 0 the colour or texel itself, 1 table[g, c], 2 table[env level, c], 3 Phong.
    kind = 1 if shaded else 2 if env_level else 3 if phong else 0
    col, at = {}, 0
    for name in attributes(mode, textured):
        col[name] = at
        at += {"intensity": 1, "uv": 2, "env_uv": 2, "normals": 3}[name]
    cu = col.get("env_uv" if mode == ENVMAP else "uv", 0)
    return _factory(
        shaded,
        fetch,
        persp,
        env_level,
        phong,
        kind,
        col.get("intensity", 0),
        cu,
        col.get("env_uv", 0),
        col.get("normals", 0),
        ztest,
        zwrite,
    )


def _factory(shaded, fetch, persp, env_level, phong, kind, ci, cu, ce, cn, ztest, zwrite):
    """One kernel; the arguments are compile-time constants (see :func:`compiled`)."""

    @kernel
    def raster_batch(
        pixels, zbuf, xy, inv_z, tris, colors, attr, tex, env, table, light, spec, cull, span, bands, claim, clear
    ):
        """Draw every triangle of ``tris`` into each band of rows ``bands[k]..bands[k + 1]``
        of ``pixels``/``zbuf`` this thread claims; returns pixels written. ``claim[0]``,
        shared by the threads drawing the batch, is the next band's number, taken with an
        atomic add: threads share the bands out without coming back to Python (and to the
        GIL) between them. ``clear`` (palette index or -1, depth): the framebuffer's pending
        clears, applied to a band's rows before it is drawn.

        ``attr`` (V, K): the columns of :func:`attributes`; ``tex``, ``env``: (256, 256)
        uint8; ``table``: (L, 256) shade table; ``light`` (8,) and ``spec`` (SPEC_STEPS,)
        the Phong terms in levels (see ``PhongLight.arrays``).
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
        top_fix = np.int64(top * ONE)
        lx, ly, lz, hx, hy, hz, amb, dif = (
            light[0],
            light[1],
            light[2],
            light[3],
            light[4],
            light[5],
            light[6],
            light[7],
        )
        spec_last = SPEC_STEPS - 1
        # Prefetch only when the 1/z buffer is larger than a core's L2 cache would hold
        # beside the rest: a smaller one stays cached, and the hints cost a few instructions a row.
        far = len(zb) > PREFETCH_ABOVE
        span = max(span, 1)
        # 1/k for run lengths k: a multiply instead of a 64-bit divide per run.
        recip = np.zeros(max(span, width) + 1)
        recip[1:] = 1.0 / np.arange(1, len(recip))
        # The rows of a chunk of triangles (at least CHUNK rows, at most CHUNK + height),
        # set up by the edge walks: per row its first pixel index, length, 1/z, u/z, v/z, the
        # triangle's 1/z, u/z and v/z steps and texture origin (the inputs of the divisions,
        # one 1-D array each, so that their loop is vectorised), u, v, du, dv and u, v at the
        # end of the first run (its outputs); g, dg, env u, env v (``ri``) and the normal
        # (``rf``) at the first pixel. Per triangle of the chunk: its first and end row,
        # colour, texture origin and env steps (``ti``), its x steps (``tf``).
        cap = CHUNK + height
        rx = np.empty(cap, dtype=np.int64)
        rn = np.empty(cap, dtype=np.int64)
        rw = np.empty(cap)
        rpu = np.empty(cap)
        rpv = np.empty(cap)
        rwg = np.empty(cap)
        rug = np.empty(cap)
        rvg = np.empty(cap)
        rub = np.empty(cap, dtype=np.int64)
        rvb = np.empty(cap, dtype=np.int64)
        ru = np.empty(cap, dtype=np.int64)
        rv = np.empty(cap, dtype=np.int64)
        rdu = np.empty(cap, dtype=np.int64)
        rdv = np.empty(cap, dtype=np.int64)
        rus = np.empty(cap, dtype=np.int64)
        rvs = np.empty(cap, dtype=np.int64)
        ri = np.empty((cap, 4), dtype=np.int64)
        rf = np.empty((cap, 3))
        ti = np.empty((CHUNK + 1, 7), dtype=np.int64)
        tf = np.empty((CHUNK + 1, 6))
        drawn = 0
        ntris = tris.shape[0]
        # All ones, but not provably so: masking the pixel counter with it hides the trip
        # count from LLVM, which then does not unroll the perspective modes' pixel loops
        # (runs of at most ``span`` pixels, where an unrolled loop mispredicts twice).
        opaque = -1 - (ntris >> 62)
        # Names of its own: the triangle loop below has a `k` and a `last` of its own.
        n_bands = len(bands) - 1
        for _ in range(n_bands):
            claimed = fetch_add(claim, 0, 1)
            if claimed >= n_bands:
                break
            row_lo = max(bands[claimed], 0)
            row_hi = min(bands[claimed + 1], height)
            if clear[0] >= 0:
                pixels[row_lo:row_hi] = clear[0]
            if clear[1]:
                zbuf[row_lo:row_hi] = 0.0
            t = 0
            while t < ntris:
                nr = 0
                nt = 0
                while t < ntris and nr < CHUNK:
                    t += 1
                    i0 = tris[t - 1, 0]
                    i1 = tris[t - 1, 1]
                    i2 = tris[t - 1, 2]
                    if min(i0, min(i1, i2)) < 0 or max(i0, max(i1, i2)) >= nv:
                        continue
                    # Wholly above or below the rows drawn (a screen band): skip before any set-up.
                    fy0, fy1, fy2 = xy[i0, 1], xy[i1, 1], xy[i2, 1]
                    if max(fy0, max(fy1, fy2)) < row_lo - 1.0 or min(fy0, min(fy1, fy2)) > row_hi + 1.0:
                        continue
                    fx0, fx1, fx2 = xy[i0, 0], xy[i1, 0], xy[i2, 0]
                    if not (
                        abs(fx0) <= GUARD
                        and abs(fy0) <= GUARD
                        and abs(fx1) <= GUARD
                        and abs(fy1) <= GUARD
                        and abs(fx2) <= GUARD
                        and abs(fy2) <= GUARD
                    ):
                        continue
                    if not (np.isfinite(inv_z[i0]) and np.isfinite(inv_z[i1]) and np.isfinite(inv_z[i2])):
                        continue
                    if persp and not (inv_z[i0] > 0.0 and inv_z[i1] > 0.0 and inv_z[i2] > 0.0):
                        continue
                    x0 = snap(fx0)
                    y0 = snap(fy0)
                    x1 = snap(fx1)
                    y1 = snap(fy1)
                    x2 = snap(fx2)
                    y2 = snap(fy2)
                    area2 = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
                    if area2 == 0 or (cull and area2 > 0):
                        continue
                    # No pixel centre in the bounding box, or the box is off-screen: nothing to draw.
                    col_lo = max(first_row(min(x0, min(x1, x2))), 0)
                    col_hi = min((max(x0, max(x1, x2)) - HALF) // SUB + 1, width)
                    lo = max(first_row(min(y0, min(y1, y2))), row_lo)
                    hi = min(first_row(max(y0, max(y1, y2)) + 1), row_hi)
                    if col_lo >= col_hi or lo >= hi:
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
                    # Attribute planes, in pixels relative to the start vertex.
                    ex1 = (x1 - x0) / SUB
                    ey1 = (y1 - y0) / SUB
                    ex2 = (x2 - x0) / SUB
                    ey2 = (y2 - y0) / SUB
                    inv_area = (SUB * SUB) / area2
                    w0 = inv_z[i0]
                    w1 = inv_z[i1]
                    w2 = inv_z[i2]
                    wgx, wgy = gradients(w0, w1, w2, ex1, ey1, ex2, ey2, inv_area)
                    ga = ggx = ggy = 0.0
                    if shaded:
                        gs = levels - 1
                        ga = attr[i0, ci] * gs + 0.5
                        ggx, ggy = gradients(
                            ga, attr[i1, ci] * gs + 0.5, attr[i2, ci] * gs + 0.5, ex1, ey1, ex2, ey2, inv_area
                        )
                    ua = ugx = ugy = va = vgx = vgy = 0.0
                    ub = vb = np.int64(0)
                    if fetch:
                        u0 = attr[i0, cu]
                        v0 = attr[i0, cu + 1]
                        k0, k1, k2 = (w0, w1, w2) if persp else (1.0, 1.0, 1.0)
                        ua = (u0 - u0) * k0
                        va = (v0 - v0) * k0
                        ugx, ugy = gradients(
                            ua, (attr[i1, cu] - u0) * k1, (attr[i2, cu] - u0) * k2, ex1, ey1, ex2, ey2, inv_area
                        )
                        vgx, vgy = gradients(
                            va, (attr[i1, cu + 1] - v0) * k1, (attr[i2, cu + 1] - v0) * k2, ex1, ey1, ex2, ey2, inv_area
                        )
                        ub = wrap_base(u0)
                        vb = wrap_base(v0)
                    eua = eugx = eugy = eva = evgx = evgy = 0.0
                    eub = evb = np.int64(0)
                    if env_level:
                        e0 = attr[i0, ce]
                        f0 = attr[i0, ce + 1]
                        eua = e0 - e0
                        eva = f0 - f0
                        eugx, eugy = gradients(eua, attr[i1, ce] - e0, attr[i2, ce] - e0, ex1, ey1, ex2, ey2, inv_area)
                        evgx, evgy = gradients(
                            eva, attr[i1, ce + 1] - f0, attr[i2, ce + 1] - f0, ex1, ey1, ex2, ey2, inv_area
                        )
                        eub = wrap_base(e0)
                        evb = wrap_base(f0)
                    nxa = nxgx = nxgy = nya = nygx = nygy = nza = nzgx = nzgy = 0.0
                    if phong:
                        nxa = attr[i0, cn]
                        nya = attr[i0, cn + 1]
                        nza = attr[i0, cn + 2]
                        nxgx, nxgy = gradients(nxa, attr[i1, cn], attr[i2, cn], ex1, ey1, ex2, ey2, inv_area)
                        nygx, nygy = gradients(nya, attr[i1, cn + 1], attr[i2, cn + 1], ex1, ey1, ex2, ey2, inv_area)
                        nzgx, nzgy = gradients(nza, attr[i1, cn + 2], attr[i2, cn + 2], ex1, ey1, ex2, ey2, inv_area)
                    color = colors[t - 1]
                    # The rows, walked down two segments. Upper segment: left edge 2→0, right edge
                    # 0→1. Below the middle vertex the edge 1→2 replaces whichever of them ends there;
                    # the other one keeps stepping. This loop has no data-dependent branch, so the
                    # setup of many rows overlaps; the pixel loops run after it.
                    mid = first_row(min(y1, y2))
                    end = lo
                    ql = rl = qsl = rsl = dl = qr = rr = qsr = rsr = dr = np.int64(0)
                    for seg in range(2):
                        if seg == 0:
                            r0 = lo
                            r1 = min(mid, hi)
                            if r0 >= r1:
                                continue
                            ql, rl, qsl, rsl, dl = edge_init(x2, y2, x0, y0, r0 * SUB + HALF)
                            qr, rr, qsr, rsr, dr = edge_init(x0, y0, x1, y1, r0 * SUB + HALF)
                        else:
                            r0 = max(mid, lo)
                            r1 = hi
                            if r0 >= r1 or y1 == y2:  # a flat bottom's row is not top-left
                                break
                            if y2 > y1:
                                qr, rr, qsr, rsr, dr = edge_init(x1, y1, x2, y2, r0 * SUB + HALF)
                                if end == lo:
                                    ql, rl, qsl, rsl, dl = edge_init(x2, y2, x0, y0, r0 * SUB + HALF)
                            else:
                                ql, rl, qsl, rsl, dl = edge_init(x1, y1, x2, y2, r0 * SUB + HALF)
                                if end == lo:
                                    qr, rr, qsr, rsr, dr = edge_init(x0, y0, x1, y1, r0 * SUB + HALF)
                        for py in range(r0, r1):
                            s = np.uint64(py + nr - lo)  # unsigned: no negative-index wraparound per access
                            xl = max(-ql, 0)
                            n = min(qr + 1, width) - xl
                            rx[s] = py * width + xl
                            rn[s] = n
                            k = max(n - 1, 0)
                            dyc = (py * SUB + HALF - y0) / SUB
                            dxc = (xl * SUB + HALF - x0) / SUB
                            wr = w0 + wgx * dxc + wgy * dyc
                            rw[s] = wr
                            if shaded:
                                gv = ga + ggx * dxc + ggy * dyc
                                g0 = clampf(gv, 0.0, top)
                                g1 = clampf(gv + ggx * (n - 1), 0.0, top)
                                g = np.int64(g0 * ONE)
                                dg = np.int64((g1 - g0) * ONE * recip[k])
                                last = g + dg * k
                                if k > 0 and (last < 0 or last >= top_fix):  # rounding overshoot: exact step
                                    dg = (np.int64(g1 * ONE) - g) // k
                                ri[s, 0] = g
                                ri[s, 1] = dg
                            if fetch:
                                pu = ua + ugx * dxc + ugy * dyc
                                pv = va + vgx * dxc + vgy * dyc
                                if persp:
                                    rpu[s] = pu
                                    rpv[s] = pv
                                    rwg[s] = wgx
                                    rug[s] = ugx
                                    rvg[s] = vgx
                                    rub[s] = ub
                                    rvb[s] = vb
                                else:
                                    ru[s] = ub + fix(pu)
                                    rv[s] = vb + fix(pv)
                                    rdu[s] = fix(ugx)
                                    rdv[s] = fix(vgx)
                            if env_level:
                                ri[s, 2] = eub + fix(eua + eugx * dxc + eugy * dyc)
                                ri[s, 3] = evb + fix(eva + evgx * dxc + evgy * dyc)
                            if phong:
                                rf[s, 0] = nxa + nxgx * dxc + nxgy * dyc
                                rf[s, 1] = nya + nygx * dxc + nygy * dyc
                                rf[s, 2] = nza + nzgx * dxc + nzgy * dyc
                            # Branch-free DDA step (a carry is as likely as not: no prediction).
                            rl += rsl
                            cl = np.int64(rl >= dl)
                            rl -= cl * dl
                            ql += qsl + cl
                            rr += rsr
                            cr = np.int64(rr >= dr)
                            rr -= cr * dr
                            qr += qsr + cr
                        end = r1
                    if end == lo:
                        continue
                    ti[nt, 0] = nr
                    ti[nt, 1] = nr + end - lo
                    ti[nt, 2] = color
                    ti[nt, 3] = ub
                    ti[nt, 4] = vb
                    ti[nt, 5] = fix(eugx)
                    ti[nt, 6] = fix(evgx)
                    tf[nt, 0] = wgx
                    tf[nt, 1] = ugx
                    tf[nt, 2] = vgx
                    tf[nt, 3] = nxgx
                    tf[nt, 4] = nygx
                    tf[nt, 5] = nzgx
                    nr += end - lo
                    nt += 1
                if persp:
                    perspective_rows(nr, span, rn, rw, rpu, rpv, rwg, rug, rvg, rub, rvb, ru, rv, rdu, rdv, rus, rvs)
                # The pixels, triangle by triangle in the input order, row by row; perspective
                # rows longer than ``span`` in several runs.
                for j in range(nt):
                    s0, s1, color, ub, vb, deu, dev = (
                        ti[j, 0],
                        ti[j, 1],
                        ti[j, 2],
                        ti[j, 3],
                        ti[j, 4],
                        ti[j, 5],
                        ti[j, 6],
                    )
                    wgx, ugx, vgx, nxgx, nygx, nzgx = tf[j, 0], tf[j, 1], tf[j, 2], tf[j, 3], tf[j, 4], tf[j, 5]
                    for q in range(s0, s1):
                        s = np.uint64(q)
                        n = rn[s]
                        if n <= 0:
                            continue
                        xa = rx[s]
                        if far and q + AHEAD < nr:
                            ahead = min(rx[np.uint64(q + AHEAD)], len(zb) - 17)
                            prefetch(zb, ahead)
                            prefetch(zb, ahead + 16)
                            prefetch(pix, ahead)
                        z = rw[s]
                        g, dg, eu, ev = ri[s, 0], ri[s, 1], ri[s, 2], ri[s, 3]
                        u, v, du, dv, us, vs = ru[s], rv[s], rdu[s], rdv[s], rus[s], rvs[s]
                        nx, ny, nz = rf[s, 0], rf[s, 1], rf[s, 2]
                        m = min(span, n) if persp else n
                        o = 0
                        while True:
                            # The next run ends on the next division point, or on the row's last
                            # pixel; its division is issued here, to overlap this run's pixels.
                            o2 = o + m
                            m2 = min(span, n - o2)
                            ue, ve = us, vs
                            if o2 < n:
                                ue, ve = persp_uv(
                                    rw[s],
                                    wgx,
                                    rpu[s],
                                    ugx,
                                    rpv[s],
                                    vgx,
                                    ub,
                                    vb,
                                    o2 + m2 if o2 + m2 < n else o2 + m2 - 1,
                                )
                            x = xa + o
                            xe = xa + o2
                            # Counted per run, less the pixels the z-test rejects: a counter
                            # stepped per pixel is spilled to memory, a chain of stores.
                            drawn += xe - x
                            while x < xe:
                                i = np.uint64(x)
                                zf = np.float32(z)
                                if ztest and not zf >= zb[i]:
                                    drawn -= 1
                                else:
                                    if zwrite:
                                        zb[i] = zf
                                    c = color
                                    if fetch:
                                        c = texf[np.uint64(((v >> 8) & 0xFF00) | ((u >> 16) & 0xFF))]
                                    if kind == 0:
                                        pix[i] = c
                                    elif kind == 1:
                                        pix[i] = tabf[np.uint64(((g >> 8) & -256) | c)]
                                    elif kind == 2:
                                        level = np.uint64(envf[np.uint64(((ev >> 8) & 0xFF00) | ((eu >> 16) & 0xFF))])
                                        pix[i] = tabf[(level << np.uint64(8)) | np.uint64(c)]
                                    else:
                                        inv = 1.0 / np.sqrt(nx * nx + ny * ny + nz * nz)
                                        d = (nx * lx + ny * ly + nz * lz) * inv
                                        sp = (nx * hx + ny * hy + nz * hz) * inv
                                        d = d if d > 0.0 else 0.0
                                        sp = sp if sp > 0.0 else 0.0
                                        sp = sp if sp < 1.0 else 1.0
                                        lev = amb + dif * d + spec[np.uint64(np.int64(sp * spec_last + 0.5))]
                                        lev = lev if lev > 0.0 else 0.0
                                        lev = lev if lev < top else top
                                        pix[i] = tabf[np.uint64((np.int64(lev) << 8) | c)]
                                z += wgx
                                g += dg
                                u += du
                                v += dv
                                eu += deu
                                ev += dev
                                nx += nxgx
                                ny += nygx
                                nz += nzgx
                                x = (x + 1) & opaque if persp else x + 1
                            if o2 >= n:
                                break
                            # The next run starts on this one's exact end value.
                            u, v = us, vs
                            if o2 + m2 < n:
                                du = np.int64((ue - u) * recip[m2])
                                dv = np.int64((ve - v) * recip[m2])
                            elif m2 > 1:
                                du = np.int64((ue - u) * recip[m2 - 1])
                                dv = np.int64((ve - v) * recip[m2 - 1])
                            us, vs = ue, ve
                            o = o2
                            m = m2
        return drawn

    return raster_batch
