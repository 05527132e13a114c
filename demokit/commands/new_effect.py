"""Write a new effect plugin package: pyproject.toml, one module, a test.

NAME becomes the effect name (letters, digits, underscores; hyphens turn into
underscores). DIR defaults to ./demokit-NAME and must not exist or be empty.

Examples:
  demokit new-effect stripes
  demokit new-effect stripes ~/src/demokit-stripes
  pip install -e demokit-stripes && demokit effects
"""

from __future__ import annotations

import argparse
import re
from importlib.resources import files
from pathlib import Path
from string import Template

from demokit.errors import InputError, UsageError

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")

#: template file → path inside the new package
FILES = {
    "effect_pyproject.toml.tmpl": "pyproject.toml",
    "effect_module.py.tmpl": "{module}.py",
    "effect_test.py.tmpl": "tests/test_{name}.py",
    "effect_readme.md.tmpl": "README.md",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("name", help="effect name, e.g. stripes")
    parser.add_argument("dir", nargs="?", type=Path, help="where to write the package (default ./demokit-NAME)")


def names(raw: str) -> dict[str, str]:
    """The names a package needs, from the effect name: module, distribution, class."""
    name = raw.strip().lower().replace("-", "_")
    if not _NAME.match(name):
        raise UsageError(f"effect name {raw!r}: expected letters, digits and underscores, starting with a letter")
    return {
        "name": name,
        "module": f"demokit_{name}",
        "dist": f"demokit-{name.replace('_', '-')}",
        "cls": "".join(part.capitalize() for part in name.split("_")),
    }


def write(target: Path, values: dict[str, str]) -> list[Path]:
    """Write the package into ``target`` (refusing to touch a non-empty folder)."""
    if target.exists() and (not target.is_dir() or any(target.iterdir())):
        raise InputError(f"{target} already exists and is not empty; not overwriting it", target)
    written = []
    for template, rel in FILES.items():
        text = Template(files("demokit.templates").joinpath(template).read_text(encoding="utf-8")).substitute(values)
        path = target / rel.format(**values)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        written.append(path)
    return written


def run(args: argparse.Namespace) -> int:
    values = names(args.name)
    target = args.dir or Path(values["dist"])
    for path in write(target, values):
        print(f"wrote {path}")
    print(f"next: pip install -e {target} && demokit effects && python -m pytest {target / 'tests'}")
    return 0
