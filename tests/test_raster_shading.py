"""Shading values against exact plane evaluation at pixel centres, and image invariances."""

import numpy as np
import pytest

from demokit.framebuffer import Framebuffer
from demokit.raster import SHADINGS, PhongLight, draw_triangles
from demokit.raster import reference as ref

W, H = 64, 48
U_TEX = np.tile(np.arange(256, dtype=np.uint8), (256, 1))  # texel [v, u] = u
V_TEX = U_TEX.T.copy()  # texel [v, u] = v


def identity_table(levels=256):
    """Shade table whose output is the level itself (so the picture shows g)."""
    return np.repeat(np.arange(levels, dtype=np.uint8)[:, None], 256, axis=1)


def triangles(rng, count, lo=4, hi=(W - 4, H - 4), spread=14.0):
    centre = rng.uniform(lo, hi, size=(count, 1, 2))
    return centre + rng.normal(0, spread, size=(count, 3, 2))


def draw(tri, shading, size=(W, H), inv_z=None, **kw):
    fb = Framebuffer(*size)
    iz = np.ones(3) if inv_z is None else inv_z
    n = draw_triangles(fb, tri, iz, [[0, 1, 2]], shading, ztest=False, **kw)
    return fb, n


def cyclic(a, b):
    d = (a.astype(int) - b.astype(int)) % 256
    return np.minimum(d, 256 - d)


def test_gouraud_matches_plane_within_one_level():
    rng = np.random.default_rng(1)
    exact = total = 0
    for tri in triangles(rng, 60):
        inten = rng.uniform(0, 1, 3)
        fb, _ = draw(tri, "gouraud", intensity=inten, shade_table=identity_table())
        mask = ref.coverage(tri, W, H)
        want = np.clip(np.floor(ref.plane(tri, inten * 255 + 0.5, W, H)), 0, 255)[mask]
        got = fb.pixels[mask].astype(int)
        assert np.all(np.abs(got - want) <= 1)  # 1/256 of the range
        exact += np.sum(got == want)
        total += mask.sum()
    assert exact / total > 0.99


@pytest.mark.parametrize("shading", ["texture_affine", "envmap"])
def test_affine_uv_matches_plane_within_one_texel(shading):
    rng = np.random.default_rng(2)
    for tri in triangles(rng, 40):
        uv = rng.uniform(-300, 700, (3, 2))
        key = ("env_uv", "env_map") if shading == "envmap" else ("uv", "texture")
        mask = ref.coverage(tri, W, H)
        for col, tex in ((0, U_TEX), (1, V_TEX)):
            fb, _ = draw(tri, shading, **{key[0]: uv, key[1]: tex})
            want = np.floor(ref.plane(tri, uv[:, col], W, H)) % 256
            assert np.all(cyclic(fb.pixels[mask], want[mask]) <= 1)


def perspective_case(rng):
    """A random cell of a textured wall turned 25° away, about a texel per pixel: depth
    varies along every row, so spans really curve (up to ~0.3 texel off a straight line)."""
    a0, b0 = rng.uniform(-1.5, 0.5), rng.uniform(-0.9, 0.1)
    a, b = np.array([a0, a0 + 1, a0, a0 + 1]), np.array([b0, b0, b0 + 1, b0 + 1])
    theta = np.radians(25)
    pts = np.column_stack([a * np.cos(theta), b, 4.0 + a * np.sin(theta)])[rng.permutation(4)[:3]]
    z = pts[:, 2]
    tri = np.column_stack([32 + 80 * pts[:, 0] / z, 24 - 80 * pts[:, 1] / z])
    uv = np.column_stack([pts[:, 0] / np.cos(theta), pts[:, 1]]) * 20 + rng.uniform(0, 256, 2)
    return tri, 1.0 / z, uv


def exact_persp(tri, inv_z, values):
    return ref.plane(tri, values * inv_z, W, H) / ref.plane(tri, inv_z, W, H)


def test_perspective_uv_within_half_texel_and_exact_at_span_starts():
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        tri, inv_z, uv = perspective_case(rng)
        mask = ref.coverage(tri, W, H)
        if mask.sum() < 20:
            continue
        starts = np.zeros_like(mask)
        for y in np.nonzero(mask.any(axis=1))[0]:
            xs = np.nonzero(mask[y])[0]
            starts[y, xs[0] :: 16] = True
        for col, tex in ((0, U_TEX), (1, V_TEX)):
            u = exact_persp(tri, inv_z, uv[:, col])
            fb16, _ = draw(tri, "texture_persp", inv_z=inv_z, uv=uv, texture=tex, span=16)
            fb1, _ = draw(tri, "texture_persp", inv_z=inv_z, uv=uv, texture=tex, span=1)
            got = fb16.pixels.astype(int)
            lo, hi = np.floor(u - 0.5) % 256, np.floor(u + 0.5) % 256
            assert np.all(((got == lo) | (got == hi))[mask])
            near_edge = np.abs(u - np.round(u)) < 1e-6
            exact = (fb1.pixels == np.floor(u) % 256) | near_edge
            assert exact[mask].all()
            assert np.array_equal(fb16.pixels[starts], fb1.pixels[starts])
            checked += 1
    assert checked > 30


def test_spans_of_8_also_stay_within_half_a_texel():
    rng = np.random.default_rng(4)
    for _ in range(20):
        tri, inv_z, uv = perspective_case(rng)
        u = exact_persp(tri, inv_z, uv[:, 0])
        fb, _ = draw(tri, "texture_persp", inv_z=inv_z, uv=uv, texture=U_TEX, span=8)
        mask = ref.coverage(tri, W, H)
        ok = (fb.pixels == np.floor(u - 0.5) % 256) | (fb.pixels == np.floor(u + 0.5) % 256)
        assert ok[mask].all()


def test_constant_attributes_stay_exactly_constant():
    rng = np.random.default_rng(5)
    tex = rng.integers(0, 256, (256, 256)).astype(np.uint8)
    for tri in triangles(rng, 30):
        inv_z = 1.0 / rng.uniform(1, 20, 3)
        mask = ref.coverage(tri, W, H)
        fb, _ = draw(tri, "gouraud", intensity=np.full(3, 0.37), shade_table=identity_table())
        assert np.all(fb.pixels[mask] == int(np.floor(0.37 * 255 + 0.5)))
        uv = np.tile([37.0, 200.0], (3, 1))  # exactly on a texel boundary
        for shading in ("texture_affine", "texture_persp", "texture_gouraud"):
            fb, _ = draw(
                tri,
                shading,
                inv_z=inv_z,
                uv=uv,
                texture=tex,
                intensity=np.ones(3),
                shade_table=np.tile(np.arange(256, dtype=np.uint8), (4, 1)),
            )
            assert np.all(fb.pixels[mask] == tex[200, 37]), shading


def test_shade_levels_never_leave_the_table():
    """Extreme intensities on slivers and large triangles: levels stay in the table, and
    in-range vertex intensities still match the plane within a level."""
    rng = np.random.default_rng(6)
    levels = 8
    tex = rng.integers(0, 256, (256, 256)).astype(np.uint8)
    for k, tri in enumerate(triangles(rng, 80, spread=20)):
        if k % 2:
            tri = tri[0] + (tri - tri[0]) * [1.0, 0.02]  # a needle
        for inten in (rng.choice([0.0, 1.0], 3), rng.choice([-0.5, 1.5], 3)):
            for shading in ("gouraud", "texture_gouraud"):
                fb, _ = draw(
                    tri,
                    shading,
                    intensity=inten,
                    uv=rng.uniform(0, 256, (3, 2)),
                    texture=tex,
                    shade_table=identity_table(levels),
                    inv_z=1.0 / rng.uniform(1, 5, 3),
                )
                mask = ref.coverage(tri, W, H)
                got = fb.pixels[mask].astype(int)
                assert got.max(initial=0) <= levels - 1
                if inten.min() >= 0 and inten.max() <= 1:
                    want = np.clip(np.floor(ref.plane(tri, inten * (levels - 1) + 0.5, W, H)), 0, levels - 1)
                    assert np.all(np.abs(got - want[mask]) <= 1)


def env_level_map(levels):
    u, v = np.meshgrid(np.arange(256), np.arange(256))
    return ((u + 3 * v) % (levels + 5)).astype(np.uint8)  # some entries beyond the last level


def test_phong_env_is_the_shade_table_at_the_env_level():
    rng = np.random.default_rng(7)
    levels = 16
    table = ((np.arange(levels)[:, None] * 7 + np.arange(256)[None, :] * 3) % 256).astype(np.uint8)
    env = env_level_map(levels)
    tex = rng.integers(0, 256, (256, 256)).astype(np.uint8)
    for tri in triangles(rng, 20):
        inv_z = 1.0 / rng.uniform(1, 8, 3)
        env_uv, uv = rng.uniform(0, 256, (3, 2)), rng.uniform(0, 512, (3, 2))
        mask = ref.coverage(tri, W, H)
        lv, _ = draw(tri, "envmap", inv_z=inv_z, env_uv=env_uv, env_map=env)
        texel, _ = draw(tri, "texture_persp", inv_z=inv_z, uv=uv, texture=tex)
        level = np.minimum(lv.pixels, levels - 1)
        alone, _ = draw(tri, "phong_env", inv_z=inv_z, env_uv=env_uv, env_map=env, shade_table=table, color=9)
        assert np.array_equal(alone.pixels[mask], table[level, 9][mask])
        both, _ = draw(tri, "phong_env", inv_z=inv_z, env_uv=env_uv, env_map=env, shade_table=table, uv=uv, texture=tex)
        assert np.array_equal(both.pixels[mask], table[level, texel.pixels][mask])


def phong_reference(tri, normals, light, levels):
    n = np.stack([ref.plane(tri, normals[:, k], W, H) for k in range(3)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    d = np.clip(n @ np.array(light.direction), 0, None)
    s = np.clip(n @ np.array(light.half), 0, 1)
    i = light.ambient + light.diffuse * d + light.specular * s**light.shininess
    return np.clip(np.floor(i * (levels - 1) + 0.5), 0, levels - 1)


def test_phong_renormalises_interpolated_normals():
    rng = np.random.default_rng(8)
    levels = 64
    light = PhongLight((0.3, 0.4, -1.0), (0.15, 0.2, -1.0), ambient=0.05, diffuse=0.6, specular=0.5, shininess=12)
    tex = rng.integers(0, 256, (256, 256)).astype(np.uint8)
    for tri in triangles(rng, 25):
        normals = rng.normal(0, 1, (3, 3)) + [0, 0, -1.5]
        mask = ref.coverage(tri, W, H)
        want = phong_reference(tri, normals, light, levels)
        fb, _ = draw(tri, "phong", normals=normals, phong=light, shade_table=identity_table(levels))
        diff = np.abs(fb.pixels.astype(int) - want)[mask]
        assert diff.max(initial=0) <= 1 and diff.mean() < 0.1
        # Scaling the normals must not change the picture: they are renormalised per pixel.
        same, _ = draw(tri, "phong", normals=normals * 3.0, phong=light, shade_table=identity_table(levels))
        assert np.abs(same.pixels.astype(int) - fb.pixels)[mask].max(initial=0) <= 1
        table = ((np.arange(levels)[:, None] + np.arange(256)[None, :]) % 256).astype(np.uint8)
        uv = rng.uniform(0, 256, (3, 2))
        textured, _ = draw(tri, "phong", normals=normals, phong=light, shade_table=table, uv=uv, texture=tex)
        texel, _ = draw(tri, "texture_persp", uv=uv, texture=tex)
        assert np.array_equal(textured.pixels[mask], table[fb.pixels, texel.pixels][mask])


def all_attributes(rng, nv):
    return dict(
        intensity=rng.uniform(0, 1, nv),
        uv=rng.uniform(0, 600, (nv, 2)),
        texture=rng.integers(0, 256, (256, 256)).astype(np.uint8),
        shade_table=identity_table(32),
        env_uv=rng.uniform(0, 256, (nv, 2)),
        env_map=env_level_map(32),
        normals=rng.normal(0, 1, (nv, 3)) + [0, 0, -1],
        phong=PhongLight((0, 0.5, -1), (0, 0.25, -1)),
    )


def draw_all(shading, xy, inv_z, tris, attrs, size=(W, H)):
    fb = Framebuffer(*size)
    kw = dict(attrs)
    if shading == "envmap":
        kw.pop("uv"), kw.pop("texture")
    draw_triangles(fb, xy, inv_z, tris, shading, color=np.arange(len(tris), dtype=np.uint8) + 1, **kw)
    return fb


@pytest.mark.parametrize("shading", SHADINGS)
def test_vertex_order_does_not_change_the_image(shading):
    rng = np.random.default_rng(9)
    xy = triangles(rng, 12).reshape(-1, 2)
    inv_z = 1.0 / rng.uniform(1, 10, len(xy))
    tris = np.arange(len(xy)).reshape(-1, 3)
    attrs = all_attributes(rng, len(xy))
    base = draw_all(shading, xy, inv_z, tris, attrs)
    for order in ([1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0]):
        fb = draw_all(shading, xy, inv_z, tris[:, order], attrs)
        assert np.array_equal(fb.pixels, base.pixels), order
        assert np.array_equal(fb.zbuf, base.zbuf), order


@pytest.mark.parametrize("shading", SHADINGS)
def test_integer_shift_shifts_the_image_exactly(shading):
    rng = np.random.default_rng(10)
    size = (96, 80)
    xy = triangles(rng, 10, lo=20, hi=(50, 40), spread=8).reshape(-1, 2)
    inv_z = 1.0 / rng.uniform(1, 10, len(xy))
    tris = np.arange(len(xy)).reshape(-1, 3)
    attrs = all_attributes(rng, len(xy))
    base = draw_all(shading, xy, inv_z, tris, attrs, size)
    moved = draw_all(shading, xy + [13, 7], inv_z, tris, attrs, size)
    assert base.pixels.any()
    assert np.array_equal(moved.pixels[7:, 13:], base.pixels[:-7, :-13])
    assert np.array_equal(moved.zbuf[7:, 13:], base.zbuf[:-7, :-13])
