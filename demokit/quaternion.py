"""Unit quaternions (w, x, y, z) for rotations: one home for the maths that the keyframer
(``demokit.spline``) and pose interpolation (``demokit.engine.transform``) share."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hamilton product a·b (rotate by b, then by a)."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def conj(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def from_axis_angle(axis: ArrayLike, angle: float) -> np.ndarray:
    """Right-handed rotation by ``angle`` radians about ``axis`` (a zero axis: identity)."""
    ax = np.asarray(axis, dtype=np.float64)
    n = float(np.linalg.norm(ax))
    if n < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    s = math.sin(angle / 2.0) / n
    return np.array([math.cos(angle / 2.0), s * ax[0], s * ax[1], s * ax[2]])


def exp(v: np.ndarray) -> np.ndarray:
    """exp of the pure quaternion (0, v): rotation by 2·|v| about v."""
    th = float(np.linalg.norm(v))
    if th < 1e-15:
        return np.array([1.0, v[0], v[1], v[2]])
    s = math.sin(th) / th
    return np.array([math.cos(th), s * v[0], s * v[1], s * v[2]])


def log(q: np.ndarray, near: np.ndarray | None = None) -> np.ndarray:
    """log of a unit quaternion as a 3-vector (half angle × axis).

    Every ``axis·(θ + kπ)`` is a log of the same rotation; ``near`` picks the branch
    closest to it (the principal one, |angle| ≤ 180°, without it).
    """
    v = np.asarray(q[1:], dtype=np.float64)
    s = float(np.linalg.norm(v))
    if s < 1e-15:
        if near is None or float(np.linalg.norm(near)) < 1e-12:
            return np.zeros(3)
        axis, th = near / np.linalg.norm(near), 0.0 if q[0] > 0 else math.pi
    else:
        axis, th = v / s, math.atan2(s, q[0])
        if th > math.pi / 2:  # principal: the shorter way round (q and -q are one rotation)
            axis, th = -axis, math.pi - th
    if near is None:
        return axis * th
    k = round((float(np.dot(axis, near)) - th) / math.pi)
    return axis * (th + k * math.pi)


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The vector v rotated by q."""
    return mul(mul(q, np.array([0.0, *v])), conj(q))[1:]


def to_matrix(q: np.ndarray) -> np.ndarray:
    """The 3×3 matrix R of q for column vectors (``R @ v`` rotates v)."""
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def from_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a proper rotation matrix (column-vector convention)."""
    m = q
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        out = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        out = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        out = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        out = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    v = np.array(out)
    return v / np.linalg.norm(v)


def slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    """Shortest-arc spherical interpolation between unit quaternions.

    The angle comes from ``atan2(|q1 - q0|, |q1 + q0|)``, which stays accurate for nearly
    equal quaternions (consecutive animation frames), where ``acos`` of the dot product
    loses half its digits.
    """
    if float(np.dot(q0, q1)) < 0:
        q1 = -q1
    th = 2.0 * math.atan2(float(np.linalg.norm(q1 - q0)), float(np.linalg.norm(q1 + q0)))
    if th < 1e-12:
        out = q0 + s * (q1 - q0)
        return out / np.linalg.norm(out)
    return (math.sin((1 - s) * th) * q0 + math.sin(s * th) * q1) / math.sin(th)
