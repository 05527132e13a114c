"""Convert 3D Studio exports and key files to a .vue animation (or a .3DS to .asc).

Inputs: one .asc (a one-frame VUE), several .asc files (walk0000.asc …, one per frame:
motion is fitted per object), a .3DS file (its keyframer, every frame of the segment),
or a .keys file (hand-made camera/object paths, see docs/convert.md). Plugins add more.
GNU Rocket: a .rocket or .track file to YAML keys, and a script's tracks to a .rocket
(--tracks); see docs/sync.md.

examples:
  demokit convert PCMAG.3DS -o pcmag.vue
  demokit convert LUDWIG.3DS -o ludwig.asc
  demokit convert walk*.asc -o walk.vue
  demokit convert flight.keys -o flight.vue --fps 60 --force
  demokit convert tracks.rocket demo.yaml -o keys.yaml   (GNU Rocket keys as script keys)
  demokit convert demo.yaml --tracks -o demo.rocket      (a script's keys for the editor)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from demokit.convert.importers import registry
from demokit.convert.run import convert


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("inputs", nargs="*", type=Path, metavar="INPUT", help="files to convert")
    parser.add_argument(
        "-o", "--output", type=Path, help="output file: .vue (animation), .asc (meshes), .yaml or .rocket (Rocket keys)"
    )
    parser.add_argument("--force", action="store_true", help="replace an existing output file")
    parser.add_argument(
        "--fps", type=float, help="output frames per second (.3DS: resample from 30; .keys: for time: keys)"
    )
    parser.add_argument("--list", action="store_true", help="list the importers and exit")
    parser.add_argument("--tracks", action="store_true", help="write a script's parameter tracks as a .rocket")


def run(args: argparse.Namespace) -> int:
    from demokit.errors import UsageError

    if args.list:
        for cls in registry().values():
            print(f"{cls.name:8} {' '.join(cls.suffixes):12} {cls.description}")
        return 0
    if not args.inputs or args.output is None:
        raise UsageError("give INPUT… and -o OUTPUT (or --list)")
    from demokit.sync import convert as rocket

    if rocket.is_rocket_conversion(args.inputs, args.tracks):
        notes = rocket.convert(args.inputs, args.output, args.force, args.tracks)
    else:
        notes = convert(args.inputs, args.output, force=args.force, fps=args.fps)
    for note in notes:
        print(note, file=sys.stderr)
    print(f"wrote {args.output}")
    return 0
