"""The engine's per-vertex and per-face work of a frame as compiled loops: transforms,
back-face tests and Gouraud intensities, one pass over the mesh each.

In numpy this was a dozen small array operations per object and light, each a pass over
memory and a few microseconds of dispatch: a fifth of a 640×480 LUDWIG frame. The
loops compute the same expressions in the same order, with the fused multiply-adds of the
BLAS kernels that drew the reference frames (OpenBLAS on AVX-512: a matrix product sums
``fma(z, c, fma(y, b, x * a))``, a matrix-vector product ``fma(z, c, fma(x, a, y * b))``),
so every picture keeps its bits, and now has them on every machine whatever BLAS numpy
uses. NaN goes through as numpy's ``maximum``/``minimum`` pass it on.
"""

from __future__ import annotations

import numpy as np
from numba.core import types
from numba.extending import intrinsic

from demokit.jit import kernel


@intrinsic
def _fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (``llvm.fma``; a library call where the CPU has no FMA)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        return builder.fma(*args)

    return sig, codegen


@kernel
def _row_dot(a, i, v0, v1, v2):
    """``a[i, :3] · v`` in the order of a matrix-vector product."""
    return _fma(a[i, 2], v2, _fma(a[i, 0], v0, a[i, 1] * v1))


@kernel
def _mapped(m, j, x, y, z):
    """Coordinate ``j`` of the point (x, y, z) mapped by ``m``, in the order of ``points @ m.T``."""
    return _fma(z, m[j, 2], _fma(y, m[j, 1], x * m[j, 0]))


@kernel
def transform(points, m, t):
    """(N, 3) ``points @ m.T + t``: object space to camera space."""
    out = np.empty((points.shape[0], 3))
    for i in range(points.shape[0]):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        for j in range(3):
            out[i, j] = _mapped(m, j, x, y, z) + t[j]
    return out


@kernel
def front_faces(planes, eye, tris):
    """The rows of ``tris`` whose face plane (``planes`` (M, 4), one per row) has the eye on
    its front side, in order; and the (M,) mask of them.

    Which side of a plane a point is on survives every affine map (normals map by the
    inverse transpose), so testing the eye brought into object space is exact even for
    scaled or mirrored objects, whose screen winding flips but whose outside does not.
    """
    if tris.shape[0] != planes.shape[0]:
        raise ValueError("front_faces needs one plane per triangle")
    shown = np.empty(planes.shape[0], dtype=np.bool_)
    count = 0
    for f in range(planes.shape[0]):
        shown[f] = _row_dot(planes, f, eye[0], eye[1], eye[2]) + planes[f, 3] > 0.0
        count += shown[f]
    out = np.empty((count, 3), dtype=tris.dtype)
    k = 0
    for f in range(planes.shape[0]):
        if shown[f]:
            out[k, 0], out[k, 1], out[k, 2] = tris[f, 0], tris[f, 1], tris[f, 2]
            k += 1
    return out, shown


@kernel
def cone_factor(cos_a, cos_hot, cos_fall):
    """A spot light's weight at ``cos_a`` (cosine of the angle off its axis): 1 inside the
    hotspot, 0 outside the falloff, a smooth step between."""
    if cos_hot <= cos_fall:
        return 1.0 if cos_a >= cos_fall else 0.0
    s = (cos_a - cos_fall) / (cos_hot - cos_fall)
    s = 0.0 if s < 0.0 else s  # np.clip: NaN stays NaN
    s = 1.0 if s > 1.0 else s
    return s * s * (3.0 - 2.0 * s)


@kernel
def intensities(points, normals, n_dot_p, p_sq, ambient, positions, strength, axis, cos_hot, cos_fall, extra):
    """(N, 1 + E): per vertex the intensity ambient + Σ strength · max(0, n·(L − p)) / |L − p|
    · spot cone, clamped to 0..1, then the E columns of ``extra`` (N, E) (the texture
    coordinates a kernel reads beside it: one array for the rasterizer, no concatenation).
    One pass per light over the surface, as :func:`demokit.engine.lighting.intensities` says."""
    n = points.shape[0]
    out = np.empty((n, 1 + extra.shape[1]))
    for i in range(n):
        out[i, 0] = ambient
        for e in range(extra.shape[1]):
            out[i, 1 + e] = extra[i, e]
    for k in range(positions.shape[0]):
        l0, l1, l2 = positions[k, 0], positions[k, 1], positions[k, 2]
        q0, q1, q2 = -2.0 * l0, -2.0 * l1, -2.0 * l2
        l_sq = _fma(l2, l2, _fma(l1, l1, l0 * l0))
        spot = cos_fall[k] > -2.0
        a0, a1, a2 = axis[k, 0], axis[k, 1], axis[k, 2]
        l_axis = _fma(l2, a2, _fma(l1, a1, l0 * a0))
        for i in range(n):
            lambert = _row_dot(normals, i, l0, l1, l2) - n_dot_p[i]
            dist = _row_dot(points, i, q0, q1, q2) + (p_sq[i] + l_sq)
            dist = np.sqrt(1e-24 if dist < 1e-24 else dist)
            lambert = (0.0 if lambert < 0.0 else lambert) / dist
            if spot:
                cos_a = (_row_dot(points, i, a0, a1, a2) - l_axis) / dist
                lambert *= cone_factor(cos_a, cos_hot[k], cos_fall[k])
            out[i, 0] += lambert * strength[k]
    for i in range(n):
        v = 0.0 if out[i, 0] < 0.0 else out[i, 0]
        out[i, 0] = 1.0 if v > 1.0 else v
    return out


@kernel
def _matmul3(a, b):
    """(3, 3) ``a @ b`` in the order of a matrix product."""
    out = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            out[i, j] = _fma(a[i, 2], b[2, j], _fma(a[i, 1], b[1, j], a[i, 0] * b[0, j]))
    return out


@kernel
def _matvec3(a, v):
    """(3,) ``a @ v`` in the order of a matrix-vector product."""
    out = np.empty(3)
    for i in range(3):
        out[i] = _row_dot(a, i, v[0], v[1], v[2])
    return out


@kernel
def _inverse3(a):
    """(3, 3) inverse by the adjugate, and False instead when ``a`` is singular or not finite."""
    c0 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c1 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c2 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c0 + a[0, 1] * c1 + a[0, 2] * c2
    inv = np.empty((3, 3))
    if not (det != 0.0 and np.isfinite(det)):
        return inv, False
    r = 1.0 / det
    inv[0, 0], inv[1, 0], inv[2, 0] = c0 * r, c1 * r, c2 * r
    inv[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) * r
    inv[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) * r
    inv[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) * r
    inv[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) * r
    inv[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) * r
    inv[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) * r
    return inv, np.isfinite(inv).all()


@kernel
def gram(a):
    """(3, 3) ``a.T @ a``: how ``a`` changes lengths and angles."""
    return _matmul3(a.T, a)


@kernel
def sphere_seen(frustum, c, radius):
    """False when the sphere (centre ``c``) lies wholly outside one plane (``frustum``
    rows n, d: inside where n·p + d ≥ 0): safe to skip. NaN counts as outside."""
    for k in range(frustum.shape[0]):
        if not _row_dot(frustum, k, c[0], c[1], c[2]) + frustum[k, 3] >= -radius:
            return False
    return True


@kernel
def is_similarity(g, tol):
    """``g`` (a Gram matrix) within ``tol`` of a positive multiple of the identity: angles
    survive the map (NaN does not)."""
    s = (g[0, 0] + g[1, 1] + g[2, 2]) / 3.0
    for i in range(3):
        for j in range(3):
            if not abs(g[i, j] - (s if i == j else 0.0)) <= tol * s:
                return False
    return s > 0


@kernel
def _max_stretch(g):
    """An upper bound of how much a matrix lengthens any vector (exact for similarities)
    from its Gram matrix ``g``: the largest Gershgorin row sum of ``g``, square-rooted,
    cheaper than an SVD (NaN when any entry is)."""
    s0 = abs(g[0, 0]) + abs(g[0, 1]) + abs(g[0, 2])
    s1 = abs(g[1, 0]) + abs(g[1, 1]) + abs(g[1, 2])
    s2 = abs(g[2, 0]) + abs(g[2, 1]) + abs(g[2, 2])
    total = s0 + s1 + s2
    return np.sqrt(total if np.isnan(total) else max(s0, max(s1, s2)))


@kernel
def _unit_axes(axis, m):
    """(K, 3) ``axis @ m.T`` with every row made unit length (zero rows stay zero)."""
    out = np.zeros_like(axis)
    for k in range(axis.shape[0]):
        x, y, z = axis[k, 0], axis[k, 1], axis[k, 2]
        for j in range(3):
            out[k, j] = _mapped(m, j, x, y, z)
        n = np.sqrt(out[k, 0] * out[k, 0] + out[k, 1] * out[k, 1] + out[k, 2] * out[k, 2])
        for j in range(3):
            out[k, j] = out[k, j] / n if n > 0 else 0.0
    return out


#: What :func:`posed_mesh` did: the object is outside the frustum, all its faces turn away,
#: it is drawn but not lit (the caller lights it), or drawn and lit.
CULLED, BACK, UNLIT, LIT = range(4)


@kernel
def posed_mesh(vertices, planes, faces, centre, radius, pose, view, eye, frustum, tol, light, surface, extra, lights):
    """A posed mesh's per-frame vertex work in one call, from the object and view poses
    (``pose``, ``view``: each a 3×3 matrix and a translation): the object→camera map, the
    bounding-sphere test (a singular pose, an object scaled to nothing, counts as outside),
    the back faces against the eye in object space, the camera-space vertices and, with
    ``light`` and a pose that keeps angles, the packed intensities of ``surface`` (points,
    normals, n·p, |p|²) with ``extra`` beside them, the lights (``lights``: ambient, then
    positions, strength, axis, cos_hot, cos_fall) moved into object space. In numpy these
    were some thirty small operations per object, each a few microseconds (a sixth of a
    640×480 LUDWIG frame). The products and sums are numpy's, in its order; the inverse is
    the adjugate's, where numpy's LAPACK solves, so it may differ in the last bit (no frame
    of the default demo or of LUDWIG changed).

    Returns (status, front triangles, visibility mask, camera-space vertices, camera-space
    centre, packed attributes); the arrays after the status are empty when it ends early.
    """
    points, normals, n_dot_p, p_sq = surface
    ambient, positions, strength, axis, cos_hot, cos_fall = lights
    a, at = pose
    rot, rt = view
    ainv, regular = _inverse3(a)
    ait = -_matvec3(ainv, at)
    m = _matmul3(rot, a)
    t = _matvec3(rot, at) + rt
    c = _matvec3(m, centre) + t
    g = gram(a)
    none = np.empty((0, 3))
    no_attr = np.empty((0, 1 + extra.shape[1]))
    if not (regular and sphere_seen(frustum, c, radius * _max_stretch(g))):
        return CULLED, np.empty((0, 3), dtype=faces.dtype), np.zeros(0, dtype=np.bool_), none, c, no_attr
    front, shown = front_faces(planes, transform(np.ascontiguousarray(eye).reshape(1, 3), ainv, ait)[0], faces)
    if front.shape[0] == 0:
        return BACK, front, shown, none, c, no_attr
    cam = transform(vertices, m, t)
    if not (light and is_similarity(g, tol)):
        return UNLIT, front, shown, cam, c, no_attr
    moved = transform(positions, ainv, ait)
    packed = intensities(
        points, normals, n_dot_p, p_sq, ambient, moved, strength, _unit_axes(axis, ainv), cos_hot, cos_fall, extra
    )
    return LIT, front, shown, cam, c, packed


@kernel
def _dot3(a, b):
    """``a @ b`` of two 3-vectors in the order of numpy's (BLAS) dot product."""
    return _fma(a[2], b[2], _fma(a[1], b[1], a[0] * b[0]))


@kernel
def _cross3(a, b):
    """``a × b`` of two 3-vectors."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@kernel
def _unit3(v):
    """``v / |v|``, and False instead when the length is 0 or not finite."""
    n = np.sqrt(_dot3(v, v))
    return v / n, np.isfinite(n) and n != 0.0


#: What :func:`camera_basis` could not normalise, when it fails: nothing, the view
#: direction (target − position), the up vector.
BASIS_OK, BASIS_NO_VIEW, BASIS_NO_UP = range(3)


@kernel
def camera_basis(position, target, up, roll):
    """(3, 3) rows right, up, forward of a camera, the translation ``-rows @ position`` of
    its world→camera map, and a :data:`BASIS_OK`-style code: :meth:`demokit.engine.camera.Camera.basis`
    and ``world_to_camera`` compiled, every product and sum in numpy's order (the camera
    moves every frame; in Python this was 10 µs of small array work, and a matrix-vector
    product alone costs ~30 µs when the caches are cold)."""
    rows = np.zeros((3, 3))
    forward, ok = _unit3(target - position)
    if not ok:
        return rows, np.zeros(3), BASIS_NO_VIEW
    up_w, ok = _unit3(up)
    if not ok:
        return rows, np.zeros(3), BASIS_NO_UP
    right = _cross3(forward, up_w)
    if _dot3(right, right) < 1e-18:
        alt = _cross3(up_w, np.array([1.0, 0.0, 0.0]))
        if _dot3(alt, alt) < 1e-18:
            alt = _cross3(up_w, np.array([0.0, 1.0, 0.0]))
        right = _cross3(alt, up_w)
    right, ok = _unit3(right)
    if not ok:
        return rows, np.zeros(3), BASIS_NO_UP
    up_c = _cross3(right, forward)
    a = np.radians(roll)
    c, s = np.cos(a), np.sin(a)
    rows[0] = c * right + s * up_c
    rows[1] = -s * right + c * up_c
    rows[2] = forward
    return rows, _matvec3(-rows, position), BASIS_OK
