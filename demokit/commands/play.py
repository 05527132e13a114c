"""Play a demo fullscreen, in sync with its music, reloading it when a file is saved.

Keys: Esc quit, Space pause, Left/Right seek a beat (Shift: a bar), comma/period step a
frame, L loop the current clip, F11 or Alt+Enter toggle fullscreen, Tab overlay, R reload.
Each key action is printed as one line (e.g. "pause t=3.21 bar=1:2.42").

examples:
  demokit play                      (the bundled default demo)
  demokit play demo.yaml --window --scale 3
  demokit play demo.yaml --start 8:0
"""

from __future__ import annotations

import argparse
import sys

from demokit import scriptargs
from demokit.commands._options import add_threads, at_size
from demokit.commands.render import _size, demo_time


def _scale(text: str) -> int:
    if not text.isdigit() or not 1 <= int(text) <= 64:
        raise argparse.ArgumentTypeError(f"expected a whole number from 1 to 64, got {text!r}")
    return int(text)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    scriptargs.add_arguments(parser)
    add_threads(parser)
    parser.add_argument("--window", action="store_true", help="play in a window instead of fullscreen")
    parser.add_argument(
        "--scale", type=_scale, help="screen pixels per framebuffer pixel (default: the largest that fits)"
    )
    parser.add_argument(
        "--size", type=_size, help="draw the frames at WIDTHxHEIGHT, not scaled up (default: the script's)"
    )
    parser.add_argument("--start", help="start time (script notation: 12.5, 16b, 4:0, 128r)")


def run(args: argparse.Namespace) -> int:
    from demokit.display import NoDisplayError
    from demokit.player import play
    from demokit.script import load_demo

    demo = at_size(scriptargs.load(args), args.size)
    for warning in demo.warnings:
        print(f"demokit: warning: {warning}", file=sys.stderr)
    start = demo_time(args.start, demo, "--start") or 0.0
    try:
        return play(
            demo,
            fullscreen=not args.window,
            scale=args.scale,
            start=start,
            load=lambda path: at_size(load_demo(path, assets=args.assets), args.size),
        )
    except NoDisplayError as e:
        command = " ".join(["demokit render"] + ([str(args.script)] if args.script else []) + ["-o demo.mp4"])
        print(f"demokit play: {e}. Without a screen, render a video or PNG frames instead: {command}", file=sys.stderr)
        return 1
