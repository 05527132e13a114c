"""Plain data for 3D Studio scenes and animations, shared by parsers, engine and converter.

Coordinates are 3D Studio's: right-handed, Z up. Arrays are float64 unless noted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: Half the 35 mm film diagonal in mm: 3D Studio's lens table is fov = 2·atan(21.6 / lens).
HALF_FILM_DIAGONAL_MM = 21.6


#: Limits every reader enforces, so a corrupt file is refused where it is wrong instead of
#: failing later in the camera maths (3D Studio's own world is far smaller than this).
MAX_COORDINATE = 1e7
MIN_LENS_MM, MAX_LENS_MM = 1.0, 1e5
#: The most frames an animation may hold (55 minutes at 30 fps).
MAX_FRAMES = 100_000
#: The highest frame rate an animation is resampled to.
MAX_FPS = 1000.0


def coordinate_problem(values: np.ndarray) -> int | None:
    """The flat index of the first value that is not finite or beyond ±MAX_COORDINATE, or None."""
    bad = np.flatnonzero(~(np.abs(np.asarray(values, dtype=np.float64)) <= MAX_COORDINATE))
    return int(bad[0]) if bad.size else None


def camera_problem(position: np.ndarray, target: np.ndarray, lens: float | None) -> str | None:
    """Why a target camera cannot be used (position on its target, lens out of range), or None."""
    if lens is not None and not MIN_LENS_MM <= lens <= MAX_LENS_MM:
        return f"camera lens {lens:g} mm is out of range: expected {MIN_LENS_MM:g} to {MAX_LENS_MM:g} mm"
    if np.array_equal(np.asarray(position, dtype=np.float64), np.asarray(target, dtype=np.float64)):
        return f"camera position equals its target ({_xyz(position)}): it looks nowhere"
    return None


def _xyz(v: np.ndarray) -> str:
    return " ".join(f"{float(x):g}" for x in v)


def lens_to_fov(lens_mm: float) -> float:
    """Horizontal field of view in degrees for a 3D Studio lens in mm."""
    return math.degrees(2.0 * math.atan(HALF_FILM_DIAGONAL_MM / lens_mm))


#: The fields of view those lenses give (0.025 to 174.7 degrees).
MIN_FOV, MAX_FOV = round(lens_to_fov(MAX_LENS_MM), 3), round(lens_to_fov(MIN_LENS_MM), 1)


def fov_to_lens(fov_deg: float) -> float:
    """The lens in mm that gives a horizontal field of view in degrees (inverse of lens_to_fov)."""
    return HALF_FILM_DIAGONAL_MM / math.tan(math.radians(fov_deg) / 2.0)


@dataclass
class Mesh:
    """A triangle mesh as exported: world-space vertices at the editor pose.

    ``faces`` (M, 3) int32 index ``vertices`` (N, 3); ``uv`` (N, 2) or None when unmapped;
    ``face_material`` (M,) int32 indexes ``materials`` (-1: no material);
    ``smoothing`` (M,) uint32 bit mask, bit g-1 set for smoothing group g (0 = faceted);
    ``edge_visible`` (M, 3) bool for the AB, BC, CA flags.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    uv: np.ndarray | None = None
    materials: list[str] = field(default_factory=list)
    face_material: np.ndarray | None = None
    smoothing: np.ndarray | None = None
    edge_visible: np.ndarray | None = None
    hidden: bool = False


@dataclass
class Light:
    """An omni light (3D Studio's "Direct light"), or a spotlight when ``target`` is set."""

    name: str
    position: np.ndarray
    colour: np.ndarray = field(default_factory=lambda: np.ones(3))
    target: np.ndarray | None = None
    hotspot: float | None = None
    falloff: float | None = None

    @property
    def is_spot(self) -> bool:
        return self.target is not None


@dataclass
class Camera:
    """A target camera: position, target, roll (bank) in degrees, lens in mm."""

    name: str
    position: np.ndarray
    target: np.ndarray
    roll: float = 0.0
    lens: float = 50.0

    @property
    def fov(self) -> float:
        return lens_to_fov(self.lens)


@dataclass
class Scene:
    """Everything an ASC (or .3DS) export holds."""

    meshes: list[Mesh] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    cameras: list[Camera] = field(default_factory=list)
    ambient: np.ndarray = field(default_factory=lambda: np.zeros(3))
    background: tuple[float, float, float] | None = None
    source: Path | None = None

    def mesh(self, name: str) -> Mesh:
        for m in self.meshes:
            if m.name == name:
                return m
        raise KeyError(name)


@dataclass
class Transform:
    """One ``transform`` line: ``rotation`` (3, 3) rows = local X, Y, Z axes in world space
    (rotation and scale together), ``translation`` (3,) = local origin in world space.

    ``p_world = rotation.T @ p_local + translation`` (row-vector form ``p · M``).
    """

    name: str
    rotation: np.ndarray
    translation: np.ndarray

    @property
    def numbers(self) -> np.ndarray:
        """The 12 numbers T1..T12 as written in the file."""
        return np.concatenate([self.rotation.reshape(9), self.translation])


@dataclass
class Morph:
    """A ``morph`` line: blend of named targets with weights, then a transform."""

    name: str
    targets: list[tuple[str, float]]
    rotation: np.ndarray
    translation: np.ndarray


@dataclass
class Viewport:
    """The line that ends a frame: ``kind`` is camera, user, or an orthographic view
    (top, bottom, left, right, front, back).

    camera: position, target, roll, lens. Orthographic: position, width. user: position,
    horiz, vert, roll, width.
    """

    kind: str
    position: np.ndarray
    target: np.ndarray | None = None
    roll: float = 0.0
    lens: float | None = None
    width: float | None = None
    horiz: float | None = None
    vert: float | None = None


@dataclass
class VueFrame:
    """One frame: commands in file order (an instanced name repeats), then the viewport."""

    number: int
    transforms: list[Transform] = field(default_factory=list)
    morphs: list[Morph] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    viewport: Viewport | None = None


@dataclass
class Vue:
    """A VUE animation. ``version`` is 201 for 3D Studio R4 files, None for older ones
    (whose transforms apply to world-space vertices directly)."""

    frames: list[VueFrame] = field(default_factory=list)
    version: int | None = None
    source: Path | None = None
