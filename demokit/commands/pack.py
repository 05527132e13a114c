"""Pack a demo into one archive (or one executable) that plays on another machine.

The archive holds the script, every file it names (found exactly as play and render find
them, --assets folders included), its music and its plugins/ files, with a manifest of
sizes, SHA-256 hashes, the demokit version, the effects it needs and the versions of the
installed packages it uses. `demokit play|render|check ARCHIVE.zip` run it directly.
Anything that would not play elsewhere (a missing file, an absolute path, a plugin that
imports something not installed) is listed, one line each, and nothing is written.

--exe builds a folder with one executable for this platform (PyInstaller, from
`pip install 'demokit[ship]'`) that plays the demo fullscreen with no Python installed;
it takes --window and --render OUT (PNG frames; .mp4 too when built with --video).

examples:
  demokit pack demo.yaml -o sunrise.zip
  demokit pack classic1998 --assets ~/pcu/199809/DATA -o classic.zip
  demokit pack demo.yaml --exe -o sunrise/            (sunrise/sunrise is the program)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from demokit import atomic, scriptargs
from demokit.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    scriptargs.add_arguments(parser)
    parser.add_argument("-o", "--output", required=True, type=Path, help="ARCHIVE.zip, or with --exe a folder")
    parser.add_argument("--exe", action="store_true", help="build a folder with a standalone executable")
    parser.add_argument("--video", action="store_true", help="with --exe: include ffmpeg (170 MB) for --render OUT.mp4")
    parser.add_argument("--force", action="store_true", help="replace an existing output")


def _check_output(args: argparse.Namespace, inputs: list[Path]) -> None:
    out: Path = args.output
    if not args.exe and out.suffix.lower() != ".zip":
        raise UsageError(f"-o {out}: expected a name ending in .zip (or --exe -o FOLDER)")
    if args.exe and out.exists() and not out.is_dir():
        raise UsageError(f"-o {out}: exists and is not a folder")
    if any(
        atomic.same_file(out, p) or (args.exe and out.is_dir() and p.resolve().is_relative_to(out.resolve()))
        for p in inputs
    ):
        raise UsageError(f"-o {out}: is one of the demo's files (or holds them); choose another output")
    if args.exe and out.is_dir() and any(out.iterdir()) and not _earlier_build(out):
        raise UsageError(f"-o {out}: a folder that is not an earlier `demokit pack --exe` output; it is never replaced")
    if out.exists() and not args.force and not (args.exe and out.is_dir() and not any(out.iterdir())):
        raise UsageError(f"-o {out}: already exists; add --force to replace it")


def _earlier_build(folder: Path) -> bool:
    """Whether ``folder`` holds only what ``--exe`` writes (the program and ``_internal``): safe to replace."""
    program = folder.resolve().name
    names = {p.name for p in folder.iterdir()}
    return "_internal" in names and names <= {"_internal", program, f"{program}.exe"}


def run(args: argparse.Namespace) -> int:
    from demokit.pack import collect, write_archive

    script = scriptargs.script_path(args.script)
    found = collect(script, args.assets)
    if found.problems:
        for problem in found.problems:
            print(problem, file=sys.stderr)
        print(f"demokit pack: {len(found.problems)} problem(s); nothing written", file=sys.stderr)
        return 1
    _check_output(args, list(found.files.values()))
    size = sum(p.stat().st_size for p in found.files.values())
    if not args.exe:
        try:
            write_archive(found, args.output)
        except OSError as e:
            raise atomic.write_error(e, args.output) from None
        print(f"wrote {args.output}: {len(found.files)} files, {size} bytes unpacked, {len(found.effects)} effects")
        return 0
    from demokit.pack.exe import build

    name = args.output.resolve().name or Path(found.script).stem
    try:
        exe = build(found, name, args.output, video=args.video)
    except OSError as e:
        raise atomic.write_error(e, args.output) from None
    total = sum(p.stat().st_size for p in args.output.rglob("*") if p.is_file() and not p.is_symlink())
    print(f"wrote {exe} ({total / 2**20:.0f} MiB folder); run it, or {exe} --window, or {exe} --render OUT")
    return 0
