"""demokit's built-in effects, registered through the same entry-point path as any plugin.

Every module in this package lists its effect classes in ``EFFECTS``; the hook below
registers them all, so adding an effect is adding a module. A module that fails to import
is named in the plugin's failure and does not take the other effects down.
"""

from __future__ import annotations

import importlib
import pkgutil

from demokit.hookspecs import hookimpl


def module_names() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


@hookimpl
def register_effects(register):
    failed = []
    for name in module_names():
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except Exception as exc:
            failed.append(f"{name}: {type(exc).__name__}: {exc}")
            continue
        for cls in getattr(module, "EFFECTS", ()):
            register(cls)
    if failed:
        raise ImportError("built-in effect modules failed to import: " + "; ".join(failed))
