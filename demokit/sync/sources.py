"""``.rocket`` track sources in a script: the ``sync:`` file, imports, and per parameter.

- ``sync: demo.rocket`` (or ``sync: {file: demo.rocket, tracks: [extra…], import: […]}``):
  the file the editor's keys are saved to, next to the script. Its keys win over the
  script's own for every track that has keys; it may not exist yet.
- ``import: [{file: old.rocket, match: "tunnel:*"}]``: tracks from other ``.rocket``
  files (or a glob of the player's ``.track`` files) for every parameter whose track name
  matches; read only, never written.
- ``speed: {rocket: old.rocket, track: "intro:speed"}`` as a parameter's value: that
  track (default: the parameter's own name) replaces the script's keys.

A track name that matches no parameter (nor an extra track) is an error at its line in
the ``.rocket`` file, with a did-you-mean.
"""

from __future__ import annotations

import fnmatch
import glob
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from yaml.nodes import MappingNode, Node, ScalarNode

from demokit import assets
from demokit.effect import Param
from demokit.errors import InputError
from demokit.sync import files
from demokit.sync.params import COMPONENTS, RocketParam, RowTrack, Slot, bind, rocket_track, track_names
from demokit.timeline import Clip
from demokit.validate import Checker, did_you_mean

SYNC = ("file", "tracks", "import")
IMPORT = ("file", "match")
PARAM_SOURCE = ("rocket", "track")


@dataclass
class SyncSpec:
    """The script's ``sync:`` entry: where saves go, extra tracks, and the file's keyed tracks."""

    file: Path
    extra: list[str] = field(default_factory=list)
    tracks: dict[str, RowTrack] = field(default_factory=dict)


def is_param_source(node: Node) -> bool:
    """Whether a parameter's value is ``{rocket: FILE, …}``."""
    return isinstance(node, MappingNode) and any(
        isinstance(k, ScalarNode) and k.value == "rocket" for k, _ in node.value
    )


def _keys(track: files.RocketTrack) -> list[tuple[int, float, int]]:
    return [(k.row, k.value, k.type) for k in track.keys]


class Sources:
    """Reads ``.rocket`` sources for one script, each file once, errors into ``ch``."""

    def __init__(self, ch: Checker, folders: Sequence[Path], watch_files: list[Path]) -> None:
        self.ch, self.folders, self.watch_files = ch, folders, watch_files
        self._read: dict[Path, files.RocketFile | None] = {}
        self.warnings: list[str] = []

    def read(self, path: Path) -> files.RocketFile | None:
        if path not in self._read:
            self.watch_files.append(path)
            try:
                self._read[path] = files.read_rocket(path)
            except InputError as e:
                self.ch.errors.append(e)
                self._read[path] = None
        return self._read[path]

    def param(self, node: Node, what: str, spec: Param, name: str, start_beat: float, rows_per_beat: int) -> Any:
        """A parameter's value from ``{rocket: FILE, track: NAME}`` (None after an error)."""
        ch = self.ch
        f = ch.fields(node, what, PARAM_SOURCE, required=("rocket",))
        if f is None or "rocket" not in f:
            return None
        if not spec.animatable:
            ch.error(node, f"{what}: a {spec.type} parameter cannot take Rocket keys; only float, int and vec3 can")
            return None
        path = ch.file(f["rocket"], f"{what} rocket", self.folders)
        wanted = ch.string(f["track"], f"{what} track") if "track" in f else name
        project = self.read(path) if path is not None else None
        if project is None or wanted is None:
            return None
        have = project.by_name()
        names = [f"{wanted}.{c}" for c in COMPONENTS] if spec.type == "vec3" else [wanted]
        slots = [Slot(rocket_track(_keys(have[n]))) if n in have else None for n in names]
        if all(s is None for s in slots):
            at = f["track"] if "track" in f else f["rocket"]
            ch.error(
                at, f"{what}: {project.path} has no track {names[0]!r}" + did_you_mean(names[0], list(have), "tracks")
            )
            return None
        filled = tuple(s or Slot() for s in slots)
        return RocketParam(filled, spec.default, start_beat, rows_per_beat)

    def sync(self, node: Node, base: Path, clips: list[Clip], rows_per_beat: int) -> tuple[SyncSpec | None, list[Clip]]:
        """Read the ``sync:`` entry; the clips with imported and sync-file keys bound."""
        ch = self.ch
        if isinstance(node, ScalarNode):
            f: dict[str, Node] | None = {"file": node}
        else:
            f = ch.fields(node, "sync", SYNC, required=("file",))
        if f is None or "file" not in f:
            return None, clips
        name = ch.string(f["file"], "sync file")
        extra = [ch.string(n, "sync tracks") for n in ch.seq(f["tracks"], "sync tracks") or []] if "tracks" in f else []
        if name is None or None in extra:
            return None, clips
        spec = SyncSpec(assets.resolve(name, [base]), [e for e in extra if e])
        known = track_names(clips, spec.extra)
        imports = (ch.seq(f["import"], "sync import") or []) if "import" in f else []
        for i, item in enumerate(imports):
            clips = self.imported(item, f"sync import {i + 1}", base, clips, known, rows_per_beat)
        if spec.file.exists():
            project = self.read(spec.file)
            if project is not None:
                tracks = self.matching(project, "*", known)
                spec.tracks = {n: t for n, t in tracks.items() if t is not None}
                slots = {n: Slot(t) for n, t in spec.tracks.items()}
                clips = [bind(c, slots, rows_per_beat, sync_file=True) for c in clips]
        else:
            self.warnings.append(f"sync file {spec.file} does not exist yet; the editor's save will create it")
        return spec, clips

    def imported(
        self, node: Node, what: str, base: Path, clips: list[Clip], known: list[str], rows_per_beat: int
    ) -> list[Clip]:
        ch = self.ch
        f = ch.fields(node, what, IMPORT, required=("file",))
        if f is None or "file" not in f:
            return clips
        pattern = ch.string(f["match"], f"{what} match") if "match" in f else "*"
        name = ch.string(f["file"], f"{what} file")
        if name is None or pattern is None:
            return clips
        paths = sorted(Path(p) for p in glob.glob(str(assets.resolve(name, [*self.folders, base]))))
        if not paths:
            ch.error(f["file"], f"{what}: no file matches {name!r}")
            return clips
        slots: dict[str, Slot] = {}
        for path in paths:
            project = self.read(path)
            if project is not None:
                slots.update((n, Slot(t)) for n, t in self.matching(project, pattern, known).items())
        return [bind(c, slots, rows_per_beat) for c in clips]

    def matching(self, project: files.RocketFile, pattern: str, known: list[str]) -> dict[str, RowTrack | None]:
        """The project's tracks whose names match ``pattern``; a match that names no track is an error."""
        out: dict[str, RowTrack | None] = {}
        for track in project.tracks:
            if not fnmatch.fnmatchcase(track.name, pattern):
                continue
            if track.name not in known:
                self.ch.errors.append(
                    InputError(
                        f"track {track.name!r} matches no parameter of the script"
                        + did_you_mean(track.name, known, "track names"),
                        project.path,
                        track.line or None,
                        track.column or None,
                    )
                )
                continue
            out[track.name] = rocket_track(_keys(track))
        return out
