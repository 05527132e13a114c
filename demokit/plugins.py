"""The plugin manager: built-in and third-party plugins load through the same path."""

from __future__ import annotations

import functools

import pluggy

from demokit import hookspecs


@functools.cache
def manager() -> pluggy.PluginManager:
    """The process-wide plugin manager with every entry point of group ``demokit`` loaded."""
    pm = pluggy.PluginManager("demokit")
    pm.add_hookspecs(hookspecs)
    pm.load_setuptools_entrypoints("demokit")
    return pm
