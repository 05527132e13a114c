"""Ambient, omni and spot lights → per-vertex Gouraud intensities, env-map uv, Phong light.

Lights are brought into the space the normals live in (object space for rigid or
uniformly scaled objects) instead of transforming every normal: one small matrix
product per light instead of one per vertex. Light colour becomes one intensity (the
mean of R, G, B): colour comes from the palette, light only brightens or darkens it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from demokit.engine.transform import Pose
from demokit.formats import model


@dataclass
class LightSet:
    """K lights as arrays in one space. Spot columns are unused (cos = -2) for omni lights.

    ``positions`` (K, 3); ``strength`` (K,) mean of the colour; ``axis`` (K, 3) unit spot
    direction; ``cos_hot`` / ``cos_fall`` (K,) cosines of the half cone angles: C-contiguous
    float64 arrays, as :meth:`from_lights` and :meth:`moved` make them (the compiled vertex
    loops take them as they are).
    """

    ambient: float
    positions: np.ndarray
    strength: np.ndarray
    axis: np.ndarray
    cos_hot: np.ndarray
    cos_fall: np.ndarray

    @classmethod
    def from_lights(cls, lights: list[model.Light], ambient) -> LightSet:
        k = len(lights)
        pos, axis = np.zeros((k, 3)), np.zeros((k, 3))
        strength, cos_hot = np.zeros(k), np.full(k, -2.0)
        cos_fall = cos_hot.copy()
        for i, light in enumerate(lights):
            pos[i] = light.position
            strength[i] = _mean(light.colour)
            if light.is_spot:
                d = np.asarray(light.target, dtype=np.float64) - pos[i]
                n = np.linalg.norm(d)
                if n > 0:
                    axis[i] = d / n
                    hot, fall = spot_cones(light)
                    cos_hot[i], cos_fall[i] = math.cos(math.radians(hot / 2)), math.cos(math.radians(fall / 2))
        return cls(_mean(ambient), pos, strength, axis, cos_hot, cos_fall)

    def arrays(self) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(ambient, positions, strength, axis, cos_hot, cos_fall), as the vertex loops take them."""
        return self.ambient, self.positions, self.strength, self.axis, self.cos_hot, self.cos_fall

    def moved(self, pose: Pose) -> LightSet:
        """The same lights seen through ``pose`` (e.g. world → object space).
        Cone angles are exact only for similarity poses, which is where this is used."""
        axis = self.axis @ pose.matrix.T
        n = np.linalg.norm(axis, axis=1)
        axis = np.divide(axis, n[:, None], out=np.zeros_like(axis), where=n[:, None] > 0)
        return LightSet(self.ambient, pose.apply(self.positions), self.strength, axis, self.cos_hot, self.cos_fall)


def _mean(values) -> float:
    """np.mean of a colour (or one number): the same sum in the same order, without numpy's
    overhead on three values, paid per light and frame."""
    if np.ndim(values) == 0:
        return float(values)
    return sum(map(float, values)) / len(values)


def spot_cones(light: model.Light) -> tuple[float, float]:
    """(hotspot, falloff) full cone angles in degrees, falloff ≥ hotspot (3D Studio's rule)."""
    fall = light.falloff if light.falloff is not None else (light.hotspot or 45.0)
    hot = light.hotspot if light.hotspot is not None else fall
    fall = min(max(fall, 0.0), 179.9)
    return min(max(hot, 0.0), fall), fall


@dataclass
class Surface:
    """Points and unit normals to light, with the per-vertex terms every light reuses
    (n·p and |p|²) precomputed, so a light costs two mat-vec products and no (N, 3) temporaries:
    n·(L − p) = n·L − n·p and |L − p|² = |L|² − 2 p·L + |p|²."""

    points: np.ndarray
    normals: np.ndarray
    n_dot_p: np.ndarray
    p_sq: np.ndarray

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(points, normals, n·p, |p|²), as the compiled vertex loops take them."""
        return self.points, self.normals, self.n_dot_p, self.p_sq

    @classmethod
    def of(cls, points: np.ndarray, normals: np.ndarray) -> Surface:
        points = np.ascontiguousarray(points, dtype=np.float64)
        normals = np.ascontiguousarray(normals, dtype=np.float64)
        return cls(points, normals, np.einsum("ij,ij->i", normals, points), np.einsum("ij,ij->i", points, points))


def intensities(surface: Surface, lights: LightSet, extra: np.ndarray | None = None) -> np.ndarray:
    """(N,) Gouraud intensity 0..1: ambient + Σ strength · max(0, n·l̂) · spot cone, where
    n·l̂ = (n·L − n·p) / |L − p| and |L − p|² = |L|² − 2 p·L + |p|² (compiled: one pass over
    the surface per light, :mod:`demokit.engine.vertex_kernels`). With ``extra`` (N, E):
    (N, 1 + E), the intensities then those columns, as the rasterizer takes them."""
    from demokit.engine import vertex_kernels

    packed = vertex_kernels.intensities(
        *surface.arrays(), *lights.arrays(), np.empty((len(surface.points), 0)) if extra is None else extra
    )
    return packed[:, 0] if extra is None else packed


def unit_rows(v: np.ndarray) -> np.ndarray:
    n = np.sqrt(np.einsum("ij,ij->i", v, v))
    return np.divide(v, n[:, None], out=np.zeros_like(v), where=n[:, None] > 0)


def env_uv(camera_normals: np.ndarray, size: int = 256) -> np.ndarray:
    """(N, 2) texel coordinates into a size×size environment map from camera-space unit
    normals: the sphere-map lookup u = ½(1 + nx), v = ½(1 − ny) (row 0 is the top)."""
    half = size / 2.0 - 0.5
    uv = np.empty((len(camera_normals), 2))
    uv[:, 0] = size / 2.0 + half * camera_normals[:, 0]
    uv[:, 1] = size / 2.0 - half * camera_normals[:, 1]
    return uv


def phong_light(
    light_cam: np.ndarray,
    centre_cam: np.ndarray,
    ambient: float = 0.1,
    diffuse: float = 0.8,
    specular: float = 0.6,
    shininess: float = 24.0,
):
    """The raster's :class:`PhongLight` for one light seen from an object's centre, all in
    camera space: unit direction towards the light and the half vector towards the eye."""
    from demokit.raster import PhongLight

    to_light = _unit_or(np.asarray(light_cam, dtype=np.float64) - centre_cam, (0.0, 0.0, -1.0))
    to_eye = _unit_or(-np.asarray(centre_cam, dtype=np.float64), (0.0, 0.0, -1.0))
    half = _unit_or(to_light + to_eye, to_eye)
    return PhongLight(tuple(to_light), tuple(half), ambient, diffuse, specular, shininess)


def _unit_or(v: np.ndarray, fallback) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-12 else np.asarray(fallback, dtype=np.float64)
