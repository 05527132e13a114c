"""Hook specifications: the points where plugins extend demokit."""

import pluggy

hookspec = pluggy.HookspecMarker("demokit")
hookimpl = pluggy.HookimplMarker("demokit")


@hookspec
def register_effects(register):
    """Register effect classes.

    :param register: call ``register(EffectClass)`` once per effect.
    """


@hookspec
def register_importers(register):
    """Register scene/animation importers for ``demokit convert``.

    :param register: call ``register(ImporterClass)`` once per importer.
    """


@hookspec
def register_commands(subparsers):
    """Add subcommands to the ``demokit`` command line.

    :param subparsers: the argparse subparsers object; add a parser and set
        ``func=callable(args) -> int`` on it with ``set_defaults``.
    """
