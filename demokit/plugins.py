"""The plugin manager and the effect registry: built-in and third-party plugins, one path.

Plugins are modules with ``@hookimpl`` functions (see :mod:`demokit.hookspecs`). They come
from entry points of group ``demokit`` (demokit's own effects are the entry point
``builtin = demokit_effects``) and from ``*.py`` files in a ``plugins/`` folder next to a
script. ``DEMOKIT_LOAD_PLUGINS`` (comma-separated entry point names) limits which
installed plugins load; ``builtin`` always loads, so an empty value means "built-ins only".
A plugin that fails to import, to validate (``check_pending``) or to register is recorded
as a :class:`PluginFailure` naming it, and the others load as usual.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import sys
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType
from typing import Any

import pluggy

from demokit import hookspecs
from demokit.effect import Effect, Param

#: What plugin code may raise that demokit reports as that plugin's fault instead of dying:
#: any error, and ``sys.exit()`` (never a silent exit); KeyboardInterrupt still stops demokit.
PLUGIN_FAULTS = (Exception, SystemExit)

GROUP = "demokit"
ENV = "DEMOKIT_LOAD_PLUGINS"
BUILTIN = "builtin"
FOLDER = "plugins"


@dataclass(frozen=True)
class PluginFailure:
    """A plugin that did not load: its name, where it came from, and why."""

    plugin: str
    origin: str
    error: str

    def __str__(self) -> str:
        return f"plugin {self.plugin!r} ({self.origin}) failed to load: {self.error}"


@dataclass(frozen=True)
class EffectInfo:
    """A registered effect: its class, the plugin that registered it, and that plugin's origin."""

    name: str
    cls: type[Effect]
    plugin: str
    origin: str


@dataclass
class Registry:
    """Every effect by name, plus the plugins that failed along the way."""

    effects: dict[str, EffectInfo] = field(default_factory=dict)
    failures: list[PluginFailure] = field(default_factory=list)


@dataclass
class _Loaded:
    pm: pluggy.PluginManager
    plugins: list[tuple[str, Any, str]]  # (name, module, origin), in load order
    failures: list[PluginFailure]


def _new_manager() -> pluggy.PluginManager:
    pm = pluggy.PluginManager(GROUP)
    pm.add_hookspecs(hookspecs)
    return pm


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _add(pm: pluggy.PluginManager, name: str, plugin: Any) -> None:
    """Register one plugin and validate its hooks; on failure leave the manager as it was."""
    pm.register(plugin, name=name)
    try:
        pm.check_pending()
    except Exception:
        pm.unregister(plugin)
        raise


def allowed() -> set[str] | None:
    """Entry point names ``DEMOKIT_LOAD_PLUGINS`` allows (``None``: all of them)."""
    value = os.environ.get(ENV)
    if value is None:
        return None
    return {n.strip() for n in value.split(",") if n.strip()} | {BUILTIN}


@functools.cache
def _entry_point_plugins() -> _Loaded:
    pm = _new_manager()
    loaded = _Loaded(pm, [], [])
    names = allowed()
    for ep in sorted(entry_points(group=GROUP), key=lambda e: (e.name != BUILTIN, e.name)):
        if names is not None and ep.name not in names:
            continue
        origin = f"{ep.dist.name} {ep.dist.version}" if ep.dist else ep.value
        try:
            module = ep.load()
            _add(pm, ep.name, module)
        except PLUGIN_FAULTS as exc:
            loaded.failures.append(PluginFailure(ep.name, origin, _describe(exc)))
            continue
        loaded.plugins.append((ep.name, module, origin))
    return loaded


def manager() -> pluggy.PluginManager:
    """The process-wide plugin manager holding every installed (allowed) plugin."""
    return _entry_point_plugins().pm


def _load_file(path: Path) -> ModuleType:
    """Execute a plugin file afresh (so an edited file is picked up on reload)."""
    tag = hashlib.sha1(str(path.parent.resolve()).encode()).hexdigest()[:8]
    name = f"_demokit_plugin_{tag}_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def folder_files(script_dir: Path | None) -> list[Path]:
    """The plugin files in ``plugins/`` next to a script (watched for hot reload)."""
    if script_dir is None or not (Path(script_dir) / FOLDER).is_dir():
        return []
    return sorted(p for p in (Path(script_dir) / FOLDER).glob("*.py") if not p.name.startswith("_"))


def _check_effect(cls: Any) -> None:
    if not (isinstance(cls, type) and issubclass(cls, Effect)):
        raise TypeError(f"register() expects an Effect subclass, got {cls!r}")
    if not isinstance(cls.name, str) or not cls.name.isidentifier():
        raise TypeError(f"effect class {cls.__name__} needs a name that is an identifier, got {cls.name!r}")
    bad = [k for k, v in cls.params.items() if not isinstance(v, Param)]
    if bad:
        raise TypeError(f"effect {cls.name!r}: parameters {', '.join(bad)} are not Param(...) declarations")


def _register_from(registry: Registry, pm: pluggy.PluginManager, name: str, plugin: Any, origin: str) -> None:
    """Call one plugin's ``register_effects`` and keep what it registered before any error.

    A hook that registers some effects and then raises (a package whose one module is
    broken) keeps the good ones; the error is still reported as the plugin's failure.
    """
    found: list[type[Effect]] = []

    def register(cls: Any) -> None:
        _check_effect(cls)
        found.append(cls)

    try:
        for impl in pm.hook.register_effects.get_hookimpls():
            if impl.plugin is plugin:
                impl.function(*[{"register": register}[a] for a in impl.argnames])
    finally:
        for cls in found:
            if cls.name in registry.effects:
                other = registry.effects[cls.name]
                raise ValueError(
                    f"effect {cls.name!r} is already registered by plugin {other.plugin!r} ({other.origin})"
                )
        for cls in found:
            registry.effects[cls.name] = EffectInfo(cls.name, cls, name, origin)


def registry(script_dir: str | Path | None = None) -> Registry:
    """Every effect from installed plugins, plus those in ``plugins/`` next to a script."""
    loaded = _entry_point_plugins()
    result = Registry(failures=list(loaded.failures))
    pm = _new_manager()
    plugins = []
    for name, module, origin in loaded.plugins:
        pm.register(module, name=name)
        plugins.append((name, module, origin))
    for path in folder_files(Path(script_dir) if script_dir is not None else None):
        name, origin = f"{FOLDER}/{path.name}", str(path)
        try:
            module = _load_file(path)
            _add(pm, name, module)
        except PLUGIN_FAULTS as exc:
            result.failures.append(PluginFailure(name, origin, _describe(exc)))
            continue
        plugins.append((name, module, origin))
    for name, module, origin in plugins:
        try:
            _register_from(result, pm, name, module, origin)
        except PLUGIN_FAULTS as exc:
            result.failures.append(PluginFailure(name, origin, _describe(exc)))
    return result


def reset() -> None:
    """Forget the loaded entry points (after installing a plugin, or in tests)."""
    _entry_point_plugins.cache_clear()
