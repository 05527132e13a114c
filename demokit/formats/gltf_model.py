"""What a glTF or OBJ import adds to :class:`~demokit.formats.model.Scene`: textures that
came inside the file, notes on what was skipped, and for glTF the node animation.

The engine's world is 3D Studio's, Z up; glTF's is Y up. :data:`Y_UP_TO_Z_UP` is the
proper rotation (+90° about X) between them, so nothing is mirrored: glTF +Y becomes
+Z and glTF's front (+Z) faces the engine's default camera at −Y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from demokit.formats.gltf_anim import Animation, NodeGraph
from demokit.formats.model import Scene

#: glTF world (Y up) → engine world (Z up), 4×4 for column vectors: (x, y, z) ↦ (x, −z, y).
Y_UP_TO_Z_UP = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])

Texture = tuple[np.ndarray, np.ndarray]


def unique_name(name: str, taken: set[str]) -> str:
    """``name``, or ``name.2``, ``name.3`` … when taken; the result is added to ``taken``."""
    out, k = name, 2
    while out in taken:
        out, k = f"{name}.{k}", k + 1
    taken.add(out)
    return out


def camera_frame(world: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position, forward, up) of a glTF camera node (it looks along its local −Z, +Y up)."""
    position = world[:3, 3].copy()
    forward = -world[:3, 2] / np.linalg.norm(world[:3, 2])
    up = world[:3, 1] / np.linalg.norm(world[:3, 1])
    return position, forward, up


def roll_for(forward: np.ndarray, up: np.ndarray) -> float:
    """The roll in degrees that gives a camera looking along unit ``forward`` the up vector
    ``up``, for cameras kept as position, target and roll about the world's +Z (3D Studio's
    way). Right is forward × Z, or +X when looking straight up or down, as the engine's
    camera takes it."""
    right = np.cross(forward, (0.0, 0.0, 1.0))
    n = float(np.linalg.norm(right))
    right = right / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])
    level_up = np.cross(right, forward)
    return math.degrees(math.atan2(-float(up @ right), float(up @ level_up)))  # positive roll tilts the top left


@dataclass
class Lens:
    """A glTF camera as the engine uses it: horizontal fov in degrees, near and far;
    ``back``: how far an orthographic camera is moved back along its view to become a
    distant telephoto one (0 for perspective cameras)."""

    fov: float
    near: float
    far: float
    back: float = 0.0


@dataclass
class SceneClip:
    """The node animation of an imported scene, evaluated at any time in seconds.

    Mesh ``i`` of the scene was stored at its t = 0 pose, so its matrix at time t is
    ``E(t) · E(0)⁻¹`` (E = engine-space world matrix of its node).
    """

    graph: NodeGraph
    animation: Animation | None
    mesh_nodes: list[int]
    rest_inverse: list[np.ndarray]
    camera_node: int | None = None
    lens: Lens | None = None

    @property
    def duration(self) -> float:
        return self.animation.duration if self.animation else 0.0

    def worlds(self, t: float) -> dict[int, np.ndarray]:
        """Engine-space world matrix of every node at time ``t``."""
        overrides = self.animation.overrides(t) if self.animation else {}
        return {n: Y_UP_TO_Z_UP @ m for n, m in self.graph.world(overrides).items()}

    def mesh_matrices(self, t: float) -> list[np.ndarray]:
        worlds = self.worlds(t)
        return [worlds[n] @ inv for n, inv in zip(self.mesh_nodes, self.rest_inverse, strict=True)]


@dataclass
class ImportedScene(Scene):
    """A scene with the textures its file carried (by material name), notes for the user
    and, for glTF, the clip that animates it."""

    textures: dict[str, Texture] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    clip: SceneClip | None = None
