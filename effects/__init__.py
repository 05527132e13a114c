"""demokit's built-in effects, registered through the same entry-point path as any plugin.

Every module in this package lists its effect classes in ``EFFECTS``; the hook below
registers them all, so adding an effect is adding a module.
"""

from __future__ import annotations

import importlib
import pkgutil

from demokit.hookspecs import hookimpl


def effect_modules():
    names = sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))
    return [importlib.import_module(f"{__name__}.{n}") for n in names]


@hookimpl
def register_effects(register):
    for module in effect_modules():
        for cls in getattr(module, "EFFECTS", ()):
            register(cls)
