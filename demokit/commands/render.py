"""Render a demo to video (with its music) or to numbered 8-bit PNG frames.

Frames are drawn at a fixed rate, so a render is the same on every machine and equals
what `demokit play` shows at those times. An -o ending in .mp4, .mkv or .webm is a
video with the music muxed in; any other -o is a folder of frame_000000.png, ...
(new, empty, or an earlier render's folder; never the script or an asset).

examples:
  demokit render demo.yaml -o demo.mp4
  demokit render demo.yaml -o frames --fps 30 --start 4:0 --end 32b
  demokit render demo.yaml -o big.mp4 --size 1280x800
  demokit render classic1998 -o classic.mp4   (a bundled demo, by name)
"""

from __future__ import annotations

import argparse
from pathlib import Path

from demokit import scriptargs
from demokit.commands._options import add_threads, parse_size
from demokit.errors import UsageError
from demokit.scriptargs import demo_time


def _size(text: str) -> tuple[int, int]:
    try:
        return parse_size(text)
    except UsageError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _fps(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not 0 < value <= 1000:
        raise argparse.ArgumentTypeError(f"expected a frame rate between 0 and 1000, got {text!r}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    scriptargs.add_arguments(parser)
    add_threads(parser)
    parser.add_argument(
        "-o", "--output", required=True, type=Path, help="OUT.mp4 / .mkv / .webm, or a folder for PNG frames"
    )
    parser.add_argument("--fps", type=_fps, default=60.0, help="frames per second (default 60)")
    parser.add_argument("--start", help="first frame's time (12.5, 16b, 4:0, 128r or a marker's name; default 0)")
    parser.add_argument("--end", help="end time, exclusive (a time or a marker's name; default: the end of the demo)")
    parser.add_argument(
        "--size", type=_size, help="output size WIDTHxHEIGHT, nearest-neighbour scaled (default: the script's)"
    )


def run(args: argparse.Namespace) -> int:
    from demokit import export

    demo = scriptargs.load(args)
    start = demo_time(args.start, demo, "--start") or 0.0
    end = demo_time(args.end, demo, "--end")
    n = export.render(demo, args.output, fps=args.fps, start=start, end=end, size=args.size)
    print(f"wrote {n} frame{'' if n == 1 else 's'} to {args.output}")
    return 0
