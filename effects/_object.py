"""One shaded object for the envmap and phong effects: mesh, pose, camera space.

The object comes from a built-in generator or a scene file, is centred and scaled to
radius 1, and is posed in the viewer's terms: ``rotation`` in degrees about the screen's
x (right), y (up) and z (into the screen) axes, ``position`` with z the distance from the
eye. 3D Studio's Z-up, right-handed model space is turned into the rasterizer's
x-right / y-up / z-forward camera space by swapping Y and Z (a mirror, which is what
keeps counter-clockwise front faces counter-clockwise on screen).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from demokit.effect import Context, Param
from demokit.errors import InputError
from demokit.procedural import meshes, palettes, textures

from ._common import RangeTexture, range_texture, setting

#: Model space (Z up) → camera space (y up, z forward).
MODEL_TO_CAMERA = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])

OBJECT_PARAMS: dict[str, Param] = {
    "shape": Param(
        "choice", "torus", choices=tuple(meshes.GENERATORS), doc="built-in mesh (used when no mesh file is given)"
    ),
    "mesh": Param("path", None, doc="an .asc or .3d file to show instead of the built-in shape"),
    "object": Param(str, "", doc="name of the mesh in that file (empty: all of them)"),
    "rotation": Param(
        "vec3",
        (20.0, 0.0, 0.0),
        min=-1e6,
        max=1e6,
        doc="degrees about the screen's x, y, z axes (added to spin × time)",
    ),
    "spin": Param("vec3", (0.0, 45.0, 10.0), min=-3600.0, max=3600.0, doc="degrees per second about x, y, z"),
    "position": Param(
        "vec3", (0.0, 0.0, 3.5), min=-1e4, max=1e4, doc="x right, y up, z distance from the eye (object radius is 1)"
    ),
    "scale": Param(float, 1.0, min=0.0, max=100.0, doc="size multiplier (0 draws nothing)"),
    "fov": Param(float, 60.0, min=1.0, max=170.0, doc="horizontal field of view in degrees"),
}


NONE = "none"
_SURFACE_KEYS = ("texture_image", "texture", "texture_palette")


def surface_params(palette: str) -> dict[str, Param]:
    """The optional texture on an object: a generated field through a ramp, or a picture."""
    return {
        "texture": Param("choice", NONE, choices=(NONE, *textures.GENERATORS), doc="also texture the object"),
        "texture_image": Param("path", None, doc="picture used as that texture instead"),
        "texture_palette": Param(
            "choice", palette, choices=palettes.names(), doc="colour ramp for a generated texture"
        ),
    }


def wants_texture(ctx: Context, effect) -> bool:
    return bool(setting(ctx, effect, "texture_image")) or setting(ctx, effect, "texture") != NONE


def surface(ctx: Context, effect, shape: UnitMesh, lo: int, hi: int) -> RangeTexture | None:
    """The object's texture in the clip's range, or None (none asked for, or the mesh is unmapped)."""
    if not wants_texture(ctx, effect) or shape.uv is None:
        return None
    return range_texture(ctx, effect, lo, hi, _SURFACE_KEYS)


@dataclass
class UnitMesh:
    """Object-space geometry in camera axes, centred, radius 1: vertices, faces, normals, uv."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    uv: np.ndarray | None

    @classmethod
    def from_mesh(cls, mesh, normals: np.ndarray, uv_texels: np.ndarray | None) -> UnitMesh:
        v = np.asarray(mesh.vertices, dtype=np.float64) @ MODEL_TO_CAMERA.T
        return cls(v, np.asarray(mesh.faces, dtype=np.int64), normals @ MODEL_TO_CAMERA.T, uv_texels)

    def normalised(self) -> UnitMesh:
        """Centred on its bounding box, scaled to radius 1."""
        if not len(self.vertices):
            return self
        centre = (self.vertices.min(axis=0) + self.vertices.max(axis=0)) / 2.0
        radius = float(np.sqrt(((self.vertices - centre) ** 2).sum(axis=1).max())) or 1.0
        return UnitMesh((self.vertices - centre) / radius, self.faces, self.normals, self.uv)


def built_in(name: str) -> UnitMesh:
    """A generated mesh, with normals welded across its texture seams."""
    mesh = meshes.generate(name)
    uv = np.asarray(mesh.uv) * 256.0
    return UnitMesh.from_mesh(mesh, meshes.vertex_normals(mesh), uv).normalised()


def from_file(path, name: str = "") -> UnitMesh:
    """The meshes of a scene file (or just the one called ``name``), merged into one shape.

    Normals respect the file's smoothing groups; uv is in texel units when mapped.
    """
    from demokit.engine.pipeline import PreparedMesh
    from demokit.formats import load_scene

    scene = load_scene(path)
    chosen = [m for m in scene.meshes if not name or m.name == name]
    if not chosen:
        names = ", ".join(m.name for m in scene.meshes) or "none"
        raise InputError(f"object {name!r} not found in {path}; meshes: {names}")
    parts = [PreparedMesh.from_mesh(m) for m in chosen]
    mapped = all(p.uv is not None for p in parts)
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts[:-1]])
    verts = np.concatenate([p.vertices for p in parts]) @ MODEL_TO_CAMERA.T
    normals = np.concatenate([p.normals for p in parts]) @ MODEL_TO_CAMERA.T
    faces = np.concatenate([p.faces + o for p, o in zip(parts, offsets, strict=True)]).astype(np.int64)
    uv = np.concatenate([p.uv for p in parts]) if mapped else None
    return UnitMesh(verts, faces, normals, uv).normalised()


def load(ctx: Context, effect) -> UnitMesh:
    """The shape an effect's ``mesh``/``object``/``shape`` settings name."""
    mesh = setting(ctx, effect, "mesh")
    if mesh:
        return from_file(ctx.asset(mesh), str(setting(ctx, effect, "object")))
    return built_in(setting(ctx, effect, "shape"))


def rotation(degrees) -> np.ndarray:
    """R = Rz · Ry · Rx for angles in degrees about the camera's x, y, z axes."""
    ax, ay, az = (math.radians(float(a)) for a in degrees)
    cx, sx, cy, sy, cz, sz = math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay), math.cos(az), math.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def pose(shape: UnitMesh, params: dict, local: float) -> tuple[np.ndarray, np.ndarray]:
    """Camera-space vertices and unit normals of the shape at clip time ``local``."""
    angles = np.asarray(params["rotation"], dtype=np.float64) + np.asarray(params["spin"], dtype=np.float64) * local
    r = rotation(np.fmod(angles, 360.0))
    xyz = shape.vertices @ (r * float(params["scale"])).T + np.asarray(params["position"], dtype=np.float64)
    return xyz, shape.normals @ r.T


def projection(width: int, height: int, fov: float):
    from demokit.raster import Projection

    return Projection.for_screen(width, height, float(fov), near=0.01)
