"""Time the rasterizer: every shading on a fixed ~5000-triangle scene at several sizes.

Prints median ms per frame, shaded pixels, ns per shaded pixel and the first call's time
(numba compile, or loading the cached kernels), then how long a fresh process needs to
draw its first frame of every shading.

examples:
  demokit bench
  demokit bench --size 640x480 --shading texture_gouraud --runs 21
  demokit bench --json > bench.json
"""

from __future__ import annotations

import argparse
import json
import re

from demokit import bench
from demokit.errors import UsageError
from demokit.raster import SHADINGS


def _size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not m or not (1 <= int(m[1]) <= 16384 and 1 <= int(m[2]) <= 16384):
        raise UsageError(f"bad --size {text!r}: expected WIDTHxHEIGHT, e.g. 640x480 (1..16384 each)")
    return int(m[1]), int(m[2])


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print a JSON list of results instead of a table")
    parser.add_argument("--size", nargs="+", action="extend", metavar="WxH",
                        help="screen sizes (default: 320x200 640x480 1920x1080)")
    parser.add_argument("--shading", nargs="+", action="extend", choices=SHADINGS, metavar="MODE",
                        help=f"shadings to time (default: all of {', '.join(SHADINGS)})")
    parser.add_argument("--runs", type=int, default=7, help="timed frames per case; the median is reported (default 7)")


def run(args: argparse.Namespace) -> int:
    sizes = [_size(s) for s in args.size] if args.size else list(bench.SIZES)
    shadings = list(dict.fromkeys(args.shading)) if args.shading else list(SHADINGS)
    if args.runs < 1:
        raise UsageError(f"bad --runs {args.runs}: expected at least 1")
    if args.json:
        print(json.dumps(list(bench.run(sizes, shadings, args.runs)), indent=1))
        return 0
    head = f"{'scene':8} {'size':>10} {'shading':16} {'tris':>6} {'pixels':>9} {'ms/frame':>9} {'ns/px':>7} {'first call':>11}"
    print(head)
    print("-" * len(head))
    for r in bench.run(sizes, shadings, args.runs):
        print(f"{r['scene']:8} {r['size']:>10} {r['shading']:16} {r['triangles']:>6} {r['pixels']:>9} "
              f"{r['ms_median']:>9.3f} {r['ns_per_pixel']:>7.2f} {r['first_call_ms']:>8.1f} ms", flush=True)
    wall, inner = bench.startup()
    print(f"\nfresh process, first frame of every shading: {wall:.2f} s wall ({inner:.2f} s after interpreter start)")
    return 0
