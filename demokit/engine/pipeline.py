"""Scene state + camera + shading mode → raster calls, one per mesh and material.

Per object and frame: compose object→camera, skip it when its bounding sphere is outside
the frustum, transform the vertices, cull back faces against the face planes with the eye
brought into object space, light the vertices (lights moved into object space when the
pose keeps angles, normals through the inverse transpose otherwise), and hand whole
batches to :func:`demokit.raster.draw_mesh`, which clips against the near plane in 3D.
Everything that depends only on the mesh is computed once in :class:`PreparedMesh`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from demokit.engine import lighting
from demokit.engine import vertex_kernels as vk
from demokit.engine.camera import Camera, Frustum
from demokit.engine.materials import Materials
from demokit.engine.normals import face_normals, face_planes, smooth_normals
from demokit.engine.transform import SIMILARITY_TOLERANCE, Pose
from demokit.formats import model
from demokit.raster.api import Projection, draw_lit_mesh, draw_mesh

LIT_MODES = ("flat", "gouraud", "texture_gouraud")
#: The lit modes whose per-vertex attributes reach the kernel packed (intensity, then u, v).
PACKED_MODES = ("gouraud", "texture_gouraud")
UV_MODES = ("texture_affine", "texture_persp", "texture_gouraud")


@dataclass
class MaterialGroup:
    """The faces of one material: indices into the mesh's faces and their triangles."""

    material: str | None
    faces: np.ndarray
    tris: np.ndarray


@dataclass
class PreparedMesh:
    """A mesh split by smoothing group, with everything per-frame work reads.

    ``source`` (N',) maps split vertices to the original ones; ``uv`` is in texel units
    (0..256, V flipped when ``v_up`` so that V = 0 is the bottom row of the image, as in
    3D Studio); ``planes`` are the face planes for culling; the bounding sphere
    (``centre``, ``radius``) lets whole objects outside the frustum be skipped.
    """

    mesh: model.Mesh
    source: np.ndarray
    vertices: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    surface: lighting.Surface
    face_surface: lighting.Surface
    planes: np.ndarray
    uv: np.ndarray | None
    groups: list[MaterialGroup]
    centre: np.ndarray
    radius: float
    v_up: bool = True

    @classmethod
    def from_mesh(cls, mesh: model.Mesh, v_up: bool = True) -> PreparedMesh:
        faces0 = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
        verts0 = np.asarray(mesh.vertices, dtype=np.float64).reshape(-1, 3)
        split = smooth_normals(verts0, faces0, mesh.smoothing)
        uv = None
        if mesh.uv is not None:
            raw = np.asarray(mesh.uv, dtype=np.float64)[split.source]
            uv = np.column_stack([raw[:, 0] * 256.0, (1.0 - raw[:, 1] if v_up else raw[:, 1]) * 256.0])
        fn = face_normals(verts0, faces0)
        centre, radius = _bounding_sphere(verts0)
        centroids = verts0[faces0].mean(axis=1) if len(faces0) else np.zeros((0, 3))
        verts = np.ascontiguousarray(verts0[split.source])
        return cls(
            mesh,
            split.source,
            verts,
            split.normals,
            split.faces.astype(np.int64),
            lighting.Surface.of(verts, split.normals),
            lighting.Surface.of(centroids, fn),
            face_planes(verts0, faces0, fn),
            uv,
            _material_groups(mesh, split.faces),
            centre,
            radius,
            v_up,
        )

    def with_vertices(self, vertices: np.ndarray) -> PreparedMesh:
        """The same mesh with new vertex positions (a morph): normals and planes redone."""
        return PreparedMesh.from_mesh(replace(self.mesh, vertices=vertices), self.v_up)


def _bounding_sphere(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre of the bounding box and the radius that encloses every point."""
    if not len(points):
        return np.zeros(3), 0.0
    centre = (points.min(axis=0) + points.max(axis=0)) / 2.0
    return centre, float(np.sqrt(((points - centre) ** 2).sum(axis=1).max()))


def _material_groups(mesh: model.Mesh, faces: np.ndarray) -> list[MaterialGroup]:
    fm = mesh.face_material
    if fm is None or not mesh.materials:
        return [MaterialGroup(None, np.arange(len(faces)), faces.astype(np.int64))]
    out = []
    for mi in np.unique(fm):
        idx = np.nonzero(fm == mi)[0]
        name = mesh.materials[mi] if 0 <= mi < len(mesh.materials) else None
        out.append(MaterialGroup(name, idx, faces[idx].astype(np.int64)))
    return out


@dataclass
class View:
    """One frame's camera for one framebuffer: world→camera, projection and frustum."""

    camera: Camera
    rotation: np.ndarray
    translation: np.ndarray
    projection: Projection
    frustum: Frustum

    @classmethod
    def of(cls, camera: Camera, width: int, height: int, pixel_aspect: float = 1.0) -> View:
        r, t = camera.world_to_camera()
        return cls(camera, r, t, *camera.lens(width, height, pixel_aspect))


def draw_object(
    fb,
    mesh: PreparedMesh,
    pose: Pose,
    view: View,
    shading: str,
    materials: Materials,
    lights: lighting.LightSet,
    phong: dict | None = None,
) -> int:
    """Draw one posed mesh; returns the number of pixels written (0 when culled).

    ``phong`` overrides :func:`lighting.phong_light`'s material terms (ambient, diffuse,
    specular, shininess) for the phong and phong_env modes. Texture modes on a mesh
    without mapping coordinates fall back to gouraud in the material's colour.
    """
    mode = "gouraud" if shading in UV_MODES and (mesh.uv is None or not materials.textured) else shading
    status, front, visible, cam_xyz, centre, packed = posed(mesh, pose, view, lights, mode)
    if status == vk.LIT:
        attrs = {"packed": packed}
    elif status == vk.UNLIT:
        attrs = _vertex_inputs(mesh, pose, pose.inverse(), centre, view, mode, materials, lights, phong or {})
    else:
        return 0
    drawn = 0
    for group in mesh.groups:
        tris = front if len(mesh.groups) == 1 else np.compress(visible[group.faces], group.tris, axis=0)
        if not len(tris):
            continue
        look = materials.look(group.material)
        if "packed" in attrs:
            texture = look.texture if mode == "texture_gouraud" else None
            drawn += draw_lit_mesh(
                fb,
                cam_xyz,
                tris,
                mode,
                view.projection,
                attrs["packed"],
                color=look.color,
                shade_table=materials.shade_table,
                texture=texture,
                cull=False,
            )
            continue
        faces = np.compress(visible[group.faces], group.faces) if mode == "flat" else None
        args = _group_inputs(mode, attrs, look, materials, mesh, faces)
        drawn += draw_mesh(fb, cam_xyz, tris, mode, view.projection, cull=False, **args)
    return drawn


def posed(mesh: PreparedMesh, pose: Pose, view: View, lights: lighting.LightSet, mode: str) -> tuple:
    """:func:`~demokit.engine.vertex_kernels.posed_mesh` of a prepared mesh for a shading
    ``mode``: lit in the same call for the packed modes."""
    return vk.posed_mesh(
        mesh.vertices,
        mesh.planes,
        mesh.faces,
        mesh.centre,
        mesh.radius,
        (pose.matrix, pose.translation),
        (view.rotation, view.translation),
        view.camera.position,
        view.frustum.planes,
        SIMILARITY_TOLERANCE,
        mode in PACKED_MODES,
        mesh.surface.arrays(),
        mesh.uv if mode == "texture_gouraud" else _no_columns(len(mesh.vertices)),
        lights.arrays(),
    )


def _vertex_inputs(mesh, pose, inv, centre, view, mode, materials, lights, phong) -> dict:
    """The per-vertex (flat: per-face) attributes a shading mode reads, shared by the material groups."""
    if mode == "flat":
        return {"face_intensity": _lit(mesh.face_surface, pose, inv, lights)}
    if mode in PACKED_MODES:  # the kernel's columns, intensity (and u, v)
        uv = mesh.uv if mode == "texture_gouraud" else _no_columns(len(mesh.vertices))
        return {"packed": _lit(mesh.surface, pose, inv, lights, uv)}
    if mode in ("envmap", "phong_env", "phong"):
        normals = lighting.unit_rows(mesh.normals @ (view.rotation @ pose.normal_matrix()).T)
        light = lighting.phong_light(_key_light_cam(lights, view), centre, **phong)
        if mode == "phong":
            return {"normals": normals, "phong": light}
        return {"env_uv": lighting.env_uv(normals), "highlight": highlight_map(light, materials.shade_table.shape[0])}
    return {}


def _no_columns(rows: int) -> np.ndarray:
    """(rows, 0): no attribute columns beside the intensity."""
    return np.empty((rows, 0))


def _group_inputs(mode, attrs, look, materials: Materials, mesh: PreparedMesh, faces: np.ndarray | None) -> dict:
    """Keyword arguments of draw_mesh for one material's faces (``faces``: their indices, flat only)."""
    table = materials.shade_table
    if mode == "flat":
        levels = table.shape[0]
        level = np.minimum((attrs["face_intensity"][faces] * levels).astype(np.int64), levels - 1)
        return {"color": table[level, look.color]}
    args = {k: v for k, v in attrs.items() if k != "highlight"}
    args["color"] = look.color
    args["shade_table"] = table
    textured = look.texture is not None and mesh.uv is not None
    if mode in UV_MODES or (mode in ("phong", "phong_env") and textured):
        args["uv"], args["texture"] = mesh.uv, look.texture
    if mode == "envmap":
        args["env_map"] = look.texture if look.texture is not None else table[attrs["highlight"], look.color]
    elif mode == "phong_env":
        args["env_map"] = attrs["highlight"]
    return args


def _lit(
    surface: lighting.Surface, pose: Pose, inv: Pose, lights: lighting.LightSet, extra: np.ndarray | None = None
) -> np.ndarray:
    """Intensities of an object-space surface: lights moved into object space when the
    pose keeps angles, else points to world and normals through the inverse transpose.
    With ``extra`` (N, E): (N, 1 + E), the intensities then those columns."""
    if pose.is_similarity():
        return lighting.intensities(surface, lights.moved(inv), extra)
    world_normals = lighting.unit_rows(surface.normals @ pose.normal_matrix().T)
    return lighting.intensities(lighting.Surface.of(pose.apply(surface.points), world_normals), lights, extra)


def _key_light_cam(lights: lighting.LightSet, view: View) -> np.ndarray:
    """Camera-space position of the strongest light (the eye when there is none)."""
    if not len(lights.strength):
        return np.zeros(3)
    k = int(np.argmax(lights.strength))
    return view.rotation @ lights.positions[k] + view.translation


_HIGHLIGHT_CACHE: dict[tuple, np.ndarray] = {}


def highlight_map(light, levels: int, size: int = 256) -> np.ndarray:
    """A (size, size) uint8 map of shade levels over camera-space normals (the sphere map
    :func:`lighting.env_uv` indexes): ambient + diffuse + specular for ``light``.
    Cached by the light's quantised directions: a still light costs nothing per frame."""
    key = (
        tuple(np.round(light.direction, 2)),
        tuple(np.round(light.half, 2)),
        light.ambient,
        light.diffuse,
        light.specular,
        light.shininess,
        levels,
        size,
    )
    hit = _HIGHLIGHT_CACHE.get(key)
    if hit is not None:
        return hit
    half = size / 2.0 - 0.5
    c = (np.arange(size) + 0.5 - size / 2.0) / half
    x = np.clip(c[None, :], -1, 1)
    y = np.clip(-c[:, None], -1, 1)
    z = -np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, 1.0))
    d, h = np.asarray(light.direction), np.asarray(light.half)
    diff = np.clip(x * d[0] + y * d[1] + z * d[2], 0.0, None)
    spec = np.clip(x * h[0] + y * h[1] + z * h[2], 0.0, None) ** light.shininess
    value = np.clip(light.ambient + light.diffuse * diff + light.specular * spec, 0.0, 1.0)
    out = np.minimum((value * levels).astype(np.int64), levels - 1).astype(np.uint8)
    if len(_HIGHLIGHT_CACHE) > 64:
        _HIGHLIGHT_CACHE.clear()
    _HIGHLIGHT_CACHE[key] = out
    return out
