"""Check a demo script: every problem at once, as file:line:column: message.

Exit code 0 when the script is valid, 1 with one line per problem otherwise.

Examples:
  demokit check demo.yaml
  demokit check demo.yaml --setup     # also set up every clip's effect (loads assets)
"""

from __future__ import annotations

import argparse
import sys

from demokit.script import load_demo


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("script", help="the demo script (YAML)")
    parser.add_argument("--setup", action="store_true", help="also set up every effect, as play and render do")


def run(args: argparse.Namespace) -> int:
    demo = load_demo(args.script)
    for warning in demo.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.setup:
        from demokit.runner import Runner

        Runner(demo)
    bars = demo.tempo.beats(demo.duration) / demo.tempo.beats_per_bar
    print(
        f"{args.script}: ok: {len(demo.clips)} clips, {len(demo.palette_events)} palette events, "
        f"{len(demo.markers)} markers, {demo.duration:.2f} s ({bars:.1f} bars)"
    )
    return 0
