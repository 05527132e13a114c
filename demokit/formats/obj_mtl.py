"""Wavefront MTL materials: ``newmtl`` names, ``Kd`` colours and ``map_Kd`` textures.

A material with ``map_Kd`` is its texture (``Kd`` is not multiplied in: exporters such
as Blender write Kd 0.8 beside a texture that is meant as is); one without is a plain
``Kd`` colour. Other statements (Ka, Ks, Ns, illum, bump maps …) are ignored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from demokit.errors import InputError

Texture = tuple[np.ndarray, np.ndarray]


@dataclass
class MtlMaterial:
    name: str
    colour: tuple[float, float, float] = (0.8, 0.8, 0.8)
    texture: str | None = None
    texture_line: int = 0


def parse_mtl(text: str) -> dict[str, MtlMaterial]:
    """Materials by name; a bad ``Kd`` names its line and column."""
    out: dict[str, MtlMaterial] = {}
    current: MtlMaterial | None = None
    for number, raw in enumerate(text.splitlines(), 1):
        words = raw.split("#", 1)[0].split()
        if not words:
            continue
        key = words[0]
        if key == "newmtl":
            current = MtlMaterial(" ".join(words[1:]) or f"material{len(out)}")
            out[current.name] = current
        elif current is None:
            continue
        elif key == "Kd":
            current.colour = _colour(words[1:], raw, number)
        elif key == "map_Kd":
            if len(words) < 2:
                raise InputError("map_Kd: expected an image file name", line=number, column=1)
            current.texture, current.texture_line = words[-1], number
    return out


def _colour(values: list[str], raw: str, number: int) -> tuple[float, float, float]:
    try:
        rgb = [float(v) for v in values[:3]]
    except ValueError:
        raise InputError(f"Kd {' '.join(values)!r}: expected three numbers 0..1", line=number, column=1) from None
    if len(rgb) == 1:
        rgb *= 3
    if len(rgb) != 3 or not all(np.isfinite(rgb)):
        raise InputError(f"Kd {' '.join(values)!r}: expected three numbers 0..1", line=number, column=1)
    return (rgb[0], rgb[1], rgb[2])


def material_textures(materials: dict[str, MtlMaterial], load: Callable[[MtlMaterial], Texture]) -> dict[str, Texture]:
    """Each material as a 256×256 texture: its map_Kd image, or a solid Kd colour."""
    out: dict[str, Texture] = {}
    for name, mat in materials.items():
        if mat.texture:
            out[name] = load(mat)
        else:
            palette = np.zeros((256, 3), np.uint8)
            palette[0] = np.clip(np.rint(np.array(mat.colour) * 255), 0, 255)
            out[name] = (np.zeros((256, 256), np.uint8), palette)
    return out
