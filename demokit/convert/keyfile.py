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
Parsed with ``yaml.compose`` (safe loader): every error names the line and column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from demokit import quaternion, spline, yamlnodes
from demokit.errors import InputError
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
from demokit.validate import shown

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


class _Doc:
    """Reads typed values out of composed YAML nodes, with line/column in every error."""

    def __init__(self, file: str | Path | None):
        self.file = file
        self.fps: float | None = None

    def fail(self, node: Node, message: str) -> InputError:
        return InputError(message, self.file, node.start_mark.line + 1, node.start_mark.column + 1)

    def mapping(self, node: Node, fields: tuple[str, ...] | None, what: str) -> dict[str, Node]:
        if not isinstance(node, MappingNode):
            raise self.fail(node, f"{what}: expected a mapping (name: value lines)")
        out: dict[str, Node] = {}
        for k, v in node.value:
            if not isinstance(k, ScalarNode):
                raise self.fail(k, f"{what}: keys must be plain names")
            if fields is not None and k.value not in fields:
                raise self.fail(k, f"{what}: unknown field {k.value!r}, expected one of: {', '.join(fields)}")
            if k.value in out:
                raise self.fail(k, f"{what}: {k.value!r} given twice")
            out[k.value] = v
        return out

    def number(self, node: Node, what: str, lo: float = -math.inf, hi: float = math.inf) -> float:
        try:
            value = yamlnodes.scalar(node) if isinstance(node, ScalarNode) else None
        except ValueError as e:
            raise self.fail(node, f"{what}: expected a number, got {e}") from None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not abs(value) <= MAX_NUMBER:
            raise self.fail(node, f"{what}: expected a finite number within ±{MAX_NUMBER:g}, got {shown(node)}")
        if not lo <= value <= hi:
            raise self.fail(node, f"{what}: {value:g} is outside {lo:g}..{hi:g}")
        return float(value)

    def vector(self, node: Node, n: int, what: str) -> np.ndarray:
        if not isinstance(node, SequenceNode) or len(node.value) != n:
            raise self.fail(node, f"{what}: expected a list of {n} numbers, got {shown(node)}")
        return np.array([self.number(v, what) for v in node.value])

    def track(self, node: Node, size: int, what: str) -> spline.TcbTrack:
        """A constant (number or vector) or a list of keys with ``value``."""
        if not isinstance(node, SequenceNode) or (node.value and not isinstance(node.value[0], MappingNode)):
            value = self.vector(node, size, what) if size > 1 else self.number(node, what)
            return spline.TcbTrack([spline.TcbKey(0.0, value)])
        keys = []
        for k in self._key_nodes(node, what):
            f = self.mapping(k, KEY_FIELDS, f"{what} key")
            if "value" not in f:
                raise self.fail(k, f"{what} key: needs a value")
            value = (
                self.vector(f["value"], size, f"{what} value") if size > 1 else self.number(f["value"], f"{what} value")
            )
            keys.append(spline.TcbKey(self._time(k, f, what), value, self._tcb(f, what)))
        return spline.TcbTrack(self._increasing(keys, node, what))

    def rotation(self, node: Node, what: str) -> spline.RotationTrack:
        keys, axes = [], []
        for k in self._key_nodes(node, what):
            f = self.mapping(k, ROTATION_FIELDS, f"{what} key")
            for needed in ("axis", "angle"):
                if needed not in f:
                    raise self.fail(k, f"{what} key: needs {needed}")
            axis = self.vector(f["axis"], 3, f"{what} axis")
            if not np.linalg.norm(axis) > 0:
                raise self.fail(f["axis"], f"{what} axis: must not be [0, 0, 0]")
            angle = math.radians(self.number(f["angle"], f"{what} angle"))
            keys.append(spline.TcbKey(self._time(k, f, what), angle, self._tcb(f, what)))
            axes.append(axis)
        self._increasing(keys, node, what)
        return spline.RotationTrack(keys, axes)

    def _key_nodes(self, node: Node, what: str) -> list[Node]:
        if not isinstance(node, SequenceNode) or not node.value:
            raise self.fail(node, f"{what}: expected a list of keys ({{frame: N, ...}})")
        return node.value

    def _time(self, key: Node, f: dict[str, Node], what: str) -> float:
        if ("frame" in f) == ("time" in f):
            raise self.fail(key, f"{what} key: give exactly one of frame (a frame number) or time (seconds)")
        if "frame" in f:
            return self.number(f["frame"], f"{what} frame", 0.0)
        if self.fps is None:
            raise self.fail(f["time"], f"{what} key: time in seconds needs fps: at the top of the file")
        return self.number(f["time"], f"{what} time", 0.0) * self.fps

    def _tcb(self, f: dict[str, Node], what: str) -> spline.Tcb:
        def field(name: str) -> float:
            lo = 0.0 if name.startswith("ease") else -1.0
            return self.number(f[name], f"{what} {name}", lo, 1.0) if name in f else 0.0

        return spline.Tcb(*(field(n) for n in spline.Tcb.FIELDS))

    def _increasing(self, keys: list[spline.TcbKey], node: Node, what: str) -> list[spline.TcbKey]:
        for a, b, n in zip(keys, keys[1:], node.value[1:]):
            if b.time <= a.time:
                raise self.fail(n, f"{what}: key at frame {b.time:g} does not come after frame {a.time:g}")
        return keys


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
    over the file's own ``fps:``.
    """
    doc = _Doc(file)
    root = yamlnodes.compose(text, file, "not valid YAML")
    if root is None:
        raise InputError("the key file is empty: it needs at least a camera", file)
    top = doc.mapping(root, TOP_FIELDS, "key file")
    if "fps" in top:
        doc.fps = doc.number(top["fps"], "fps", 1e-6)
    if fps is not None:
        doc.fps = fps
    if "camera" not in top:
        raise doc.fail(root, "key file: needs a camera (position and target keys)")
    cam = doc.mapping(top["camera"], CAMERA_FIELDS, "camera")
    for needed in ("position", "target"):
        if needed not in cam:
            raise doc.fail(top["camera"], f"camera: needs {needed}")
    if "lens" in cam and "fov" in cam:
        raise doc.fail(cam["fov"], "camera: give lens (mm) or fov (degrees), not both")
    c_pos, c_tgt = doc.track(cam["position"], 3, "camera position"), doc.track(cam["target"], 3, "camera target")
    c_roll = doc.track(cam["roll"], 1, "camera roll") if "roll" in cam else None
    c_lens = doc.track(cam["lens"], 1, "camera lens") if "lens" in cam else None
    c_fov = doc.track(cam["fov"], 1, "camera fov") if "fov" in cam else None
    named = {k: doc.mapping(top[k], None, k).items() if k in top else () for k in ("objects", "lights")}
    objects = [_object(doc, name, node) for name, node in named["objects"]]
    lights = [_light(doc, name, node) for name, node in named["lights"]]
    tracks = [c_pos, c_tgt, c_roll, c_lens, c_fov] + [t for o in objects for t in (o.position, o.rotation, o.scale)]
    tracks += [t for light in lights for t in light.tracks()]
    last = max(float(t.times[-1]) for t in tracks if t is not None)
    first, final = 0, int(math.ceil(last))
    if "frames" in top:
        span = doc.vector(top["frames"], 2, "frames")
        if span[1] < span[0] or span[0] < 0 or not np.array_equal(span, np.round(span)):
            raise doc.fail(
                top["frames"], f"frames: expected [first, last] with 0 <= first <= last, got {span.tolist()}"
            )
        first, final = int(span[0]), int(span[1])
    if final - first >= MAX_FRAMES:
        where = top["frames"] if "frames" in top else root
        raise doc.fail(where, f"frames {first} to {final}: more than {MAX_FRAMES} frames")
    vue = Vue(version=201)
    for n in range(first, final + 1):
        frame = VueFrame(n, [o.transform(n) for o in objects])
        frame.lights = [light.light(n) for light in lights]
        lens = float(c_lens(n)) if c_lens else fov_to_lens(float(c_fov(n))) if c_fov else 50.0
        position, target = c_pos(n), c_tgt(n)
        frame.viewport = Viewport("camera", position, target, float(c_roll(n)) if c_roll else 0.0, lens)
        problem = camera_problem(position, target, lens)
        if problem is not None:
            raise doc.fail(top["camera"], f"camera at frame {n}: {problem}")
        vue.frames.append(frame)
    return vue


def _object(doc: _Doc, name: str, node: Node) -> _Object:
    f = doc.mapping(node, OBJECT_FIELDS, f'object "{name}"')
    return _Object(
        name,
        doc.track(f["position"], 3, f'object "{name}" position') if "position" in f else None,
        doc.rotation(f["rotation"], f'object "{name}" rotation') if "rotation" in f else None,
        doc.track(f["scale"], 3, f'object "{name}" scale') if "scale" in f else None,
        doc.vector(f["pivot"], 3, f'object "{name}" pivot') if "pivot" in f else np.zeros(3),
    )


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


def _light(doc: _Doc, name: str, node: Node) -> _LightPath:
    f = doc.mapping(node, LIGHT_FIELDS, f'light "{name}"')
    if "position" not in f:
        raise doc.fail(node, f'light "{name}": needs position')
    if "colour" in f and "color" in f:
        raise doc.fail(f["color"], f'light "{name}": colour given twice (colour and color)')
    colour = f.get("colour", f.get("color"))
    track = lambda key, size: doc.track(f[key], size, f'light "{name}" {key}') if key in f else None  # noqa: E731
    return _LightPath(
        name,
        doc.track(f["position"], 3, f'light "{name}" position'),
        doc.track(colour, 3, f'light "{name}" colour') if colour is not None else None,
        track("target", 3),
        track("hotspot", 1),
        track("falloff", 1),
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
