"""Object poses: a 3×3 rotation+scale and a translation, composed, inverted, interpolated.

Column-vector form throughout: ``p_world = A @ p_local + t``. A VUE ``transform`` line
stores the rows of the row-vector matrix M (local axes in world space), so
``A = Transform.rotation.T`` (FORMATS.md, "The 12 numbers").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from demokit import quaternion
from demokit.formats import model

#: How far from a multiple of the identity AᵀA may be, relative to its scale, for a pose
#: to count as keeping angles (rounding in composed rotations is far below it).
SIMILARITY_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Pose:
    """An affine map ``p ↦ A @ p + t`` (A may scale, shear or mirror)."""

    matrix: np.ndarray
    translation: np.ndarray

    @classmethod
    def identity(cls) -> Pose:
        return cls(np.eye(3), np.zeros(3))

    @classmethod
    def from_transform(cls, tr: model.Transform | model.Morph, transpose_1998: bool = False) -> Pose:
        """The pose a VUE line describes. ``transpose_1998`` reproduces the 1998 engine,
        which applied the 3×3 block transposed (animated rotations ran backwards)."""
        r = np.asarray(tr.rotation, dtype=np.float64)
        return cls(r if transpose_1998 else r.T.copy(), np.asarray(tr.translation, dtype=np.float64).copy())

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map (N, 3) points."""
        return points @ self.matrix.T + self.translation

    def then(self, other: Pose) -> Pose:
        """This pose followed by ``other`` (``other ∘ self``)."""
        return Pose(other.matrix @ self.matrix, other.matrix @ self.translation + other.translation)

    def inverse(self) -> Pose:
        inv = np.linalg.inv(self.matrix)
        return Pose(inv, -inv @ self.translation)

    def normal_matrix(self) -> np.ndarray:
        """The inverse transpose: maps normals so they stay perpendicular to surfaces
        under non-uniform scale (renormalise afterwards)."""
        return np.linalg.inv(self.matrix).T

    def is_similarity(self, tol: float = SIMILARITY_TOLERANCE) -> bool:
        """True when A is a rotation (or mirror) times a uniform scale: angles survive,
        so lighting may be done in object space. The posed-mesh kernel's own test
        (:func:`demokit.engine.vertex_kernels.is_similarity`)."""
        from demokit.engine import vertex_kernels as vk

        return bool(vk.is_similarity(vk.gram(np.ascontiguousarray(self.matrix, dtype=np.float64)), float(tol)))


def polar(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split ``a = Q @ S``: Q a proper rotation, S symmetric (scale and shear).

    A mirroring matrix gets the reflection in S (negative), so Q can be slerped.
    """
    u, sig, vt = np.linalg.svd(a)
    q = u @ vt
    if np.linalg.det(q) < 0:
        q = -q
    return q, q.T @ a


@dataclass(frozen=True)
class PolarPose:
    """A pose split for interpolation: rotation as a unit quaternion, the symmetric
    scale/shear ``stretch`` and the translation. Splitting takes an SVD; an animation
    player splits each key pose once (:class:`demokit.engine.playback.Playback`) instead of
    twice per drawn frame."""

    rotation: np.ndarray
    stretch: np.ndarray
    translation: np.ndarray

    @classmethod
    def of(cls, pose: Pose) -> PolarPose:
        q, stretch = polar(pose.matrix)
        return cls(quaternion.from_matrix(q), stretch, pose.translation)


def interpolate(p0: Pose, p1: Pose, s: float) -> Pose:
    """The pose a fraction ``s`` (0..1) of the way from p0 to p1: rotation by slerp,
    scale/shear and translation linearly. Exact at s = 0 and s = 1 (see :func:`blend`
    for poses split once and blended many times)."""
    if s <= 0.0:
        return p0
    if s >= 1.0:
        return p1
    return blend(PolarPose.of(p0), PolarPose.of(p1), s)


def blend(a: PolarPose, b: PolarPose, s: float) -> Pose:
    """The pose a fraction ``s`` (0 < s < 1) of the way from a to b: rotation by slerp,
    scale/shear and translation linearly."""
    rot = quaternion.to_matrix(quaternion.slerp(a.rotation, b.rotation, s))
    return Pose(rot @ (a.stretch + s * (b.stretch - a.stretch)), a.translation + s * (b.translation - a.translation))
