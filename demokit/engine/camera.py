"""The free camera: position, target, roll and field of view → camera space and projection.

Camera space is what the rasterizer expects: x right, y up, z forward (depth > 0 is in
front). The world is 3D Studio's: right-handed with +Z up. Because x-right/y-up/z-forward
is a left-handed frame, the world→camera rotation has determinant -1; that is what keeps
the picture unmirrored (world +X appears on the right when looking along +Y with Z up).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from demokit.formats import model

if TYPE_CHECKING:
    from demokit.raster import Projection

#: 3D Studio's world up.
Z_UP = (0.0, 0.0, 1.0)


def pixel_aspect_for(width: int, height: int, display_aspect: float = 4.0 / 3.0) -> float:
    """Width / height of one pixel when a width×height image fills a display_aspect screen.

    320×200 on a 4:3 monitor gives 0.833: pixels are taller than wide.
    """
    return display_aspect * height / width


@dataclass
class Camera:
    """A target camera. ``fov`` is the horizontal field of view of the image in degrees.

    ``roll`` (degrees) turns the camera about its view axis as the 1998 article does:
    the camera-space up vector becomes ``(-sin roll, cos roll, 0)``, so a positive roll
    tilts the camera's top to the left and the picture turns clockwise.
    """

    position: np.ndarray
    target: np.ndarray
    roll: float = 0.0
    fov: float = model.lens_to_fov(50.0)
    near: float = 0.1
    far: float = 1e9
    up: np.ndarray = field(default_factory=lambda: np.array(Z_UP))

    def __post_init__(self) -> None:
        self.position = np.asarray(self.position, dtype=np.float64)
        self.target = np.asarray(self.target, dtype=np.float64)
        self.up = np.asarray(self.up, dtype=np.float64)
        if not 0.0 < self.fov < 180.0:
            raise ValueError(f"field of view {self.fov} degrees: expected 0 < fov < 180")
        if not 0.0 < self.near < self.far:
            raise ValueError(f"near {self.near}, far {self.far}: expected 0 < near < far")

    @classmethod
    def from_model(cls, cam: model.Camera, **kw) -> Camera:
        """A 3D Studio camera (lens in mm) as a demokit camera."""
        return cls(cam.position, cam.target, cam.roll, fov=kw.pop("fov", None) or cam.fov, **kw)

    def basis(self) -> np.ndarray:
        """(3, 3) rows = right, up, forward in world space; orthonormal.

        When forward is (anti)parallel to world up the cross product vanishes; then the
        right vector is taken perpendicular to world up and world Y (world X for a Z-up
        world), the limit of a camera facing +Y tilted to the pole: a top view shows +Y
        at the top, nothing is divided by zero and the picture does not flip. Compiled
        (:func:`demokit.engine.vertex_kernels.camera_basis`): it runs every frame.
        """
        return self.world_to_camera()[0]

    def world_to_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """(R, t) with ``p_cam = R @ p_world + t``: R is :meth:`basis`, t is ``-R @ position``."""
        from demokit.engine import vertex_kernels as vk

        rows, t, code = vk.camera_basis(self.position, self.target, self.up, float(self.roll))
        if code == vk.BASIS_NO_VIEW:
            raise ValueError(
                f"camera position {self.position} and target {self.target}: expected two different, finite points"
            )
        if code == vk.BASIS_NO_UP:
            raise ValueError(f"camera up vector {self.up}: expected a finite vector that is not zero")
        return rows, t

    def projection_params(
        self, width: int, height: int, pixel_aspect: float = 1.0
    ) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) for ``sx = cx + fx·x/z``, ``sy = cy − fy·y/z``.

        The horizontal fov spans the image width; ``pixel_aspect`` (pixel width / height)
        scales fy so that a circle stays round on the display.
        """
        fx = (width / 2.0) / math.tan(math.radians(self.fov) / 2.0)
        return fx, fx * pixel_aspect, width / 2.0, height / 2.0

    def lens(self, width: int, height: int, pixel_aspect: float = 1.0) -> tuple[Projection, Frustum]:
        """The raster's :class:`Projection` and the view frustum in camera space for a
        width×height image (one cache lookup for both, per frame)."""
        return _lens(float(self.fov), width, height, float(pixel_aspect), float(self.near), float(self.far))

    def projection(self, width: int, height: int, pixel_aspect: float = 1.0) -> Projection:
        """The raster's :class:`Projection` for a width×height image."""
        return self.lens(width, height, pixel_aspect)[0]

    def frustum(self, width: int, height: int, pixel_aspect: float = 1.0) -> Frustum:
        """The view frustum in camera space for a width×height image."""
        return self.lens(width, height, pixel_aspect)[1]


@functools.lru_cache(maxsize=64)
def _lens(fov: float, width: int, height: int, pixel_aspect: float, near: float, far: float):
    """Projection and frustum depend on the lens and image only, not on where the camera
    is: cached, so a moving camera pays for neither per frame."""
    from demokit.raster import Projection

    cam = Camera(np.zeros(3), np.array([0.0, 1.0, 0.0]), fov=fov, near=near, far=far)
    fx, fy, cx, cy = cam.projection_params(width, height, pixel_aspect)
    return Projection(fx, fy, cx, cy, near=near, far=far), Frustum.from_projection(
        fx, fy, cx, cy, width, height, near, far
    )


@dataclass
class Frustum:
    """Six planes in camera space, rows ``(nx, ny, nz, d)``: inside where n·p + d ≥ 0 for all."""

    planes: np.ndarray

    @classmethod
    def from_projection(
        cls, fx: float, fy: float, cx: float, cy: float, width: int, height: int, near: float, far: float
    ) -> Frustum:
        # Screen edge x = 0 ⇔ x/z = -cx/fx: the plane fx·x + cx·z ≥ 0 keeps the right side.
        planes = [
            (fx, 0.0, cx, 0.0),
            (-fx, 0.0, width - cx, 0.0),
            (0.0, fy, cy, 0.0),
            (0.0, -fy, height - cy, 0.0),
            (0.0, 0.0, 1.0, -near),
            (0.0, 0.0, -1.0, far),
        ]
        p = np.array(planes, dtype=np.float64)
        p /= np.linalg.norm(p[:, :3], axis=1)[:, None]
        return cls(p)

    def sphere_visible(self, centre: np.ndarray, radius: float) -> bool:
        """False only when the sphere lies wholly outside one plane (safe to skip): the
        test the engine culls objects with (:func:`demokit.engine.vertex_kernels.sphere_seen`)."""
        from demokit.engine.vertex_kernels import sphere_seen

        return bool(sphere_seen(self.planes, np.asarray(centre, dtype=np.float64), float(radius)))

    def contains(self, points: np.ndarray) -> np.ndarray:
        """(N,) bool: which camera-space points are inside."""
        return np.all(points @ self.planes[:, :3].T + self.planes[:, 3] >= 0.0, axis=1)
