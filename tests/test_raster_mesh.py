"""draw_mesh: 3D near/far/guard clipping, projection, culling, and the z-buffer."""

import numpy as np
import pytest

from demokit.framebuffer import Framebuffer
from demokit.raster import SHADINGS, PhongLight, Projection, draw_mesh, draw_triangles
from demokit.raster import reference as ref

W, H = 64, 48
PROJ = Projection(40.0, 40.0, 32.0, 24.0, near=0.5, far=100.0)


def mesh(fb, xyz, tris, shading="flat", **kw):
    return draw_mesh(fb, np.asarray(xyz, float), np.asarray(tris), shading, PROJ, **kw)


def clip_near(poly, near):
    """Sutherland–Hodgman of one polygon against z >= near, for the expected picture."""
    out = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        if a[2] >= near:
            out.append(a)
        if (a[2] >= near) != (b[2] >= near):
            t = (near - a[2]) / (b[2] - a[2])
            out.append(a + t * (b - a))
    return np.array(out)


def test_mesh_in_front_equals_projected_triangles():
    rng = np.random.default_rng(1)
    xyz = np.column_stack([rng.uniform(-2, 2, 30), rng.uniform(-1.5, 1.5, 30), rng.uniform(2, 6, 30)])
    tris = np.arange(30).reshape(-1, 3)
    kw = dict(
        intensity=rng.uniform(0, 1, 30),
        shade_table=np.tile(np.arange(256, dtype=np.uint8), (8, 1)),
        color=np.arange(10, dtype=np.uint8) * 20 + 5,
    )
    a, b = Framebuffer(W, H), Framebuffer(W, H)
    na = mesh(a, xyz, tris, "gouraud", cull=False, **kw)
    xy, iz = PROJ.project(xyz)
    nb = draw_triangles(b, xy, iz, tris, "gouraud", **kw)
    assert na > 0 and na == nb
    assert np.array_equal(a.pixels, b.pixels) and np.array_equal(a.zbuf, b.zbuf)


def test_triangle_through_the_camera_plane_is_clipped_not_wrapped():
    tri = np.array([[-1.0, -1.0, 3.0], [1.5, -1.0, 3.0], [0.2, 0.5, -2.0]])  # apex behind the camera
    fb = Framebuffer(W, H)
    n = mesh(fb, tri, [[0, 1, 2]], color=5, cull=False)
    poly = clip_near(tri, PROJ.near)
    xy, iz = PROJ.project(poly)
    want = np.zeros((H, W), dtype=bool)
    for k in range(1, len(poly) - 1):
        want |= ref.coverage(xy[[0, k, k + 1]], W, H)
    assert n == want.sum() > 0
    assert np.array_equal(fb.pixels == 5, want)
    assert fb.zbuf.max() <= 1 / PROJ.near + 1e-6


def test_geometry_behind_the_camera_draws_nothing():
    fb = Framebuffer(W, H)
    tri = [[-1.0, -1.0, -3.0], [1.0, -1.0, -3.0], [0.0, 1.0, -3.0]]
    for order in ([0, 1, 2], [0, 2, 1]):
        assert mesh(fb, tri, [order], cull=False) == 0
    assert not fb.pixels.any()


def test_far_plane_clips():
    fb = Framebuffer(W, H)
    wall = [[-500.0, -300.0, 50.0], [500.0, -300.0, 50.0], [0.0, 400.0, 150.0]]
    n = mesh(fb, wall, [[0, 2, 1]], color=3, cull=False)
    assert 0 < n < W * H
    assert fb.zbuf[fb.pixels == 3].min() >= np.float32(1 / PROJ.far) * (1 - 1e-6)


def test_huge_triangle_covering_the_screen_is_clipped_to_the_guard_band():
    fb = Framebuffer(W, H)
    tri = [[-1e7, -1e7, 1.0], [1e7, -1e7, 1.0], [0.0, 1e7, 1.0]]
    assert mesh(fb, tri, [[0, 1, 2]], color=7, cull=False) == W * H
    assert np.all(fb.pixels == 7)


def test_ground_grid_through_the_near_plane_is_watertight():
    xs, zs = np.linspace(-4, 4, 9), np.linspace(-2, 12, 8)
    gx, gz = np.meshgrid(xs, zs)
    xyz = np.column_stack([gx.ravel(), np.full(gx.size, -0.8), gz.ravel()])
    n = len(xs)
    tris = []
    for j in range(len(zs) - 1):
        for i in range(n - 1):
            a, b, c, d = j * n + i, j * n + i + 1, (j + 1) * n + i, (j + 1) * n + i + 1
            tris += [[a, b, d], [a, d, c]]
    fb = Framebuffer(W, H)
    colours = (np.arange(len(tris)) % 200 + 1).astype(np.uint8)
    drawn = mesh(fb, xyz, tris, color=colours, ztest=False, cull=False)
    covered = np.count_nonzero(fb.pixels)
    assert drawn == covered > 0  # no pixel written twice
    horizon = int(PROJ.cy)
    assert not fb.pixels[: horizon - 1].any()  # below the horizon only: nothing wrapped
    assert fb.pixels[32:].all()  # no gaps where the grid spans the whole width (z < 4.9)


def test_back_faces_are_culled_by_default():
    tri = np.array([[-1.0, -1.0, 3.0], [1.0, -1.0, 3.0], [0.0, 1.0, 3.0]])  # counter-clockwise: front
    fb = Framebuffer(W, H)
    assert mesh(fb, tri, [[0, 1, 2]]) > 0
    assert mesh(Framebuffer(W, H), tri, [[0, 2, 1]]) == 0


def test_z_buffer_nearer_wins_and_switches_work():
    near_tri = np.array([[-1.0, -1.0, 2.0], [1.0, -1.0, 2.0], [0.0, 1.0, 2.0]])
    far_tri = near_tri * [2, 2, 2]  # same screen footprint, twice as far
    xyz = np.vstack([near_tri, far_tri])
    for order in ([[0, 1, 2], [3, 4, 5]], [[3, 4, 5], [0, 1, 2]]):
        fb = Framebuffer(W, H)
        mesh(fb, xyz, order, color=np.array([10, 20], dtype=np.uint8)[[o[0] // 3 for o in order]])
        assert set(np.unique(fb.pixels)) == {0, 10}
    fb = Framebuffer(W, H)
    mesh(fb, near_tri, [[0, 1, 2]], color=10, zwrite=False)
    assert not fb.zbuf.any()
    mesh(fb, far_tri, [[0, 1, 2]], color=20)
    assert set(np.unique(fb.pixels)) == {0, 20}  # nothing was written to stop it
    mesh(fb, near_tri * [1, 1, 3], [[0, 1, 2]], color=30, ztest=False)  # behind, drawn anyway
    assert 30 in fb.pixels


def test_every_shading_draws_through_draw_mesh():
    rng = np.random.default_rng(2)
    tri = np.array([[-1.0, -1.0, 2.0], [1.0, -1.0, 3.0], [0.0, 1.0, 2.5], [0.0, 0.0, 0.1]])
    tris = [[0, 1, 2], [0, 1, 3]]
    table = np.tile(np.arange(256, dtype=np.uint8), (16, 1))
    tex = rng.integers(1, 256, (256, 256)).astype(np.uint8)
    kw = dict(
        intensity=np.ones(4),
        uv=rng.uniform(0, 256, (4, 2)),
        texture=tex,
        shade_table=table,
        env_uv=rng.uniform(0, 256, (4, 2)),
        env_map=np.full((256, 256), 15, dtype=np.uint8),
        normals=np.tile([0.0, 0.0, -1.0], (4, 1)),
        phong=PhongLight((0, 0, -1), (0, 0, -1)),
    )
    for shading in SHADINGS:
        fb = Framebuffer(W, H)
        args = dict(kw)
        if shading == "envmap":
            args.pop("uv"), args.pop("texture")
        assert mesh(fb, tri, tris, shading, color=9, cull=False, **args) > 0, shading


@pytest.mark.parametrize("bad", [dict(near=0.0), dict(near=2.0, far=1.0), dict(fx=0.0), dict(cx=float("nan"))])
def test_projection_validates(bad):
    args = dict(fx=1.0, fy=1.0, cx=0.0, cy=0.0) | bad
    with pytest.raises(ValueError):
        Projection(**args)


def test_projection_for_screen_centres_the_axis():
    p = Projection.for_screen(320, 200, fov=90)
    xy, iz = p.project(np.array([[0.0, 0.0, 5.0], [5.0, 0.0, 5.0]]))
    assert np.allclose(xy, [[160, 100], [320, 100]]) and np.allclose(iz, 0.2)
