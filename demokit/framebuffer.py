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

    Clearing is deferred: :meth:`clear` and :meth:`clear_z` only note it, and the next
    rasterizer batch clears each screen band right before drawing into it, on the thread
    drawing that band (a large frame's buffers do not fit a core's cache: cleared
    elsewhere first, they would be fetched again). Reading ``pixels`` or ``zbuf`` applies
    a pending clear first, so nobody ever sees the difference.
    """

    width: int = 320
    height: int = 200
    palette: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ValueError(f"framebuffer size must be positive, got {self.width}x{self.height}")
        self._pixels = np.zeros((self.height, self.width), dtype=np.uint8)
        self._zbuf = np.zeros((self.height, self.width), dtype=np.float32)
        self._clear_index = -1  # palette index the pixels still have to be filled with, -1: none
        self._clear_depth = False
        self.palette = pal.grey()

    @property
    def pixels(self) -> np.ndarray:
        """(H, W) uint8 palette indices."""
        self._apply_clear()
        return self._pixels

    @pixels.setter
    def pixels(self, value: np.ndarray) -> None:
        self._pixels, self._clear_index = value, -1

    @property
    def zbuf(self) -> np.ndarray:
        """(H, W) float32 1/z."""
        self._apply_clear_z()
        return self._zbuf

    @zbuf.setter
    def zbuf(self, value: np.ndarray) -> None:
        self._zbuf, self._clear_depth = value, False

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height

    def clear(self, index: int = 0) -> None:
        """Fill every pixel with one palette index (when next drawn into or read)."""
        if not (isinstance(index, (int, np.integer)) and 0 <= index <= 255):
            raise ValueError(f"clear needs a palette index 0..255, got {index!r}")
        self._clear_index = int(index)

    def clear_z(self) -> None:
        """Forget all depth: the next draw is in front of everything."""
        self._clear_depth = True

    def _apply_clear(self) -> None:
        if self._clear_index >= 0:
            self._pixels.fill(self._clear_index)
            self._clear_index = -1

    def _apply_clear_z(self) -> None:
        if self._clear_depth:
            self._zbuf.fill(0.0)
            self._clear_depth = False

    def target(self) -> tuple[np.ndarray, np.ndarray, int, bool]:
        """For the rasterizer: both buffers as they are and the clears still pending
        (palette index or -1, depth); see :meth:`cleared`."""
        return self._pixels, self._zbuf, self._clear_index, self._clear_depth

    def cleared(self) -> None:
        """The rasterizer has taken over the pending clears: it applies them to every row."""
        self._clear_index, self._clear_depth = -1, False

    def to_rgb(self) -> np.ndarray:
        """The frame as an (H, W, 3) uint8 RGB image (one table lookup)."""
        return self.palette[self.pixels]
