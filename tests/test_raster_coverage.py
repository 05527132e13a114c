"""Coverage is bit-exact against the per-pixel reference, and meshes are watertight."""

import numpy as np
import pytest

from demokit.framebuffer import Framebuffer
from demokit.raster import draw_triangles
from demokit.raster import reference as ref

W, H = 48, 40


def draw_one(tri_xy, cull=False, size=(W, H)):
    fb = Framebuffer(*size)
    n = draw_triangles(fb, tri_xy, np.ones(3), [[0, 1, 2]], "flat", color=1, ztest=False, cull=cull)
    return fb.pixels == 1, n


def random_triangles(rng, count, spread):
    centre = rng.uniform(-8, [W + 8, H + 8], size=(count, 1, 2))
    return centre + rng.normal(0, spread, size=(count, 3, 2))


@pytest.mark.parametrize("spread", [0.7, 4.0, 25.0])
def test_random_triangles_match_reference(spread):
    rng = np.random.default_rng(int(spread * 10))
    for tri in random_triangles(rng, 150, spread):
        got, n = draw_one(tri)
        want = ref.coverage(tri, W, H)
        assert np.array_equal(got, want), tri
        assert n == want.sum()


def test_quarter_pixel_and_grid_aligned_vertices_match_reference():
    rng = np.random.default_rng(3)
    for tri in random_triangles(rng, 200, 6.0):
        for step in (0.5, 1.0 / 16):
            q = np.round(tri / step) * step
            got, _ = draw_one(q)
            assert np.array_equal(got, ref.coverage(q, W, H)), q


def test_back_faces_cull_and_both_windings_draw_without_culling():
    tri = np.array([[5.2, 4.1], [30.7, 9.3], [12.4, 33.8]])  # clockwise on screen: back face
    assert ref.oriented(tri, cull=True) is None
    assert draw_one(tri, cull=True)[1] == 0
    back, _ = draw_one(tri)
    front, n_front = draw_one(tri[::-1], cull=True)
    assert n_front > 0 and np.array_equal(back, front)


def fan(centre, radius, count, phase=0.0):
    ang = phase + np.linspace(0, 2 * np.pi, count, endpoint=False)
    ring = centre + radius * np.column_stack([np.cos(ang), np.sin(ang)])
    xy = np.vstack([centre, ring])
    tris = np.array([[0, 1 + i, 1 + (i + 1) % count] for i in range(count)])
    return xy, tris


def assert_drawn_once(xy, tris, size=(W, H)):
    """Draw with distinct colours and ztest off; compare with the reference, count writes."""
    fb = Framebuffer(*size)
    colours = (np.arange(len(tris)) % 250 + 1).astype(np.uint8)
    n = draw_triangles(fb, xy, np.ones(len(xy)), tris, "flat", color=colours, ztest=False)
    hits = np.zeros((size[1], size[0]), dtype=int)
    want = np.zeros((size[1], size[0]), dtype=np.uint8)
    for t, c in zip(tris, colours, strict=True):
        m = ref.coverage(xy[t], *size)
        hits += m
        want[m] = c
    assert hits.max() <= 1, "reference draws a pixel twice"
    assert np.array_equal(fb.pixels, want)
    assert n == hits.sum() == np.count_nonzero(fb.pixels)
    return fb.pixels != 0


@pytest.mark.parametrize("count", [7, 64, 301])
def test_fans_of_slivers_draw_every_pixel_once(count):
    xy, tris = fan(np.array([23.3, 19.6]), 17.9, count, phase=0.1)
    drawn = assert_drawn_once(xy, tris)
    # No gaps: every centre more than the 1/32 px snap inside the polygon is drawn.
    cy, cx = np.mgrid[0:H, 0:W] + 0.5
    ring = xy[1:]
    inside = np.ones((H, W), dtype=bool)
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        inside &= (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]) > 0.1 * np.hypot(
            *(b - a)
        )  # beyond snapping
    assert drawn[inside].all()


def grid_mesh(x0, y0, x1, y1, nx, ny, rng=None, jitter=0.0):
    gx, gy = np.meshgrid(np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1))
    if rng is not None:
        gx[1:-1, 1:-1] += rng.uniform(-jitter, jitter, (ny - 1, nx - 1))
        gy[1:-1, 1:-1] += rng.uniform(-jitter, jitter, (ny - 1, nx - 1))
    xy = np.column_stack([gx.ravel(), gy.ravel()])
    tris = []
    for j in range(ny):
        for i in range(nx):
            a, b = j * (nx + 1) + i, j * (nx + 1) + i + 1
            c, d = a + nx + 1, b + nx + 1
            tris += [[a, c, b], [b, c, d]] if (i + j) % 2 else [[a, d, b], [a, c, d]]
    return xy, np.array(tris)


def rectangle_centres(x0, y0, x1, y1, w=W, h=H):
    """Pixel centres of the box under the top-left rule: left/top edges in, right/bottom out."""
    cy, cx = np.mgrid[0:h, 0:w] + 0.5
    return (cx >= x0) & (cx < x1) & (cy >= y0) & (cy < y1)


def test_jittered_grid_covers_its_rectangle_exactly_once():
    rng = np.random.default_rng(7)
    box = (2.3, 1.9, 45.1, 37.2)
    xy, tris = grid_mesh(*box, 9, 7, rng, jitter=1.5)
    drawn = assert_drawn_once(xy, tris)
    assert np.array_equal(drawn, rectangle_centres(*box))


def test_mesh_with_edges_through_pixel_centres():
    box = (0.5, 0.5, 44.5, 36.5)  # vertices and edges (even diagonals) hit pixel centres
    xy, tris = grid_mesh(*box, 11, 9)
    drawn = assert_drawn_once(xy, tris)
    assert np.array_equal(drawn, rectangle_centres(*box))


def test_mesh_larger_than_screen_is_clipped_exactly():
    box = (-30.25, -20.5, 70.5, 61.75)
    xy, tris = grid_mesh(*box, 6, 5, np.random.default_rng(2), jitter=3.0)
    drawn = assert_drawn_once(xy, tris)
    assert drawn.all()


def test_degenerate_and_far_triangles_draw_nothing():
    for tri in (
        [[3, 3], [3, 3], [3, 3]],
        [[1, 1], [20, 20], [40, 40]],  # collinear
        [[1.0, 1.0], [1.01, 1.01], [30.0, 30.0]],  # collinear after snapping
        [[-50, -50], [-40, -60], [-45, -30]],  # off screen
        [[0, 0], [2e9, 0], [0, 30]],  # beyond the guard band
    ):
        assert draw_one(np.array(tri, dtype=float))[1] == 0
