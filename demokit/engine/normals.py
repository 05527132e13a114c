"""Face normals, vertex normals by smoothing group, and the face planes for culling.

3D Studio smooths a face corner with every face around the vertex that shares one of
its smoothing groups; group 0 means faceted. A vertex whose faces disagree therefore
needs several normals, so it is split into one vertex per distinct corner normal. All
of this is vectorised numpy and runs once per mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(M, 3) unit normals, counter-clockwise winding = outward; degenerate faces get 0."""
    v0, v1, v2 = (vertices[faces[:, k]] for k in range(3))
    n = np.cross(v1 - v0, v2 - v0)
    length = np.linalg.norm(n, axis=1)
    return np.divide(n, length[:, None], out=np.zeros_like(n), where=length[:, None] > 0)


def face_planes(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
    """(M, 4) planes (n, d) with n·p + d = 0 on the face; an eye with n·e + d > 0 sees its front."""
    n = face_normals(vertices, faces) if normals is None else normals
    d = -np.einsum("ij,ij->i", n, vertices[faces[:, 0]])
    return np.concatenate([n, d[:, None]], axis=1)


@dataclass
class SmoothNormals:
    """The split mesh: ``source[i]`` is the original vertex of new vertex i, ``faces``
    index the new vertices, ``normals`` (N', 3) are unit vertex normals."""

    source: np.ndarray
    faces: np.ndarray
    normals: np.ndarray


def smooth_normals(vertices: np.ndarray, faces: np.ndarray, smoothing: np.ndarray | None = None) -> SmoothNormals:
    """Vertex normals = normalised sum of the unit normals of the faces around the vertex
    that share a smoothing group with the corner's face; group 0 corners keep the face normal."""
    m = len(faces)
    fn = face_normals(vertices, faces)
    groups = np.zeros(m, dtype=np.int64) if smoothing is None else np.asarray(smoothing, dtype=np.int64)
    corner_v = faces.reshape(-1).astype(np.int64)
    corner_f = np.repeat(np.arange(m, dtype=np.int64), 3)
    corner_g = groups[corner_f]
    # Split key: (vertex, groups) for smoothed corners, (vertex, own face) for faceted ones.
    key_b = np.where(corner_g != 0, corner_g, -1 - corner_f)
    keys = np.stack([corner_v, key_b], axis=1)
    uniq, corner_key = np.unique(keys, axis=0, return_inverse=True)
    corner_key = corner_key.reshape(-1)
    key_v, key_g = uniq[:, 0], uniq[:, 1]
    normals = np.zeros((len(uniq), 3))
    faceted = key_g < 0
    normals[faceted] = fn[-1 - key_g[faceted]]
    smooth_keys = np.nonzero(~faceted)[0]
    if len(smooth_keys):
        _accumulate(normals, smooth_keys, key_v, key_g, corner_v, corner_f, corner_g, fn)
    length = np.linalg.norm(normals, axis=1)
    normals = np.divide(normals, length[:, None], out=np.zeros_like(normals), where=length[:, None] > 0)
    return SmoothNormals(key_v.astype(np.int64), corner_key.reshape(m, 3).astype(np.int32), normals)


def _accumulate(normals, smooth_keys, key_v, key_g, corner_v, corner_f, corner_g, fn) -> None:
    """Add every smoothed corner's face normal into each key of its vertex sharing a group."""
    # Smoothed keys sorted by vertex (np.unique already sorted them): a range per vertex.
    kv = key_v[smooth_keys]
    nverts = int(max(corner_v.max(), kv.max())) + 1
    start = np.searchsorted(kv, np.arange(nverts), side="left")
    count = np.searchsorted(kv, np.arange(nverts), side="right") - start
    sc = np.nonzero(corner_g != 0)[0]
    reps = count[corner_v[sc]]
    pair_corner = np.repeat(sc, reps)
    offsets = np.arange(len(pair_corner)) - np.repeat(np.cumsum(reps) - reps, reps)
    pair_key = smooth_keys[np.repeat(start[corner_v[sc]], reps) + offsets]
    share = (key_g[pair_key] & corner_g[pair_corner]) != 0
    pair_key, pair_corner = pair_key[share], pair_corner[share]
    contrib = fn[corner_f[pair_corner]]
    for axis in range(3):
        normals[:, axis] += np.bincount(pair_key, weights=contrib[:, axis], minlength=len(normals))
