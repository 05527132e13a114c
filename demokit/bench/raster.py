"""Rasterizer benchmark: fixed synthetic scenes, every shading, median time per frame.

The scene ("sheets") is two wavy, textured height-field sheets of 2500 triangles each,
filling the view at two depths, the far one drawn first: about 5000 triangles and every
pixel shaded about twice (overdraw ~2) at any screen size. Timing covers a frame as an
effect draws it: clearing both buffers (deferred into the raster bands, see
:class:`~demokit.framebuffer.Framebuffer`) and one ``draw_mesh`` call (3D reject/clip,
projection, rasterization).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from dataclasses import dataclass

import numpy as np

from demokit import palette as pal
from demokit.framebuffer import Framebuffer
from demokit.raster import SHADINGS, PhongLight, Projection, draw_mesh, threads
from demokit.shading import shade_table

SIZES = ((320, 200), (640, 480), (1920, 1080))
SCENE = "sheets"
LEVELS = 64
FOV = 60.0


@dataclass
class Scene:
    """A mesh in camera space with every attribute any shading needs."""

    width: int
    height: int
    proj: Projection
    xyz: np.ndarray
    tris: np.ndarray
    attrs: dict

    def kwargs(self, shading: str) -> dict:
        """The keyword attributes ``draw_mesh`` takes for ``shading``."""
        a = self.attrs
        common = {"shade_table": a["shade_table"], "color": a["color"]}
        return {
            "flat": {"color": a["color"]},
            "gouraud": {**common, "intensity": a["intensity"]},
            "texture_affine": {"uv": a["uv"], "texture": a["texture"]},
            "texture_persp": {"uv": a["uv"], "texture": a["texture"]},
            "texture_gouraud": {**common, "uv": a["uv"], "texture": a["texture"], "intensity": a["intensity"]},
            "envmap": {"env_uv": a["env_uv"], "env_map": a["env_map"]},
            "phong_env": {**common, "env_uv": a["env_uv"], "env_map": a["highlight"]},
            "phong": {**common, "normals": a["normals"], "phong": a["phong"]},
        }[shading]


def _sheet(nx: int, ny: int, depth: float, half_w: float, half_h: float, phase: float):
    """A wavy grid facing the camera: vertices, triangles (front faces), normals, uv."""
    s, t = np.meshgrid(np.linspace(-1, 1, nx + 1), np.linspace(-1, 1, ny + 1))
    amp = 0.12 * depth
    z = depth + amp * np.sin(3.1 * s + phase) * np.cos(2.3 * t - phase)
    x, y = s * half_w * depth, t * half_h * depth
    dzds = amp * 3.1 * np.cos(3.1 * s + phase) * np.cos(2.3 * t - phase)
    dzdt = -amp * 2.3 * np.sin(3.1 * s + phase) * np.sin(2.3 * t - phase)
    normals = np.stack([dzds / (half_w * depth), dzdt / (half_h * depth), -np.ones_like(z)], axis=-1)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    idx = np.arange((nx + 1) * (ny + 1)).reshape(ny + 1, nx + 1)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    # y up in camera space, so (a, b, d) runs counter-clockwise on screen: front faces.
    tris = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    uv = np.stack([(s + 1) * 512, (1 - t) * 384], axis=-1)
    return np.stack([x, y, z], -1).reshape(-1, 3), tris, normals.reshape(-1, 3), uv.reshape(-1, 2)


def _maps() -> dict:
    """Procedural texture, environment map and highlight map (256×256 palette indices)."""
    u, v = np.meshgrid(np.arange(256), np.arange(256))
    texture = ((u ^ v) & 0xFF) // 2 + 64 * (((u // 32) + (v // 32)) % 2)
    r = np.hypot(u - 128, v - 128) / 128
    env_map = np.clip(255 * (1 - r), 0, 255)
    highlight = np.clip((LEVELS - 1) * (1 - r) ** 2, 0, LEVELS - 1)
    return {k: a.astype(np.uint8) for k, a in {"texture": texture, "env_map": env_map, "highlight": highlight}.items()}


def scene(width: int, height: int) -> Scene:
    """The fixed benchmark scene for one screen size (deterministic)."""
    proj = Projection.for_screen(width, height, FOV)
    half_w = 1.08 * (width / 2) / proj.fx
    half_h = 1.08 * (height / 2) / proj.fy
    parts = [_sheet(50, 25, depth, half_w, half_h, phase) for depth, phase in ((4.0, 0.0), (2.5, 1.3))]
    offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
    xyz = np.concatenate([p[0] for p in parts])
    tris = np.concatenate([p[1] + o for p, o in zip(parts, offsets, strict=True)]).astype(np.int32)
    normals = np.concatenate([p[2] for p in parts])
    light = np.array([0.4, 0.5, -1.0]) / np.linalg.norm([0.4, 0.5, -1.0])
    half = light + np.array([0.0, 0.0, -1.0])
    attrs = {
        "color": (np.arange(len(tris)) * 37 % 200 + 30).astype(np.uint8),
        "intensity": np.clip(0.15 + 0.85 * (normals @ light), 0.0, 1.0),
        "uv": np.concatenate([p[3] for p in parts]),
        "env_uv": 128 + 120 * normals[:, :2] * [1, -1],
        "normals": normals,
        "phong": PhongLight(tuple(light), tuple(half / np.linalg.norm(half))),
        "shade_table": shade_table(pal.grey(), LEVELS),
        **_maps(),
    }
    return Scene(width, height, proj, xyz, tris, attrs)


def measure(sc: Scene, shading: str, runs: int) -> dict:
    """Time ``runs`` frames of one shading (after one untimed first call, timed separately)."""
    fb = Framebuffer(sc.width, sc.height)
    kw = sc.kwargs(shading)

    def frame() -> tuple[float, int]:
        t0 = time.perf_counter()
        fb.clear()
        fb.clear_z()
        n = draw_mesh(fb, sc.xyz, sc.tris, shading, sc.proj, **kw)
        return time.perf_counter() - t0, n

    first, pixels = frame()
    times = [frame()[0] for _ in range(runs)]
    ms = statistics.median(times) * 1e3
    return {
        "scene": SCENE,
        "size": f"{sc.width}x{sc.height}",
        "shading": shading,
        "triangles": int(len(sc.tris)),
        "pixels": int(pixels),
        "overdraw": round(pixels / (sc.width * sc.height), 3),
        "ms_median": round(ms, 4),
        "ns_per_pixel": round(ms * 1e6 / max(pixels, 1), 3),
        "first_call_ms": round(first * 1e3, 2),
        "runs": runs,
        "threads": threads.now(),
    }


def run(sizes=SIZES, shadings=SHADINGS, runs: int = 7):
    """One result dict per (size, shading), sizes in the outer loop."""
    for width, height in sizes:
        sc = scene(width, height)
        for shading in shadings:
            yield measure(sc, shading, runs)


STARTUP_SCRIPT = """
import sys, time
t0 = time.perf_counter()
from demokit.bench.raster import first_frames
first_frames(shadings=sys.argv[1:])
print(time.perf_counter() - t0)
"""


def first_frames(width: int = 320, height: int = 200, shadings=SHADINGS) -> None:
    """Draw one frame of each shading (what a fresh process pays before its first frame)."""
    sc = scene(width, height)
    fb = Framebuffer(width, height)
    for shading in shadings:
        draw_mesh(fb, sc.xyz, sc.tris, shading, sc.proj, **sc.kwargs(shading))


def startup(shadings=SHADINGS) -> tuple[float, float]:
    """Seconds a new Python process needs to draw one frame of each shading: (wall, after start).

    Run after the kernels are compiled, so it measures loading them from the numba cache.
    """
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", STARTUP_SCRIPT, *shadings], capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, float(out.stdout.strip().splitlines()[-1])
