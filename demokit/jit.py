"""The numba flags every kernel uses, and where their compiled code is cached.

Kernels are compiled once and cached on disk (``cache=True``) so a second process starts
in well under a second. The cache lives in the user's cache folder (platformdirs, which
honours ``$XDG_CACHE_HOME``), never next to the installed modules: numba's default puts
``__pycache__/*.nbi``/``*.nbc`` into site-packages, which may be read-only, and whose
leftover folders shadow a later editable install as namespace packages.
``NUMBA_CACHE_DIR`` still wins when set (tests point it at a temp dir).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import platformdirs

ENV = "NUMBA_CACHE_DIR"


def cache_dir() -> Path:
    """The folder numba caches demokit's kernels in: ``$NUMBA_CACHE_DIR``, else the user's cache."""
    chosen = os.environ.get(ENV)
    if chosen:
        return Path(chosen)
    path = Path(platformdirs.user_cache_dir("demokit", appauthor=False)) / "numba"
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:  # no writable home (a service account): a private temp folder, still not site-packages
        path = Path(tempfile.gettempdir()) / f"demokit-numba-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
    return path


def _point_numba_at_cache() -> None:
    """Set the cache folder before any kernel is decorated (numba reads it per decorated function).

    The environment variable also reaches worker processes; ``config.CACHE_DIR`` covers a numba
    that was imported before demokit.
    """
    os.environ[ENV] = str(cache_dir())
    from numba.core import config

    config.CACHE_DIR = os.environ[ENV]  # type: ignore[attr-defined]  # set by numba at run time


_point_numba_at_cache()

from numba import njit  # noqa: E402  (after the cache folder is chosen)
from numba.core.event import Event, Listener, install_listener  # noqa: E402  (likewise)

#: Decorator for pixel kernels: nopython, cached, fastmath off (bit-exact coverage needs
#: IEEE arithmetic), error model numpy (no Python exceptions for division by zero).
kernel = njit(cache=True, nogil=True, error_model="numpy")


class _CompileListener(Listener):
    def __init__(self, on_compile: Callable[[str], None]) -> None:
        self.on_compile = on_compile
        self.count = 0

    def on_start(self, event: Event) -> None:
        self.count += 1
        self.on_compile(event.data["dispatcher"].py_func.__name__)

    def on_end(self, event: Event) -> None:
        pass


class _LockListener(Listener):
    def __init__(self) -> None:
        self.count = 0

    def on_start(self, event: Event) -> None:
        self.count += 1

    def on_end(self, event: Event) -> None:
        pass


@contextmanager
def watch_compiles(on_compile: Callable[[str], None] = lambda name: None) -> Iterator[_CompileListener]:
    """Count (and report by name) the kernels numba really compiles inside the block.

    Kernels loaded from the cache do not count: numba signals a compile only on a cache miss,
    which is how "first run only" progress shows up on the first run and never after it.
    """
    listener = _CompileListener(on_compile)
    with install_listener("numba:compile", listener):
        yield listener


@contextmanager
def watch_compiles_or_loads() -> Iterator[_LockListener]:
    """Count numba's compiler-lock entries inside the block: every compile *and* every cache load
    (what a prepared demo must no longer do once its clock runs)."""
    listener = _LockListener()
    with install_listener("numba:compiler_lock", listener):
        yield listener
