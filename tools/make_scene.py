"""Build the default demo's 3D scene from demokit's own procedural meshes and textures.

    python tools/make_scene.py            # writes demos/hall.asc and demos/hall_*.png

A hall of eight marble columns around a golden torus knot on a checkered floor, under a
ring beam, with two lights and a camera: written as a 3D Studio ASC export through the
converter's ASC writer, so the demo plays it exactly like a file from 3D Studio. The
textures are 8-bit PNGs drawn by :mod:`demokit.procedural`. The camera path that flies
through it is the hand-written key file ``demos/hall.keys``.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from demokit.convert.asc_writer import write_asc
from demokit.formats.model import Camera, Light, Mesh, Scene
from demokit.pngio import write_indexed
from demokit.procedural import meshes, palettes, textures

DEMOS = Path(__file__).resolve().parents[1] / "demos"

#: A column: base, shaft, capital (radius, height), bottom to top.
COLUMN = [
    (0.0, 0.0),
    (6.0, 0.0),
    (6.0, 2.0),
    (4.5, 3.0),
    (3.6, 4.0),
    (3.2, 36.0),
    (4.5, 38.0),
    (6.0, 39.0),
    (6.0, 41.0),
    (0.0, 41.0),
]

#: Texture files: material → (generator, ramp).
TEXTURES = {
    "MARBLE": ("marble", "marble"),
    "FLOOR": ("checker", "copper"),
    "GOLD": ("wood", "gold"),
    "BEAM": ("clouds", "sky"),
}


def placed(
    mesh: Mesh, name: str, material: str, scale: float | np.ndarray = 1.0, offset=(0.0, 0.0, 0.0), uv_scale: float = 1.0
) -> Mesh:
    """A copy of ``mesh`` scaled, moved (world coordinates, as ASC stores them) and renamed."""
    v = np.asarray(mesh.vertices) * scale + np.asarray(offset, dtype=np.float64)
    return replace(mesh, name=name, vertices=v, materials=[material], uv=np.asarray(mesh.uv) * uv_scale)


def hall() -> Scene:
    """The scene: floor, columns, ring beam, knot, lights and a camera."""
    parts = [placed(meshes.box((220.0, 220.0, 4.0)), "Floor", "FLOOR", offset=(0, 0, -2.0), uv_scale=1.0)]
    column = meshes.lathe(np.array(COLUMN), segments=12, name="column")
    for k in range(8):
        a = 2 * np.pi * (k + 0.5) / 8
        parts.append(placed(column, f"Column{k + 1}", "MARBLE", offset=(60 * np.cos(a), 60 * np.sin(a), 0.0)))
    parts.append(placed(meshes.torus(1.0, 0.045, 48, 6), "Beam", "BEAM", scale=62.0, offset=(0, 0, 44.0)))
    knot = meshes.torus_knot(2, 3, 1.0, 0.4, 0.16, segments=128, sides=8)
    parts.append(placed(knot, "Knot", "GOLD", scale=18.0, offset=(0, 0, 26.0)))
    parts.append(
        placed(meshes.lathe("goblet", 16), "Pedestal", "MARBLE", scale=np.array([8.0, 8.0, 4.0]), offset=(0, 0, 4.0))
    )
    lights = [
        Light("Sun", np.array([80.0, -120.0, 160.0]), np.array([1.0, 0.95, 0.85])),
        Light("Fill", np.array([-120.0, 80.0, 60.0]), np.array([0.35, 0.4, 0.6])),
    ]
    cameras = [Camera("Camera01", np.array([0.0, -160.0, 45.0]), np.array([0.0, 0.0, 22.0]), 0.0, 28.0)]
    return Scene(meshes=parts, lights=lights, cameras=cameras, ambient=np.array([0.12, 0.12, 0.15]))


def write_textures(folder: Path) -> list[Path]:
    """One 8-bit PNG per material, named hall_<material>.png."""
    out = []
    for material, (generator, ramp) in TEXTURES.items():
        pal = np.zeros((256, 3), dtype=np.uint8)
        palettes.write(pal, ramp, 0, 255)
        path = folder / f"hall_{material.lower()}.png"
        write_indexed(path, textures.to_indices(textures.generate(generator), 0, 255), pal)
        out.append(path)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--folder", type=Path, default=DEMOS, help="where to write (default: %(default)s)")
    args = parser.parse_args(argv)
    args.folder.mkdir(parents=True, exist_ok=True)
    asc = args.folder / "hall.asc"
    tmp = asc.with_suffix(".asc.part")
    tmp.write_bytes(write_asc(hall()).encode("latin-1"))
    tmp.replace(asc)
    written = [asc, *write_textures(args.folder)]
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
