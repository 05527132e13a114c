"""Key files: hand-made camera, object and light paths with TCB keys, as YAML.

A demo can fly a camera through a scene without a modeller: write the keys, evaluate
them with the same spline code that reproduces 3D Studio's keyframer, get a VUE.
The format is documented in docs/convert.md; in short::

    fps: 30                  # only needed when keys give `time:` in seconds
    frames: [0, 200]         # optional; default: frame 0 to the last key
    camera:
      position: [{frame: 0, value: [0, -300, 80]}, {frame: 200, value: [300, 0, 80], ease_to: 0.5}]
      target:   [{frame: 0, value: [0, 0, 20]}]
      roll: 0                # a constant or keys; degrees
      lens: 35               # a constant or keys; mm (or `fov:` in degrees)
    objects:
      Ding:
        pivot: [0, 0, 70]
        rotation: [{frame: 0, axis: [0, 0, 1], angle: 0}, {frame: 200, axis: [0, 0, 1], angle: 720}]
    lights:
      Light01: {position: [{frame: 0, value: [0, 0, 200]}], colour: [1, 1, 1]}

Every key takes ``tension``, ``continuity``, ``bias`` (-1..1) and ``ease_to``,
``ease_from`` (0..1). Rotation keys are degrees about an axis, right-handed, each
*relative to the previous key* (as in 3D Studio, so one key may spin several turns).
Composed (never loaded) by demokit.yamlnodes and read by the script Checker: every mistake
is reported at once, each with its line and column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from yaml.nodes import MappingNode, Node, SequenceNode

from demokit import quaternion, spline, yamlnodes
from demokit.errors import InputError, InputErrors
from demokit.formats._io import read_bytes
from demokit.formats.model import (
    MAX_COORDINATE,
    MAX_FRAMES,
    Light,
    Transform,
    Viewport,
    Vue,
    VueFrame,
    camera_problem,
    fov_to_lens,
)
from demokit.validate import Checker

KEY_FIELDS = ("frame", "time", "value", *spline.Tcb.FIELDS)
ROTATION_FIELDS = ("frame", "time", "axis", "angle", *spline.Tcb.FIELDS)
TOP_FIELDS = ("fps", "frames", "camera", "objects", "lights")
CAMERA_FIELDS = ("position", "target", "roll", "lens", "fov")
OBJECT_FIELDS = ("position", "rotation", "scale", "pivot")
LIGHT_FIELDS = ("position", "target", "colour", "color", "hotspot", "falloff")
#: Spotlight cone angles (degrees) when a key file gives a target but no cone.
DEFAULT_HOTSPOT, DEFAULT_FALLOFF = 30.0, 45.0
#: No number in a key file (a coordinate, a frame, an angle) needs to be larger.
MAX_NUMBER = MAX_COORDINATE


class _Reader:
    """Typed key-file values read through the script :class:`~demokit.validate.Checker`:
    every mistake is recorded at its node, and ``None`` stands in for a value that had one."""

    def __init__(self, file: str | Path | None):
        self.ch = Checker(file)
        self.fps: float | None = None
        self.fps_given = False

    def number(self, node: Node, what: str, lo: float = -MAX_NUMBER, hi: float = MAX_NUMBER) -> float | None:
        return self.ch.number(node, what, lo=lo, hi=hi)

    def vector(self, node: Node, what: str) -> np.ndarray | None:
        xyz = self.ch.numbers(node, what, lo=-MAX_NUMBER, hi=MAX_NUMBER)
        return None if xyz is None else np.array(xyz)

    def value(self, node: Node, size: int, what: str) -> np.ndarray | float | None:
        return self.vector(node, what) if size > 1 else self.number(node, what)

    def track(self, node: Node, size: int, what: str) -> spline.TcbTrack | None:
        """A constant (number or vector) or a list of keys with ``value``."""
        if not isinstance(node, SequenceNode) or (node.value and not isinstance(node.value[0], MappingNode)):
            value = self.value(node, size, what)
            return None if value is None else spline.TcbTrack([spline.TcbKey(0.0, value)])
        keys: list[spline.TcbKey | None] = []
        for k in self._key_nodes(node, what):
            f = self.ch.fields(k, f"{what} key", KEY_FIELDS, required=("value",))
            if f is None:
                keys.append(None)
                continue
            value = self.value(f["value"], size, f"{what} value") if "value" in f else None
            keys.append(self._key(k, f, what, value))
        ordered = self._increasing(keys, node, what)
        return None if ordered is None else spline.TcbTrack(ordered)

    def rotation(self, node: Node, what: str) -> spline.RotationTrack | None:
        keys: list[spline.TcbKey | None] = []
        axes: list[np.ndarray | None] = []
        for k in self._key_nodes(node, what):
            f = self.ch.fields(k, f"{what} key", ROTATION_FIELDS, required=("axis", "angle"))
            if f is None:
                keys.append(None)
                continue
            axis = self.vector(f["axis"], f"{what} axis") if "axis" in f else None
            if axis is not None and not np.linalg.norm(axis) > 0:
                self.ch.error(f["axis"], f"{what} axis: must not be [0, 0, 0]")
                axis = None
            angle = self.number(f["angle"], f"{what} angle") if "angle" in f else None
            keys.append(self._key(k, f, what, None if angle is None else math.radians(angle)))
            axes.append(axis)
        ordered, known = self._increasing(keys, node, what), [a for a in axes if a is not None]
        return None if ordered is None or len(known) < len(axes) else spline.RotationTrack(ordered, known)

    def _key(self, key: Node, f: dict[str, Node], what: str, value: np.ndarray | float | None) -> spline.TcbKey | None:
        time, tcb = self._time(key, f, what), self.ch.tcb(f, what)
        if time is None or tcb is None or value is None:
            return None
        return spline.TcbKey(time, value, tcb)

    def _key_nodes(self, node: Node, what: str) -> list[Node]:
        if not isinstance(node, SequenceNode) or not node.value:
            self.ch.error(node, f"{what}: expected a list of keys ({{frame: N, ...}})")
            return []
        return node.value

    def _time(self, key: Node, f: dict[str, Node], what: str) -> float | None:
        if ("frame" in f) == ("time" in f):
            self.ch.error(key, f"{what} key: give exactly one of frame (a frame number) or time (seconds)")
            return None
        if "frame" in f:
            return self.number(f["frame"], f"{what} frame", 0.0)
        seconds = self.number(f["time"], f"{what} time", 0.0)
        if self.fps is None and not self.fps_given:
            self.ch.error(f["time"], f"{what} key: time in seconds needs fps: at the top of the file")
        return None if seconds is None or self.fps is None else seconds * self.fps

    def _increasing(self, read: list[spline.TcbKey | None], node: Node, what: str) -> list[spline.TcbKey] | None:
        """The keys when every one was read and their frames increase, else None (errors recorded)."""
        keys = [k for k in read if k is not None]
        if not keys or len(keys) < len(read):
            return None
        late = [(a, b, n) for a, b, n in zip(keys, keys[1:], node.value[1:], strict=False) if b.time <= a.time]
        for a, b, n in late:
            self.ch.error(n, f"{what}: key at frame {b.time:g} does not come after frame {a.time:g}")
        return None if late else keys


@dataclass
class _Object:
    name: str
    position: spline.TcbTrack | None
    rotation: spline.RotationTrack | None
    scale: spline.TcbTrack | None
    pivot: np.ndarray

    def transform(self, t: float) -> Transform:
        """Rotation and scale about the pivot, then the position offset (row form)."""
        r = quaternion.to_matrix(self.rotation(t)) if self.rotation else np.eye(3)
        s = np.asarray(self.scale(t)) if self.scale else np.ones(3)
        a = r * s.reshape(1, 3)  # column form: p' = a @ (p - pivot) + pivot + position
        offset = self.position(t) if self.position else np.zeros(3)
        return Transform(self.name, a.T.copy(), self.pivot - a @ self.pivot + offset)


def parse_keyfile(text: str, file: str | Path | None = None, fps: float | None = None) -> Vue:
    """The VUE (VERSION 201) for the key file's text; ``file`` names it in errors.

    ``fps`` (the command line's ``--fps``) converts ``time:`` keys to frames and wins
    over the file's own ``fps:``. A bad file raises :class:`InputErrors` with every mistake.
    """
    doc = _Reader(file)
    ch = doc.ch
    try:
        root = yamlnodes.compose(text, file, "not valid YAML")
    except InputError as e:
        raise InputErrors([e]) from None
    if root is None:
        raise InputErrors([InputError("the key file is empty: it needs at least a camera", file)])
    top = ch.fields(root, "key file", TOP_FIELDS, required=("camera",)) or {}
    doc.fps_given = "fps" in top
    if "fps" in top:
        doc.fps = ch.number(top["fps"], "fps", above=0, hi=MAX_NUMBER)
    if fps is not None:
        doc.fps = fps
    cam = (
        ch.fields(top["camera"], "camera", CAMERA_FIELDS, required=("position", "target")) if "camera" in top else None
    )
    cam = cam or {}
    if "lens" in cam and "fov" in cam:
        ch.error(cam["fov"], "camera: give lens (mm) or fov (degrees), not both")
    camera = {k: doc.track(cam[k], 3 if k in ("position", "target") else 1, f"camera {k}") for k in cam}
    named = {k: (ch.mapping(top[k], k) or []) if k in top else [] for k in ("objects", "lights")}
    objects = [_object(doc, name, node) for name, _, node in named["objects"]]
    lights = [_light(doc, name, node) for name, _, node in named["lights"]]
    span = ch.numbers(top["frames"], "frames", "first, last", lo=0, hi=MAX_NUMBER) if "frames" in top else None
    if span is not None and (span[1] < span[0] or not all(v == round(v) for v in span)):
        ch.error(top["frames"], f"frames: expected [first, last] with 0 <= first <= last, got {list(span)}")
    if ch.errors:
        raise InputErrors(ch.errors)
    return _evaluate(ch, top, root, camera, [o for o in objects if o], [li for li in lights if li], span)


def _evaluate(
    ch: Checker,
    top: dict[str, Node],
    root: Node,
    camera: dict[str, spline.TcbTrack | None],
    objects: list[_Object],
    lights: list[_LightPath],
    span: tuple[float, ...] | None,
) -> Vue:
    """Every frame of a key file whose values all checked out."""
    c_pos, c_tgt, c_roll, c_lens, c_fov = (camera.get(k) for k in CAMERA_FIELDS)
    assert c_pos is not None and c_tgt is not None  # required keys, checked
    tracks = [*camera.values()] + [t for o in objects for t in (o.position, o.rotation, o.scale)]
    tracks += [t for light in lights for t in light.tracks()]
    last = max(float(t.times[-1]) for t in tracks if t is not None)
    first, final = (int(span[0]), int(span[1])) if span else (0, int(math.ceil(last)))
    if final - first >= MAX_FRAMES:
        where = top.get("frames", root)
        ch.error(where, f"frames {first} to {final}: more than {MAX_FRAMES} frames")
        raise InputErrors(ch.errors)
    vue = Vue(version=201)
    for n in range(first, final + 1):
        frame = VueFrame(n, [o.transform(n) for o in objects])
        frame.lights = [light.light(n) for light in lights]
        lens = float(c_lens(n)) if c_lens else fov_to_lens(float(c_fov(n))) if c_fov else 50.0
        position, target = c_pos(n), c_tgt(n)
        frame.viewport = Viewport("camera", position, target, float(c_roll(n)) if c_roll else 0.0, lens)
        problem = camera_problem(position, target, lens)
        if problem is not None:
            ch.error(top["camera"], f"camera at frame {n}: {problem}")
            raise InputErrors(ch.errors)
        vue.frames.append(frame)
    return vue


def _object(doc: _Reader, name: str, node: Node) -> _Object | None:
    what = f'object "{name}"'
    f = doc.ch.fields(node, what, OBJECT_FIELDS)
    if f is None:
        return None
    position = doc.track(f["position"], 3, f"{what} position") if "position" in f else None
    rotation = doc.rotation(f["rotation"], f"{what} rotation") if "rotation" in f else None
    scale = doc.track(f["scale"], 3, f"{what} scale") if "scale" in f else None
    pivot = doc.vector(f["pivot"], f"{what} pivot") if "pivot" in f else np.zeros(3)
    if any(
        f.get(k) is not None and v is None
        for k, v in zip(OBJECT_FIELDS, (position, rotation, scale, pivot), strict=True)
    ):
        return None
    assert pivot is not None
    return _Object(name, position, rotation, scale, pivot)


@dataclass
class _LightPath:
    name: str
    position: spline.TcbTrack
    colour: spline.TcbTrack | None
    target: spline.TcbTrack | None
    hotspot: spline.TcbTrack | None
    falloff: spline.TcbTrack | None

    def tracks(self) -> list[spline.TcbTrack]:
        return [t for t in (self.position, self.colour, self.target, self.hotspot, self.falloff) if t is not None]

    def light(self, t: float) -> Light:
        light = Light(self.name, self.position(t), np.asarray(self.colour(t), float) if self.colour else np.ones(3))
        if self.target is not None:
            light.target = self.target(t)
            light.hotspot = float(self.hotspot(t)) if self.hotspot else DEFAULT_HOTSPOT
            light.falloff = float(self.falloff(t)) if self.falloff else DEFAULT_FALLOFF
        return light


def _light(doc: _Reader, name: str, node: Node) -> _LightPath | None:
    what = f'light "{name}"'
    f = doc.ch.fields(node, what, LIGHT_FIELDS, required=("position",))
    if f is None:
        return None
    if "colour" in f and "color" in f:
        doc.ch.error(f["color"], f"{what}: colour given twice (colour and color)")
    given = {"colour" if k == "color" else k: v for k, v in f.items()}
    tracks = {k: doc.track(v, 1 if k in ("hotspot", "falloff") else 3, f"{what} {k}") for k, v in given.items()}
    position = tracks.get("position")
    if position is None or any(t is None for t in tracks.values()):
        return None
    return _LightPath(
        name, position, tracks.get("colour"), tracks.get("target"), tracks.get("hotspot"), tracks.get("falloff")
    )


def load_keyfile(path: str | Path, fps: float | None = None) -> Vue:
    """Read and evaluate a key file (``fps`` as in :func:`parse_keyfile`)."""
    path = Path(path)
    return parse_keyfile(yamlnodes.decode(read_bytes(path), path), path, fps)


def load_animation(path: str | Path, fps: float | None = None) -> Vue:
    """An animation for a scene: a ``.vue`` file as written, any other file as a key file."""
    from demokit.formats import load_vue

    path = Path(path)
    return load_vue(path) if path.suffix.lower() == ".vue" else load_keyfile(path, fps)
