"""The SCRIPT and ``--assets`` arguments that play, render and check share.

SCRIPT may be a file, a packed demo (``.zip`` from ``demokit pack``, checked and unpacked
into a private temporary folder), the name of a bundled demo (``default``, ``classic1998``),
or left out for the bundled default demo; ``--assets DIR`` names folders searched for the
script's relative file names before its own folder.
"""

from __future__ import annotations

import argparse
from importlib import resources
from pathlib import Path

from demokit.errors import InputError
from demokit.script import Demo, load_demo

DEFAULT = "default"


def bundled() -> dict[str, Path]:
    """The demo scripts that come with demokit, by name."""
    folder = resources.files("demokit_demos")
    return {Path(f.name).stem: Path(str(f)) for f in folder.iterdir() if f.name.endswith(".yaml")}


def script_path(script: str | None) -> Path:
    """The file to load for a SCRIPT argument (a path, a packed demo, a bundled demo's name, or None)."""
    if script is not None and Path(script).suffix.lower() == ".zip":
        from demokit.pack import open_archive

        return open_archive(Path(script))
    if script is not None and (Path(script).exists() or Path(script).suffix):
        return Path(script)
    name = script or DEFAULT
    demos = bundled()
    if name not in demos:
        raise InputError(f"no such script or bundled demo; bundled demos: {', '.join(sorted(demos))}", script)
    return demos[name]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "script",
        nargs="?",
        help="demo script (YAML), a packed demo (.zip), or a bundled demo's name (default, classic1998); default: the default demo",
    )
    parser.add_argument(
        "--assets",
        action="append",
        default=[],
        metavar="DIR",
        type=Path,
        help="folder searched for the script's files before the script's own folder (repeatable)",
    )


def load(args: argparse.Namespace) -> Demo:
    """Load and check the demo the arguments name."""
    return load_demo(script_path(args.script), assets=args.assets)
