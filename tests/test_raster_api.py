"""The wrappers check what a shading needs and reject bad shapes with a clear message."""

import numpy as np
import pytest

import demokit.raster as raster
from demokit.framebuffer import Framebuffer
from demokit.raster import SHADINGS, PhongLight, draw_triangles

XY = np.array([[2.0, 2.0], [30.0, 4.0], [10.0, 25.0]])
IZ = np.ones(3)
TRI = [[0, 1, 2]]
TABLE = np.tile(np.arange(256, dtype=np.uint8), (4, 1))
TEX = np.full((256, 256), 3, dtype=np.uint8)


def draw(shading="flat", xy=XY, tris=TRI, **kw):
    return draw_triangles(Framebuffer(32, 32), xy, IZ if len(xy) == 3 else np.ones(len(xy)), tris, shading, **kw)


def test_public_api():
    assert raster.__all__ == ["SHADINGS", "PhongLight", "Projection", "draw_mesh", "draw_triangles"]
    assert SHADINGS == (
        "flat",
        "gouraud",
        "texture_affine",
        "texture_persp",
        "texture_gouraud",
        "envmap",
        "phong_env",
        "phong",
    )


def test_unknown_shading_names_the_choices():
    with pytest.raises(ValueError, match="unknown shading 'wire'.*texture_gouraud"):
        draw("wire")


@pytest.mark.parametrize(
    "shading, kw, missing",
    [
        ("gouraud", {"shade_table": TABLE}, "intensity"),
        ("gouraud", {"intensity": IZ}, "shade_table"),
        ("texture_persp", {"uv": XY}, "texture"),
        ("texture_gouraud", {"uv": XY, "texture": TEX, "shade_table": TABLE}, "intensity"),
        ("envmap", {"env_uv": XY}, "env_map"),
        ("phong_env", {"env_uv": XY, "env_map": TEX, "shade_table": TABLE, "uv": XY}, "texture"),
        ("phong", {"normals": np.ones((3, 3)), "shade_table": TABLE}, "phong"),
    ],
)
def test_missing_attributes_are_named(shading, kw, missing):
    with pytest.raises(ValueError, match=f"needs.*{missing}="):
        draw(shading, **kw)


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(xy=np.ones((3, 3))), r"xy must have shape \(N, 2\)"),
        (dict(tris=[[0, 1, 3]]), r"tris index vertices 0..2, got 0..3"),
        (dict(tris=[[0.0, 1.0, 2.0]]), "integer"),
        (dict(color=300), "0..255"),
        (dict(color=np.array([1, 2], dtype=np.uint8)), r"one per triangle \(1,\)"),
        (dict(span=0), "span"),
    ],
)
def test_bad_inputs_raise(kw, message):
    with pytest.raises(ValueError, match=message):
        draw(**kw)


def test_texture_must_be_256_square_uint8():
    with pytest.raises(ValueError, match=r"texture must have shape \(256, 256\)"):
        draw("texture_affine", uv=XY, texture=np.zeros((128, 128), np.uint8))
    with pytest.raises(ValueError, match="uint8"):
        draw("texture_affine", uv=XY, texture=np.zeros((256, 256)))


def test_read_only_and_strided_inputs_are_accepted():
    tex = np.full((256, 512), 9, dtype=np.uint8)[:, ::2]
    tex.flags.writeable = False
    xy = np.asfortranarray(XY.astype(np.float32))
    assert draw("texture_affine", xy=xy, uv=XY, texture=tex) > 0


def test_empty_batch_draws_nothing():
    assert draw(tris=np.zeros((0, 3), np.int32)) == 0


def test_returns_pixels_written_and_respects_the_framebuffer():
    fb = Framebuffer(32, 32)
    n = draw_triangles(fb, XY, IZ, TRI, "flat", color=4)
    assert n == np.count_nonzero(fb.pixels == 4) > 0
    assert draw_triangles(fb, XY, IZ, TRI, "flat", color=5) == n  # equal 1/z passes the test


def test_phong_light_is_normalised_and_validated():
    light = PhongLight((0, 0, -2), (0, 3, 0))
    assert np.allclose(light.direction, (0, 0, -1)) and np.allclose(light.half, (0, 1, 0))
    with pytest.raises(ValueError, match="non-zero"):
        PhongLight((0, 0, 0), (0, 0, 1))
    with pytest.raises(ValueError, match=">= 0"):
        PhongLight((0, 0, 1), (0, 0, 1), ambient=-1)


@pytest.mark.parametrize("shading", ["gouraud", "texture_gouraud"])
def test_draw_lit_mesh_draws_what_draw_mesh_draws(shading):
    from demokit.bench.raster import scene
    from demokit.raster.api import draw_lit_mesh

    sc = scene(160, 120)
    kw = sc.kwargs(shading)
    columns = [kw["intensity"][:, None]] + ([kw["uv"]] if shading == "texture_gouraud" else [])
    packed = np.ascontiguousarray(np.concatenate(columns, axis=1))
    tris = np.asarray(sc.tris, dtype=np.int64)
    a, b = Framebuffer(160, 120), Framebuffer(160, 120)
    n_a = raster.draw_mesh(a, sc.xyz, tris, shading, sc.proj, **kw)
    n_b = draw_lit_mesh(
        b,
        sc.xyz,
        tris,
        shading,
        sc.proj,
        packed,
        color=kw["color"],
        shade_table=kw["shade_table"],
        texture=kw.get("texture"),
    )
    assert n_a == n_b > 1000
    assert np.array_equal(a.pixels, b.pixels) and np.array_equal(a.zbuf, b.zbuf)


@pytest.mark.parametrize(
    ("shading", "attr", "tris", "message"),
    [
        ("flat", np.zeros((3, 1)), np.array(TRI), "gouraud or texture_gouraud"),
        ("gouraud", np.zeros((3, 3)), np.array(TRI), r"attr must have shape \(3, 1\)"),
        ("texture_gouraud", np.zeros((2, 3)), np.array(TRI), r"attr must have shape \(3, 3\)"),
        ("gouraud", np.zeros((3, 1)), np.array(TRI, dtype=np.int32), "int64"),
    ],
)
def test_draw_lit_mesh_checks_its_arrays(shading, attr, tris, message):
    from demokit.raster import Projection
    from demokit.raster.api import draw_lit_mesh

    xyz = np.array([[0.0, 0, 5], [1, 0, 5], [0, 1, 5]])
    with pytest.raises(ValueError, match=message):
        draw_lit_mesh(
            Framebuffer(32, 32),
            xyz,
            tris,
            shading,
            Projection.for_screen(32, 32),
            attr,
            color=1,
            shade_table=TABLE,
            texture=TEX,
        )
