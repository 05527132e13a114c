"""The play loop: keys, a clock, hot reload, and the frame at the clock's time.

:class:`Player` is one demo being played. :meth:`Player.step` is one iteration (check the
files, handle key names, read the clock, render, present) and needs no window, so a test
drives it with a :class:`~demokit.clock.FixedClock` and compares its frames with the
renderer's. The frame comes from ``Runner.render(t, fb)`` exactly as ``demokit render``
draws it; only the overlay and the error box are drawn on the screen above it.

Hot reload keeps the last good version: a script that fails to load, or an effect that
fails to set up or draw, leaves the previous demo running and shows the error on screen
until a save fixes it. Every key action is logged as one line (``pause t=3.2166``) with
the time written exactly (``repr``), so a script watching stdout knows what is shown.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from demokit.audio import overlay as audio_overlay
from demokit.clock import Clock, open_clock
from demokit.errors import InputError, InputErrors
from demokit.framebuffer import Framebuffer
from demokit.runner import Runner
from demokit.script import Demo, load_demo

#: Seconds between checks of the watched files for changes.
WATCH_INTERVAL = 0.25
#: One frame step (``,``/``.``) when the clock has no frame rate of its own.
FRAME_STEP = 1.0 / 60.0
_EPS = 1e-9

ClockFactory = Callable[[Demo, float], Clock]


def _music_clock(demo: Demo, t: float) -> Clock:
    return open_clock(demo.music, t, demo.tempo)


def _error_lines(error: Exception) -> list[str]:
    if isinstance(error, InputErrors):
        return [str(e) for e in error.errors]
    if isinstance(error, InputError):
        return [str(error)]
    return [f"{type(error).__name__}: {error}"]


def _snapshot(paths: Sequence[Path]) -> dict[Path, tuple[int, int] | None]:
    """(mtime, size) of each file, None for a missing one: what "changed on disk" compares."""
    out: dict[Path, tuple[int, int] | None] = {}
    for p in paths:
        try:
            st = p.stat()
            out[p] = (st.st_mtime_ns, st.st_size)
        except OSError:
            out[p] = None
    return out


def grid_step(t: float, tempo, direction: int, bar: bool = False) -> float:
    """The next (direction +1) or previous (-1) whole beat, or bar, from time ``t``."""
    unit = tempo.beats_per_bar if bar else 1
    pos = tempo.beats(t) / unit
    target = math.floor(pos + _EPS) + 1 if direction > 0 else math.ceil(pos - _EPS) - 1
    return tempo.seconds(target * unit)


@dataclass(frozen=True)
class Loop:
    """A clip whose time range the player repeats (key L)."""

    name: str
    start: float
    end: float


class Player:
    """One demo being played (see the module docstring).

    ``display`` may be None (headless). ``load(path)`` loads the script again on a reload
    (``load_demo`` by default; the command passes its ``--assets``). ``clock_for(demo, t)``
    makes the clock (music by default); ``frame_step`` is what ``,`` and ``.`` move; ``watch_interval`` 0 checks the
    files every step; ``log`` gets one line per key action.
    """

    def __init__(
        self,
        demo: Demo,
        *,
        display=None,
        start: float = 0.0,
        load: Callable[[Path], Demo] = load_demo,
        clock_for: ClockFactory = _music_clock,
        frame_step: float = FRAME_STEP,
        watch_interval: float = WATCH_INTERVAL,
        log: Callable[[str], None] = print,
        now: Callable[[], float] = time.monotonic,
    ) -> None:
        self.demo = demo
        self.runner = Runner(demo)
        self.display = display
        self.load, self.clock_for, self.frame_step, self.log, self.now = load, clock_for, frame_step, log, now
        self.watch_interval = watch_interval
        self.fb = Framebuffer(demo.width, demo.height)
        self.clock = clock_for(demo, start)
        self._music_stamp = self._stamp(demo.music)
        self.t = self.clock.time()
        self.overlay = False
        self.loop: Loop | None = None
        self.reload_errors: list[str] = []
        self.draw_errors: list[str] = []
        self.fps = 0.0
        self._watched = _snapshot(demo.watch_files)
        self._next_check = now() + watch_interval
        self._last_step: float | None = None

    @property
    def paused(self) -> bool:
        return self.clock.paused

    @property
    def errors(self) -> list[str]:
        """What the error box shows: the last failed reload's errors, then a failed draw's."""
        return self.reload_errors + self.draw_errors

    # -- one iteration --------------------------------------------------------------
    def step(self, events: Sequence[str] = ()) -> bool:
        """Check for changed files, handle key names, render and present. False: quit."""
        now = self.now()
        if self._last_step is not None and now > self._last_step:
            self.fps += (1.0 / (now - self._last_step) - self.fps) * (0.1 if self.fps else 1.0)
        self._last_step = now
        if now >= self._next_check:
            self._next_check = now + self.watch_interval
            if _snapshot(list(self._watched)) != self._watched:
                self.reload()
        for name in events:
            if not self.handle(name):
                return False
        self.t = self._current_time()
        self._draw()
        return True

    def _current_time(self) -> float:
        t = self.clock.time()
        if self.loop and not (self.loop.start <= t < self.loop.end):
            t = self.clock.seek(self.loop.start)
        elif not self.loop and t >= self.demo.duration > 0 and not self.clock.paused:
            t = self.clock.seek(max(0.0, self.demo.duration - self.frame_step))
            self.clock.pause()
            self._say("end", t)
        return t

    def _draw(self) -> None:
        try:
            self.runner.render(self.t, self.fb)
            self.draw_errors = []
        except Exception as e:  # an effect's bug while editing: show it, keep playing
            self.draw_errors = _error_lines(e)
        if self.display is not None:
            self.display.present(
                self.fb.pixels,
                self.fb.palette,
                self.overlay_lines() if self.overlay else None,
                self.errors or None,
                audio_overlay.painter(self.demo.audio, self.t) if self.overlay else None,
            )

    def overlay_lines(self) -> list[str]:
        """Time, bar:beat, tempo, fps, state and the active clips."""
        tempo = self.demo.tempo
        bar, beat = tempo.bar_beat(self.t)
        state = "paused" if self.paused else "playing"
        if self.loop:
            state += f", looping {self.loop.name} {self.loop.start:.2f}-{self.loop.end:.2f}s"
        return [
            f"{self.t:8.3f}s   bar {bar}:{beat:05.2f}   {tempo.bpm_at(self.t):g} bpm",
            f"{self.fps:5.1f} fps   {state}",
            "clips: " + (", ".join(self.runner.active(self.t)) or "-"),
        ]

    # -- keys ------------------------------------------------------------------
    def handle(self, name: str) -> bool:
        """Act on one key name (see docs/player.md). False means quit."""
        base = name.rsplit("+", 1)[-1] if len(name) > 1 else name
        shift = "shift+" in name
        if base in ("quit", "escape"):
            return False
        if base == "space":
            (self.clock.resume if self.paused else self.clock.pause)()
            self._say("play" if not self.paused else "pause")
        elif base in ("left", "right"):
            t = grid_step(self.clock.time(), self.demo.tempo, 1 if base == "right" else -1, bar=shift)
            self._seek(t)
        elif base in (",", "."):
            self.clock.pause()
            self._seek(self.clock.time() + (self.frame_step if base == "." else -self.frame_step), "frame")
        elif base == "l":
            self._toggle_loop()
        elif base == "f11" or name == "alt+return":
            if self.display is not None:
                self.display.toggle_fullscreen()
        elif base == "tab":
            self.overlay = not self.overlay
        elif base == "r":
            self.reload()
        return True

    def _seek(self, t: float, what: str = "seek") -> None:
        t = min(max(t, 0.0), max(self.demo.duration - self.frame_step, 0.0))
        if self.loop and not (self.loop.start <= t < self.loop.end):
            self.loop = None
        self.t = self.clock.seek(t)
        self._say(what, self.t)

    def _toggle_loop(self) -> None:
        if self.loop:
            self.loop = None
            self._say("loop off")
            return
        t = self.clock.time()
        active = [c for c in self.demo.clips if c.start <= t < c.end]
        if not active:
            self._say("loop: no clip")
            return
        clip = max(active, key=lambda c: (c.layer, c.start))
        self.loop = Loop(clip.name, clip.start, clip.end)
        self._say(f"loop {clip.name}")

    def _say(self, what: str, t: float | None = None) -> None:
        t = self.clock.time() if t is None else t
        bar, beat = self.demo.tempo.bar_beat(t)
        self.log(f"{what} t={t!r} bar={bar}:{beat:g}")

    # -- hot reload ----------------------------------------------------------------
    def reload(self) -> bool:
        """Load the script again; on any error keep the running version and show why."""
        old = self.demo
        try:
            demo = self.load(old.path)
            runner = Runner(demo)
            fb = Framebuffer(demo.width, demo.height)
            runner.render(self.clock.time(), fb)
        except Exception as e:  # a broken save must never stop the show
            self.reload_errors = _error_lines(e)
            self._watched = _snapshot(list(self._watched))  # retry only after the next save
            for line in self.reload_errors:
                self.log(f"reload failed: {line}")
            return False
        self.demo, self.runner, self.fb, self.reload_errors = demo, runner, fb, []
        self._watched = _snapshot(demo.watch_files)
        if self.loop:
            clip = next((c for c in demo.clips if c.name == self.loop.name), None)
            self.loop = Loop(clip.name, clip.start, clip.end) if clip else None
        if demo.music != old.music or self._stamp(demo.music) != self._music_stamp:
            self._restart_clock()
        if self.display is not None:
            self.display.set_picture(demo.width, demo.height, demo.pixel_aspect)
        self.log(f"reloaded {demo.path}")
        return True

    @staticmethod
    def _stamp(music: Path | None) -> tuple[int, int] | None:
        return None if music is None else _snapshot([music])[music]

    def _restart_clock(self) -> None:
        """New music (another file, or the same one saved again): reopen it at the same time."""
        t, paused = self.clock.time(), self.clock.paused
        self.clock.close()
        self.clock = self.clock_for(self.demo, t)
        self._music_stamp = self._stamp(self.demo.music)
        if paused:
            self.clock.pause()

    def close(self) -> None:
        self.clock.close()


def play(
    demo: Demo,
    *,
    fullscreen: bool = True,
    scale: int | None = None,
    start: float = 0.0,
    load: Callable[[Path], Demo] = load_demo,
) -> int:
    """Play ``demo`` in a window until Esc (raises NoDisplayError without a screen)."""
    from demokit.display import Display

    display = Display(demo.width, demo.height, demo.pixel_aspect, fullscreen=fullscreen, scale=scale, title=demo.title)
    try:
        player = Player(demo, display=display, start=start, load=load, log=lambda line: print(line, flush=True))
        player.log(
            f"start t={player.t!r} screen={display.size[0]}x{display.size[1]} scale={display.layout.sx}x{display.layout.sy}"
        )
        period = 1.0 / display.refresh_rate
        deadline = time.monotonic()
        try:
            while player.step(display.poll()):
                deadline = max(deadline + period, time.monotonic() - period)
                time.sleep(max(0.0, deadline - time.monotonic()))
        finally:
            player.close()
    finally:
        display.close()
    return 0
