"""Seeded, tileable gradient noise and turbulence on a square grid.

Everything here is a pure function of its arguments (the seed picks the gradient table),
so a texture generated today is the texture generated tomorrow: golden hashes hold.
Noise tiles with the period ``cells``, which lets 256×256 textures wrap without seams.
"""

from __future__ import annotations

import numpy as np


def _gradients(seed: int, cells: int) -> np.ndarray:
    """(cells, cells, 2) unit gradient vectors drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0.0, 2.0 * np.pi, size=(cells, cells))
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _fade(t: np.ndarray) -> np.ndarray:
    """Perlin's quintic: zero first and second derivative at the lattice, so no creases."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def perlin(size: int, cells: int, seed: int = 0) -> np.ndarray:
    """(size, size) gradient noise in about -0.7..0.7, ``cells`` lattice cells per side.

    The lattice wraps, so the image tiles with period ``size``.
    """
    if size < 1 or cells < 1:
        raise ValueError(f"noise needs size >= 1 and cells >= 1, got size={size}, cells={cells}")
    g = _gradients(seed, cells)
    coord = np.arange(size, dtype=np.float64) * (cells / size)
    i0 = np.floor(coord).astype(np.int64)
    f = coord - i0
    i0 %= cells
    i1 = (i0 + 1) % cells
    # y along rows, x along columns
    fy, fx = f[:, None], f[None, :]
    y0, y1, x0, x1 = i0[:, None], i1[:, None], i0[None, :], i1[None, :]

    def dot(iy, ix, dy, dx):
        gv = g[iy, ix]
        return gv[..., 0] * dx + gv[..., 1] * dy

    n00 = dot(y0, x0, fy, fx)
    n01 = dot(y0, x1, fy, fx - 1.0)
    n10 = dot(y1, x0, fy - 1.0, fx)
    n11 = dot(y1, x1, fy - 1.0, fx - 1.0)
    u, v = _fade(fx), _fade(fy)
    top = n00 + (n01 - n00) * u
    bottom = n10 + (n11 - n10) * u
    return top + (bottom - top) * v


def fbm(size: int, cells: int = 4, octaves: int = 5, seed: int = 0, absolute: bool = False) -> np.ndarray:
    """Sum of octaves of noise, each twice the frequency and half the amplitude.

    ``absolute=True`` sums ``|noise|`` instead: Perlin's *turbulence*, the sharp-creased
    field that marble and flames are made of. The result is normalised to 0..1.
    """
    if octaves < 1:
        raise ValueError(f"octaves must be >= 1, got {octaves}")
    total = np.zeros((size, size))
    amp = 1.0
    for o in range(octaves):
        n = perlin(size, cells << o, seed + 7919 * o)
        total += amp * (np.abs(n) if absolute else n)
        amp *= 0.5
    lo, hi = total.min(), total.max()
    return (total - lo) / (hi - lo) if hi > lo else np.zeros_like(total)


def turbulence(size: int, cells: int = 4, octaves: int = 5, seed: int = 0) -> np.ndarray:
    """Perlin turbulence (sum of absolute octaves), 0..1."""
    return fbm(size, cells, octaves, seed, absolute=True)
