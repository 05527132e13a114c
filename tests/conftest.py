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


#: A plugin with one effect, "probe", that declares a parameter of every kind and draws nothing.
PROBE_PLUGIN = """
from demokit import Effect, Param, hookimpl

class Probe(Effect):
    name = "probe"
    params = {
        "level": Param(float, default=0.5, min=0.0, max=1.0),
        "count": Param(int, default=1, min=1, max=9),
        "pos": Param("vec3", default=(0.0, 0.0, 0.0)),
        "kind": Param("choice", default="wave", choices=("wave", "noise")),
        "image": Param("path"),
        "label": Param(str, default=""),
    }
    def draw(self, frame):
        pass

@hookimpl
def register_effects(register):
    register(Probe)
"""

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


@pytest.fixture
def probe_plugin(tmp_path: Path) -> Path:
    """plugins/probe.py in tmp_path: the "probe" effect for scripts written there."""
    path = tmp_path / "plugins" / "probe.py"
    path.parent.mkdir()
    path.write_text(PROBE_PLUGIN)
    return path


@pytest.fixture
def check(
    probe_plugin: Path, capsys: pytest.CaptureFixture[str], write_script: ScriptWriter
) -> Callable[[str], list[str]]:
    """``check(text)``: `demokit check` on a script beside the probe plugin must exit 1 with
    no traceback; its error lines without the ``file:`` prefix every one of them has."""
    from demokit.cli import main  # here, not at the top: the environment above comes first

    def run(text: str) -> list[str]:
        path = write_script(text.lstrip("\n"))
        assert main(["check", str(path)]) == 1
        captured = capsys.readouterr()
        assert "Traceback" not in captured.err + captured.out
        prefix = f"{path}:"
        lines = captured.err.splitlines()
        assert all(line.startswith(prefix) for line in lines), lines
        return [line[len(prefix) :] for line in lines]

    return run


@pytest.fixture
def x_display(request: pytest.FixtureRequest) -> str:
    """DISPLAY of a fresh Xvfb with openbox on it (tests/xserver.py), for real-window tests."""
    import xserver

    return xserver.start(request)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Slow tests (soak, fuzz, real windows, installs, builds) run last, so a quick failure shows first."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is not None)
