"""The typed, validating wrappers around the kernels: what effects and the engine call.

``draw_triangles`` takes screen-space vertices; ``draw_mesh`` takes camera-space ones,
rejects/clips them against the frustum in 3D and projects them first. Both check shapes
and the attributes a shading needs, pack everything into the fixed set of array types the
kernels are compiled for (one compiled specialisation each, so a warm cache loads fast),
and make one numba call per batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from demokit.raster import balance, bands, clip, kernel, threads
from demokit.raster.kernel import SPEC_STEPS

SHADINGS = ("flat", "gouraud", "texture_affine", "texture_persp", "texture_gouraud", "envmap", "phong_env", "phong")

_NO_TEXTURE = np.zeros((256, 256), dtype=np.uint8)
_NO_TABLE = np.zeros((1, 256), dtype=np.uint8)
_NO_LIGHT = np.zeros(8)
_NO_SPEC = np.zeros(SPEC_STEPS)
#: The longest perspective-correction span: a kernel buffer is sized by it, and no screen is wider.
MAX_SPAN = 4096


@dataclass(frozen=True)
class Projection:
    """Pinhole projection ``sx = cx + fx x / z``, ``sy = cy - fy y / z`` (camera z forward)."""

    fx: float
    fy: float
    cx: float
    cy: float
    near: float = 0.1
    far: float = 1e9

    def __post_init__(self) -> None:
        vals = (self.fx, self.fy, self.cx, self.cy, self.near, self.far)
        if not all(np.isfinite(vals)) or self.fx == 0 or self.fy == 0:
            raise ValueError(f"projection needs finite values and non-zero fx, fy, got {vals}")
        if not 0 < self.near < self.far:
            raise ValueError(f"projection needs 0 < near < far, got near={self.near}, far={self.far}")

    @classmethod
    def for_screen(cls, width: int, height: int, fov: float = 60.0, near: float = 0.1, far: float = 1e9) -> Projection:
        """Square pixels, horizontal field of view ``fov`` degrees, centred on the screen."""
        f = 0.5 * width / np.tan(np.radians(fov) / 2)
        return cls(f, f, width / 2, height / 2, near, far)

    def project(self, xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Screen ``xy`` (V, 2) and ``inv_z`` (V,) of camera-space points in front of the camera."""
        xyz = np.asarray(xyz, dtype=np.float64)
        iz = 1.0 / xyz[:, 2]
        return np.stack([self.cx + self.fx * xyz[:, 0] * iz, self.cy - self.fy * xyz[:, 1] * iz], axis=1), iz


@dataclass(frozen=True)
class PhongLight:
    """A directional light for ``phong``: camera-space unit vectors towards the light and
    the half-vector, and the weights of ambient + diffuse (n·l) + specular (n·h)^shininess,
    in units of the shade table's brightest level."""

    direction: tuple[float, float, float]
    half: tuple[float, float, float]
    ambient: float = 0.1
    diffuse: float = 0.7
    specular: float = 0.4
    shininess: float = 16.0

    def __post_init__(self) -> None:
        for name in ("direction", "half"):
            vec = np.asarray(getattr(self, name), dtype=np.float64)
            if vec.shape != (3,) or not np.all(np.isfinite(vec)) or not np.any(vec):
                raise ValueError(f"PhongLight.{name} must be a non-zero finite 3-vector, got {vec!r}")
            object.__setattr__(self, name, tuple(vec / np.linalg.norm(vec)))
        weights = (self.ambient, self.diffuse, self.specular, self.shininess)
        if not all(np.isfinite(weights)) or min(weights) < 0:
            raise ValueError(f"PhongLight weights must be finite and >= 0, got {weights}")

    def arrays(self, levels: int) -> tuple[np.ndarray, np.ndarray]:
        """The kernel's light vector and specular table, scaled to shade levels."""
        scale = levels - 1
        light = np.array([*self.direction, *self.half, self.ambient * scale + 0.5, self.diffuse * scale])
        spec = self.specular * scale * np.linspace(0.0, 1.0, SPEC_STEPS) ** self.shininess
        return light, spec


@dataclass
class KernelInputs:
    """Everything the raster kernel takes besides geometry, in its compiled types."""

    colors: np.ndarray
    attr: np.ndarray
    mode: int
    textured: bool
    tex: np.ndarray
    env: np.ndarray
    table: np.ndarray
    light: np.ndarray
    spec: np.ndarray


def _array(value, name: str, dtype, shape: tuple) -> np.ndarray:
    """``value`` as a C-contiguous writeable array of ``dtype``; ``None`` in ``shape`` is free."""
    arr = np.asarray(value)
    if not _shape_fits(arr.shape, shape):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if dtype == np.uint8 and arr.dtype != np.uint8:
        raise ValueError(f"{name} must be uint8 palette indices, got {arr.dtype}")
    flags = arr.flags
    if arr.dtype == dtype and flags.c_contiguous and flags.writeable and flags.aligned:
        return arr  # the usual case, without np.require's few microseconds per array
    return np.require(arr, dtype=dtype, requirements=("C", "W", "A"))


def _shape_fits(got: tuple, shape: tuple) -> bool:
    """``got`` has ``shape``'s length and sizes (None: any); a loop, not a generator, as it
    runs for every array of every batch."""
    if len(got) != len(shape):
        return False
    for n, want in zip(got, shape, strict=True):
        if want is not None and n != want:
            return False
    return True


def _need(shading: str, **given) -> None:
    missing = [k for k, v in given.items() if v is None]
    if missing:
        raise ValueError(f"shading {shading!r} needs {', '.join(k + '=' for k in missing)}")


#: Per palette index, a run of it at least as long as the longest batch drawn in it: the
#: usual one-colour batch reads a slice of it (the kernels only read colours).
_COLOR_RUNS: dict[int, np.ndarray] = {}


def _face_colors(color, n_tris: int) -> np.ndarray:
    if isinstance(color, (int, np.integer)) and 0 <= color <= 255:  # one index: the usual case
        run = _COLOR_RUNS.get(int(color))
        if run is None or len(run) < n_tris:
            run = _COLOR_RUNS[int(color)] = np.full(
                max(n_tris, 2 * len(run) if run is not None else 0), color, np.uint8
            )
        return run[:n_tris]
    col = np.asarray(color)
    if col.ndim != 0 and col.shape != (n_tris,):
        raise ValueError(f"color must be an index or one per triangle ({n_tris},), got shape {col.shape}")
    if col.dtype != np.uint8:
        numeric = np.issubdtype(col.dtype, np.integer) or np.issubdtype(col.dtype, np.floating)
        whole = numeric and bool(np.all(np.isfinite(col) & (col == np.round(col)) & (col >= 0) & (col <= 255)))
        if not whole:
            raise ValueError(f"color must be palette indices, whole numbers 0..255, got {_sample(col)}")
        col = col.astype(np.uint8)
    return np.full(n_tris, col, dtype=np.uint8) if col.ndim == 0 else np.ascontiguousarray(col)


def _sample(values: np.ndarray) -> str:
    """A few values of an array for a message (never the whole of a large one)."""
    flat = values.reshape(-1)
    return f"{flat[:4].tolist()}{' …' if flat.size > 4 else ''} ({values.dtype})"


def _shade_table(shade_table) -> np.ndarray:
    """A shade table as the kernels read it: (L, 256) uint8, at least one level."""
    table = _array(shade_table, "shade_table", np.uint8, (None, 256))
    if table.shape[0] < 1:
        raise ValueError("shade_table needs at least one level")
    return table


def _kernel_inputs(
    shading, n_verts, n_tris, color, intensity, uv, texture, shade_table, env_uv, env_map, normals, phong
):
    """Check a shading's attributes and pack them into one (V, K) array, the columns of
    :func:`kernel.attributes`."""
    if shading not in SHADINGS:
        raise ValueError(f"unknown shading {shading!r}; expected one of {', '.join(SHADINGS)}")
    mode = SHADINGS.index(shading)
    given = {}
    tex, env, table, light, spec = _NO_TEXTURE, _NO_TEXTURE, _NO_TABLE, _NO_LIGHT, _NO_SPEC
    if shading in ("gouraud", "texture_gouraud", "phong_env", "phong"):
        _need(shading, shade_table=shade_table)
        table = _shade_table(shade_table)
    if shading in ("gouraud", "texture_gouraud"):
        _need(shading, intensity=intensity)
        given["intensity"] = _array(intensity, "intensity", np.float64, (n_verts,))[:, None]
    textured = shading in ("texture_affine", "texture_persp", "texture_gouraud")
    if shading in ("phong_env", "phong") and (uv is not None or texture is not None):
        _need(shading + " with a texture", uv=uv, texture=texture)
        textured = True
    if textured:
        _need(shading, uv=uv, texture=texture)
        given["uv"] = _array(uv, "uv", np.float64, (n_verts, 2))
        tex = _array(texture, "texture", np.uint8, (256, 256))
    if shading in ("envmap", "phong_env"):
        _need(shading, env_uv=env_uv, env_map=env_map)
        given["env_uv"] = _array(env_uv, "env_uv", np.float64, (n_verts, 2))
        maps = _array(env_map, "env_map", np.uint8, (256, 256))
        if shading == "envmap":
            tex = maps
        else:
            env = maps if int(maps.max()) < table.shape[0] else np.minimum(maps, table.shape[0] - 1)
    if shading == "phong":
        _need(shading, normals=normals, phong=phong)
        given["normals"] = _array(normals, "normals", np.float64, (n_verts, 3))
        light, spec = phong.arrays(table.shape[0])
    names = kernel.attributes(mode, textured)
    cols = [given[name] for name in names]
    attr = np.concatenate(cols, axis=1) if len(cols) > 1 else cols[0] if cols else np.empty((n_verts, 0))
    return KernelInputs(_face_colors(color, n_tris), attr, mode, textured, tex, env, table, light, spec)


def _target(fb) -> tuple[np.ndarray, np.ndarray, tuple[int, bool]]:
    """The framebuffer's arrays and the clears still pending on them (see :class:`Framebuffer`)."""
    target = getattr(fb, "target", None)
    pixels, zbuf, *pending = target() if target is not None else (fb.pixels, fb.zbuf, -1, False)
    if pixels.dtype != np.uint8 or pixels.ndim != 2 or zbuf.dtype != np.float32 or zbuf.shape != pixels.shape:
        raise ValueError("framebuffer needs (H, W) uint8 pixels and a float32 zbuf of the same shape")
    if not (pixels.flags.c_contiguous and zbuf.flags.c_contiguous and pixels.flags.writeable and zbuf.flags.writeable):
        raise ValueError("framebuffer arrays must be C-contiguous and writeable")
    return pixels, zbuf, (int(pending[0]), bool(pending[1]))


def _triangles(tris, n_verts: int) -> np.ndarray:
    arr = np.asarray(tris)
    if arr.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 3 or not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"tris must be (T, 3) integer vertex indices, got {arr.dtype} {arr.shape}")
    lo, hi = int(arr.min()), int(arr.max())
    if lo < 0 or hi >= n_verts:
        raise ValueError(f"tris index vertices 0..{n_verts - 1}, got {lo}..{hi}")
    return np.ascontiguousarray(arr, dtype=np.int64)


#: Below both of these a batch is drawn on the calling thread: handing bands to other
#: threads costs tens of microseconds, more than a few triangles on few rows take.
MIN_TRIANGLES_THREADED = 256
MIN_AREA_THREADED = 1 << 16


class BandPlan(NamedTuple):
    """What the bands of the next batch depend on: the framebuffer's arrays and pending
    clears (:func:`_target`), the thread count, and whether a clear is pending."""

    pixels: np.ndarray
    zbuf: np.ndarray
    clear: tuple[int, bool]
    threads: int
    clearing: bool

    @classmethod
    def of(cls, fb) -> BandPlan:
        pixels, zbuf, clear = _target(fb)
        return cls(pixels, zbuf, clear, threads.now(), clear[0] >= 0 or clear[1])


def _raster(fb, plan: BandPlan, xy, inv_z, tris, b: KernelInputs, ztest, zwrite, cull, span, cuts) -> int:
    """Draw a batch into ``fb`` in the bands ``cuts`` (:func:`balance.band_cuts` for
    ``plan``): on the calling thread when there is one band or the batch is small, else on
    the plan's threads."""
    if not (isinstance(span, (int, np.integer)) and 1 <= span <= MAX_SPAN):
        raise ValueError(f"span must be a whole number of pixels from 1 to {MAX_SPAN}, got {span!r}")
    pixels, zbuf, clear, n, clearing = plan
    args = (
        pixels,
        zbuf,
        xy,
        inv_z,
        tris,
        b.colors,
        b.attr,
        b.tex,
        b.env,
        b.table,
        b.light,
        b.spec,
        bool(cull),
        int(span),
    )
    draw = kernel.compiled(b.mode, b.textured, bool(ztest), bool(zwrite))
    if clearing:
        fb.cleared()  # every row of the bands is cleared by the band drawing it
    lo, hi = int(cuts[0]), int(cuts[-1])
    if len(cuts) == 2:
        return int(draw(*args, cuts, np.zeros(1, dtype=np.int64), clear))
    if len(tris) < MIN_TRIANGLES_THREADED and (hi - lo) * pixels.shape[1] < MIN_AREA_THREADED:
        return int(draw(*args, np.array([lo, hi], dtype=np.int64), np.zeros(1, dtype=np.int64), clear))
    # ``claim``: the next band's number, shared by the threads of the batch.
    return bands.run(lambda claim: int(draw(*args, cuts, claim, clear)), n)


@lru_cache(maxsize=32)
def _planes(
    fx: float, fy: float, cx: float, cy: float, near: float, far: float, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """The reject planes (frustum and screen) and clip planes (frustum and guard band) of a
    projection: the same every frame for a still camera lens, so built once."""
    reject = clip.frustum_planes(fx, fy, cx, cy, near, far, 0.0, width, 0.0, height)
    band = clip.frustum_planes(fx, fy, cx, cy, near, far, -clip.BAND, clip.BAND, -clip.BAND, clip.BAND)
    return reject, band


def draw_triangles(
    fb,
    xy,
    inv_z,
    tris,
    shading,
    *,
    color=0,
    intensity=None,
    uv=None,
    texture=None,
    shade_table=None,
    env_uv=None,
    env_map=None,
    normals=None,
    phong=None,
    ztest=True,
    zwrite=True,
    cull=False,
    span=16,
) -> int:
    """Draw screen-space triangles (``xy`` pixels, y down; ``inv_z`` = 1/z); returns pixels written.

    Triangles with a vertex that is not finite or beyond ±2^24 px, zero area (on the 1/16
    grid), or, in perspective modes, ``inv_z <= 0`` draw nothing. ``cull=True`` drops back
    faces (clockwise on screen).
    """
    xy = _array(xy, "xy", np.float64, (None, 2))
    n_verts = xy.shape[0]
    inv_z = _array(inv_z, "inv_z", np.float64, (n_verts,))
    tris = _triangles(tris, n_verts)
    b = _kernel_inputs(
        shading, n_verts, len(tris), color, intensity, uv, texture, shade_table, env_uv, env_map, normals, phong
    )
    if len(tris) == 0:
        return 0
    plan = BandPlan.of(fb)
    height, width = plan.pixels.shape
    cuts = balance.band_cuts(xy, tris, height, width, plan.threads, plan.clearing)
    return _raster(fb, plan, xy, inv_z, tris, b, ztest, zwrite, cull, span, cuts)


def draw_mesh(
    fb,
    cam_xyz,
    tris,
    shading,
    proj: Projection,
    *,
    color=0,
    intensity=None,
    uv=None,
    texture=None,
    shade_table=None,
    env_uv=None,
    env_map=None,
    normals=None,
    phong=None,
    ztest=True,
    zwrite=True,
    cull=True,
    span=16,
) -> int:
    """Draw camera-space triangles (x right, y up, z forward): reject and clip against the
    frustum in 3D, project with ``proj``, rasterize; returns pixels written."""
    xyz = _array(cam_xyz, "cam_xyz", np.float64, (None, 3))
    n_verts = xyz.shape[0]
    tris = _triangles(tris, n_verts)
    b = _kernel_inputs(
        shading,
        n_verts,
        len(tris),
        color,
        intensity,
        uv,
        texture,
        shade_table,
        env_uv,
        env_map,
        normals,
        phong,
    )
    return _clip_and_raster(fb, xyz, tris, b, proj, ztest, zwrite, cull, span)


def draw_lit_mesh(
    fb, cam_xyz, tris, shading, proj: Projection, attr, *, color, shade_table, texture=None, cull=True
) -> int:
    """:func:`draw_mesh` of ``gouraud`` or ``texture_gouraud`` for a caller whose per-vertex
    attributes come packed as the kernel reads them: ``attr`` (V, 1) intensity, or (V, 3)
    intensity, u, v. The engine's vertex loops write them so, which saves the concatenation
    and conversions of draw_mesh (a few percent of a small frame); ``tris`` must be int64,
    and a triangle with an index out of range draws nothing, as in the kernels."""
    width = {"gouraud": 1, "texture_gouraud": 3}.get(shading)
    if width is None:
        raise ValueError(f"draw_lit_mesh draws gouraud or texture_gouraud, not {shading!r}")
    xyz = _array(cam_xyz, "cam_xyz", np.float64, (None, 3))
    attr = _array(attr, "attr", np.float64, (len(xyz), width))
    if tris.dtype != np.int64 or tris.ndim != 2 or tris.shape[1] != 3:
        raise ValueError(f"tris must be (T, 3) int64 vertex indices, got {tris.dtype} {tris.shape}")
    table = _shade_table(shade_table)
    textured = width == 3
    tex = _array(texture, "texture", np.uint8, (256, 256)) if textured else _NO_TEXTURE
    mode = SHADINGS.index(shading)
    b = KernelInputs(_face_colors(color, len(tris)), attr, mode, textured, tex, _NO_TEXTURE, table, _NO_LIGHT, _NO_SPEC)
    return _clip_and_raster(fb, xyz, tris, b, proj, True, True, cull, 16)


def _clip_and_raster(fb, xyz, tris, b: KernelInputs, proj: Projection, ztest, zwrite, cull, span) -> int:
    if len(tris) == 0:
        return 0
    plan = BandPlan.of(fb)
    height, width = plan.pixels.shape
    p = proj
    reject, band = _planes(
        float(p.fx), float(p.fy), float(p.cx), float(p.cy), float(p.near), float(p.far), width, height
    )
    xy, inv_z, b.attr, tris, b.colors, cuts = clip.clip_and_cut(
        xyz, b.attr, tris, b.colors, reject, band, p.fx, p.fy, p.cx, p.cy, height, width, plan.threads, plan.clearing
    )
    if len(tris) == 0:
        return 0
    return _raster(fb, plan, xy, inv_z, tris, b, ztest, zwrite, cull, span, cuts)
