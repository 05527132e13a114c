"""The program inside a packed executable: play (or render) the demo frozen beside it.

Playing, it quits when the demo ends, as a released demo does (``play --exit-at-end``).

PyInstaller runs this file as the executable's main script. It starts the demo exactly
as ``demokit play`` / ``demokit render`` do (through :func:`demokit.cli.main`, so the
player's start-up, kernel preparation and error lines are the ones users know), with the
packed archive as SCRIPT. In a frozen program numba keeps its compiled kernels in the
user's cache folder (``~/.cache/numba``, ``%LOCALAPPDATA%\\numba``, ``~/Library/Caches/numba``),
never inside the bundle, so the first start compiles and later ones load.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ARCHIVE = "demo.zip"


def bundle_dir() -> Path:
    """Where the frozen files are (PyInstaller's ``sys._MEIPASS``), or this file's folder when not frozen."""
    return Path(getattr(sys, "_MEIPASS", Path(__file__).resolve().parent))


def parser(name: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=name, description=f"{name}: a demo made with demokit. It quits at its end; Esc quits sooner."
    )
    p.add_argument("--window", action="store_true", help="play in a window instead of fullscreen")
    p.add_argument("--render", metavar="OUT", help="render to OUT (.mp4/.mkv/.webm, or a folder of PNG frames)")
    p.add_argument("--fps", help="frames per second when rendering (default 60)")
    p.add_argument("--start", help="start time (12.5, 16b, 4:0, 128r)")
    p.add_argument("--end", help="end time when rendering (default: the end of the demo)")
    p.add_argument("--size", help="render size WIDTHxHEIGHT (default: the demo's)")
    return p


def command(args: argparse.Namespace, archive: Path) -> list[str]:
    """The ``demokit`` command line these options mean."""
    if args.render:
        argv = ["render", str(archive), "-o", args.render]
        for option in ("fps", "start", "end", "size"):
            if getattr(args, option) is not None:
                argv += [f"--{option}", getattr(args, option)]
        return argv
    argv = ["play", str(archive), "--exit-at-end"] + (["--window"] if args.window else [])
    return argv + (["--start", args.start] if args.start else [])


def main(argv: list[str] | None = None) -> int:
    name = Path(sys.executable if getattr(sys, "frozen", False) else sys.argv[0]).stem
    args = parser(name).parse_args(argv)
    from demokit.cli import main as demokit_main

    return demokit_main(command(args, bundle_dir() / ARCHIVE))


if __name__ == "__main__":
    sys.exit(main())
