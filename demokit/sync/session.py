"""The player's side of a live GNU Rocket session, advanced once per frame.

:meth:`Session.bind` points every parameter track of a loaded demo at the session's
slots (before the editor connects they hold the ``sync:`` file's keys, so the demo plays
from its files). :meth:`Session.update` runs at the start of each frame: it reports the
player's row, then takes what the editor sent since the last frame: keys (the changed
tracks are rebuilt once, so the frame drawn next shows them), rows (a frame-exact seek),
pause, and save (the editor's keys are written to the ``sync:`` file, atomically; the
YAML is never touched). Nothing here blocks; a bad message is a warning.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from demokit.sync import client as net
from demokit.sync import files, protocol
from demokit.sync.params import Slot, bind, rocket_track, track_names

if TYPE_CHECKING:
    from demokit.player import Player
    from demokit.script import Demo

_EPS = 1e-9


class Session:
    """Tracks shared between the editor and the player (see the module docstring)."""

    def __init__(self, client: net.Client, log: Callable[[str], None], warn: Callable[[str], None]) -> None:
        self.client, self.log, self.warn = client, log, warn
        self.slots: dict[str, Slot] = {}
        self.keys: dict[str, dict[int, tuple[float, int]]] = {}
        self.names: list[str] = []
        self.requested: list[str] = []
        self.sync_file: Path | None = None
        self._rows = 1
        self._last_row: int | None = None
        self._told_missing = False

    def bind(self, demo: Demo) -> Demo:
        """Read ``demo``'s parameter tracks from the session's slots; ask the editor for new ones."""
        extra = demo.sync.extra if demo.sync else []
        self.names = track_names(demo.clips, extra)
        self.sync_file = demo.sync.file if demo.sync else None
        self._rows = max(1, math.ceil(demo.tempo.rows(demo.duration)))
        for name in self.names:
            if name in self.slots:
                continue
            self.keys[name] = {}
            if self.client.connected:  # the editor holds the keys: start from its answer
                self.slots[name] = Slot()
                self._request(name)
            else:
                self.slots[name] = Slot(demo.sync.tracks.get(name) if demo.sync else None)
        demo.clips = [bind(c, self.slots, demo.tempo.rows_per_beat) for c in demo.clips]
        return demo

    def _request(self, name: str) -> None:
        self.requested.append(name)
        self.client.send(protocol.get_track(name))

    def update(self, player: Player) -> None:
        """Once per frame: report the row, then apply what the editor sent."""
        tempo = player.demo.tempo
        if self.client.connected:
            row = self._row(player)
            if row != self._last_row and row >= 0:
                self.client.send(protocol.set_row(row))
                self._last_row = row
        dirty: set[str] = set()
        problems: dict[str, int] = {}
        for event in self.client.poll():
            if isinstance(event, net.Connected):
                self._connected(event, dirty)
            elif isinstance(event, net.Disconnected):
                self._disconnected(event)
            elif isinstance(event, protocol.SetRow):
                player.seek(tempo.seconds_at_row(event.row), "rocket row")
                self._last_row = self._row(player)  # the row shown (clamped to the demo): no echo
            elif isinstance(event, protocol.Pause):
                if event.paused != player.paused:
                    player.handle("space")
            elif isinstance(event, protocol.SaveTracks):
                self.save()
            else:
                problem = self._edit(event, dirty)
                if problem:
                    problems[problem] = problems.get(problem, 0) + 1
        for name in dirty:
            self.slots[name].track = rocket_track((r, v, k) for r, (v, k) in self.keys[name].items())
        for problem, count in problems.items():
            self.warn(f"rocket: {problem}; ignored" + (f" ({count} messages)" if count > 1 else ""))

    @staticmethod
    def _row(player: Player) -> int:
        return math.floor(player.demo.tempo.rows(player.clock.time()) + _EPS)

    def _connected(self, event: net.Connected, dirty: set[str]) -> None:
        self.log(f"rocket: connected to the editor at {event.address}; it holds the keys now")
        self._told_missing, self._last_row, self.requested = False, None, []
        for name in self.names:
            self.keys[name] = {}
            dirty.add(name)
            self._request(name)

    def _disconnected(self, event: net.Disconnected) -> None:
        if event.malformed:
            self.warn(f"rocket: warning: {event.reason}; dropped the connection, reconnecting")
        elif not event.attempt:
            self.log(f"rocket: the editor went away ({event.reason}); playing on with its keys, reconnecting")
        elif not self._told_missing:
            self.log(
                f"rocket: no editor at {self.client.address} ({event.reason}); "
                "playing from the script's files, connecting when one starts"
            )
        self._told_missing = True

    def _edit(self, event: protocol.SetKey | protocol.DeleteKey, dirty: set[str]) -> str | None:
        """Apply SET_KEY / DELETE_KEY; a problem's description when it cannot be applied."""
        if not 0 <= event.track < len(self.requested):
            return f"a key for track number {event.track}, but only {len(self.requested)} tracks were asked for"
        name = self.requested[event.track]
        if isinstance(event, protocol.SetKey):
            if event.type >= len(protocol.KEY_TYPES) or not math.isfinite(event.value):
                return f"a key on {name!r} with interpolation {event.type} and value {event.value}"
            self.keys[name][event.row] = (event.value, event.type)
        else:
            self.keys[name].pop(event.row, None)
        dirty.add(name)
        return None

    def save(self) -> None:
        """SAVE_TRACKS: the editor's keys for every track of the demo, into the ``sync:`` file."""
        if self.sync_file is None:
            self.warn("rocket: the editor saved, but the script has no 'sync:' file to keep its keys in; add one")
            return
        tracks = {n: sorted((r, v, k) for r, (v, k) in self.keys[n].items()) for n in self.names}
        try:
            files.write_rocket(self.sync_file, tracks, self._rows)
        except OSError as e:
            self.warn(f"rocket: cannot save {self.sync_file}: {e.strerror or e}")
            return
        self.log(f"rocket: saved {sum(map(len, tracks.values()))} keys on {len(tracks)} tracks to {self.sync_file}")

    def close(self) -> None:
        self.client.close()
