"""Build a one-folder executable of a packed demo with PyInstaller.

The folder holds one program plus its ``_internal`` files: Python, numpy, numba/llvmlite,
SDL (pygame-ce), demokit, the demo archive and, with ``video``, imageio-ffmpeg's ffmpeg
(170 MB) for ``--render OUT.mp4``. The packages are copied under their import names
first: PyInstaller cannot see through an editable install that maps a folder to another
package name (``effects/`` → ``demokit_effects``).
"""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from demokit import atomic
from demokit.errors import InputError
from demokit.pack import app
from demokit.pack.archive import archive_bytes
from demokit.pack.collect import Collection
from demokit.pack.imports import distributions

#: demokit's own packages (the effects are loaded through an entry point, so nothing imports them).
PACKAGES = ("demokit", "demokit_effects")


def _pyinstaller() -> None:
    if importlib.util.find_spec("PyInstaller") is None:
        raise InputError("--exe needs PyInstaller: pip install 'demokit[ship]'")


def _top_level_modules(dist: str) -> list[str]:
    """The importable top-level names a distribution installs (its plugin modules)."""
    return sorted(m for m, dists in distributions().items() if dist in dists)


def _copy_sources(modules: list[str], into: Path) -> None:
    """Copy each importable module or package to ``into/<import name>`` for PyInstaller's analysis."""
    into.mkdir(exist_ok=True)
    for module in modules:
        spec = importlib.util.find_spec(module)
        if spec is None:
            continue
        if spec.submodule_search_locations:
            folder = Path(next(iter(spec.submodule_search_locations)))
            shutil.copytree(folder, into / module, ignore=shutil.ignore_patterns("__pycache__"), dirs_exist_ok=True)
        elif spec.origin and spec.origin.endswith(".py"):
            shutil.copy2(spec.origin, into / f"{module}.py")


def _effect_packages(collection: Collection) -> list[str]:
    """Installed plugin distributions (other than demokit) whose effects the demo uses."""
    return sorted({o["package"] for o in collection.effects.values() if o.get("package", "demokit") != "demokit"})


def pyinstaller_args(name: str, archive: Path, work: Path, collection: Collection, video: bool) -> list[str]:
    """PyInstaller's command line for the program ``name`` playing ``archive``."""
    packages = _effect_packages(collection)
    plugin_modules = [m for dist in packages for m in _top_level_modules(dist)]
    _copy_sources([*PACKAGES, *plugin_modules], work / "src")
    args = [
        sys.executable, "-m", "PyInstaller", str(Path(app.__file__)),
        "--name", name, "--onedir", "--noconfirm", "--log-level", "WARN",
        "--distpath", str(work / "dist"), "--workpath", str(work / "build"), "--specpath", str(work),
        "--paths", str(work / "src"),
        "--add-data", f"{archive}{':' if sys.platform != 'win32' else ';'}.",
        "--collect-submodules", "demokit", "--collect-submodules", "demokit_effects",
        "--copy-metadata", "demokit",
        "--exclude-module", "tkinter", "--exclude-module", "PyInstaller", "--exclude-module", "pytest",
    ]  # fmt: skip
    if video:
        if importlib.util.find_spec("imageio_ffmpeg") is None:
            raise InputError("--video needs imageio-ffmpeg: pip install 'demokit[video]'")
        args += ["--collect-all", "imageio_ffmpeg"]
    else:
        args += ["--exclude-module", "imageio_ffmpeg"]
    for dist in packages:  # entry points need their metadata; nothing imports their modules
        args += ["--copy-metadata", dist]
    for module in plugin_modules:
        args += ["--collect-submodules", module]
    for module in sorted(collection.imports):  # imported by plugins/ files, which are loaded from the archive
        args += ["--hidden-import", module]
    return args


def build(collection: Collection, name: str, output: Path, video: bool = False) -> Path:
    """Build ``output/`` holding the executable ``name`` that plays ``collection``; the executable's path."""
    _pyinstaller()
    with tempfile.TemporaryDirectory(prefix="demokit-exe-") as tmp:
        work = Path(tmp)
        (work / app.ARCHIVE).write_bytes(archive_bytes(collection))
        proc = subprocess.run(
            pyinstaller_args(name, work / app.ARCHIVE, work, collection, video), capture_output=True, text=True
        )
        if proc.returncode != 0:
            lines = [line for line in proc.stderr.splitlines() if line.strip()]
            raise InputError(f"PyInstaller failed: {lines[-1] if lines else f'exit code {proc.returncode}'}")
        new = atomic.folder_beside(output)  # swapped in complete: a failure keeps an earlier build
        shutil.copytree(work / "dist" / name, new, symlinks=True, dirs_exist_ok=True)
        atomic.swap_folder(new, output)
    return output / (name + (".exe" if sys.platform == "win32" else ""))
