"""Render a demo to video (with its music), to one PNG, or to numbered 8-bit PNG frames.

Frames are drawn at a fixed rate, so a render is the same on every machine and equals
what `demokit play` shows at those times. An -o ending in .mp4, .mkv or .webm is a
video with the music muxed in; .png is one picture (--at TIME); any other -o is a
folder of frame_000000.png, ... An existing output is replaced only with --force, never
the script or an asset. --jobs N draws frames in N worker processes, --scheduler on a
Dask cluster: the same frames, in parallel (when that pays: docs/render-farm.md).
--size draws the frames at another size than the script's (as play --size); --scale N
enlarges each drawn frame N times, nearest neighbour, keeping the pixel look.

examples:
  demokit render demo.yaml -o demo.mp4
  demokit render demo.yaml -o frames --fps 30 --start 4:0 --end 32b
  demokit render demo.yaml -o shot.png --at 78
  demokit render demo.yaml -o big.mp4 --size 1920x1080 --jobs 2 --force
  demokit render demo.yaml -o pixels.mp4 --scale 6   (320x200 drawn, 1920x1200 written)
  demokit render demo.yaml -o big.mp4 --scheduler tcp://farm:8786
  demokit render classic1998 -o classic.mp4   (a bundled demo, by name)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from demokit import interrupts, scriptargs
from demokit.commands._options import add_threads, parse_size, scale_factor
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


def _jobs(text: str) -> int:
    if not (text.isdigit() and 1 <= int(text) <= 1024):
        raise argparse.ArgumentTypeError(f"expected a number of worker processes 1..1024, got {text!r}")
    return int(text)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    scriptargs.add_arguments(parser)
    add_threads(parser)
    parser.add_argument(
        "-o",
        "--output",
        required=True,
        type=Path,
        help="OUT.mp4 / .mkv / .webm, OUT.png for one picture, or a folder for PNG frames",
    )
    parser.add_argument("--fps", type=_fps, default=60.0, help="frames per second (default 60)")
    parser.add_argument("--start", help="first frame's time (12.5, 16b, 4:0, 128r or a marker's name; default 0)")
    parser.add_argument("--end", help="end time, exclusive (a time or a marker's name; default: the end of the demo)")
    parser.add_argument("--at", help="render the one frame at this time or marker (for an -o ending in .png)")
    parser.add_argument(
        "--size", type=_size, help="draw the frames at WIDTHxHEIGHT, not scaled up (default: the script's)"
    )
    parser.add_argument(
        "--scale",
        type=scale_factor,
        default=1,
        help="write each frame N times larger, nearest neighbour (the pixel look; default 1)",
    )
    parser.add_argument("--force", action="store_true", help="replace an existing output")
    parser.add_argument("--jobs", type=_jobs, help="draw frames in N worker processes (a local Dask cluster)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:8786", help="draw frames on this Dask cluster")


def run(args: argparse.Namespace) -> int:
    from demokit import export

    if args.at is not None and (args.start is not None or args.end is not None):
        raise UsageError("--at names one frame; give it without --start and --end")
    if args.jobs is not None and args.scheduler is not None:
        raise UsageError("--jobs starts a local cluster; a --scheduler cluster has its own workers: give one of them")
    demo = scriptargs.load(args)
    start = demo_time(args.at or args.start, demo, "--at" if args.at else "--start") or 0.0
    end = start + 1 / args.fps if args.at is not None else demo_time(args.end, demo, "--end")
    try:
        with interrupts.terminate_as_interrupt():
            n = export.render(
                demo,
                args.output,
                fps=args.fps,
                start=start,
                end=end,
                size=args.size,
                scale=args.scale,
                force=args.force,
                jobs=args.jobs,
                scheduler=args.scheduler,
                progress=sys.stderr,
            )
    except interrupts.Terminated as e:
        return e.exit_code
    print(f"wrote {n} frame{'' if n == 1 else 's'} to {args.output}")
    return 0
