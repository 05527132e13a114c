"""Procedural content: noise, textures, palettes, meshes and the bitmap font."""

import numpy as np
import pytest

from demokit.procedural import font, meshes, noise, palettes, textures


def test_noise_is_seeded_and_tiles():
    a = noise.perlin(64, 4, seed=3)
    assert np.array_equal(a, noise.perlin(64, 4, seed=3))
    assert not np.array_equal(a, noise.perlin(64, 4, seed=4))
    # the lattice wraps: the column after the last equals the first
    wide = noise.perlin(128, 8, seed=3)
    assert np.allclose(wide[:, :64][:, :1], wide[:, :1])
    t = noise.turbulence(64, 2, 4, seed=1)
    assert t.min() == 0.0 and t.max() == 1.0


@pytest.mark.parametrize("size,cells", [(0, 4), (16, 0)])
def test_noise_rejects_empty_grids(size, cells):
    with pytest.raises(ValueError):
        noise.perlin(size, cells)


@pytest.mark.parametrize("name", list(textures.GENERATORS))
def test_generated_textures_are_256_fields_in_0_1(name):
    field = textures.generate(name)
    assert field.shape == (256, 256)
    assert 0.0 <= field.min() and field.max() <= 1.0
    assert field.max() - field.min() > 0.5, "a texture needs contrast"
    assert textures.generate(name) is field, "generated once, then cached"
    assert not field.flags.writeable


@pytest.mark.parametrize("name", ["marble", "wood", "clouds"])
def test_noise_textures_wrap_without_a_seam(name):
    field = textures.generate(name)
    # the jump across the wrap is no larger than the jumps inside the texture
    inside = np.abs(np.diff(field, axis=1)).max()
    assert np.abs(field[:, 0] - field[:, -1]).max() <= inside * 1.5 + 1e-9
    inside_v = np.abs(np.diff(field, axis=0)).max()
    assert np.abs(field[0] - field[-1]).max() <= inside_v * 1.5 + 1e-9


def test_checker_alternates():
    c = textures.checker(8)
    assert c[0, 0] == 0 and c[0, 32] == 1 and c[32, 32] == 0
    assert c.mean() == 0.5
    with pytest.raises(ValueError):
        textures.checker(0)


def test_to_indices_stays_in_range_and_uses_it_all():
    field = np.linspace(-0.5, 1.5, 1000)
    idx = textures.to_indices(field, 40, 47)
    assert idx.min() == 40 and idx.max() == 47
    assert set(np.unique(idx)) == set(range(40, 48))
    assert np.all(np.diff(idx.astype(int)) >= 0), "monotonic"


def test_palette_write_touches_only_its_range():
    pal = np.full((256, 3), 7, dtype=np.uint8)
    palettes.write(pal, "fire", 10, 20)
    assert np.all(pal[:10] == 7) and np.all(pal[21:] == 7)
    assert tuple(pal[10]) == (0, 0, 0) and tuple(pal[20]) == (255, 255, 255)
    with pytest.raises(KeyError, match="expected one of"):
        palettes.write(pal, "nope", 0, 1)


def test_fit_image_is_exact_for_few_colours_and_reduces_many():
    rng = np.random.default_rng(0)
    few = np.array([[10, 20, 30], [200, 0, 0], [0, 255, 0]], dtype=np.uint8)[rng.integers(0, 3, (20, 20))]
    idx, cols = palettes.fit_image(few, 100, 109)
    assert idx.min() >= 100 and idx.max() <= 109
    assert np.array_equal(cols[idx - 100], few)
    many = rng.integers(0, 256, (64, 64, 3), dtype=np.uint8)
    idx, cols = palettes.fit_image(many, 0, 15)
    assert len(np.unique(idx)) <= 16 and cols.shape == (16, 3)
    err = np.abs(cols[idx].astype(int) - many).mean()
    assert err < 50, "median cut keeps the colours close"


def _signed_volume(m):
    p = m.vertices[m.faces]
    return np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0


@pytest.mark.parametrize("name", list(meshes.GENERATORS))
def test_meshes_are_closed_outward_and_well_formed(name):
    m = meshes.generate(name)
    assert m.faces.dtype == np.int32 and m.faces.min() >= 0 and m.faces.max() < len(m.vertices)
    assert m.uv.shape == (len(m.vertices), 2)
    assert len(m.face_material) == len(m.faces) == len(m.smoothing)
    assert _signed_volume(m) > 0, "counter-clockwise seen from outside"
    # after welding the seam, every edge is shared by exactly two faces: closed
    _, weld = np.unique(np.round(m.vertices, 9), axis=0, return_inverse=True)
    f = weld.reshape(-1)[m.faces]
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)


def test_sphere_normals_point_outward_and_are_unit():
    m = meshes.sphere(2.0, 24, 12)
    n = meshes.vertex_normals(m)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert np.all((n * m.vertices / 2.0).sum(1) > 0.98)


def test_torus_volume_matches_the_formula():
    m = meshes.torus(1.0, 0.25, 96, 48)
    assert _signed_volume(m) == pytest.approx(2 * np.pi**2 * 1.0 * 0.25**2, rel=0.01)


def test_mesh_generators_reject_degenerate_arguments():
    with pytest.raises(ValueError):
        meshes.torus(segments=2)
    with pytest.raises(ValueError):
        meshes.torus_knot(minor=2.0, major=1.0)
    with pytest.raises(KeyError, match="expected one of"):
        meshes.lathe("nope")


def test_font_covers_printable_ascii_and_is_proportional():
    for code in range(32, 127):
        assert chr(code) in font.characters()
    assert font.glyph("i").shape[1] < font.glyph("W").shape[1]
    assert font.glyph("A").shape[0] == font.HEIGHT
    assert font.glyph("g")[font.BASELINE :].any(), "descender below the baseline"
    assert not font.glyph("A")[font.BASELINE :].any()
    assert font.text_width("AB") == font.glyph("A").shape[1] + 1 + font.glyph("B").shape[1]
    assert np.array_equal(font.glyph("\x01"), font.glyph("?"))


def test_font_bitmap_stacks_lines():
    m = font.bitmap("A\nBB", line_gap=2)
    assert m.shape == (2 * (font.HEIGHT + 2), font.text_width("BB"))
    assert m[: font.HEIGHT, : font.glyph("A").shape[1]].sum() == font.glyph("A").sum()
