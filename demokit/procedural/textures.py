"""Procedural 256×256 textures: marble, wood, checker, noise, environment and Phong maps.

Generators return a float field in 0..1 (``[v, u]`` like the rasterizer's textures);
:func:`to_indices` turns a field into palette indices inside a clip's range, so one field
serves any palette. :func:`phong_map` is different: it holds *shade levels* for the
rasterizer's ``phong_env`` mode. All are deterministic functions of their arguments.

Environment maps are indexed by the camera-space normal as the engine's
``lighting.env_uv`` does: texel ``[v, u]`` belongs to the normal with
``nx = (u - 127.5) / 127.5`` and ``ny = -(v - 127.5) / 127.5`` (up is the top row).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cache

import numpy as np

from demokit.procedural.noise import fbm, turbulence

SIZE = 256


def _grid(size: int = SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Texel coordinates u (columns) and v (rows) as 0..1 floats."""
    c = np.arange(size, dtype=np.float64) / size
    return c[None, :].repeat(size, 0), c[:, None].repeat(size, 1)


def marble(seed: int = 1, veins: float = 3.0, turb: float = 1.2) -> np.ndarray:
    """Perlin's marble: ``sin`` bands across the tile bent by turbulence; 0..1, tiles."""
    u, v = _grid()
    t = turbulence(SIZE, 2, 5, seed)
    # an integer number of bands per tile keeps the texture seamless
    bands = round(veins)
    s = np.sin(2.0 * np.pi * (bands * (u + v) + turb * t))
    return 1.0 - np.abs(s) ** 0.5 * 0.85


def wood(seed: int = 2, rings: float = 6.0, turb: float = 0.6) -> np.ndarray:
    """Growth rings as wavy stripes along u, warped by noise, with fine grain; 0..1, tiles."""
    u, v = _grid()
    warp = fbm(SIZE, 2, 4, seed)
    ring = round(rings) * (v + 0.08 * np.sin(2.0 * np.pi * u)) + turb * warp
    grain = fbm(SIZE, 32, 2, seed + 1)
    return np.clip(0.15 + 0.7 * np.mod(ring, 1.0) ** 2 + 0.15 * grain, 0.0, 1.0)


def checker(squares: int = 8) -> np.ndarray:
    """A checkerboard of ``squares`` × ``squares`` cells: 0 and 1."""
    if squares < 1:
        raise ValueError(f"checker needs at least 1 square per side, got {squares}")
    idx = np.arange(SIZE) * squares // SIZE
    return ((idx[:, None] + idx[None, :]) % 2).astype(np.float64)


def clouds(seed: int = 3) -> np.ndarray:
    """Soft fractal noise, 0..1."""
    return fbm(SIZE, 4, 6, seed)


def _normal_grid() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """nx, ny, nz per env-map texel, and a mask of the texels inside the unit disc."""
    c = (np.arange(SIZE, dtype=np.float64) - 127.5) / 127.5
    nx = c[None, :].repeat(SIZE, 0)
    ny = -c[:, None].repeat(SIZE, 1)
    rr = nx * nx + ny * ny
    inside = rr <= 1.0
    nz = np.sqrt(np.clip(1.0 - rr, 0.0, 1.0))
    return nx, ny, nz, inside


def chrome() -> np.ndarray:
    """A sphere map of a chrome world: bright sky, dark horizon line, warm ground; 0..1."""
    nx, ny, nz, _ = _normal_grid()
    sky = 0.55 + 0.45 * np.clip(ny, 0.0, 1.0) ** 0.6
    ground = 0.35 * (1.0 - np.clip(-ny, 0.0, 1.0)) ** 2 + 0.1
    horizon = np.exp(-((ny * 12.0) ** 2))
    field = np.where(ny >= 0.0, sky, ground) - 0.3 * horizon
    sun = np.exp(-(((nx + 0.35) ** 2 + (ny - 0.45) ** 2) * 30.0))
    return np.clip(field + 0.4 * sun, 0.0, 1.0)


def blob() -> np.ndarray:
    """A sphere map that brightens towards the viewer: the cheapest 'lit' look; 0..1."""
    _, _, nz, _ = _normal_grid()
    return nz


#: Direction towards the eye in camera space (x right, y up, z forward).
TO_EYE = np.array([0.0, 0.0, -1.0])


#: Sharpest highlight: beyond this exponent the spot is smaller than a texel of the map.
MAX_SHININESS = 1000.0


def shininess(spot: float) -> float:
    """The Phong exponent whose highlight falls to half at ``spot`` (sine of the angle, 0..1],
    at most :data:`MAX_SHININESS`."""
    if not 0.0 < spot <= 1.0:
        raise ValueError(f"spot size must be in (0, 1], got {spot}")
    edge = math.sqrt(max(1.0 - spot * spot, 1e-9))
    return min(math.log(0.5) / math.log(edge), MAX_SHININESS)


def phong_light(
    direction=(0.0, 0.0, 1.0), spot: float = 0.3, strength: float = 1.0, ambient: float = 0.1, diffuse: float = 0.6
):
    """The rasterizer's PhongLight for a light ``direction`` in screen terms (x right, y up,
    z towards the viewer), seen by a viewer straight ahead; ``strength`` weights the highlight."""
    from demokit.raster import PhongLight

    d = np.array([float(direction[0]), float(direction[1]), -float(direction[2])])
    d = d / np.linalg.norm(d) if np.any(d) else TO_EYE.copy()
    half = d + TO_EYE
    half = half / np.linalg.norm(half) if np.linalg.norm(half) > 1e-9 else TO_EYE
    return PhongLight(tuple(d), tuple(half), ambient, diffuse, strength, shininess(spot))


def phong_map(
    levels: int = 64,
    direction=(0.0, 0.0, 1.0),
    spot: float = 0.3,
    strength: float = 1.0,
    ambient: float = 0.1,
    diffuse: float = 0.6,
) -> np.ndarray:
    """Highlight gradient for ``phong_env``: uint8 shade levels ``0..levels-1`` per normal.

    Texel ``[v, u]`` holds ambient + diffuse·(n·l) + strength·(n·h)^k for the normal that
    :func:`demokit.engine.lighting.env_uv` maps there, with ``k`` from :func:`shininess`:
    the highlight's half-intensity radius is ``spot``. The engine builds (and caches) it.
    """
    from demokit.engine.pipeline import highlight_map

    if levels < 2:
        raise ValueError(f"a Phong map needs at least 2 levels, got {levels}")
    return highlight_map(phong_light(direction, spot, strength, ambient, diffuse), levels)


def to_indices(field: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """Map a 0..1 field onto palette indices ``lo..hi`` (uint8), clipping outside values."""
    if not 0 <= lo <= hi <= 255:
        raise ValueError(f"palette range {lo}..{hi} outside 0..255")
    n = hi - lo + 1
    idx = np.floor(np.clip(field, 0.0, 1.0) * n).astype(np.int64)
    return (lo + np.minimum(idx, n - 1)).astype(np.uint8)


#: Generated textures by name, as effect parameters spell them.
GENERATORS: dict[str, Callable[[], np.ndarray]] = {
    "marble": marble,
    "wood": wood,
    "checker": checker,
    "clouds": clouds,
    "chrome": chrome,
    "blob": blob,
}


@cache
def generate(name: str) -> np.ndarray:
    """The named generated field (0..1, read-only, computed once); KeyError lists the names."""
    try:
        field = GENERATORS[name]()
    except KeyError:
        raise KeyError(f"unknown generated texture {name!r}; expected one of {', '.join(GENERATORS)}") from None
    field.setflags(write=False)
    return field
