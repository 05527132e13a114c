"""Headless settings (made before anything imports pygame or numba) and the fixtures tests share."""

import os
import tempfile
import textwrap
from collections.abc import Callable

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(tempfile.gettempdir(), "demokit-test-numba-cache"))

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture
def shared_data() -> Path:
    """The real 1993-1998 files in ../shared/data; tests that need them skip without it."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"real sample files not found at {SHARED_DATA}")
    return SHARED_DATA


ScriptWriter = Callable[..., Path]


@pytest.fixture
def write_script(tmp_path: Path) -> ScriptWriter:
    """``write_script(text, name="demo.yaml")``: the dedented text as a file in tmp_path.

    Its mtime is pushed a second past the previous one, so a rewrite always looks like a
    newer save to the player's watcher, even within the file system's timestamp step.
    """

    def write(text: str, name: str = "demo.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        os.utime(path, ns=(path.stat().st_mtime_ns + 10**9,) * 2)
        return path

    return write


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Slow tests (soak, fuzz, real windows, installs, builds) run last, so a quick failure shows first."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is not None)
