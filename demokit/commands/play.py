"""Play a demo fullscreen, in sync with its music, reloading it when a file is saved.

Keys: Esc quit, Space pause, Left/Right seek a beat (Shift: a bar), comma/period step a
frame, PgUp/PgDn previous/next marker, L loop the current clip, F11 or Alt+Enter toggle
fullscreen, Tab overlay, R reload. Each key action is printed as one line (e.g.
"pause t=3.21 bar=1:2.42"). The first run after an install compiles the kernels before
the music starts, with a progress bar ("first run only").

examples:
  demokit play                      (the bundled default demo)
  demokit play demo.yaml --window --scale 3
  demokit play demo.yaml --start 8:0
  demokit play demo.yaml --start drop      (a marker's name)
  demokit play demo.yaml --exit-at-end     (quit at the end instead of holding the last frame)
  demokit play demo.yaml --rocket   (live keys from the GNU Rocket editor on localhost:1338)
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from demokit import scriptargs
from demokit.commands._options import add_threads, scale_factor
from demokit.commands.render import _size
from demokit.errors import UsageError
from demokit.script import at_size

if TYPE_CHECKING:
    from demokit.script import Demo
    from demokit.sync.session import Session


def add_arguments(parser: argparse.ArgumentParser) -> None:
    scriptargs.add_arguments(parser)
    add_threads(parser)
    parser.add_argument("--window", action="store_true", help="play in a window instead of fullscreen")
    parser.add_argument(
        "--scale", type=scale_factor, help="screen pixels per framebuffer pixel (default: the largest that fits)"
    )
    parser.add_argument(
        "--size", type=_size, help="draw the frames at WIDTHxHEIGHT, not scaled up (default: the script's)"
    )
    parser.add_argument("--start", help="start time: script notation (12.5, 16b, 4:0, 128r) or a marker's name")
    parser.add_argument(
        "--exit-at-end",
        action="store_true",
        help="quit when the demo has played to its end (default: hold the last frame until Esc)",
    )
    parser.add_argument(
        "--rocket",
        nargs="?",
        const="localhost:1338",
        metavar="HOST:PORT",
        help="sync with a GNU Rocket editor (default localhost:1338); see docs/sync.md",
    )


def run(args: argparse.Namespace) -> int:
    from demokit.player import play
    from demokit.player.display import NoDisplayError
    from demokit.script import load_demo

    if args.exit_at_end and args.rocket is not None:
        raise UsageError("--exit-at-end: not with --rocket (the editor decides where the time goes)")
    demo = at_size(scriptargs.load(args), args.size)
    session = _rocket_session(args.rocket)
    if session is not None:
        demo = session.bind(demo)
    for warning in demo.warnings:
        print(f"demokit: warning: {warning}", file=sys.stderr)
    start = scriptargs.demo_time(args.start, demo, "--start") or 0.0
    try:
        return play(
            demo,
            fullscreen=not args.window,
            scale=args.scale,
            start=start,
            load=lambda path: _bound(session, at_size(load_demo(path, assets=args.assets), args.size)),
            sync=session,
            exit_at_end=args.exit_at_end,
        )
    except NoDisplayError as e:
        command = " ".join(["demokit render"] + ([str(args.script)] if args.script else []) + ["-o demo.mp4"])
        print(f"demokit play: {e}. Without a screen, render a video or PNG frames instead: {command}", file=sys.stderr)
        return 1


def _rocket_session(address: str | None) -> Session | None:
    """The live session for ``--rocket [HOST:PORT]`` (None without the option)."""
    if address is None:
        return None
    from demokit.sync.client import Client, parse_address
    from demokit.sync.session import Session

    try:
        host, port = parse_address(address)
        client = Client(host, port)
    except (ValueError, OSError) as e:
        raise UsageError(f"--rocket {address}: {e}") from None
    return Session(client, log=lambda line: print(line, flush=True), warn=lambda line: print(line, file=sys.stderr))


def _bound(session: Session | None, demo: Demo) -> Demo:
    return demo if session is None else session.bind(demo)
