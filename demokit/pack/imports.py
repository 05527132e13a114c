"""Which modules a plugin file imports, and whether each is installed here.

A plugin in a demo's ``plugins/`` folder that imports a package the packing machine does
not have would fail on every machine; one that imports an installed package makes that
package (and its version) a requirement written into the manifest.
"""

from __future__ import annotations

import ast
import importlib.util
import sys
from dataclasses import dataclass, field
from functools import cache
from importlib import metadata
from pathlib import Path


@dataclass
class PluginImports:
    """Problems (one line each) and the installed distributions a plugin file needs."""

    problems: list[str] = field(default_factory=list)
    packages: dict[str, str] = field(default_factory=dict)


def top_level_imports(source: str) -> list[tuple[str, int]]:
    """``(top-level module, line)`` for each absolute import in ``source`` (empty if it does not parse)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return []  # the plugin loader reports the syntax error itself
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name.partition(".")[0], node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.module.partition(".")[0], node.lineno))
    return found


@cache
def _distributions() -> dict[str, list[str]]:
    return dict(metadata.packages_distributions())


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def check_plugin(path: Path) -> PluginImports:
    """Check every import of one plugin file against what is installed."""
    result = PluginImports()
    try:
        source = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        result.problems.append(f"{path}: cannot read plugin: {e}")
        return result
    for module, line in top_level_imports(source):
        if module in sys.stdlib_module_names or module in sys.builtin_module_names:
            continue
        if not _installed(module):
            result.problems.append(
                f"{path}:{line}: plugin imports {module!r}, which is not installed here, so the demo would not play elsewhere"
            )
            continue
        for dist in _distributions().get(module, []):
            result.packages[dist] = metadata.version(dist)
    return result
