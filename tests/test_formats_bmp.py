"""8-bit BMP reading, texture loading and quantisation."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from demokit.errors import InputError
from demokit.formats import load, load_texture
from demokit.formats.bmp import parse_bmp
from demokit.formats.image import resize_nearest
from demokit.formats.quantise import quantise

TEXTURES = ["BENEDETI.BMP", "METAL7.BMP", "SAND.BMP", "SKY.BMP", "TEXTURE.BMP"]


def make_bmp(
    pixels: np.ndarray,
    palette: np.ndarray,
    top_down: bool = False,
    bpp: int = 8,
    compression: int = 0,
    colours: int = 0,
    core: bool = False,
) -> bytes:
    """An independent BMP writer: rows padded to 4 bytes, stored bottom-up unless ``top_down``."""
    h, w = pixels.shape
    stride = (w + 3) // 4 * 4
    rows = pixels if top_down else pixels[::-1]
    body = b"".join(bytes(r) + b"\0" * (stride - w) for r in rows.astype(np.uint8))
    n = colours or len(palette)
    if core:
        info = struct.pack("<IHHHH", 12, w, h, 1, bpp)
        pal = b"".join(bytes((b, g, r)) for r, g, b in palette[:n].tolist())
    else:
        info = struct.pack(
            "<IiiHHIIiiII", 40, w, -h if top_down else h, 1, bpp, compression, len(body), 0, 0, colours, 0
        )
        pal = b"".join(bytes((b, g, r, 0)) for r, g, b in palette[:n].tolist())
    offset = 14 + len(info) + len(pal)
    return b"BM" + struct.pack("<IHHI", offset + len(body), 0, 0, offset) + info + pal + body


@pytest.fixture
def image() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(1)
    pixels = rng.integers(0, 256, (5, 7), dtype=np.uint8)  # odd width: rows are padded
    pixels[0] = 9  # a distinct top row
    palette = rng.integers(0, 256, (256, 3), dtype=np.uint8)
    return pixels, palette


@pytest.mark.parametrize("top_down", [False, True])
def test_row_zero_is_the_top(image, top_down: bool) -> None:
    pixels, palette = image
    got, pal = parse_bmp(make_bmp(pixels, palette, top_down=top_down))
    np.testing.assert_array_equal(got, pixels)
    np.testing.assert_array_equal(pal, palette)
    assert got.dtype == np.uint8 and got.flags.c_contiguous


def test_short_palette_and_core_header(image) -> None:
    pixels, palette = image
    small = pixels % 4
    got, pal = parse_bmp(make_bmp(small, palette, colours=4))
    np.testing.assert_array_equal(got, small)
    np.testing.assert_array_equal(pal[:4], palette[:4])
    assert not pal[4:].any()
    got, pal = parse_bmp(make_bmp(pixels, palette, core=True))
    np.testing.assert_array_equal(got, pixels)
    np.testing.assert_array_equal(pal, palette)


@pytest.mark.parametrize("name", TEXTURES)
def test_real_textures(shared_data: Path, name: str) -> None:
    pixels, palette = load(shared_data / "pcu_199809" / name)
    assert pixels.shape == (256, 256) and palette.shape == (256, 3) and palette.dtype == np.uint8
    data = (shared_data / "pcu_199809" / name).read_bytes()
    # The last row in the file is the top of the image.
    np.testing.assert_array_equal(pixels[0], np.frombuffer(data[-256:], np.uint8))
    np.testing.assert_array_equal(palette[1], list(data[54 + 4 : 54 + 7][::-1]))


def _bmp_error(data: bytes) -> InputError:
    with pytest.raises(InputError) as info:
        parse_bmp(data)
    return info.value


def test_bad_bmps_name_what_and_where(image) -> None:
    pixels, palette = image
    good = make_bmp(pixels, palette)
    assert "offset 1078" in _bmp_error(good[:-3]).message and "truncated" in _bmp_error(good[:-3]).message
    assert "'BM'" in _bmp_error(b"GIF89a" + good[6:]).message
    assert "offset 14" in _bmp_error(good[:20]).message
    assert "24 bits per pixel" in _bmp_error(make_bmp(pixels, palette, bpp=24)).message
    assert "RLE8" in _bmp_error(make_bmp(pixels, palette, compression=1)).message
    assert "header size" in _bmp_error(good[:14] + b"\x07" + good[15:]).message
    assert "bytes" in _bmp_error(b"B").message
    bad_offset = good[:10] + struct.pack("<I", 20) + good[14:]
    assert "points into the header" in _bmp_error(bad_offset).message


def test_load_names_the_file_for_a_bad_bmp(tmp_path: Path, image) -> None:
    path = tmp_path / "cut.bmp"
    path.write_bytes(make_bmp(*image)[:-10])
    with pytest.raises(InputError) as info:
        load(path)
    assert str(info.value).startswith(f"{path}: truncated BMP")


def test_load_texture_keeps_8bit_bmp_exactly(tmp_path: Path, image) -> None:
    pixels, palette = image
    square = np.resize(pixels, (128, 128))
    path = tmp_path / "t.bmp"
    path.write_bytes(make_bmp(square, palette))
    tex, pal = load_texture(path)
    assert tex.shape == (256, 256)
    np.testing.assert_array_equal(tex[::2, ::2], square)  # nearest-neighbour doubling
    np.testing.assert_array_equal(pal, palette)


def test_resize_nearest_shrinks_by_sampling_centres() -> None:
    big = np.arange(16, dtype=np.uint8).reshape(4, 4)
    np.testing.assert_array_equal(resize_nearest(big, 2), [[5, 7], [13, 15]])


def test_load_texture_quantises_truecolour_png(tmp_path: Path) -> None:
    import pygame

    y, x = np.mgrid[0:300, 0:200]
    rgb = np.stack([x * 255 // 199, y * 255 // 299, (x + y) % 256], axis=-1).astype(np.uint8)
    rgb[:10] = (255, 0, 0)  # a red band across the top
    path = tmp_path / "grad.png"
    pygame.image.save(pygame.surfarray.make_surface(rgb.transpose(1, 0, 2)), str(path))
    tex, pal = load_texture(path)
    assert tex.shape == (256, 256) and tex.dtype == np.uint8 and pal.shape == (256, 3)
    assert np.abs(pal[tex[2, 128]].astype(int) - [255, 0, 0]).max() <= 8  # V=0 is the top row
    smooth = pygame.surfarray.array3d(pygame.transform.smoothscale(pygame.image.load(str(path)), (256, 256)))
    error = np.abs(pal[tex].astype(int) - smooth.transpose(1, 0, 2).astype(int)).mean()
    assert error < 6  # 256 colours for a 3-channel gradient: a few levels off on average
    tex2, pal2 = load_texture(path)
    np.testing.assert_array_equal(tex, tex2)
    np.testing.assert_array_equal(pal, pal2)


def test_load_texture_of_the_spot_png_matches_the_derived_bmp(shared_data: Path) -> None:
    tex, pal = load_texture(shared_data / "spot/spot_texture.png")
    ref, ref_pal = load(shared_data / "spot/derived/spot_texture_256x256_8bit.bmp")
    assert np.abs(pal[tex].astype(int) - ref_pal[ref].astype(int)).mean() < 2


def test_load_texture_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such file"):
        load_texture(tmp_path / "missing.png")
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not an image at all")
    with pytest.raises(InputError) as info:
        load_texture(junk)
    assert str(info.value).startswith(f"{junk}: cannot read image")


def test_quantise_keeps_few_colours_exactly_and_is_deterministic() -> None:
    rng = np.random.default_rng(3)
    colours = rng.integers(0, 256, (40, 3), dtype=np.uint8)
    img = colours[rng.integers(0, 40, (64, 64))]
    idx, pal = quantise(img)
    np.testing.assert_array_equal(pal[idx], img)
    many = rng.integers(0, 256, (64, 64, 3), dtype=np.uint8)
    a, b = quantise(many), quantise(many)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert len(np.unique(a[0])) > 200
