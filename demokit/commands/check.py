"""Check a demo script: every problem at once, as file:line:column: message.

Exit code 0 when the script is valid, 1 with one line per problem otherwise.

Examples:
  demokit check demo.yaml
  demokit check demo.yaml --setup     # also set up every clip's effect (loads assets)
  demokit check classic1998 --assets ~/pcu/199809/DATA
"""

from __future__ import annotations

import argparse
import sys

from demokit import scriptargs


def add_arguments(parser: argparse.ArgumentParser) -> None:
    scriptargs.add_arguments(parser)
    parser.add_argument("--setup", action="store_true", help="also set up every effect, as play and render do")


def run(args: argparse.Namespace) -> int:
    demo = scriptargs.load(args)
    for warning in demo.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.setup:
        from demokit.runner import Runner

        Runner(demo)
    bars = demo.tempo.beats(demo.duration) / demo.tempo.beats_per_bar
    print(
        f"{demo.path}: ok: {len(demo.clips)} clips, {len(demo.palette_events)} palette events, "
        f"{len(demo.markers)} markers, {demo.duration:.2f} s ({bars:.1f} bars)"
    )
    return 0
