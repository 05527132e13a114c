"""Write a :class:`~demokit.formats.model.Scene` as a 3D Studio ASC export.

The layout follows 3D Studio's own ASC files (see FORMATS.md): ambient light, then each
light, camera and mesh as a ``Named object`` block; numbers as C ``%f`` with trailing
zeros stripped; ``Mapped`` meshes carry ``U:``/``V:`` on every vertex line; CRLF line
ends. No printer pagination (the ``Page N`` footers are an artefact readers skip).
"""

from __future__ import annotations

import numpy as np

from demokit.convert.numbers import fixed
from demokit.errors import InputError
from demokit.formats.model import Camera, Light, Mesh, Scene


def number(x: float) -> str:
    """C's ``%f`` with trailing zeros stripped, as 3D Studio writes ASC numbers."""
    return fixed(x, 6, "an ASC")


def _name(name: str) -> str:
    if '"' in name or "\n" in name or "\r" in name:
        raise InputError(f"object name {name!r} cannot be written to an ASC file: it contains a quote or a line break")
    return f'Named object: "{name}"'


def _xyz(label: str, v) -> str:
    return f"{label}  X:{number(v[0])} Y:{number(v[1])} Z:{number(v[2])}"


def light_lines(light: Light) -> list[str]:
    lines = [_name(light.name), "Direct light", _xyz("Position:", light.position)]
    if light.is_spot:
        lines += [
            _xyz("Spotlight to:", light.target),
            f"Hotspot size: {number(light.hotspot or 0.0)} degrees",
            f"Falloff size: {number(light.falloff or 0.0)} degrees",
        ]
    r, g, b = light.colour
    return lines + [f"Light color: Red={number(r)} Green={number(g)} Blue={number(b)}"]


def camera_lines(cam: Camera) -> list[str]:
    return [
        _name(cam.name),
        f"Camera ({number(cam.lens)}mm)",
        _xyz("Position:", cam.position),
        _xyz("Target:", cam.target),
        f"Bank angle: {number(cam.roll)} degrees",
    ]


def _groups(mask: int) -> str:
    return ", ".join(str(g + 1) for g in range(32) if mask >> g & 1)


def mesh_lines(mesh: Mesh) -> list[str]:
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    uv = mesh.uv
    lines = [_name(mesh.name), f"Tri-mesh, Vertices: {len(v)}     Faces: {len(f)}"]
    if uv is not None:
        lines.append("Mapped")
    lines.append("Vertex list:")
    for i, p in enumerate(v):
        line = f"Vertex {i}:  X:{number(p[0])}     Y:{number(p[1])}     Z:{number(p[2])}"
        if uv is not None:
            line += f"     U:{number(uv[i, 0])}     V:{number(uv[i, 1])}"
        lines.append(line)
    lines.append("Face list:")
    edges = mesh.edge_visible if mesh.edge_visible is not None else np.ones((len(f), 3), bool)
    for i, (a, b, c) in enumerate(f):
        ab, bc, ca = (int(bool(e)) for e in edges[i])
        lines.append(f"Face {i}:    A:{a} B:{b} C:{c} AB:{ab} BC:{bc} CA:{ca}")
        if mesh.face_material is not None and mesh.face_material[i] >= 0:
            lines.append(f'Material:"{mesh.materials[mesh.face_material[i]]}"')
        if mesh.smoothing is not None and mesh.smoothing[i]:
            lines.append(f"Smoothing:  {_groups(int(mesh.smoothing[i]))}")
    return lines


def write_asc(scene: Scene) -> str:
    """The text of the ASC file (CRLF line ends)."""
    r, g, b = scene.ambient
    blocks = [[f"Ambient light color: Red={number(r)} Green={number(g)} Blue={number(b)}"]]
    blocks += [light_lines(light) for light in scene.lights]
    blocks += [camera_lines(cam) for cam in scene.cameras]
    blocks += [mesh_lines(m) for m in scene.meshes]
    return "\r\n\r\n".join("\r\n".join(b) for b in blocks) + "\r\n"
