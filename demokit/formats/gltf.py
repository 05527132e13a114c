"""Read glTF 2.0 (``.gltf`` with embedded or external buffers, ``.glb``) into an
:class:`~demokit.formats.gltf_model.ImportedScene`.

Errors name the JSON path (``accessors[2] (meshes[0].primitives[0].attributes.POSITION)``);
:func:`load_gltf` adds the file name, so every bad file gives one line.
"""

from __future__ import annotations

from pathlib import Path

from demokit.errors import InputError
from demokit.formats._io import read_bytes
from demokit.formats.gltf_data import GLB_MAGIC, Document, Resolver, parse_json, split_glb
from demokit.formats.gltf_model import ImportedScene
from demokit.formats.gltf_scene import build_scene

SUFFIXES = (".gltf", ".glb")


def parse_gltf(data: bytes, resolve: Resolver, animation: int | None = 0) -> ImportedScene:
    """A scene from the bytes of a .gltf or .glb; ``resolve`` reads files it refers to."""
    if data[:4] == GLB_MAGIC:
        text, binary = split_glb(data)
    else:
        text, binary = data.decode("utf-8-sig", errors="replace"), None
    gltf = parse_json(text)
    try:
        return build_scene(Document(gltf, binary, resolve), animation)
    except (TypeError, AttributeError, ValueError) as e:
        # pygltflib does not check JSON types: a string where a number belongs ends here.
        raise InputError(f"malformed glTF (a value of the wrong type): {e}") from None


def load_gltf(path: str | Path, animation: int | None = 0) -> ImportedScene:
    """The scene in a glTF file, with files it names read from beside it."""
    path = Path(path)

    data = read_bytes(path)
    try:
        scene = parse_gltf(data, lambda uri: read_bytes(path.parent / uri), animation)
    except InputError as e:
        if e.file is None:
            raise e.at(path) from None
        raise InputError(f"{e.message} of {path.name}", e.file) from None
    scene.source = path
    return scene
