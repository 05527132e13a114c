"""The README's two set-up commands, run one after the other in one fresh venv, in both orders.

A regular install followed by an editable one (or the reverse) must leave a working
demokit: numba's cache goes to the user's cache folder, never into site-packages, where
its leftover ``__pycache__`` folders would shadow the editable install as namespace
packages ("unknown effect 'image'; valid effects: (none)").
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: A quick test file for the editable install's "python -m pytest -q" step.
QUICK_TESTS = "tests/test_tempo.py"

pytestmark = pytest.mark.slow


def _copy_checkout(dest: Path) -> Path:
    """The repository's files as a fresh clone would have them (no build/ or egg-info)."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=REPO,
        check=True,
        capture_output=True,
    ).stdout.split(b"\0")
    for name in filter(None, listed):
        src = REPO / os.fsdecode(name)
        if src.is_file():
            (dest / src.relative_to(REPO)).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / src.relative_to(REPO))
    return dest


class Venv:
    """A fresh virtual environment with a user cache folder of its own and no NUMBA_CACHE_DIR."""

    def __init__(self, root: Path, checkout: Path) -> None:
        self.checkout = checkout
        subprocess.run([sys.executable, "-m", "venv", str(root / "venv")], check=True)
        self.bin = root / "venv" / "bin"
        self.env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "VIRTUAL_ENV", "PYTHONPATH")}
        self.env |= {"XDG_CACHE_HOME": str(root / "user-cache"), "PATH": f"{self.bin}{os.pathsep}{os.environ['PATH']}"}
        self.site = Path(self.run("python", "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])").strip())

    def run(self, *cmd: str, cwd: Path | None = None) -> str:
        done = subprocess.run(
            cmd, cwd=cwd or self.checkout, env=self.env, capture_output=True, text=True, timeout=600, check=False
        )
        assert done.returncode == 0, f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stdout}\n{done.stderr}"
        return done.stdout

    def install_and_render(self, folder: Path) -> None:
        """``pip install . && demokit play``, with a short headless render standing in for play:
        to mp4, as the README shows (a plain install includes video)."""
        self.run("pip", "install", "-q", ".")
        folder.mkdir()
        self.run("demokit", "render", "-o", "demo.mp4", "--end", "0.25", "--fps", "20", cwd=folder)
        assert (folder / "demo.mp4").stat().st_size > 1000

    def install_editable_and_test(self) -> None:
        """``pip install -e '.[test]' && python -m pytest -q`` (on one quick test file)."""
        self.run("pip", "install", "-q", "-e", ".[test]")
        self.run("python", "-m", "pytest", "-q", "-p", "no:cacheprovider", QUICK_TESTS)

    def assert_no_numba_cache_in_site_packages(self) -> None:
        found = [p for p in self.site.rglob("*") if p.suffix in (".nbi", ".nbc")]
        assert not found, f"numba cache files inside site-packages: {found[:5]}"

    def assert_demokit_is_the_checkout(self) -> None:
        """The editable install is the one imported: it has __version__ and the built-in effects."""
        script = (
            "import demokit, demokit.plugins as p; "
            "print(demokit.__file__); print(demokit.__version__); print(','.join(sorted(p.registry().effects)))"
        )
        where, version, effects = self.run("python", "-c", script, cwd=self.checkout.parent / "elsewhere").splitlines()
        assert Path(where).resolve() == (self.checkout / "demokit" / "__init__.py").resolve()
        assert version
        assert {"image", "plasma", "scene3d", "tunnel"} <= set(effects.split(","))


@pytest.fixture
def venv(tmp_path) -> Venv:
    (tmp_path / "elsewhere").mkdir()  # a working folder with no demokit/ in it to import by accident
    return Venv(tmp_path, _copy_checkout(tmp_path / "checkout"))


def test_install_then_editable(venv, tmp_path):
    venv.install_and_render(tmp_path / "frames")
    venv.assert_no_numba_cache_in_site_packages()
    assert list((tmp_path / "user-cache" / "demokit" / "numba").rglob("*.nbi")), "numba cached nothing"
    venv.install_editable_and_test()
    venv.assert_demokit_is_the_checkout()


def test_editable_then_install(venv, tmp_path):
    venv.install_editable_and_test()
    venv.assert_demokit_is_the_checkout()
    venv.install_and_render(tmp_path / "frames")
    venv.assert_no_numba_cache_in_site_packages()
    assert not [p for p in venv.checkout.rglob("*") if p.suffix in (".nbi", ".nbc")]
    version = venv.run("python", "-c", "import demokit; print(demokit.__version__)", cwd=tmp_path / "elsewhere")
    assert version.strip()
