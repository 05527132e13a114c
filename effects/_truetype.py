"""Outline and bitmap fonts (TTF, OTF, BDF …) rasterised by pygame-ce's FreeType module.

A line becomes a uint8 mask of anti-aliasing levels: 0 paper, 1..levels the coverage
rounded up onto the ramp, so the text effect can map it onto palette entries. Lines
share one height (the font's ascender to descender), so baselines stay level whatever
the glyphs; kerning is on.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from demokit.errors import InputError

#: What FreeType reads; BDF/PCF are bitmap fonts with fixed sizes.
FONT_SUFFIXES = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".bdf", ".pcf", ".pfb")


@cache
def open_font(path: str):
    """The font at ``path`` (cached: a script reuses one face for many clips)."""
    import pygame.freetype

    pygame.freetype.init()
    try:
        font = pygame.freetype.Font(path)
    except (OSError, pygame.error) as e:
        raise InputError(f"cannot read font: {e}", path) from None
    font.kerning = True
    font.origin = True
    font.pad = True
    return font


def native_size(font, px: float) -> tuple[float, float]:
    """(size to rasterise at, scale to draw with): outline fonts render at ``px``;
    a bitmap font uses its nearest strike, scaled."""
    if font.scalable:
        return max(px, 1.0), 1.0
    sizes = [s[0] for s in font.get_sizes()] or [12]
    best = min(sizes, key=lambda s: abs(s - px))
    return float(best), px / best


def line_levels(font, lines: list[str], size: float, levels: int) -> tuple[list[np.ndarray], int]:
    """One (height, width) uint8 level mask per line, and the line height in pixels."""
    import pygame

    ascender = int(font.get_sized_ascender(size))
    height = max(int(font.get_sized_height(size)), 1)
    out = []
    for text in lines:
        rect = font.get_rect(text, size=size) if text else pygame.Rect(0, 0, 0, 0)
        width = max(rect.width + max(rect.x, 0) + 2, 1)
        surface = pygame.Surface((width, height), 0, 32)
        surface.fill((0, 0, 0))
        if text:
            font.render_to(surface, (max(-rect.x, 0), ascender), text, fgcolor=(255, 255, 255), size=size)
        coverage = pygame.surfarray.array_red(surface).T.astype(np.int32)
        out.append(((coverage * levels + 254) // 255).astype(np.uint8))
    return out, height


def text_width(font, text: str, size: float) -> int:
    """Advance width of a line in pixels (kerned)."""
    return int(font.get_rect(text, size=size).width) if text else 0
