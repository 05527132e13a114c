"""Evaluate a .3DS keyframer frame by frame, as 3D Studio does when it writes a VUE file.

Per node: position, rotation and scale tracks (TCB splines with ease, see
:mod:`demokit.spline`) give the local matrix ``T(position)·R(rotation)·S(scale)``
(column-vector form); a node's world matrix is its parent's world matrix times that.
A mesh is placed by its node's world matrix times ``T(-pivot)`` (the pivot belongs to
the object itself, so children hang off the parent's pivot-centred frame).

Conventions that 3D Studio R4's own output (LUDWIG.VUE, PCMAG.VUE) pins down:
rotation keys turn *clockwise* about their axis (the angle is negated for the
right-handed quaternion) and each key rotates on top of the previous one in world
space; the camera's lens is ``2400 / fov`` (fov track in degrees); frames run from the
segment's start to its end inclusive.

Choices where no sample file says more: a hidden node (flag 0x800, or an editor object
marked hidden) is left out of the frames, and each key of a hide track toggles that;
dummy nodes (``$$$DUMMY``) and objects without a mesh only act as parents; morph tracks
are not evaluated (their objects keep their own mesh).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from demokit import quaternion, spline
from demokit.convert.threeds import NO_PARENT, Node, RawTrack, ThreeDS
from demokit.errors import InputError
from demokit.formats.model import MAX_FPS, MAX_FRAMES, Light, Transform, Viewport, Vue, VueFrame

#: 3D Studio's keyframer runs at 30 frames per second.
KEYFRAMER_FPS = 30.0
#: 3D Studio's keyframer stores the camera's field of view; lens (mm) = 2400 / fov (deg).
LENS_TIMES_FOV = 2400.0


def _keys(track: RawTrack, value) -> list[spline.TcbKey]:
    return [spline.TcbKey(k.frame, value(k), k.shape) for k in track.keys]


class NodeTracks:
    """The evaluable tracks of one node; missing tracks hold their neutral value."""

    def __init__(self, node: Node, file=None):
        self.node = node
        t = node.tracks
        for name, track in t.items():
            if name != "hide" and not track.keys:
                raise InputError(f"byte {node.offset}: {node.kind} node {node.name!r} has an empty {name} track", file)
        self.position = self._vector(t.get("position"), np.zeros(3))
        self.scale = self._vector(t.get("scale"), np.ones(3))
        self.colour = self._vector(t.get("colour"), None)
        self.roll = self._vector(t.get("roll"), None)
        self.fov = self._vector(t.get("fov"), None)
        self.hotspot = self._vector(t.get("hotspot"), None)
        self.falloff = self._vector(t.get("falloff"), None)
        rot = t.get("rotation")
        self.rotation = None
        if rot is not None:
            # 3D Studio's angles turn clockwise: negate for the right-handed quaternion.
            keys = _keys(rot, lambda k: -k.value[0])
            self.rotation = spline.RotationTrack(keys, [k.value[1:4] for k in rot.keys], wrap=rot.mode != "single")
        hide = t.get("hide")
        self.hide_frames = np.array(sorted(k.frame for k in hide.keys)) if hide else np.zeros(0)

    @staticmethod
    def _vector(track: RawTrack | None, default):
        if track is None:
            return (lambda frame: default) if default is not None else None
        keys = _keys(track, lambda k: np.array(k.value) if len(k.value) > 1 else k.value[0])
        return spline.TcbTrack(keys, closed=track.mode == "loop", wrap=track.mode == "repeat")

    def local(self, frame: float) -> np.ndarray:
        """T(position)·R(rotation)·S(scale) as a 4×4 column-vector matrix."""
        m = np.eye(4)
        r = quaternion.to_matrix(self.rotation(frame)) if self.rotation else np.eye(3)
        m[:3, :3] = r * np.asarray(self.scale(frame)).reshape(1, 3)
        m[:3, 3] = self.position(frame)
        return m

    def visible(self, frame: float) -> bool:
        toggles = int(np.searchsorted(self.hide_frames, frame, side="right"))
        return (not self.node.hidden) ^ bool(toggles % 2)


@dataclass
class Pose:
    """One node at one frame: its world matrix (4×4, column vectors) and visibility."""

    world: np.ndarray
    visible: bool


class KeyframerScene:
    """All nodes of a .3DS keyframer, ready to be evaluated at any frame."""

    def __init__(self, scene: ThreeDS, file=None):
        self.source = scene
        self.file = file
        self.nodes = scene.keyframer.nodes
        self.tracks = [NodeTracks(n, file) for n in self.nodes]
        by_id = {n.node_id: i for i, n in enumerate(self.nodes) if n.node_id != NO_PARENT}
        self.parent: list[int | None] = []
        for n in self.nodes:
            if n.parent_id == NO_PARENT:
                self.parent.append(None)
            elif n.parent_id in by_id:
                self.parent.append(by_id[n.parent_id])
            else:
                raise InputError(
                    f"byte {n.offset}: node {n.name!r} names parent node {n.parent_id}, which does not exist", file
                )
        self.order = self._topological()

    def _topological(self) -> list[int]:
        """Node indices, parents before children; a cycle is an input error."""
        order: list[int] = []
        state = [0] * len(self.nodes)  # 0 new, 1 visiting, 2 done
        for start in range(len(self.nodes)):
            chain = []
            i: int | None = start
            while i is not None and state[i] == 0:
                state[i] = 1
                chain.append(i)
                i = self.parent[i]
            if i is not None and state[i] == 1:
                n = self.nodes[i]
                raise InputError(
                    f"byte {n.offset}: node {n.name!r} is its own ancestor (a cycle in the hierarchy)", self.file
                )
            for j in reversed(chain):
                state[j] = 2
                order.append(j)
        return order

    def poses(self, frame: float) -> list[Pose]:
        """Every node's world matrix and visibility at ``frame``."""
        poses: dict[int, Pose] = {}
        for i in self.order:  # parents come first, so poses[parent] is always there
            local = self.tracks[i].local(frame)
            p = self.parent[i]
            world = local if p is None else poses[p].world @ local
            poses[i] = Pose(world, self.tracks[i].visible(frame))
        return [poses[i] for i in range(len(self.nodes))]

    def frame(self, number: int, time: float | None = None) -> VueFrame:
        """The VUE frame ``number`` with the keyframer evaluated at ``time`` (default:
        the same frame, as 3D Studio writes it)."""
        time = float(number) if time is None else time
        poses = self.poses(time)
        meshes = {m.name for m in self.source.scene.meshes} - self.source.hidden
        frame = VueFrame(number)
        for node, pose in zip(self.nodes, poses, strict=True):
            if node.kind == "object" and node.name in meshes and pose.visible:
                world = pose.world.copy()
                world[:3, 3] -= world[:3, :3] @ node.pivot
                frame.transforms.append(Transform(node.name, world[:3, :3].T.copy(), world[:3, 3].copy()))
        frame.lights = [
            self._light(i, poses, time)
            for i, node in enumerate(self.nodes)
            if node.kind in ("light", "spot") and poses[i].visible
        ]
        frame.viewport = self._viewport(poses, time)
        return frame

    def _position_of(self, kind: str, name: str, poses: list[Pose]) -> np.ndarray | None:
        for node, pose in zip(self.nodes, poses, strict=True):
            if node.kind == kind and node.name == name:
                return pose.world[:3, 3].copy()
        return None

    def _light(self, i: int, poses: list[Pose], time: float) -> Light:
        node, tr = self.nodes[i], self.tracks[i]
        base = next(
            (light for light in self.source.scene.lights if light.name == node.name), Light(node.name, np.zeros(3))
        )
        colour = tr.colour(time) if tr.colour else base.colour
        light = Light(node.name, poses[i].world[:3, 3].copy(), np.asarray(colour, dtype=np.float64))
        if node.kind == "spot":
            target = self._position_of("spot_target", node.name, poses)
            light.target = target if target is not None else base.target if base.target is not None else np.zeros(3)
            light.hotspot = float(tr.hotspot(time)) if tr.hotspot else base.hotspot
            light.falloff = float(tr.falloff(time)) if tr.falloff else base.falloff
        return light

    def _viewport(self, poses: list[Pose], time: float) -> Viewport:
        """The first camera node and its target node; roll in degrees, lens from fov."""
        i = next((i for i, n in enumerate(self.nodes) if n.kind == "camera"), None)
        if i is None:
            raise InputError("no camera in the keyframer: every VUE frame ends with a camera line", self.file)
        node, tr = self.nodes[i], self.tracks[i]
        target = self._position_of("target", node.name, poses)
        if target is None:
            raise InputError(f"byte {node.offset}: camera {node.name!r} has no target node in the keyframer", self.file)
        editor = next((c for c in self.source.scene.cameras if c.name == node.name), None)
        roll = float(tr.roll(time)) if tr.roll else editor.roll if editor else 0.0
        lens = lens_from_fov(float(tr.fov(time))) if tr.fov else editor.lens if editor else 50.0
        return Viewport("camera", poses[i].world[:3, 3].copy(), target, roll, lens)


def to_vue(scene: ThreeDS, file=None, fps: float | None = None) -> Vue:
    """Every frame of the keyframer segment as a ``VERSION 201`` VUE.

    ``fps`` other than 3D Studio's 30 resamples the segment: output frame k shows the
    keyframer at ``start + k·30/fps`` and is numbered ``round(start·fps/30) + k``.
    """
    kf = scene.keyframer
    if kf.end < kf.start:
        raise InputError(f"keyframer segment ends (frame {kf.end}) before it starts (frame {kf.start})", file)
    ks = KeyframerScene(scene, file)
    if fps is None or fps == KEYFRAMER_FPS:
        return Vue([ks.frame(n) for n in range(kf.start, kf.end + 1)], version=201)
    if not 0 < fps <= MAX_FPS:
        raise InputError(f"frames per second must be above 0 and at most {MAX_FPS}, got {fps:g}")
    step = KEYFRAMER_FPS / fps
    count = int(math.floor((kf.end - kf.start) / step + 1e-9)) + 1
    if count > MAX_FRAMES:
        raise InputError(
            f"the keyframer segment (frames {kf.start} to {kf.end}) at {fps:g} fps makes {count} frames, "
            f"more than {MAX_FRAMES}",
            file,
        )
    first = round(kf.start / step)
    return Vue([ks.frame(first + k, kf.start + k * step) for k in range(count)], version=201)


def lens_from_fov(fov_deg: float) -> float:
    """3D Studio's keyframer lens for a field of view (degrees)."""
    if not fov_deg > 0:
        raise InputError(f"camera field of view {fov_deg:g} degrees, expected more than 0")
    return LENS_TIMES_FOV / fov_deg
