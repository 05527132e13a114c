"""Procedural meshes: torus, torus knot, sphere, lathe shapes and a cube.

Each generator returns a :class:`demokit.formats.model.Mesh` with per-vertex ``uv``
(0..1 like an ASC export, repeating across the surface), one smoothing group on every
face, and faces wound counter-clockwise seen from outside (3D Studio's rule). Seams
carry duplicate vertices so the texture wraps; :func:`vertex_normals` welds them back
when it averages normals, so shading shows no seam.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from demokit.formats.model import Mesh

#: Lathe profiles as (radius, height) points from bottom to top, around the Z axis.
PROFILES: dict[str, list[tuple[float, float]]] = {
    "vase": [(0.0, -1.0), (0.45, -1.0), (0.6, -0.7), (0.7, -0.2), (0.45, 0.35), (0.28, 0.7), (0.4, 1.0), (0.0, 1.0)],
    "goblet": [
        (0.0, -1.0),
        (0.55, -1.0),
        (0.5, -0.9),
        (0.12, -0.8),
        (0.08, -0.2),
        (0.18, 0.05),
        (0.6, 0.3),
        (0.75, 0.7),
        (0.78, 1.0),
        (0.0, 1.0),
    ],
    "spinner": [(0.0, -1.0), (0.3, -0.6), (1.0, 0.0), (0.3, 0.6), (0.0, 1.0)],
    "bell": [(0.0, -1.0), (1.0, -1.0), (0.95, -0.9), (0.55, -0.3), (0.4, 0.6), (0.25, 0.95), (0.0, 1.0)],
}


def _grid_mesh(name: str, points: np.ndarray, uv_repeat: tuple[float, float] = (1.0, 1.0)) -> Mesh:
    """Triangulate a (rows+1, cols+1, 3) point grid; uv from the grid position.

    Each quad becomes two triangles; triangles that collapse (at poles or on the axis)
    are dropped. Winding follows increasing row × increasing column.
    """
    rows, cols = points.shape[0] - 1, points.shape[1] - 1
    verts = points.reshape(-1, 3)
    u = np.linspace(0.0, uv_repeat[0], cols + 1)
    v = np.linspace(0.0, uv_repeat[1], rows + 1)
    uv = np.stack(np.meshgrid(u, v), axis=-1).reshape(-1, 2)
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = (r * (cols + 1) + c).ravel()
    b, d, e = a + 1, a + cols + 1, a + cols + 2
    faces = np.concatenate([np.stack([a, b, e], 1), np.stack([a, e, d], 1)]).astype(np.int32)
    p = verts[faces]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    faces = faces[area > 1e-9 * max(1.0, float(np.abs(verts).max()) ** 2)]
    m = len(faces)
    return Mesh(
        name=name,
        vertices=verts.astype(np.float64),
        faces=faces,
        uv=uv,
        materials=[name.upper()],
        face_material=np.zeros(m, dtype=np.int32),
        smoothing=np.ones(m, dtype=np.uint32),
        edge_visible=np.ones((m, 3), dtype=bool),
    )


def _check(**counts: int) -> None:
    for key, n in counts.items():
        if n < 3:
            raise ValueError(f"{key} must be at least 3, got {n}")


def torus(major: float = 1.0, minor: float = 0.4, segments: int = 32, sides: int = 16) -> Mesh:
    """A ring around the Z axis: ``segments`` around the ring, ``sides`` around the tube."""
    _check(segments=segments, sides=sides)
    a = np.linspace(0.0, 2 * np.pi, sides + 1)[:, None]  # around the tube (rows)
    b = np.linspace(0.0, 2 * np.pi, segments + 1)[None, :]  # around the ring (columns)
    ring = major + minor * np.cos(a)
    pts = np.stack([ring * np.cos(b), ring * np.sin(b), minor * np.sin(a) * np.ones_like(b)], axis=-1)
    return _grid_mesh("torus", pts, (4.0, 1.0))


def _tube(name: str, curve: np.ndarray, radius: float, sides: int, uv_repeat: tuple[float, float]) -> Mesh:
    """Sweep a circle along a closed curve (K+1, 3) whose last point repeats the first.

    The frame's normal is the curve point's direction from the origin made perpendicular
    to the tangent: periodic and twist-free for curves that wind around the axis.
    """
    tangent = np.roll(curve[:-1], -1, axis=0) - np.roll(curve[:-1], 1, axis=0)
    tangent = np.vstack([tangent, tangent[:1]])
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    radial = curve - (curve * tangent).sum(1, keepdims=True) * tangent
    normal = radial / np.linalg.norm(radial, axis=1, keepdims=True)
    binormal = np.cross(normal, tangent)  # (tangent, binormal) order makes faces point outward
    a = np.linspace(0.0, 2 * np.pi, sides + 1)[:, None, None]
    pts = curve[None] + radius * (np.cos(a) * normal[None] + np.sin(a) * binormal[None])
    return _grid_mesh(name, pts, uv_repeat)


def torus_knot(
    p: int = 2,
    q: int = 3,
    major: float = 1.0,
    minor: float = 0.4,
    tube: float = 0.18,
    segments: int = 128,
    sides: int = 12,
) -> Mesh:
    """The (p, q) torus knot: winds ``p`` times around the Z axis and ``q`` times through the hole."""
    _check(segments=segments, sides=sides)
    if p < 1 or q < 1:
        raise ValueError(f"torus knot needs p, q >= 1, got p={p}, q={q}")
    if minor >= major:
        raise ValueError(f"torus knot needs minor < major radius, got {minor} >= {major}")
    t = np.linspace(0.0, 2 * np.pi, segments + 1)
    ring = major + minor * np.cos(q * t)
    curve = np.stack([ring * np.cos(p * t), ring * np.sin(p * t), minor * np.sin(q * t)], axis=1)
    curve[-1] = curve[0]
    return _tube("knot", curve, tube, sides, (8.0, 1.0))


def sphere(radius: float = 1.0, segments: int = 32, rings: int = 16) -> Mesh:
    """A UV sphere around the origin, poles on the Z axis."""
    _check(segments=segments, rings=rings)
    th = np.linspace(-np.pi / 2, np.pi / 2, rings + 1)[:, None]
    ph = np.linspace(0.0, 2 * np.pi, segments + 1)[None, :]
    pts = radius * np.stack([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), np.sin(th) * np.ones_like(ph)], axis=-1)
    return _grid_mesh("sphere", pts, (2.0, 1.0))


def lathe(profile: str | np.ndarray = "vase", segments: int = 32, name: str | None = None) -> Mesh:
    """Revolve a (radius, height) profile, bottom to top, around the Z axis.

    ``profile`` is a name from :data:`PROFILES` or a (K, 2) array; points with radius 0
    close the shape on the axis.
    """
    _check(segments=segments)
    label = name or (profile if isinstance(profile, str) else "lathe")
    if isinstance(profile, str):
        try:
            prof = np.asarray(PROFILES[profile], dtype=np.float64)
        except KeyError:
            raise KeyError(f"unknown lathe profile {profile!r}; expected one of {', '.join(PROFILES)}") from None
    else:
        prof = np.asarray(profile, dtype=np.float64)
    if prof.ndim != 2 or prof.shape[1] != 2 or len(prof) < 2:
        raise ValueError("a lathe profile is at least 2 (radius, height) points")
    ph = np.linspace(0.0, 2 * np.pi, segments + 1)[None, :]
    r, z = prof[:, :1], prof[:, 1:]
    pts = np.stack([r * np.cos(ph), r * np.sin(ph), z * np.ones_like(ph)], axis=-1)
    return _grid_mesh(label, pts, (4.0, 1.0))


def box(size: tuple[float, float, float] = (1.0, 1.0, 1.0), name: str = "box") -> Mesh:
    """An axis-aligned box centred on the origin, one texture per side, faceted."""
    hx, hy, hz = (s / 2.0 for s in size)
    corners = np.array([[x, y, z] for z in (-hz, hz) for y in (-hy, hy) for x in (-hx, hx)])
    sides = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    verts, uv, faces = [], [], []
    for k, quad in enumerate(sides):
        base = 4 * k
        verts += [corners[i] for i in quad]
        uv += [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
        faces += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    m = len(faces)
    return Mesh(
        name=name,
        vertices=np.array(verts, dtype=np.float64),
        faces=np.array(faces, dtype=np.int32),
        uv=np.array(uv),
        materials=[name.upper()],
        face_material=np.zeros(m, dtype=np.int32),
        smoothing=np.zeros(m, dtype=np.uint32),
        edge_visible=np.ones((m, 3), dtype=bool),
    )


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unnormalised face normals (area-weighted), CCW → outward."""
    p = vertices[faces]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def vertex_normals(mesh: Mesh) -> np.ndarray:
    """Smooth unit normals per vertex, welding vertices at the same position (seams)."""
    keys = np.round(mesh.vertices, 9)
    _, weld = np.unique(keys, axis=0, return_inverse=True)
    weld = weld.reshape(-1)
    fn = face_normals(mesh.vertices, mesh.faces)
    acc = np.zeros((weld.max() + 1, 3))
    for k in range(3):
        np.add.at(acc, weld[mesh.faces[:, k]], fn)
    n = acc[weld]
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


#: Built-in generators by name, as effect parameters spell them.
GENERATORS: dict[str, Callable[[], Mesh]] = {
    "torus": torus,
    "knot": torus_knot,
    "sphere": sphere,
    "vase": lambda: lathe("vase"),
    "goblet": lambda: lathe("goblet"),
    "spinner": lambda: lathe("spinner"),
    "bell": lambda: lathe("bell"),
    "box": box,
}


def generate(name: str) -> Mesh:
    """The named built-in mesh; KeyError lists the names."""
    try:
        return GENERATORS[name]()
    except KeyError:
        raise KeyError(f"unknown mesh {name!r}; expected one of {', '.join(GENERATORS)}") from None
