"""The player's Tab overlay: the analysed bands as bars, so an author sees what reacts.

Sixteen bars from 20 Hz to 11 kHz (the analysis bands grouped by octave share), each 0..1
relative to its own loudest frame like the ``{audio: band}`` sources, drawn in the top
right corner of the screen, with the onset and beat pulses as two dots under them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from demokit.audio.analysis import FRAME_RATE, Analysis

BARS = 16
BAR_WIDTH, GAP, HEIGHT, PAD = 6, 2, 48, 6
_meters: dict[int, tuple[Analysis, np.ndarray, np.ndarray, np.ndarray]] = {}


def _meter(analysis: Analysis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-frame bar levels (frames, BARS) and the onset / beat pulse trains, computed once."""
    cached = _meters.get(id(analysis))
    if cached is None or cached[0] is not analysis:
        edges = np.geomspace(analysis.band_edges[0], analysis.band_edges[-1], BARS + 1)
        levels = np.stack([analysis.level(lo, hi) for lo, hi in zip(edges[:-1], edges[1:], strict=True)], axis=1)
        cached = (analysis, levels, analysis.pulses(analysis.onsets), analysis.pulses(analysis.beats))
        _meters.clear()
        _meters[id(analysis)] = cached
    return cached[1], cached[2], cached[3]


def painter(analysis: Analysis | None, t: float) -> Callable[[object], None] | None:
    """A function drawing the bars at music time ``t`` onto a pygame surface (None without audio)."""
    if analysis is None:
        return None
    levels, onsets, beats = _meter(analysis)
    k = min(max(int(round(t * FRAME_RATE)), 0), len(levels) - 1)
    near = slice(max(k - 3, 0), k + 1)  # a pulse stays lit for 4 frames (~46 ms)
    row = levels[k].tolist()
    lit = (bool(onsets[near].any()), bool(beats[near].any()))

    def draw(surface) -> None:
        import pygame

        width = BARS * (BAR_WIDTH + GAP) - GAP + 2 * PAD
        box = pygame.Surface((width, HEIGHT + 2 * PAD + 10), pygame.SRCALPHA)
        box.fill((0, 0, 0, 170))
        for i, level in enumerate(row):
            h = int(round(min(max(level, 0.0), 1.0) * HEIGHT))
            x = PAD + i * (BAR_WIDTH + GAP)
            box.fill((80, 200, 255, 255), (x, PAD + HEIGHT - h, BAR_WIDTH, h))
        for j, (on, colour) in enumerate(zip(lit, ((255, 255, 255, 255), (255, 180, 60, 255)), strict=True)):
            if on:
                box.fill(colour, (PAD + j * 12, PAD + HEIGHT + 4, 8, 6))
        surface.blit(box, (surface.get_width() - width, 0))

    return draw
