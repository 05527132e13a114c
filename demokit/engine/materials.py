"""Materials → palette, shade table and per-material looks for one scene.

One 8-bit palette has to serve every material, so the choice is made here, once:

* **Textured modes** (``texture_*``, ``envmap``, and ``phong``/``phong_env`` when a texture
  is given): the palette range is filled with the textures' own colours (exactly when they
  fit, else a weighted k-means of them); modes that shade quantise the colours together
  with darkened copies of them (:data:`SHADE_SAMPLES`), so the shade table finds real
  dark tones instead of mud. Texture pixels are remapped into that palette.
* **Untextured modes** (``flat``, ``gouraud``, ``phong`` without texture): each material
  gets a ramp from black to its colour (the mean colour of its texture if one was given,
  else a fixed hue list), splitting the range evenly.
* Slot ``lo`` always holds the background colour (black unless given).

The shade table is then built over the whole range by nearest-colour search
(:func:`demokit.shading.shade_table`), so a (level, colour) pair always lands in range.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from demokit import shading as sh

TEXTURED_MODES = ("texture_affine", "texture_persp", "texture_gouraud", "envmap")
SHADED_MODES = ("flat", "gouraud", "texture_gouraud", "phong", "phong_env")

#: Material colours when no texture says otherwise: distinct, mid-bright hues.
DEFAULT_COLOURS = [
    (200, 200, 210),
    (220, 120, 60),
    (90, 160, 220),
    (120, 200, 90),
    (220, 200, 80),
    (190, 100, 200),
    (80, 200, 190),
    (230, 110, 140),
]

Texture = tuple[np.ndarray, np.ndarray]  # (256, 256) uint8 pixels indexed [v, u], (256, 3) palette


@dataclass
class Look:
    """How one material is drawn: ``color`` is the palette index of its full-intensity
    colour; ``texture`` (256, 256) uint8 indexes the scene palette (None: untextured)."""

    color: int
    texture: np.ndarray | None = None


@dataclass
class Materials:
    """The palette (256, 3) (only ``lo..hi`` is meant to be installed), the shade table
    (levels, 256), the background index and one :class:`Look` per material name.
    ``textured``: every look has a texture (the palette was built from textures)."""

    palette: np.ndarray
    shade_table: np.ndarray
    background: int
    looks: dict[str, Look] = field(default_factory=dict)
    default: Look = field(default_factory=lambda: Look(0))
    palette_range: tuple[int, int] = (0, 255)
    textured: bool = False

    def look(self, material: str | None) -> Look:
        return self.looks.get(material, self.default) if material is not None else self.default

    def install(self, palette: np.ndarray) -> None:
        """Write this scene's colours into a framebuffer palette, inside its range only."""
        lo, hi = self.palette_range
        palette[lo : hi + 1] = self.palette[lo : hi + 1]


def uses_textures(shading: str, have_textures: bool) -> bool:
    return shading in TEXTURED_MODES or (have_textures and shading in ("phong", "phong_env"))


def match_textures(
    materials: list[str], named: dict[str, Path], unnamed: list[Path]
) -> tuple[dict[str, Path], Path | None]:
    """Map images to materials: ``MATERIAL=IMAGE`` pairs first; an unnamed image goes to
    the materials one of whose words starts with (or begins) its file stem's letters
    (``SAND.BMP`` → "SAND TEXTURE", ``METAL7.BMP`` → "BRUSHED METAL"); an unnamed image
    that matches nothing becomes the default for every material left over."""
    upper = {m.upper(): m for m in materials}
    out: dict[str, Path] = {}
    for name, path in named.items():
        out[upper.get(name.upper(), name)] = path
    default = None
    for path in unnamed:
        stem = re.sub(r"[^A-Z]", "", path.stem.upper())
        hits = [
            m
            for m in materials
            if m not in out
            and len(stem) >= 3
            and any(w.startswith(stem[:5]) or stem.startswith(w) for w in re.findall(r"[A-Z]{3,}", m.upper()))
        ]
        for m in hits:
            out[m] = path
        if not hits:
            default = path
    return out, default


def build(
    materials: list[str],
    textures: dict[str, Texture],
    default_texture: Texture | None,
    shading: str,
    palette_range: tuple[int, int] = (0, 255),
    background=(0, 0, 0),
    levels: int = 64,
) -> Materials:
    """Palette, shade table and looks for these material names in this shading mode."""
    lo, hi = palette_range
    if not 0 <= lo < hi <= 255 or hi - lo < 8:
        raise ValueError(f"palette range {lo}..{hi}: need at least 9 entries inside 0..255")
    pal = np.zeros((256, 3), dtype=np.uint8)
    pal[lo] = background
    textured = uses_textures(shading, bool(textures) or default_texture is not None)
    names: list[str | None] = [*dict.fromkeys(materials)] or [None]
    tex_of = {m: default_texture if m is None else textures.get(m, default_texture) for m in names}
    textured = textured and any(t is not None for t in tex_of.values())
    if textured:
        looks = _textured_palette(pal, names, tex_of, lo + 1, hi, shading in SHADED_MODES)
    else:
        looks = _ramp_palette(pal, names, tex_of, lo + 1, hi)
    table = sh.shade_table(pal, levels=levels, lo=lo, hi=hi)
    default = looks.pop(None, None) or looks[names[0]]
    return Materials(pal, table, lo, looks, default, (lo, hi), textured)


def _colour_of(tex: Texture | None, i: int) -> np.ndarray:
    if tex is None:
        return np.array(DEFAULT_COLOURS[i % len(DEFAULT_COLOURS)], dtype=np.float64)
    pixels, palette = tex
    return palette[pixels].reshape(-1, 3).astype(np.float64).mean(axis=0)


def _ramp_palette(pal, names, tex_of, lo, hi) -> dict:
    """One black→colour ramp per material; the look's colour is the ramp's bright end."""
    n = hi - lo + 1
    per = max(n // len(names), 2)
    looks = {}
    for i, m in enumerate(names[: n // 2]):
        start = lo + i * per
        end = min(start + per - 1, hi)
        colour = _colour_of(tex_of[m], i)
        k = np.linspace(1.0 / (end - start + 1), 1.0, end - start + 1)[:, None]
        pal[start : end + 1] = np.rint(colour * k).astype(np.uint8)
        looks[m] = Look(end)
    for m in names[n // 2 :]:
        looks[m] = looks[names[0]]
    return looks


#: Intensities (and weights) at which texture colours are sampled for shaded modes: the
#: palette covers the shades a shade table will ask for, brighter ones given more room.
SHADE_SAMPLES = ((1.0, 4.0), (0.82, 2.0), (0.66, 1.5), (0.5, 1.0), (0.36, 0.7), (0.22, 0.4), (0.1, 0.2))


def _textured_palette(pal, names, tex_of, lo, hi, shaded: bool) -> dict:
    """Texture colours (exact when they fit, else k-means; joined by their darker tones
    in shaded modes) fill the range; textures are remapped to the nearest entries."""
    distinct = {id(t): t for t in tex_of.values() if t is not None}
    cols, weights = _used_colours(list(distinct.values()))
    solid = [_colour_of(None, i) for i, m in enumerate(names) if tex_of[m] is None]
    if solid:
        cols = np.concatenate([cols, np.array(solid)])
        weights = np.concatenate([weights, np.full(len(solid), weights.sum() / 8)])
    samples = SHADE_SAMPLES if shaded else SHADE_SAMPLES[:1]
    pts = np.concatenate([cols * k for k, _ in samples])
    pts_w = np.concatenate([weights * w for _, w in samples])
    chosen = _quantize(pts, pts_w, hi - lo + 1)
    pal[lo : lo + len(chosen)] = chosen
    idx = np.arange(lo, lo + len(chosen))
    looks, remapped, mean_index, solid_i = {}, {}, {}, 0
    for m in names:
        tex = tex_of[m]
        if tex is None:
            c = _nearest(pal, idx, np.array([solid[solid_i]]))[0]
            solid_i += 1
            looks[m] = Look(int(c), np.full((256, 256), c, dtype=np.uint8))
            continue
        if id(tex) not in remapped:
            remapped[id(tex)] = _nearest(pal, idx, tex[1].astype(np.float64))[tex[0]]
            mean_index[id(tex)] = int(_nearest(pal, idx, _colour_of(tex, 0)[None])[0])
        looks[m] = Look(mean_index[id(tex)], remapped[id(tex)])
    return looks


def _used_colours(textures: list[Texture]) -> tuple[np.ndarray, np.ndarray]:
    """Distinct RGB colours the textures use, weighted by pixel count."""
    counts: dict[tuple, float] = {}
    for pixels, palette in textures:
        hist = np.bincount(pixels.reshape(-1), minlength=256)
        for idx in np.nonzero(hist)[0]:
            key = tuple(int(c) for c in palette[idx])
            counts[key] = counts.get(key, 0.0) + float(hist[idx])
    keys = sorted(counts)
    return np.array(keys, dtype=np.float64).reshape(-1, 3), np.array([counts[k] for k in keys])


def _nearest(pal: np.ndarray, idx: np.ndarray, colours: np.ndarray) -> np.ndarray:
    cand = np.ascontiguousarray(pal[idx], dtype=np.float64)
    return idx[sh.nearest_rows(np.ascontiguousarray(colours, dtype=np.float64), cand)].astype(np.uint8)


def _quantize(cols: np.ndarray, weights: np.ndarray, k: int, iterations: int = 10) -> np.ndarray:
    """At most ``k`` colours representing weighted ``cols``: the colours themselves when
    they fit, else weighted k-means (Lloyd) started from the heaviest colours."""
    uniq, inv = np.unique(np.rint(cols), axis=0, return_inverse=True)
    w = np.bincount(inv.reshape(-1), weights=weights, minlength=len(uniq))
    if len(uniq) <= k:
        return np.clip(uniq, 0, 255).astype(np.uint8)
    k = min(k, len(uniq))
    centres = uniq[np.argsort(-w, kind="stable")[:k]].copy()
    for _ in range(iterations):
        near = sh.nearest_rows(uniq, centres)
        mass = np.bincount(near, weights=w, minlength=k)
        for c in range(3):
            s = np.bincount(near, weights=w * uniq[:, c], minlength=k)
            centres[:, c] = np.where(mass > 0, s / np.maximum(mass, 1e-12), centres[:, c])
    return np.clip(np.rint(centres), 0, 255).astype(np.uint8)
