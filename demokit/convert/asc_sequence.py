"""A sequence of ASC exports (one per frame) → a ``VERSION 201`` VUE animation.

3D Studio's ASC export holds world-space vertices only, so motion has to be recovered:
per object, the transform taking its frame-0 vertices to frame n is fitted by least
squares — rigid (rotation + translation, Kabsch) when that fits, else affine (any 3×4) —
and its worst vertex residual is reported. A residual above tolerance means the object
changed shape (a morph), which a transform cannot express: that is refused, naming the
object and the frame.

Frame 0's transform is the identity, so VERSION 201 playback ``v_asc · M0⁻¹ · M(n)``
becomes ``v_asc · M(n)`` and reproduces frame n's vertices. One ASC file is the
one-frame case. Cameras and lights are taken from each frame as exported.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import numpy as np

from demokit.errors import InputError
from demokit.formats.model import Light, Mesh, Scene, Transform, Viewport, Vue, VueFrame

Named = TypeVar("Named", Mesh, Light)

#: A fit is accepted when no vertex is further than this × max(1, object size) from its
#: exported position (ASC numbers carry 6 decimals of 32-bit floats).
RELATIVE_TOLERANCE = 1e-4

_DIGITS = re.compile(r"(\d+)(?!.*\d)")


def frame_number(path: Path) -> int:
    """The number in a sequence file's name: its last run of digits (``walk0012.asc`` → 12)."""
    m = _DIGITS.search(path.stem)
    if m is None:
        raise InputError("a file of an ASC sequence needs a frame number in its name (e.g. walk0012.asc)", path)
    return int(m.group(1))


def order_sequence(paths: list[Path]) -> list[Path]:
    """The files sorted by frame number; two files with one number are an error."""
    seen: dict[int, Path] = {}
    for p in paths:
        n = frame_number(p)
        if n in seen:
            raise InputError(f"frame number {n} also belongs to {seen[n]}; one file per frame", p)
        seen[n] = p
    return [seen[n] for n in sorted(seen)]


@dataclass
class Fit:
    """A fitted VUE transform (row form: ``v1 ≈ v0 @ matrix[:3] + matrix[3]``)."""

    matrix: np.ndarray
    kind: str
    residual: float


def _residual(v0: np.ndarray, v1: np.ndarray, m: np.ndarray) -> float:
    return float(np.abs(v0 @ m[:3] + m[3] - v1).max()) if len(v0) else 0.0


def fit_rigid(v0: np.ndarray, v1: np.ndarray) -> np.ndarray:
    """Least-squares rotation + translation (Kabsch) in VUE row form (4, 3)."""
    c0, c1 = v0.mean(axis=0), v1.mean(axis=0)
    u, _, wt = np.linalg.svd((v0 - c0).T @ (v1 - c1))
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ wt)) or 1.0])
    r = u @ d @ wt
    return np.vstack([r, c1 - c0 @ r])


def fit_affine(v0: np.ndarray, v1: np.ndarray) -> np.ndarray | None:
    """Least-squares affine map in VUE row form, or None for fewer than 3 points off a line.

    A flat object only determines the map within its plane; its normal is then sent to
    the cross product of the mapped plane axes (scaled by their geometric mean), which
    keeps a rotation a rotation and a uniform scale uniform.
    """
    c0, c1 = v0.mean(axis=0), v1.mean(axis=0)
    d0, d1 = v0 - c0, v1 - c1
    _, sv, axes = np.linalg.svd(d0, full_matrices=True)
    size = sv[0] if len(sv) else 0.0
    rank = int(np.sum(sv > 1e-9 * max(size, 1e-300)))
    if rank < 2:
        return None
    a, *_ = np.linalg.lstsq(d0, d1, rcond=None)
    if rank == 2:
        u, v, n = axes
        image = np.cross(u @ a, v @ a)
        length = float(np.linalg.norm(image))
        want = image / math.sqrt(length) if length > 0 else np.zeros(3)
        a = a + np.outer(n, want - n @ a)
    return np.vstack([a, c1 - c0 @ a])


def fit_motion(v0: np.ndarray, v1: np.ndarray, tolerance: float) -> Fit | None:
    """The rigid fit if within ``tolerance``, else the affine one if within it, else None."""
    if len(v0) == 0:
        return Fit(np.vstack([np.eye(3), np.zeros(3)]), "rigid", 0.0)
    rigid = fit_rigid(v0, v1)
    res = _residual(v0, v1, rigid)
    if res <= tolerance:
        return Fit(rigid, "rigid", res)
    affine = fit_affine(v0, v1)
    if affine is not None:
        res_a = _residual(v0, v1, affine)
        if res_a <= tolerance:
            return Fit(affine, "affine", res_a)
    return None


def _by_occurrence(items: Iterable[Named]) -> dict[tuple[str, int], Named]:
    """Objects keyed by (name, n-th occurrence): instances share a name."""
    out: dict[tuple[str, int], Named] = {}
    for item in items:
        k = 0
        while (item.name, k) in out:
            k += 1
        out[(item.name, k)] = item
    return out


def _camera(scene: Scene, path: Path, name: str | None) -> Viewport:
    cams = scene.cameras if name is None else [c for c in scene.cameras if c.name == name]
    if not cams:
        missing = "has no camera" if name is None else f'has no camera "{name}" (the first frame has it)'
        raise InputError(f"{missing}: every VUE frame ends with a camera line", path)
    c = cams[0]
    return Viewport("camera", np.asarray(c.position, float), np.asarray(c.target, float), float(c.roll), float(c.lens))


def sequence_to_vue(frames: list[tuple[Path, Scene]]) -> tuple[Vue, list[str]]:
    """The VUE for ASC scenes in frame order, and one note per object on its fit."""
    if not frames:
        raise InputError("an ASC sequence needs at least one file")
    path0, scene0 = frames[0]
    meshes0 = _by_occurrence(scene0.meshes)
    lights0 = _by_occurrence(scene0.lights)
    camera_name = scene0.cameras[0].name if scene0.cameras else None
    worst = {key: 0.0 for key in meshes0}
    kinds: dict[tuple[str, int], set[str]] = {key: set() for key in meshes0}
    tolerance = {
        key: RELATIVE_TOLERANCE * max(1.0, float(np.ptp(m.vertices, axis=0).max())) if len(m.vertices) else 0.0
        for key, m in meshes0.items()
    }
    vue = Vue(version=201)
    for number, (path, scene) in enumerate(frames):
        meshes = _by_occurrence(scene.meshes)
        lights = _by_occurrence(scene.lights)
        _same_names(meshes0, meshes, path0, path, "object")
        _same_names(lights0, lights, path0, path, "light")
        frame = VueFrame(number)
        for key, m0 in meshes0.items():
            m1: Mesh = meshes[key]
            if m1.vertices.shape != m0.vertices.shape:
                raise InputError(
                    f'object "{key[0]}" has {len(m1.vertices)} vertices here but {len(m0.vertices)} in {path0}',
                    path,
                )
            fit = fit_motion(np.asarray(m0.vertices, float), np.asarray(m1.vertices, float), tolerance[key])
            if fit is None:
                raise InputError(
                    f'object "{key[0]}" changes shape at frame {number} (not a rigid or affine motion of '
                    f"{path0}'s vertices: a morph, which a VUE transform cannot express)",
                    path,
                )
            worst[key] = max(worst[key], fit.residual)
            kinds[key].add(fit.kind)
            frame.transforms.append(Transform(key[0], fit.matrix[:3].copy(), fit.matrix[3].copy()))
        for key in lights0:
            light: Light = lights[key]
            frame.lights.append(
                Light(
                    light.name,
                    np.asarray(light.position, float),
                    np.asarray(light.colour, float),
                    light.target,
                    light.hotspot,
                    light.falloff,
                )
            )
        frame.viewport = _camera(scene, path, camera_name)
        vue.frames.append(frame)
    notes = [
        f'object "{k[0]}": {"affine" if "affine" in kinds[k] else "rigid"} motion, worst vertex residual {w:.3g}'
        for k, w in worst.items()
    ]
    return vue, notes


def _same_names(first: dict, here: dict, path0: Path, path: Path, what: str) -> None:
    for key in first:
        if key not in here:
            raise InputError(f'{what} "{key[0]}" of {path0} is missing from this frame', path)
    for key in here:
        if key not in first:
            raise InputError(
                f'{what} "{key[0]}" is not in the first frame {path0}; every frame needs the same {what}s', path
            )
