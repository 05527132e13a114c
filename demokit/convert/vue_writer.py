"""Write a :class:`~demokit.formats.model.Vue` in 3D Studio's own layout.

As 3D Studio R4 writes it (compare LUDWIG.VUE, PCMAG.VUE): ``VERSION 201`` and a blank
line, then per frame ``frame N``, one line per object or light, the viewport line last,
frames separated by a blank line; CRLF line ends; numbers with at most 4 decimals and
trailing zeros stripped (``1``, ``-5.9977``, never ``-0``). Within a frame the writer
puts transforms, then morphs, then lights (the model keeps no order across kinds; every
reader matches by name).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from demokit.convert.numbers import fixed
from demokit.errors import InputError
from demokit.formats.model import Light, Morph, Transform, Viewport, Vue, VueFrame

ORTHOGRAPHIC = ("top", "bottom", "left", "right", "front", "back")


def number(x: float) -> str:
    """``x`` rounded to 4 decimals, trailing zeros and a negative zero removed."""
    return fixed(x, 4, "a VUE")


def numbers(values: Iterable[float]) -> str:
    return " ".join(number(v) for v in values)


def quoted(name: str) -> str:
    if '"' in name or "\n" in name or "\r" in name:
        raise InputError(f"object name {name!r} cannot be written to a VUE file: it contains a quote or a line break")
    return f'"{name}"'


def transform_line(t: Transform) -> str:
    return f"transform {quoted(t.name)} {numbers(t.numbers)}"


def morph_line(m: Morph) -> str:
    targets = " ".join(f"{quoted(n)} {number(w)}" for n, w in m.targets)
    matrix = numbers(np.concatenate([np.asarray(m.rotation).reshape(9), m.translation]))
    return f"morph {quoted(m.name)} {len(m.targets)} {targets} {matrix}"


def light_line(light: Light) -> str:
    if light.is_spot:
        cone = [light.hotspot or 0.0, light.falloff or 0.0]
        values = np.concatenate([light.position, light.target, light.colour, cone])
        return f"spotlight {quoted(light.name)} {numbers(values)}"
    return f"light {quoted(light.name)} {numbers(np.concatenate([light.position, light.colour]))}"


def viewport_line(v: Viewport) -> str:
    if v.kind == "camera":
        target, roll, lens = _fields(v, "target", "roll", "lens")
        return f"camera {numbers([*v.position, *target, roll, lens])}"
    if v.kind in ORTHOGRAPHIC:
        (width,) = _fields(v, "width")
        return f"{v.kind} {numbers([*v.position, width])}"
    if v.kind == "user":
        horiz, vert, roll, width = _fields(v, "horiz", "vert", "roll", "width")
        return f"user {numbers([*v.position, horiz, vert, roll, width])}"
    raise InputError(f"viewport kind {v.kind!r}: expected camera, user or one of {', '.join(ORTHOGRAPHIC)}")


def frame_lines(f: VueFrame) -> list[str]:
    if f.viewport is None:
        raise InputError(f"frame {f.number} has no viewport: every VUE frame ends with a camera or view line")
    return (
        [f"frame {int(f.number)}"]
        + [transform_line(t) for t in f.transforms]
        + [morph_line(m) for m in f.morphs]
        + [light_line(light) for light in f.lights]
        + [viewport_line(f.viewport)]
    )


def write_vue(vue: Vue) -> str:
    """The text of the VUE file (CRLF line ends)."""
    blocks = ([f"VERSION {int(vue.version)}"] if vue.version is not None else []) + [
        "\r\n".join(frame_lines(f)) for f in vue.frames
    ]
    return "\r\n\r\n".join(blocks) + "\r\n"


def _fields(v: Viewport, *names: str) -> list:
    """The values a viewport line of this kind needs; a missing one is named."""
    missing = [n for n in names if getattr(v, n) is None]
    if missing:
        raise InputError(f"a {v.kind} viewport needs {', '.join(missing)} to be written to a VUE file")
    return [getattr(v, n) for n in names]
