"""Scene, animation, mesh and texture files: pure parsers behind one ``load()``.

The parsers (``parse_asc``, ``parse_vue``, ``parse_bmp``, ``parse_3d``) take text or
bytes and never see a file name; ``load`` reads the file, picks the parser by suffix
and attributes any InputError to the path, so errors print as ``file:line:col: message``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from demokit.errors import InputError
from demokit.formats._io import read_bytes, read_text
from demokit.formats.asc import parse_asc
from demokit.formats.bmp import parse_bmp
from demokit.formats.image import load_texture
from demokit.formats.mesh3d import parse_3d
from demokit.formats.model import Camera, Light, Mesh, Morph, Scene, Transform, Viewport, Vue, VueFrame
from demokit.formats.vue import parse_vue

#: Suffixes read through pygame and quantised (BMP has its own exact reader).
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".tga", ".pcx", ".tif", ".tiff", ".webp", ".lbm", ".ppm", ".pgm")

__all__ = [
    "Camera",
    "IMAGE_SUFFIXES",
    "IMPORTED_SCENE_SUFFIXES",
    "Light",
    "Mesh",
    "Morph",
    "Scene",
    "Transform",
    "Viewport",
    "Vue",
    "VueFrame",
    "load",
    "load_scene",
    "load_texture",
    "load_vue",
    "parse_3d",
    "parse_asc",
    "parse_bmp",
    "parse_vue",
]


def _parse(path: Path, parse: Callable, read: Callable[[Path], object] = read_text):
    """``parse`` of the file's text (or bytes, with ``read=read_bytes``), errors naming the file."""
    try:
        return parse(read(path))
    except InputError as e:
        raise e.at(path) from None


#: Scene files besides 3D Studio's: glTF 2.0 and Wavefront OBJ (with MTL materials).
IMPORTED_SCENE_SUFFIXES = (".gltf", ".glb", ".obj")


def load_scene(path: str | Path) -> Scene:
    """A scene from an ASC export, a one-mesh scene from a ``.3D`` mesh, or an imported
    glTF / OBJ scene (an :class:`ImportedScene`, with its textures and animation)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".gltf", ".glb"):
        from demokit.formats.gltf import load_gltf

        return load_gltf(path)
    if suffix == ".obj":
        from demokit.formats.obj import load_obj

        return load_obj(path)
    if suffix == ".asc":
        scene = _parse(path, parse_asc)
    elif suffix == ".3d":
        scene = Scene(meshes=[_parse(path, lambda text: parse_3d(text, path.stem))])
    else:
        raise InputError(
            f"not a scene file: expected .asc, .3d, .gltf, .glb or .obj, got {path.suffix or 'no suffix'!r}", file=path
        )
    scene.source = path
    return scene


def load_vue(path: str | Path) -> Vue:
    """A VUE animation."""
    path = Path(path)
    vue = _parse(path, parse_vue)
    vue.source = path
    return vue


def load(path: str | Path) -> Scene | Vue | Mesh | tuple[np.ndarray, np.ndarray]:
    """Read any supported file by its suffix.

    ``.asc`` → Scene, ``.gltf``/``.glb``/``.obj`` → ImportedScene, ``.vue`` → Vue, ``.3d`` → Mesh (named after the file stem),
    ``.bmp`` → (pixels, palette) exactly as stored (8-bit only), other images →
    a 256×256 texture as :func:`load_texture` makes it.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".asc" or suffix in IMPORTED_SCENE_SUFFIXES:
        return load_scene(path)
    if suffix == ".vue":
        return load_vue(path)
    if suffix == ".3d":
        return _parse(path, lambda text: parse_3d(text, path.stem))
    if suffix == ".bmp":
        return _parse(path, parse_bmp, read_bytes)
    if suffix in IMAGE_SUFFIXES:
        return load_texture(path)
    raise InputError(
        f"unknown file type {path.suffix or '(no suffix)'!r}: expected .asc, .gltf, .glb, .obj, .vue, .3d, .bmp or an "
        f"image ({', '.join(IMAGE_SUFFIXES)})",
        file=path,
    )
