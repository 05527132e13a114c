"""The importer interface of ``demokit convert``, and the registry that plugins extend.

An importer turns input files into an :class:`Imported` (a VUE animation and/or a
scene of meshes); writers turn that into the output format chosen by the output's
suffix. Built-in importers register through the same ``register_importers`` hook as
third-party plugins::

    @demokit.hookimpl
    def register_importers(register):
        register(FourDBuilderImporter)

    class FourDBuilderImporter(Importer):
        name = "4db"
        description = "4D-Builder text scenes"
        suffixes = (".4db",)
        def read(self, paths, options):
            ...                                  # parse, raise InputError on bad input
            return Imported(vue=vue, scene=scene)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from demokit import plugins
from demokit.convert.asc_sequence import order_sequence, sequence_to_vue
from demokit.convert.keyfile import load_keyfile
from demokit.convert.keyframer import to_vue
from demokit.convert.threeds import load_3ds
from demokit.errors import InputError, UsageError
from demokit.formats._io import read_text
from demokit.formats.asc import parse_asc
from demokit.formats.model import Scene, Vue
from demokit.hookspecs import hookimpl


@dataclass
class Options:
    """Settings from the command line that importers may use. ``fps``: frames per
    second of the output (None: the input's own rate, 3D Studio's 30 for .3DS)."""

    fps: float | None = None


@dataclass
class Imported:
    """What an importer read: an animation, a scene of meshes (either may be None),
    and notes for the user (fit residuals, skipped features)."""

    vue: Vue | None = None
    scene: Scene | None = None
    notes: list[str] = field(default_factory=list)


class Importer:
    """Base class of importers. Set ``name``, ``description``, ``suffixes`` (lower case,
    with the dot); set ``many = True`` to accept several inputs at once (a sequence);
    implement :meth:`read`, raising :class:`InputError` for bad input."""

    name: str = ""
    description: str = ""
    suffixes: tuple[str, ...] = ()
    many: bool = False

    def read(self, paths: list[Path], options: Options) -> Imported:
        raise NotImplementedError


class AscImporter(Importer):
    name = "asc"
    description = "3D Studio ASC export; one file → a one-frame VUE, several (walk0000.asc …) → an animation"
    suffixes = (".asc",)
    many = True

    def read(self, paths: list[Path], options: Options) -> Imported:
        ordered = order_sequence(paths) if len(paths) > 1 else paths
        scenes = []
        for p in ordered:
            try:
                scenes.append((p, parse_asc(read_text(p))))
            except InputError as e:
                raise e.at(p) from None
        vue, notes = sequence_to_vue(scenes)
        return Imported(vue=vue, scene=scenes[0][1], notes=notes if len(scenes) > 1 else [])


class ThreeDSImporter(Importer):
    name = "3ds"
    description = "3D Studio binary scene; the keyframer evaluated at every frame of its segment"
    suffixes = (".3ds",)

    def read(self, paths: list[Path], options: Options) -> Imported:
        scene = load_3ds(paths[0])
        return Imported(vue=to_vue(scene, paths[0], fps=options.fps), scene=scene.scene)


class KeyFileImporter(Importer):
    name = "keys"
    description = "demokit key file: hand-made camera, object and light paths with TCB keys (YAML)"
    suffixes = (".keys",)

    def read(self, paths: list[Path], options: Options) -> Imported:
        return Imported(vue=load_keyfile(paths[0], options.fps))


class SceneFileImporter(Importer):
    name = "scene"
    description = "glTF 2.0 (.gltf, .glb) and Wavefront OBJ scenes; a glTF animation sampled at every frame"
    suffixes = (".gltf", ".glb", ".obj")

    def read(self, paths: list[Path], options: Options) -> Imported:
        from demokit.formats import load_scene

        scene = load_scene(paths[0])
        if not scene.meshes:
            raise InputError("holds no triangles to convert", paths[0])
        return Imported(
            vue=clip_to_vue(scene, options.fps or 30.0), scene=scene, notes=list(getattr(scene, "notes", []))
        )


def clip_to_vue(scene, fps: float) -> Vue:
    """An imported scene's clip sampled at ``fps`` as a VERSION 201 VUE: the meshes are
    stored at their t = 0 pose, so each transform is the pose relative to it."""
    from demokit.engine.playback import CLIP_FPS, Playback
    from demokit.engine.scene_drawer import auto_camera
    from demokit.formats.gltf_model import roll_for
    from demokit.formats.model import Transform, Viewport, VueFrame, fov_to_lens

    playback = Playback(scene)
    fallback = auto_camera(scene)
    last = playback.frame_range[1] / CLIP_FPS * fps
    vue = Vue(version=201)
    for number in range(int(math.ceil(last - 1e-9)) + 1):
        state = playback.state(number / fps * CLIP_FPS)
        frame = VueFrame(number)
        for obj in state.objects:
            frame.transforms.append(
                Transform(scene.meshes[obj.mesh].name, obj.pose.matrix.T.copy(), obj.pose.translation)
            )
        cam = state.camera or fallback
        forward = cam.target - cam.position
        roll = roll_for(forward / np.linalg.norm(forward), cam.basis()[1]) if state.camera else cam.roll
        frame.viewport = Viewport("camera", cam.position, cam.target, roll, fov_to_lens(cam.fov))
        vue.frames.append(frame)
    return vue


BUILTIN_IMPORTERS = (AscImporter, ThreeDSImporter, KeyFileImporter, SceneFileImporter)


class _Builtins:
    """The built-in importers as a plugin, so they load like third-party ones."""

    @hookimpl
    def register_importers(self, register: Callable[[type], None]) -> None:
        for cls in BUILTIN_IMPORTERS:
            register(cls)


_BUILTIN_PLUGIN = "demokit.convert.builtin"


def registry() -> dict[str, type[Importer]]:
    """Every registered importer class by name (built-ins first, then plugins)."""
    pm = plugins.manager()
    if not pm.has_plugin(_BUILTIN_PLUGIN):
        pm.register(_Builtins(), name=_BUILTIN_PLUGIN)
    found: dict[str, type[Importer]] = {}

    def register(cls: type[Importer]) -> None:
        for attr in ("name", "suffixes", "read"):
            if not getattr(cls, attr, None):
                raise TypeError(f"importer {cls!r} has no {attr}; subclass demokit.convert.importers.Importer")
        if cls.name in found and found[cls.name] is not cls:
            raise TypeError(f"two importers are named {cls.name!r}: {found[cls.name]!r} and {cls!r}")
        found[cls.name] = cls

    pm.hook.register_importers(register=register)
    builtin = {c.name: found.pop(c.name) for c in BUILTIN_IMPORTERS if c.name in found}
    return {**builtin, **found}


def importer_for(paths: list[Path]) -> Importer:
    """The importer for these inputs, chosen by their (shared) suffix."""
    suffixes = {p.suffix.lower() for p in paths}
    if len(suffixes) != 1:
        raise UsageError(f"inputs of one conversion must be one kind of file, got {', '.join(sorted(suffixes))}")
    suffix = suffixes.pop()
    for cls in registry().values():
        if suffix in cls.suffixes:
            importer = cls()
            if len(paths) > 1 and not importer.many:
                raise UsageError(f"{cls.name} importer converts one {suffix} file at a time, got {len(paths)}")
            return importer
    known = ", ".join(s for c in registry().values() for s in c.suffixes)
    raise UsageError(f"no importer for {suffix or 'files without a suffix'} files; known: {known}")
