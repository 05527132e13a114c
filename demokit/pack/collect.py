"""Find every file a demo script needs, named as they will be inside the archive.

Nothing here re-implements asset lookup: the script is loaded and its effects set up
exactly as play and render do, while :func:`demokit.assets.recording` notes each name
they resolve and the folder it was found in. Archive names are relative to the script's
folder; an ``assets:`` folder keeps its place beside the script, and files found through
``--assets`` folders go to the archive's top level, where the unpacked script finds them
without any option.
"""

from __future__ import annotations

import posixpath
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path

from demokit import __version__, assets, plugins
from demokit.errors import InputErrors
from demokit.pack.imports import check_plugin
from demokit.runner import Runner
from demokit.script import Demo, load_demo


@dataclass
class Collection:
    """What goes into an archive: ``files`` maps archive names to source files.

    ``problems`` holds one line per reason the demo would not play elsewhere; an archive
    is only written when it is empty.
    """

    script: str
    files: dict[str, Path] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    #: ``assets:`` folders of the script (archive names); they exist in the archive even when empty.
    folders: list[str] = field(default_factory=list)
    #: Effect name → where it comes from: ``{"package", "version", "plugin"}`` or ``{"plugin": "plugins/x.py"}``.
    effects: dict[str, dict[str, str]] = field(default_factory=dict)
    #: Installed distributions the demo's effects and plugin files use, with their versions.
    packages: dict[str, str] = field(default_factory=dict)
    #: Installed top-level modules the ``plugins/`` files import (an executable must include them).
    imports: set[str] = field(default_factory=set)


def _inside(path: Path, base: Path) -> str | None:
    """``path`` as an archive name relative to ``base``, or None when it lies outside."""
    try:
        return path.resolve().relative_to(base).as_posix()
    except ValueError:
        return None


def _join(prefix: str, name: str) -> str:
    return posixpath.normpath(posixpath.join(prefix, Path(name).as_posix()))


class _Collector:
    """Turns the recorded lookups of one script into archive names, noting what cannot be packed."""

    def __init__(self, script: Path, asset_folders: Sequence[Path]) -> None:
        self.script = script
        self.base = script.resolve().parent
        self.cli_folders = [Path(a).expanduser().resolve() for a in asset_folders]
        self.out = Collection(script.name, {script.name: script})
        self.prefixes: dict[Path, str] = {self.base: ""}

    def problem(self, message: str) -> None:
        if message not in self.out.problems:
            self.out.problems.append(message)

    def add(self, name: str, source: Path) -> None:
        other = self.out.files.setdefault(name, source)
        if other.resolve() != source.resolve():
            self.problem(f"{self.script}: two files would be {name!r} in the archive: {other} and {source}")

    def script_folders(self, lookups: list[assets.Lookup]) -> None:
        """The script's ``assets:`` folders (the lookups that found a folder) keep their place."""
        for look in lookups:
            if not look.path.is_dir():
                continue
            rel = _inside(look.path, self.base) if look.folder is not None else None
            if rel is None:
                self.problem(
                    f"{self.script}: assets: folder {look.name!r} is outside the script's folder ({look.path}); "
                    "an archive can only hold folders beside the script"
                )
            elif look.path not in self.prefixes:
                self.prefixes[look.path] = rel
                self.out.folders.append(rel)
        for folder in self.cli_folders:
            self.prefixes.setdefault(folder, "")

    def asset_files(self, lookups: list[assets.Lookup]) -> None:
        files = [look for look in lookups if look.path.is_file()]  # missing ones are load errors already
        found = {look.path for look in files if look.folder is not None}
        for look in files:
            if look.folder is None and look.path in found:
                continue  # a path the loader resolved, handed to an effect's setup
            if look.folder is None:
                self.problem(
                    f"{self.script}: {look.name!r} is an absolute path that only exists on this machine; "
                    "name it relative to the script or to an assets folder"
                )
            elif look.folder in self.prefixes:
                name = _join(self.prefixes[look.folder], look.name)
                if name == ".." or name.startswith("../"):
                    self.problem(f"{self.script}: {look.name!r} lies outside the script's folder ({look.path})")
                else:
                    self.add(name, look.path)
        self.check_found_the_same(files)

    def check_found_the_same(self, files: list[assets.Lookup]) -> None:
        """Each name must find the same file in the unpacked archive as it does here."""
        order = [*self.out.folders, ""]
        for look in files:
            if look.folder not in self.prefixes:
                continue
            want = _join(self.prefixes[look.folder], look.name)
            got = next((n for n in (_join(p, look.name) for p in order) if n in self.out.files), want)
            if got != want:
                self.problem(
                    f"{self.script}: {look.name!r} would find {got!r} in the archive instead of {look.path}; "
                    "rename one of the two files"
                )

    def plugin_files(self, registry: plugins.Registry) -> None:
        explained = set()  # plugins whose failure to load a missing import already explains
        for path in plugins.folder_files(self.base):
            name = f"{plugins.FOLDER}/{path.name}"
            self.add(name, path)
            found = check_plugin(path)
            for problem in found.problems:
                self.problem(problem)
                explained.add(name)
            self.out.packages.update(found.packages)
            self.out.imports |= found.modules
        for failure in registry.failures:
            if failure.plugin.startswith(f"{plugins.FOLDER}/") and failure.plugin not in explained:
                self.problem(str(failure))

    def effects(self, demo: Demo) -> None:
        dists = {ep.name: ep.dist for ep in entry_points(group=plugins.GROUP)}
        for clip in demo.clips:
            info = demo.registry.effects[clip.effect]
            dist = dists.get(info.plugin)
            if info.plugin.startswith(f"{plugins.FOLDER}/") or dist is None:
                self.out.effects[clip.effect] = {"plugin": info.plugin}
                continue
            self.out.effects[clip.effect] = {"plugin": info.plugin, "package": dist.name, "version": dist.version}
            if dist.name != "demokit":
                self.out.packages[dist.name] = dist.version
        self.out.packages.setdefault("demokit", __version__)


def collect(script: Path, assets_folders: Sequence[Path] = ()) -> Collection:
    """Load ``script`` as play and render do and list every file it uses; problems instead of errors."""
    # Effects resolve their files against absolute folders: relative names given here
    # would not compare equal to them, and those files would be left out.
    script = Path(script).absolute()
    assets_folders = [Path(folder).absolute() for folder in assets_folders]
    c = _Collector(script, assets_folders)
    registry = plugins.registry(c.base)
    with assets.recording() as lookups:
        try:
            demo = load_demo(script, registry=registry, assets=assets_folders)
            Runner(demo)
        except InputErrors as e:
            c.out.problems += [str(err) for err in e.errors]
            demo = None
    c.script_folders(lookups)
    c.asset_files(lookups)
    c.plugin_files(registry)
    if demo is not None:
        c.effects(demo)
    return c.out
