"""Render frames from every part of a demo into one contact-sheet PNG (and a hero frame).

    python tools/contact_sheet.py                                   # the default demo
    python tools/contact_sheet.py demo.yaml -o sheet.png --columns 4 --hero hero.png

Takes a frame from the middle of every marker's section (or of every clip when a script
has no markers), labels each with its time and name in demokit's own font, and writes
an RGB PNG through pygame. ``--hero`` also saves one frame at ``--hero-time`` at 2× size.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def moments(demo) -> list[tuple[str, float]]:
    """(label, time) pairs: a little past the middle of each marker's section (clear of the
    flashes that mark bar lines), else of each clip."""
    if demo.markers:
        marks = sorted(demo.markers, key=lambda m: m[1])
        ends = [t for _, t in marks[1:]] + [demo.duration]
        return [(name, t + (end - t) * 0.58) for (name, t), end in zip(marks, ends, strict=True)]
    return [(c.name, c.start + (c.end - c.start) * 0.58) for c in demo.clips]


def label(rgb: np.ndarray, text: str) -> None:
    """Write ``text`` into the top-left corner of an RGB frame, white on a dark box."""
    from demokit.procedural import font

    mask = font.bitmap(text)
    h, w = min(mask.shape[0], rgb.shape[0] - 2), min(mask.shape[1], rgb.shape[1] - 2)
    rgb[: h + 3, : w + 4] //= 3
    area = rgb[2 : 2 + h, 2 : 2 + w]
    area[mask[:h, :w]] = 255


def frame(runner, demo, t: float) -> np.ndarray:
    from demokit.framebuffer import Framebuffer

    fb = Framebuffer(demo.width, demo.height)
    runner.render(t, fb)
    return fb.to_rgb()


def save_png(path: Path, rgb: np.ndarray) -> None:
    import pygame

    path.parent.mkdir(parents=True, exist_ok=True)
    surface = pygame.surfarray.make_surface(np.ascontiguousarray(rgb.transpose(1, 0, 2)))
    tmp = path.with_name(path.stem + ".part" + path.suffix)
    pygame.image.save(surface, str(tmp))
    tmp.replace(path)


def sheet(frames: list[np.ndarray], columns: int, gap: int = 4) -> np.ndarray:
    h, w, _ = frames[0].shape
    rows = -(-len(frames) // columns)
    out = np.full((rows * (h + gap) + gap, columns * (w + gap) + gap, 3), 24, dtype=np.uint8)
    for i, f in enumerate(frames):
        r, c = divmod(i, columns)
        out[gap + r * (h + gap) : gap + r * (h + gap) + h, gap + c * (w + gap) : gap + c * (w + gap) + w] = f
    return out


def main(argv: list[str] | None = None) -> int:
    from demokit.runner import Runner
    from demokit.script import load_demo

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("script", nargs="?", type=Path, default=ROOT / "demos" / "default.yaml")
    parser.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "images" / "contact_sheet.png")
    parser.add_argument("--columns", type=int, default=4)
    parser.add_argument("--hero", type=Path, default=ROOT / "docs" / "images" / "demo.png")
    parser.add_argument("--hero-time", type=float, default=63.5, help="seconds (default: %(default)s, the Phong part)")
    args = parser.parse_args(argv)
    demo = load_demo(args.script)
    runner = Runner(demo)
    shots = []
    for name, t in moments(demo):
        rgb = frame(runner, demo, t)
        label(rgb, f"{t:5.1f}s {name}")
        shots.append(rgb)
    save_png(args.output, sheet(shots, args.columns))
    print(f"wrote {args.output} ({len(shots)} frames)")
    if args.hero:
        hero = frame(runner, demo, args.hero_time)
        save_png(args.hero, np.repeat(np.repeat(hero, 2, axis=0), 2, axis=1))
        print(f"wrote {args.hero}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
