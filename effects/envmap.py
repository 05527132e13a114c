"""The environment-mapped object: chrome without ray tracing, as in the 1998 engine.

Each vertex's camera-space normal picks a texel of a sphere map (u = ½(1 + nx),
v = ½(1 − ny)), so the reflection slides over the object as it turns. With a ``texture``
the object is drawn textured instead, and the environment map becomes its light: the
map's brightness is a shade level applied to each texel (the rasterizer's phong_env mode).
"""

from __future__ import annotations

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.engine.lighting import env_uv
from demokit.procedural import palettes, textures
from demokit.raster import draw_mesh

from . import _object
from ._common import load_picture, require_range, setting

LEVELS = 32


class EnvMap(Effect):
    """An environment-mapped mesh (built-in or from a file), turning and moving.

    Palette: the clip's range holds the environment's colours (at least 8 entries), or
    the texture's colours and their shades when a texture is given (at least 16).
    """

    name = "envmap"
    params = {
        **_object.OBJECT_PARAMS,
        "env": Param("choice", "chrome", choices=tuple(textures.GENERATORS), doc="generated environment map"),
        "env_image": Param("path", None, doc="picture used as the environment map instead"),
        "palette": Param("choice", "chrome", choices=palettes.names(), doc="colour ramp for a generated environment"),
        **_object.surface_params("wood"),
    }

    def setup(self, ctx: Context) -> None:
        self.shape = _object.load(ctx, self)
        lo, hi = require_range(self, ctx.palette_range, 16 if _object.wants_texture(ctx, self) else 8)
        self.lo = lo
        self.texture = _object.surface(ctx, self, self.shape, lo, hi)
        image = setting(ctx, self, "env_image")
        if self.texture is not None:
            # the environment's brightness is the light level; level LEVELS/1.5 shows the texel as it is
            self.env_map = np.minimum(self._brightness(ctx) * LEVELS, LEVELS - 1).astype(np.uint8)
            self.table = self.texture.shading(LEVELS, 1.5)
            self.colours = self.texture.colours
        elif image:
            self.env_map, self.colours = palettes.fit_image(load_picture(ctx.asset(image)), lo, hi)
        else:
            self.env_map = textures.to_indices(textures.generate(setting(ctx, self, "env")), lo, hi)
            self.colours = palettes.colours(setting(ctx, self, "palette"), hi - lo + 1)

    def _brightness(self, ctx: Context) -> np.ndarray:
        """The environment as a 0..1 field: a picture's luminance, or the generated map."""
        image = setting(ctx, self, "env_image")
        if image:
            rgb = load_picture(ctx.asset(image)).astype(np.float64)
            return (rgb @ np.array([0.299, 0.587, 0.114])) / 255.0
        return np.asarray(textures.generate(setting(ctx, self, "env")))

    def draw(self, frame: Frame) -> None:
        fb, p = frame.fb, frame.params
        xyz, normals = _object.pose(self.shape, p, frame.local)
        proj = _object.projection(fb.width, fb.height, p["fov"])
        fb.palette[self.lo : self.lo + len(self.colours)] = self.colours
        uv = env_uv(normals)
        if self.texture is None:
            draw_mesh(fb, xyz, self.shape.faces, "envmap", proj, env_uv=uv, env_map=self.env_map)
        else:
            draw_mesh(
                fb,
                xyz,
                self.shape.faces,
                "phong_env",
                proj,
                env_uv=uv,
                env_map=self.env_map,
                uv=self.shape.uv,
                texture=self.texture.pixels,
                shade_table=self.table,
            )


EFFECTS = [EnvMap]
