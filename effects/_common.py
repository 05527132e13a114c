"""What the built-in effects share: setup-time parameters, palette ranges, textures.

Not an effect module (the leading underscore keeps the registry from scanning it).
Textures for the 2D effects are 256×256 palette indices *inside the clip's range* plus
the colours of that range: a generated field through a named ramp, or a picture from a
file squeezed into the range by the quantiser.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from demokit.effect import Context, Effect, Frame, Param
from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.palette import parse_colour
from demokit.procedural import palettes, textures
from demokit.shading import shade_table


def setting(ctx: Context, effect: type[Effect] | Effect, name: str) -> Any:
    """A parameter's value at setup: the script's constant, or the declared default."""
    value = ctx.params.get(name)
    return effect.params[name].default if value is None else value


def colour(value: Any, name: str) -> tuple[int, int, int]:
    """A colour parameter (``#rrggbb`` or an RGB triple) as a tuple; InputError naming it."""
    if isinstance(value, str):
        try:
            return parse_colour(value)
        except ValueError as e:
            raise InputError(f"parameter {name}: {e}") from None
    parts = tuple(int(c) for c in value)
    if len(parts) != 3:
        raise InputError(f"parameter {name}: expected #rrggbb or [red, green, blue], got {len(parts)} numbers")
    red, green, blue = parts
    return red, green, blue


def require_range(effect: type[Effect] | Effect, palette_range: tuple[int, int], minimum: int) -> tuple[int, int]:
    """The clip's (lo, hi), or an InputError when it has fewer than ``minimum`` entries."""
    lo, hi = palette_range
    if hi - lo + 1 < minimum:
        raise InputError(
            f"effect {effect.name!r} needs a palette range of at least {minimum} entries, "
            f"got {lo}..{hi} ({hi - lo + 1})"
        )
    return lo, hi


def texture_params(texture: str = "marble", palette: str = "marble") -> dict[str, Param]:
    """The parameter trio every textured 2D effect declares."""
    return {
        "texture": Param(
            "choice",
            texture,
            choices=tuple(textures.GENERATORS),
            doc="generated 256×256 texture (used when no image is given)",
        ),
        "image": Param("path", None, doc="picture file used as the texture instead (scaled to 256×256)"),
        "palette": Param(
            "choice",
            palette,
            choices=palettes.names(),
            doc="colour ramp spread over the clip's palette range for a generated texture",
        ),
    }


@dataclass
class RangeTexture:
    """Indices (256, 256) uint8 within lo..hi and the colours of that range. ``ramp``: the
    colours run along a gradient in index order (a generated texture), so an index between
    two texels' is a colour between theirs and the texture may be filtered; a picture's
    fitted colours are in no such order."""

    pixels: np.ndarray
    colours: np.ndarray
    lo: int
    ramp: bool = False

    def write_palette(self, palette: np.ndarray) -> None:
        palette[self.lo : self.lo + len(self.colours)] = self.colours

    def shading(self, levels: int, max_intensity: float = 1.0) -> np.ndarray:
        """(levels, 256) table shading the range's colours, searched within the range."""
        scratch = np.zeros((256, 3), dtype=np.uint8)
        scratch[self.lo : self.lo + len(self.colours)] = self.colours
        return shade_table(scratch, levels, self.lo, self.lo + len(self.colours) - 1, max_intensity)


def load_picture(path: Path) -> np.ndarray:
    """An image file as a 256×256 (H, W, 3) uint8 RGB picture, through the texture loader."""
    from demokit.formats import load_texture

    pixels, palette = load_texture(path, 256)
    return palette[pixels]


def range_texture(
    ctx: Context,
    effect: type[Effect] | Effect,
    lo: int,
    hi: int,
    keys: tuple[str, str, str] = ("image", "texture", "palette"),
) -> RangeTexture:
    """The clip's texture: the picture its ``keys[0]`` parameter names fitted into lo..hi,
    else the generated field ``keys[1]`` through the ramp ``keys[2]``."""
    image_key, texture_key, palette_key = keys
    image = setting(ctx, effect, image_key)
    if image:
        idx, cols = palettes.fit_image(load_picture(ctx.asset(image)), lo, hi)
        return RangeTexture(idx, cols, lo)
    field = textures.generate(setting(ctx, effect, texture_key))
    return RangeTexture(
        textures.to_indices(field, lo, hi),
        palettes.colours(setting(ctx, effect, palette_key), hi - lo + 1),
        lo,
        ramp=True,
    )


def draw_once(
    cls: type[Effect],
    params: dict[str, Any] | None = None,
    *,
    size: tuple[int, int] = (320, 200),
    t: float = 1.0,
    palette_range: tuple[int, int] = (0, 255),
    duration: float = 4.0,
    base_dir: Path | None = None,
    effect: Effect | None = None,
    fb: Framebuffer | None = None,
) -> tuple[Effect, Framebuffer]:
    """Set up ``cls`` with defaults overridden by ``params`` and draw one frame at clip time ``t``.

    Returns ``(effect, framebuffer)``; pass them back in to draw another frame of the
    same instance. For tests, previews and benchmarks, without a script (beats at 120 BPM).
    """
    values = {k: p.default for k, p in cls.params.items()} | dict(params or {})
    if effect is None:
        effect = cls()
        effect.setup(Context(size[0], size[1], palette_range, Path(base_dir or Path.cwd()), dict(values)))
    fb = fb or Framebuffer(*size)
    effect.draw(Frame(fb, t, t * 2.0, t, t / duration, duration, values, palette_range))
    return effect, fb
