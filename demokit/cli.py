"""The ``demokit`` command line: one subcommand per module in ``demokit.commands``.

Each command module has a docstring (its help: first line short, the rest examples),
``add_arguments(parser)`` and ``run(args) -> int``. Domain errors become CLI errors only
here: an :class:`InputError` prints as one ``file:line:column: message`` line, exit 1;
a :class:`UsageError`, exit 2. Never a traceback for bad input.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

from demokit import __version__, commands
from demokit.errors import InputError, InputErrors, UsageError


def command_modules():
    """The built-in command modules, in name order."""
    names = sorted(m.name for m in pkgutil.iter_modules(commands.__path__) if not m.name.startswith("_"))
    return [importlib.import_module(f"demokit.commands.{n}") for n in names]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="demokit",
        description="demokit: demos as YAML scripts, palette effects and a 1998-style software 3D engine.",
    )
    parser.add_argument("--version", action="version", version=f"demokit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for mod in command_modules():
        doc = (mod.__doc__ or "").strip()
        summary = doc.splitlines()[0] if doc else ""
        p = sub.add_parser(
            mod.__name__.rsplit(".", 1)[1].replace("_", "-"),
            help=summary,
            description=doc,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        mod.add_arguments(p)
        p.set_defaults(func=mod.run)
    _plugin_commands(sub)
    return parser


def _plugin_commands(sub) -> None:
    """Let each plugin add its subcommands; a broken one is named and skipped."""
    from demokit import plugins

    pm = plugins.manager()
    for impl in pm.hook.register_commands.get_hookimpls():
        try:
            impl.function(subparsers=sub)
        except Exception as exc:
            print(
                f"demokit: plugin {impl.plugin_name!r} failed to add its commands: {type(exc).__name__}: {exc}",
                file=sys.stderr,
            )


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except InputErrors as e:
        for err in e.errors:
            print(err, file=sys.stderr)
        return 1
    except InputError as e:
        print(e, file=sys.stderr)
        return 1
    except UsageError as e:
        print(f"demokit {args.command}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
