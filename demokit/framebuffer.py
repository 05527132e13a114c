"""The shared 8-bit palette framebuffer every effect draws into."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from demokit import palette as pal


@dataclass
class Framebuffer:
    """Palette indices, a 1/z buffer beside them, and the 256-colour palette.

    ``pixels[y, x]`` is a palette index; ``zbuf[y, x]`` holds 1/z (larger is nearer,
    0 is "infinitely far", so clearing to 0 lets everything through). Colours exist only
    as ``palette`` (256×3 uint8) until the frame is presented.
    """

    width: int = 320
    height: int = 200
    pixels: np.ndarray = field(init=False)
    zbuf: np.ndarray = field(init=False)
    palette: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ValueError(f"framebuffer size must be positive, got {self.width}x{self.height}")
        self.pixels = np.zeros((self.height, self.width), dtype=np.uint8)
        self.zbuf = np.zeros((self.height, self.width), dtype=np.float32)
        self.palette = pal.grey()

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height

    def clear(self, index: int = 0) -> None:
        """Fill every pixel with one palette index."""
        self.pixels.fill(index)

    def clear_z(self) -> None:
        """Forget all depth: the next draw is in front of everything."""
        self.zbuf.fill(0.0)

    def to_rgb(self) -> np.ndarray:
        """The frame as an (H, W, 3) uint8 RGB image (one table lookup)."""
        return self.palette[self.pixels]
