"""glTF node hierarchy and animations: local TRS per node at any time → world matrices.

Samplers follow the spec: before the first key the first value holds, after the last
the last; STEP holds a key until the next; LINEAR interpolates (rotations by slerp);
CUBICSPLINE is the cubic Hermite spline of (in-tangent, value, out-tangent) triples
with tangents scaled by the key interval. Rotations are unit quaternions (w, x, y, z)
here, glTF stores (x, y, z, w).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from demokit import quaternion

PATHS = {"translation": 3, "rotation": 4, "scale": 3}
INTERPOLATIONS = ("STEP", "LINEAR", "CUBICSPLINE")


@dataclass
class Channel:
    """One animated property of one node: key ``times`` (K,) and ``values`` (K, width),
    or (3K, width) in-tangent / value / out-tangent triples for CUBICSPLINE."""

    node: int
    path: str
    interpolation: str
    times: np.ndarray
    values: np.ndarray

    def sample(self, t: float) -> np.ndarray:
        times, cubic = self.times, self.interpolation == "CUBICSPLINE"
        keys = self.values[1::3] if cubic else self.values
        if t <= times[0] or len(times) == 1:
            return self._unit(keys[0])
        if t >= times[-1]:
            return self._unit(keys[-1])
        j = int(np.searchsorted(times, t, side="right"))
        i = j - 1
        dt = float(times[j] - times[i])
        s = (t - float(times[i])) / dt if dt > 0 else 0.0
        if self.interpolation == "STEP":
            return self._unit(keys[i])
        if cubic:
            p0, m0 = self.values[3 * i + 1], self.values[3 * i + 2] * dt
            p1, m1 = self.values[3 * j + 1], self.values[3 * j] * dt
            s2, s3 = s * s, s * s * s
            value = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1
            return self._unit(value)
        if self.path == "rotation":
            return quaternion.slerp(self._unit(keys[i]), self._unit(keys[j]), s)
        return keys[i] + s * (keys[j] - keys[i])

    def _unit(self, value: np.ndarray) -> np.ndarray:
        if self.path != "rotation":
            return np.asarray(value, dtype=np.float64)
        n = float(np.linalg.norm(value))
        return value / n if n > 0 else np.array([1.0, 0.0, 0.0, 0.0])


@dataclass
class NodeGraph:
    """The nodes of the shown scene: parent links, rest TRS (or a fixed matrix), and the
    order in which parents come before children."""

    parents: dict[int, int | None]
    order: list[int]
    translation: dict[int, np.ndarray] = field(default_factory=dict)
    rotation: dict[int, np.ndarray] = field(default_factory=dict)
    scale: dict[int, np.ndarray] = field(default_factory=dict)
    matrix: dict[int, np.ndarray] = field(default_factory=dict)

    def local(self, node: int, overrides: dict[tuple[int, str], np.ndarray]) -> np.ndarray:
        if node in self.matrix:
            return self.matrix[node]
        t = overrides.get((node, "translation"), self.translation[node])
        r = overrides.get((node, "rotation"), self.rotation[node])
        s = overrides.get((node, "scale"), self.scale[node])
        m = np.eye(4)
        m[:3, :3] = quaternion.to_matrix(r) * s[None, :]
        m[:3, 3] = t
        return m

    def world(self, overrides: dict[tuple[int, str], np.ndarray]) -> dict[int, np.ndarray]:
        """Every node's local → glTF world matrix (4×4, column vectors)."""
        out: dict[int, np.ndarray] = {}
        for n in self.order:
            parent = self.parents[n]
            local = self.local(n, overrides)
            out[n] = local if parent is None else out[parent] @ local
        return out


@dataclass
class Animation:
    """One glTF animation: its channels and its length in seconds."""

    name: str
    channels: list[Channel]

    @property
    def duration(self) -> float:
        return max((float(c.times[-1]) for c in self.channels), default=0.0)

    def overrides(self, t: float) -> dict[tuple[int, str], np.ndarray]:
        return {(c.node, c.path): c.sample(t) for c in self.channels}
