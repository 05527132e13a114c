"""The Phong highlight, two ways: the 1998 environment-map trick and true per-pixel Phong.

``mode: env`` precomputes ambient + diffuse + specular over every normal direction into
a 256×256 map of shade levels (a highlight gradient) and lets the env-map lookup pick a
level per vertex, interpolated across faces: as cheap as Gouraud, with a round
highlight that is not tied to the vertices. ``mode: true`` interpolates the normals
themselves and evaluates the light per pixel. Both use the same light, so switching
modes changes the picture only where the approximation shows.

The level selects an entry of a palette ramp (dark → colour → white) spread over the
clip's range, or, with a texture, a shade of the texel.
"""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.engine.lighting import env_uv
from demokit.procedural import palettes, textures
from demokit.raster import draw_mesh

from . import _object
from ._common import require_range, setting

LEVELS = 64


def ramp_table(lo: int, hi: int, levels: int = LEVELS) -> np.ndarray:
    """A shade table that is the palette ramp itself: level l → entry l/(levels-1) up the range."""
    ramp = lo + np.rint(np.linspace(0.0, hi - lo, levels)).astype(np.uint8)
    return np.repeat(ramp[:, None], 256, axis=1)


class Phong(Effect):
    """A Phong-lit object: the env-map highlight approximation or true per-pixel Phong.

    Palette: a ramp over the clip's range (at least 16 entries), or the texture's colours
    and their shades when a texture is given (at least 32).
    """

    name = "phong"
    params = {
        **_object.OBJECT_PARAMS,
        "shape": Param(
            "choice",
            "knot",
            choices=_object.OBJECT_PARAMS["shape"].choices,
            doc="built-in mesh (used when no mesh file is given)",
        ),
        "mode": Param(
            "choice", "env", choices=("env", "true"), doc="env: highlight gradient map (1998); true: per-pixel Phong"
        ),
        "light": Param(
            "vec3",
            (-0.6, 0.7, 1.0),
            min=-1e3,
            max=1e3,
            doc="direction towards the light: x right, y up, z towards the viewer",
        ),
        "spot": Param(
            float, 0.3, min=0.05, max=1.0, doc="highlight size: where it falls to half, as the sine of the angle"
        ),
        "strength": Param(float, 0.8, min=0.0, max=4.0, doc="highlight brightness (1 = the ramp's top)"),
        "ambient": Param(float, 0.08, min=0.0, max=1.0, doc="light where nothing shines"),
        "diffuse": Param(float, 0.55, min=0.0, max=2.0, doc="weight of the diffuse term n·l"),
        "palette": Param(
            "choice", "gold", choices=palettes.names(), doc="ramp dark → colour → highlight over the range"
        ),
        **_object.surface_params("marble"),
    }

    def setup(self, ctx: Context) -> None:
        self.shape = _object.load(ctx, self)
        self.mode = setting(ctx, self, "mode")
        lo, hi = require_range(self, ctx.palette_range, 32 if _object.wants_texture(ctx, self) else 16)
        self.lo = lo
        self.texture = _object.surface(ctx, self, self.shape, lo, hi)
        if self.texture is not None:
            self.colours = self.texture.colours
            self.table = self.texture.shading(LEVELS, 1.6)
        else:
            self.colours = palettes.colours(setting(ctx, self, "palette"), hi - lo + 1)
            self.table = ramp_table(lo, hi)

    def draw(self, frame: Frame) -> None:
        fb, p = frame.fb, frame.params
        xyz, normals = _object.pose(self.shape, p, frame.local)
        proj = _object.projection(fb.width, fb.height, p["fov"])
        light = (p["light"], float(p["spot"]), float(p["strength"]), float(p["ambient"]), float(p["diffuse"]))
        fb.palette[self.lo : self.lo + len(self.colours)] = self.colours
        looks = {"color": self.lo, "shade_table": self.table}
        if self.texture is not None:
            looks |= {"uv": self.shape.uv, "texture": self.texture.pixels}
        if self.mode == "true":
            draw_mesh(
                fb, xyz, self.shape.faces, "phong", proj, normals=normals, phong=textures.phong_light(*light), **looks
            )
        else:
            draw_mesh(
                fb,
                xyz,
                self.shape.faces,
                "phong_env",
                proj,
                env_uv=env_uv(normals),
                env_map=textures.phong_map(LEVELS, *light),
                **looks,
            )


EFFECTS = [Phong]
