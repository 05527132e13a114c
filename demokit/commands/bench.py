"""Time the rasterizer on a fixed scene, and (with --suite) the rest of the pipeline.

The raster suite (the default) draws a fixed ~5000-triangle scene with overdraw ~2 in
every shading at several sizes and prints median ms per frame, shaded pixels, ns per
shaded pixel and the first call's time (numba compile, or loading the cached kernels),
then how long a fresh process needs to draw its first frame. Other suites:
  timeline  evaluating 200 clips with 5000 keys per frame
  present   showing a 320x200 frame on a 1920x1080 window
  video     what mp4 output adds per 320x200 frame
  demo      the default demo: frames per second of effect time, 10 s to mp4
  player    one player iteration per frame of the default demo in a 640x480 window
            (--size WxH: frames drawn at that size, as play --size, with each part's times)
  llvmpipe  LUDWIG (--assets: the PC Underground 9/98 folder) against Mesa llvmpipe, interleaved,
            at 640x480 and 1920x1080 (or --size); needs moderngl: pip install 'demokit[bench]'

examples:
  demokit bench
  demokit bench --size 640x480 --shading texture_gouraud --runs 21
  demokit bench --json > bench.json
  demokit bench --suite demo --suite player
  demokit bench --suite all --json
  demokit bench --threads 1 --size 640x480 --shading texture_gouraud
  demokit bench --suite player --size 1280x720
  demokit bench --suite llvmpipe --assets /data/pcu_199809 --runs 21
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from demokit.bench import llvmpipe, raster, suites
from demokit.commands._options import add_threads, parse_size
from demokit.errors import UsageError
from demokit.raster import SHADINGS, threads


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_threads(parser)
    parser.add_argument("--json", action="store_true", help="print a JSON list of results instead of a table")
    parser.add_argument(
        "--size", nargs="+", action="extend", metavar="WxH", help="screen sizes (default: 320x200 640x480 1920x1080)"
    )
    parser.add_argument(
        "--shading",
        nargs="+",
        action="extend",
        choices=SHADINGS,
        metavar="MODE",
        help=f"shadings to time (default: all of {', '.join(SHADINGS)})",
    )
    parser.add_argument("--runs", type=int, default=7, help="timed frames per case; the median is reported (default 7)")
    parser.add_argument(
        "--suite",
        action="append",
        choices=[*suites.SUITES, "all", "llvmpipe"],
        metavar="NAME",
        help=f"what to time (repeatable): {', '.join(suites.SUITES)}, all of those, or llvmpipe (default: raster)",
    )
    parser.add_argument(
        "--assets", type=Path, metavar="DIR", help="folder with LUDWIG.ASC/.VUE, TEXTURE.BMP (llvmpipe)"
    )


def run(args: argparse.Namespace) -> int:
    sizes = [parse_size(s) for s in args.size] if args.size else list(raster.SIZES)
    shadings = list(dict.fromkeys(args.shading)) if args.shading else list(SHADINGS)
    if args.runs < 1:
        raise UsageError(f"bad --runs {args.runs}: expected at least 1")
    chosen = args.suite or ["raster"]
    wanted = list(suites.SUITES) if "all" in chosen else list(dict.fromkeys(chosen))
    rows = []
    if "raster" in wanted:
        rows += _raster(sizes, shadings, args.runs, args.json)
    if "llvmpipe" in wanted:
        rows += _llvmpipe(args.assets, sizes if args.size else None, args.runs, args.json)
    for name in (s for s in wanted if s not in ("raster", "llvmpipe")):
        result = {"suite": name, **suites.run(name, sizes[0] if args.size else None)}
        rows.append(result)
        if not args.json:
            print(f"\n{name}: " + "  ".join(f"{k} {_fmt(v)}" for k, v in result.items() if k != "suite"), flush=True)
    if args.json:
        print(json.dumps(rows, indent=1))
    return 0


def _fmt(v: float | str) -> str:
    if isinstance(v, str):
        return v
    return f"{v:.0f}" if float(v).is_integer() else f"{v:.3f}"


def _raster(sizes, shadings, runs: int, quiet: bool) -> list[dict]:
    rows = []
    head = f"{'scene':8} {'size':>10} {'shading':16} {'tris':>6} {'pixels':>9} {'ms/frame':>9} {'ns/px':>7} {'first call':>11}"
    if not quiet:
        print(head)
        print("-" * len(head))
    for r in raster.run(sizes, shadings, runs):
        rows.append(r)
        if not quiet:
            print(
                f"{r['scene']:8} {r['size']:>10} {r['shading']:16} {r['triangles']:>6} {r['pixels']:>9} "
                f"{r['ms_median']:>9.3f} {r['ns_per_pixel']:>7.2f} {r['first_call_ms']:>8.1f} ms",
                flush=True,
            )
    if not quiet:
        print(f"\nthreads: {threads.now()} (choose with --threads N or ${threads.ENV})")
        one, _ = raster.startup([shadings[0]])
        every, inner = raster.startup(shadings)
        print(
            f"\nfresh process, first frame ({shadings[0]}): {one:.2f} s wall; "
            f"one frame of each of {len(shadings)} shadings: {every:.2f} s wall ({inner:.2f} s after interpreter start)"
        )
    return rows


def _llvmpipe(folder: Path | None, sizes, runs: int, quiet: bool) -> list[dict]:
    if folder is None:
        raise UsageError("--suite llvmpipe needs --assets DIR: the folder with LUDWIG.ASC, LUDWIG.VUE and TEXTURE.BMP")
    try:
        import moderngl  # noqa: F401
    except ImportError:
        raise UsageError("--suite llvmpipe needs moderngl: pip install 'demokit[bench]'") from None
    rows = llvmpipe.run(folder, sizes or llvmpipe.SIZES, runs)
    if not quiet:
        for r in rows:
            print(
                f"LUDWIG {r['size']:>10} frame {r['frame']:g}: demokit {r['demokit_ms']:.3f} ms "
                f"({r['threads']} threads), llvmpipe {r['llvmpipe_ms']:.3f} ms (LP_NUM_THREADS={r['lp_num_threads']}), "
                f"ratio {r['ratio']:.2f} (medians of {r['runs']} interleaved runs)",
                flush=True,
            )
    return rows
