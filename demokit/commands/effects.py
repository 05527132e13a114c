"""List every effect with its origin (package and version, or file) and parameters.

Examples:
  demokit effects
  demokit effects --script demo.yaml    # include plugins/ next to the script
  DEMOKIT_LOAD_PLUGINS= demokit effects # built-in effects only
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from demokit import plugins
from demokit.effect import Param


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--script", type=Path, help="also list the plugins/ folder next to this script")


def describe(name: str, p: Param) -> str:
    """One parameter as a line: name, type, default, range or choices, doc."""
    parts = [f"    {name:<14} {p.type:<7} default {p.default!r}"]
    if p.min is not None or p.max is not None:
        lo = "" if p.min is None else f"{p.min:g}"
        hi = "" if p.max is None else f"{p.max:g}"
        parts.append(f"range {lo}..{hi}")
    if p.choices:
        parts.append("choices " + "|".join(p.choices))
    if p.animatable:
        parts.append("keyframable")
    return "  ".join(parts) + (f"  - {p.doc}" if p.doc else "")


def run(args: argparse.Namespace) -> int:
    reg = plugins.registry(args.script.parent if args.script else None)
    for failure in reg.failures:
        print(f"warning: {failure}", file=sys.stderr)
    for name in sorted(reg.effects):
        info = reg.effects[name]
        print(f"{name}  (plugin {info.plugin}: {info.origin})")
        doc = (info.cls.__doc__ or "").strip().splitlines()
        if doc:
            print(f"  {doc[0]}")
        for pname, p in info.cls.params.items():
            print(describe(pname, p))
    if not reg.effects:
        print("no effects registered")
    return 0
