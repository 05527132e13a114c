"""Textures for the engine: any image → (size, size) uint8 indices + (256, 3) palette.

An 8-bit BMP is read directly (its indices and palette kept); other palettised images
pygame reads keep their indices too; truecolour images are scaled with pygame's
smoothscale and quantised to 256 colours (:mod:`quantise`). Indexed images are resized
nearest-neighbour, since indices cannot be averaged. Textures are indexed ``[v, u]``
with V=0 the top row of the image, as the 1998 engine did.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from demokit.errors import InputError
from demokit.formats._io import read_bytes
from demokit.formats.bmp import is_8bit_bmp, parse_bmp
from demokit.formats.quantise import quantise


def load_texture(path: str | Path, size: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """(pixels (size, size) uint8 indexed [v, u], V=0 top; palette (256, 3) uint8)."""
    path = Path(path)
    data = read_bytes(path)
    try:
        return texture_from_bytes(data, path.name, size)  # the bytes read once, not again by pygame
    except InputError as e:
        raise e.at(path) from None


def texture_from_bytes(data: bytes, name: str, size: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """A texture from image bytes held elsewhere (a glTF buffer or data URI); ``name``
    (a file name or MIME subtype such as ``x.png``) tells pygame the format."""
    import io

    if is_8bit_bmp(data):
        pixels, palette = parse_bmp(data)
        return resize_nearest(pixels, size), palette
    return _via_pygame(io.BytesIO(data), size, name)


def resize_nearest(pixels: np.ndarray, size: int) -> np.ndarray:
    """Nearest-neighbour resize of an index image to (size, size), sampling texel centres."""
    h, w = pixels.shape
    if (h, w) == (size, size):
        return pixels
    rows = ((np.arange(size) + 0.5) * h / size).astype(np.int64)
    cols = ((np.arange(size) + 0.5) * w / size).astype(np.int64)
    return np.ascontiguousarray(pixels[rows[:, None], cols[None, :]])


def _via_pygame(source, size: int, name: str = "") -> tuple[np.ndarray, np.ndarray]:
    import pygame  # lazily: parsers and the engine stay importable without it

    try:
        surface = pygame.image.load(source, name) if name else pygame.image.load(source)
    except (pygame.error, FileNotFoundError) as e:
        raise InputError(f"cannot read image: {e}") from None
    if surface.get_bitsize() == 8 and surface.get_palette() is not None:
        pixels = pygame.surfarray.array2d(surface).T.astype(np.uint8)
        palette = np.zeros((256, 3), np.uint8)
        entries = np.array([c[:3] for c in surface.get_palette()], np.uint8)[:256]
        palette[: len(entries)] = entries
        return resize_nearest(pixels, size), palette
    opaque = pygame.Surface(surface.get_size(), 0, 32)
    opaque.fill((0, 0, 0))
    opaque.blit(surface, (0, 0))  # transparent parts become black
    scaled = pygame.transform.smoothscale(opaque, (size, size))
    rgb = pygame.surfarray.array3d(scaled).transpose(1, 0, 2)
    return quantise(np.ascontiguousarray(rgb, dtype=np.uint8))
