"""ASC scene + VUE animation → the scene's state at any (fractional) frame.

``VERSION 201`` VUE transforms map *local* mesh coordinates to world, while ASC vertices
are world coordinates at the editor pose M0 (the object's first transform), so an
object's pose is ``M0⁻¹`` then ``M(t)``: frame 0 reproduces the ASC. Older VUE files
apply M(t) to the stored world vertices directly. Between two frames the transform is
interpolated (rotation by slerp, scale and translation linearly) before composing.
An instanced object repeats its name within a frame: the n-th occurrence is instance n,
and every instance draws the one mesh of that name.

A glTF scene carries its own clip (node animation in seconds); played without a VUE it
is sampled at :data:`CLIP_FPS` frames per second, so frame 45 is time 1.5 s and
fractional frames are exact times, not interpolated frames.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np

from demokit.engine.camera import Camera
from demokit.engine.transform import PolarPose, Pose, blend
from demokit.formats import model
from demokit.formats.gltf_model import SceneClip, camera_frame

#: How far behind an orthographic viewport's centre the stand-in perspective camera sits,
#: in viewport widths: far enough that perspective is negligible (the raster only projects).
ORTHO_DISTANCE = 50.0
#: Frames per second at which an imported scene's clip (seconds) is played as frames.
CLIP_FPS = 30.0

_ORTHO_DIRECTIONS = {
    "top": (0.0, 0.0, -1.0),
    "bottom": (0.0, 0.0, 1.0),
    "front": (0.0, 1.0, 0.0),
    "back": (0.0, -1.0, 0.0),
    "left": (1.0, 0.0, 0.0),
    "right": (-1.0, 0.0, 0.0),
}


@dataclass
class ObjectState:
    """One drawn object: a scene mesh, its pose (ASC coordinates → world) and, for a
    morph, the blended vertices (ASC coordinates) that replace the mesh's."""

    mesh: int
    pose: Pose
    vertices: np.ndarray | None = None


@dataclass
class SceneState:
    frame: float
    objects: list[ObjectState] = field(default_factory=list)
    lights: list[model.Light] = field(default_factory=list)
    camera: Camera | None = None


def viewport_camera(vp: model.Viewport) -> Camera:
    """A camera for a VUE viewport line. Orthographic views (top, …, user) become a
    distant telephoto camera showing ``width`` world units across."""
    if vp.kind == "camera":
        assert vp.target is not None, "every maker of a camera viewport gives it a target"
        return Camera(vp.position, vp.target, vp.roll, model.lens_to_fov(vp.lens or 50.0))
    width = vp.width if vp.width and vp.width > 0 else 100.0
    if vp.kind == "user":
        h, v = math.radians(vp.horiz or 0.0), math.radians(vp.vert or 0.0)
        direction = np.array([-math.sin(h) * math.cos(v), math.cos(h) * math.cos(v), -math.sin(v)])
    else:
        direction = np.array(_ORTHO_DIRECTIONS[vp.kind])
    dist = ORTHO_DISTANCE * width
    fov = math.degrees(2.0 * math.atan(width / 2.0 / dist))
    eye = np.asarray(vp.position, dtype=np.float64) - direction * dist
    return Camera(eye, vp.position, vp.roll, fov, near=dist / 100.0)


class Playback:
    """Evaluate ``scene`` animated by ``vue`` (or static without one) at any frame."""

    def __init__(self, scene: model.Scene, vue: model.Vue | None = None, transpose_1998: bool = False):
        self.scene = scene
        self.vue = vue
        self.transpose_1998 = transpose_1998
        self._index = {m.name: i for i, m in reversed(list(enumerate(scene.meshes)))}
        frames = sorted(vue.frames, key=lambda f: f.number) if vue else []
        self._numbers = [f.number for f in frames]
        self._frames = frames
        self._poses = [self._frame_poses(f) for f in frames]
        self._animated = {name for poses in self._poses for name, _ in poses}
        self._rest = self._rest_poses() if vue is not None and vue.version is not None else {}
        # Filled as frames are drawn: each key pose is split (an SVD) and rested once.
        self._polar: dict[tuple[int, tuple[str, int]], PolarPose] = {}
        self._world: dict[tuple[int, tuple[str, int]], Pose] = {}
        self.clip: SceneClip | None = getattr(scene, "clip", None) if vue is None else None

    @property
    def frame_range(self) -> tuple[int, int]:
        """First and last frame numbers (0, 0 without animation)."""
        if self.clip is not None:
            return 0, math.ceil(self.clip.duration * CLIP_FPS - 1e-9)
        return (self._numbers[0], self._numbers[-1]) if self._numbers else (0, 0)

    def _frame_poses(self, frame: model.VueFrame) -> dict[tuple[str, int], tuple[Pose, model.Morph | None]]:
        out: dict[tuple[str, int], tuple[Pose, model.Morph | None]] = {}
        seen: dict[str, int] = {}
        lines: list[model.Transform | model.Morph] = [*frame.transforms, *frame.morphs]
        for line in lines:
            k = seen.get(line.name, 0)
            seen[line.name] = k + 1
            out[line.name, k] = (
                Pose.from_transform(line, self.transpose_1998),
                line if isinstance(line, model.Morph) else None,
            )
        return out

    def _rest_poses(self) -> dict[str, Pose]:
        """M0⁻¹ per name: the inverse of its first transform (first frame, first instance)."""
        rest: dict[str, Pose] = {}
        for poses in self._poses:
            for (name, k), (pose, _) in poses.items():
                if k == 0 and name not in rest:
                    rest[name] = pose.inverse()
        return rest

    def _bracket(self, frame: float) -> tuple[int, int, float]:
        n = self._numbers
        if frame <= n[0]:
            return 0, 0, 0.0
        if frame >= n[-1]:
            return len(n) - 1, len(n) - 1, 0.0
        j = bisect.bisect_right(n, frame)
        i = j - 1
        if n[i] == frame:
            return i, i, 0.0
        return i, j, (frame - n[i]) / (n[j] - n[i])

    def state(self, frame: float) -> SceneState:
        """Objects, lights and camera at ``frame`` (clamped to the animation's range)."""
        if self.clip is not None:
            return self._clip_state(self.clip, frame)
        out = SceneState(frame)
        scene = self.scene
        for i, mesh in enumerate(scene.meshes):
            if mesh.name not in self._animated and not mesh.hidden:
                out.objects.append(ObjectState(i, Pose.identity()))
        out.lights = [_copy_light(light) for light in scene.lights]
        if not self._frames:
            return out
        a, b, s = self._bracket(frame)
        pa, pb = self._poses[a], self._poses[b]
        for key, (_, morph) in pa.items():
            if key[0] not in self._index:
                continue
            if s > 0 and key in pb:
                world = self._rested(key[0], blend(self._split(a, key), self._split(b, key), s))
            else:
                world = self._key_world(a, key)
            verts = self._morph_vertices(morph, pb[key][1] if s > 0 and key in pb else None, s)
            out.objects.append(ObjectState(self._index[key[0]], world, verts))
        out.lights = self._lights(self._frames[a], self._frames[b], s, out.lights)
        vpa, vpb = self._frames[a].viewport, self._frames[b].viewport
        if vpa is not None:
            # On a key frame (s = 0) the next viewport is not looked at: one camera built, not two.
            other = viewport_camera(vpb) if s > 0 and vpb is not None and vpb.kind == vpa.kind else None
            out.camera = _lerp_camera(viewport_camera(vpa), other, s)
        return out

    def _rested(self, name: str, pose: Pose) -> Pose:
        """An animated pose as the mesh's ASC vertices need it (see the module docstring)."""
        rest = self._rest.get(name)
        return rest.then(pose) if rest is not None else pose

    def _key_world(self, i: int, key: tuple[str, int]) -> Pose:
        """The pose of ``key`` on key frame ``i``, computed once: poses are shared values."""
        world = self._world.get((i, key))
        if world is None:
            world = self._world[i, key] = self._rested(key[0], self._poses[i][key][0])
        return world

    def _split(self, i: int, key: tuple[str, int]) -> PolarPose:
        """The pose of ``key`` on key frame ``i`` split for interpolation, computed once."""
        split = self._polar.get((i, key))
        if split is None:
            split = self._polar[i, key] = PolarPose.of(self._poses[i][key][0])
        return split

    def _clip_state(self, clip: SceneClip, frame: float) -> SceneState:
        """An imported scene's nodes and camera at time ``frame / CLIP_FPS``."""
        t = max(frame, 0.0) / CLIP_FPS
        out = SceneState(frame, lights=[_copy_light(light) for light in self.scene.lights])
        for i, m in enumerate(clip.mesh_matrices(t)):
            out.objects.append(ObjectState(i, Pose(m[:3, :3].copy(), m[:3, 3].copy())))
        if clip.camera_node is not None and clip.lens is not None:
            world = clip.worlds(t)[clip.camera_node]
            lens = clip.lens
            position, forward, up = camera_frame(world)
            eye = position - forward * lens.back
            out.camera = Camera(eye, eye + forward, 0.0, lens.fov, near=lens.near, far=lens.far, up=up)
        return out

    def _morph_vertices(self, ma: model.Morph | None, mb: model.Morph | None, s: float) -> np.ndarray | None:
        if ma is None:
            return None
        va = self._blend(ma)
        return va if mb is None else va + s * (self._blend(mb) - va)

    def _blend(self, morph: model.Morph) -> np.ndarray:
        base = self.scene.meshes[self._index[morph.name]].vertices
        out = np.zeros_like(base, dtype=np.float64)
        for name, weight in morph.targets:
            target = self.scene.meshes[self._index[name]].vertices if name in self._index else base
            if target.shape != base.shape:
                target = base
            out += weight * target
        return out

    def _lights(self, fa: model.VueFrame, fb: model.VueFrame, s: float, lights: list[model.Light]) -> list[model.Light]:
        """ASC lights overridden (and extended) by the frame's light lines, by name."""
        if not fa.lights:
            return lights
        by_name = {light.name: i for i, light in enumerate(lights)}
        other = {light.name: light for light in fb.lights}
        for la in fa.lights:
            light = _lerp_light(la, other.get(la.name), s)
            if la.name in by_name:
                lights[by_name[la.name]] = light
            else:
                by_name[la.name] = len(lights)
                lights.append(light)
        return lights


def _copy_light(light: model.Light) -> model.Light:
    return model.Light(
        light.name,
        np.asarray(light.position, float),
        np.asarray(light.colour, float),
        None if light.target is None else np.asarray(light.target, float),
        light.hotspot,
        light.falloff,
    )


def _lerp(a, b, s):
    return a if b is None or s == 0 else a + s * (np.asarray(b, float) - a)


def _lerp_light(a: model.Light, b: model.Light | None, s: float) -> model.Light:
    if b is None or s == 0 or (a.target is None) != (b.target is None):
        return _copy_light(a)
    return model.Light(
        a.name,
        _lerp(np.asarray(a.position, float), b.position, s),
        _lerp(np.asarray(a.colour, float), b.colour, s),
        None if a.target is None else _lerp(np.asarray(a.target, float), b.target, s),
        None if a.hotspot is None else _lerp(a.hotspot, b.hotspot, s),
        None if a.falloff is None else _lerp(a.falloff, b.falloff, s),
    )


def _lerp_camera(a: Camera, b: Camera | None, s: float) -> Camera:
    if b is None or s == 0:
        return a
    return Camera(
        _lerp(a.position, b.position, s),
        _lerp(a.target, b.target, s),
        _lerp(a.roll, b.roll, s),
        _lerp(a.fov, b.fov, s),
        near=a.near,
    )
