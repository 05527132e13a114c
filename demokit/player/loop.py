"""The play loop: keys, a clock, hot reload, and the frame at the clock's time.

:class:`Player` is one demo being played. :meth:`Player.step` is one iteration (check the
files, handle key names, read the clock, render, present) and needs no window, so a test
drives it with a :class:`~demokit.player.clock.FixedClock` and compares its frames with the
renderer's. The frame comes from ``Runner.render(t, fb)`` exactly as ``demokit render``
draws it; only the overlay and the error box are drawn on the screen above it.

Hot reload keeps the last good version: a script that fails to load, or an effect that
fails to set up or draw, leaves the previous demo running and shows the error on screen
until a save fixes it. A reload counts as good only once its frames draw: it is drawn at
the current time and at each clip's start, middle and end before it replaces the running
version, and the version it replaced is kept, so a draw that fails later still (at a time
those checks missed) swaps the last good version back in. A plugin's ``sys.exit()`` is
such a failure too, never the player's exit.

:func:`play` prepares every kernel the script needs before the music starts (a progress
bar in the window and on the terminal when numba really compiles: the first run only).
Every key action is logged as one line (``pause t=3.2166``) with the time written exactly
(``repr``), so a script watching stdout knows what is shown.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from demokit import warmup
from demokit.audio import overlay as audio_overlay
from demokit.errors import InputError, InputErrors
from demokit.framebuffer import Framebuffer
from demokit.player.clock import Clock, open_clock
from demokit.plugins import PLUGIN_FAULTS
from demokit.runner import Runner, sample_times
from demokit.script import Demo, load_demo

#: Seconds between checks of the watched files for changes.
WATCH_INTERVAL = 0.25
#: One frame step (``,``/``.``) when the clock has no frame rate of its own.
FRAME_STEP = 1.0 / 60.0
#: PgUp within this many seconds after a marker goes to the one before it, not back to it.
MARKER_GRACE = 0.5
_EPS = 1e-9

ClockFactory = Callable[[Demo, float], Clock]


def _music_clock(demo: Demo, t: float) -> Clock:
    return open_clock(demo.music, t, demo.tempo)


def _error_lines(error: BaseException) -> list[str]:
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


def marker_at(markers: Sequence[tuple[str, float]], t: float) -> tuple[str, float] | None:
    """The last marker at or before ``t`` (markers sorted by time), None before the first."""
    passed = [m for m in markers if m[1] <= t + _EPS]
    return passed[-1] if passed else None


def marker_step(markers: Sequence[tuple[str, float]], t: float, direction: int) -> tuple[str, float] | None:
    """The next (+1) or previous (-1) marker from ``t``; None when there is none that way."""
    if direction > 0:
        return next((m for m in markers if m[1] > t + _EPS), None)
    before = [m for m in markers if m[1] < t - MARKER_GRACE]
    return before[-1] if before else None


def grid_step(t: float, tempo, direction: int, bar: bool = False) -> float:
    """The next (direction +1) or previous (-1) whole beat, or bar, from time ``t``."""
    unit = tempo.beats_per_bar if bar else 1
    pos = tempo.beats(t) / unit
    target = math.floor(pos + _EPS) + 1 if direction > 0 else math.ceil(pos - _EPS) - 1
    return tempo.seconds(target * unit)


@dataclass(frozen=True)
class Version:
    """One loaded version of the script: what the player swaps on a reload (and back)."""

    demo: Demo
    runner: Runner
    fb: Framebuffer

    @classmethod
    def of(cls, demo: Demo, runner: Runner | None = None) -> Version:
        return cls(demo, runner or Runner(demo), Framebuffer(demo.width, demo.height))

    def check(self, t: float) -> None:
        """Draw time ``t`` and every clip's sample times; raises what a draw raises."""
        for when in sorted({t, *(s for c in self.demo.clips for s in sample_times(c))}):
            self.runner.render(when, self.fb)


@dataclass(frozen=True)
class Loop:
    """A clip whose time range the player repeats (key L)."""

    name: str
    start: float
    end: float


class Player:
    """One demo being played (see the module docstring).

    ``display`` may be None (headless). ``runner`` is the demo's runner when the caller made
    it already (to prepare its kernels first). ``load(path)`` loads the script again on a reload
    (``load_demo`` by default; the command passes its ``--assets``). ``clock_for(demo, t)``
    makes the clock (music by default); ``frame_step`` is what ``,`` and ``.`` move; ``watch_interval`` 0 checks the
    files every step; ``log`` gets one line per key action. At the end the player holds the
    last frame (for scrubbing back), or with ``exit_at_end`` quits after drawing it, as a
    released demo does.
    """

    def __init__(
        self,
        demo: Demo,
        *,
        display=None,
        runner: Runner | None = None,
        start: float = 0.0,
        load: Callable[[Path], Demo] = load_demo,
        clock_for: ClockFactory = _music_clock,
        frame_step: float = FRAME_STEP,
        watch_interval: float = WATCH_INTERVAL,
        log: Callable[[str], None] = print,
        now: Callable[[], float] = time.monotonic,
        sync=None,
        exit_at_end: bool = False,
    ) -> None:
        self.version = Version.of(demo, runner)
        self.exit_at_end = exit_at_end
        self._ended = False
        self.fallback: Version | None = None  # the version a reload replaced, until that reload fails
        #: A live sync session (demokit.sync.session.Session), updated at the start of each step.
        self.sync = sync
        self.display = display
        self.load, self.clock_for, self.frame_step, self.log, self.now = load, clock_for, frame_step, log, now
        self.watch_interval = watch_interval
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
    def demo(self) -> Demo:
        return self.version.demo

    @property
    def runner(self) -> Runner:
        return self.version.runner

    @property
    def fb(self) -> Framebuffer:
        return self.version.fb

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
        if self.sync is not None:
            self.sync.update(self)
        if now >= self._next_check:
            self._next_check = now + self.watch_interval
            if _snapshot(list(self._watched)) != self._watched:
                self.reload()
        for name in events:
            if not self.handle(name):
                return False
        self.t = self._current_time()
        self._draw()
        return not (self._ended and self.exit_at_end)

    def _current_time(self) -> float:
        t = self.clock.time()
        if self.loop and not (self.loop.start <= t < self.loop.end):
            t = self.clock.seek(self.loop.start)
        elif not self.loop and t >= self.demo.duration > 0 and not self.clock.paused:
            t = self.clock.seek(max(0.0, self.demo.duration - self.frame_step))
            self.clock.pause()
            self._say("end", t)
            self._ended = True
        return t

    def _draw(self) -> None:
        try:
            self.runner.render(self.t, self.fb)
            self.draw_errors = []
        except PLUGIN_FAULTS as e:  # an effect's bug while editing: show it, keep playing
            if self.fallback is None:
                self.draw_errors = _error_lines(e)
            else:
                self._revert(e)
                return self._draw()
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
        marker = marker_at(self.demo.markers, self.t)
        return [
            f"{self.t:8.3f}s   bar {bar}:{beat:05.2f}   {tempo.bpm_at(self.t):g} bpm",
            f"{self.fps:5.1f} fps   {state}",
            "marker: " + (f"{marker[0]} ({marker[1]:.2f}s)" if marker else "-"),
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
        elif base in ("page up", "page down"):
            marker = marker_step(self.demo.markers, self.clock.time(), 1 if base == "page down" else -1)
            if marker is None:
                self._say("marker: none " + ("after" if base == "page down" else "before"))
            else:
                self._seek(marker[1], f"marker {marker[0]}")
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

    def seek(self, t: float, what: str = "seek") -> None:
        """Jump to ``t`` (clamped to the demo), as the seek keys do; logged as ``what``."""
        self._seek(t, what)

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
        """Load the script again and check that it draws; on any error keep the running version."""
        try:
            new = Version.of(self.load(self.demo.path))
            new.check(self.clock.time())
        except PLUGIN_FAULTS as e:  # a broken save must never stop the show
            self._reject(e, list(self._watched))
            return False
        self.fallback = self.version
        self._switch(new)
        self.log(f"reloaded {new.demo.path}")
        return True

    def _revert(self, error: BaseException) -> None:
        """The reloaded version failed to draw after all: the one it replaced plays again."""
        failed, good = self.version, self.fallback
        assert good is not None
        self.fallback = None
        self._switch(good)
        self._reject(error, list(failed.demo.watch_files) + list(good.demo.watch_files))
        self.log(f"back to the last good version of {good.demo.path}")

    def _reject(self, error: BaseException, watched: list[Path]) -> None:
        self.reload_errors = _error_lines(error)
        self._watched = _snapshot(watched)  # retry only after the next save
        for line in self.reload_errors:
            self.log(f"reload failed: {line}")

    def _switch(self, version: Version) -> None:
        """Make ``version`` the one playing: its files watched, loop, music and picture size kept in step."""
        old, demo = self.demo, version.demo
        self.version, self.reload_errors = version, []
        self._watched = _snapshot(demo.watch_files)
        if self.loop:
            clip = next((c for c in demo.clips if c.name == self.loop.name), None)
            self.loop = Loop(clip.name, clip.start, clip.end) if clip else None
        if demo.music != old.music or self._stamp(demo.music) != self._music_stamp:
            self._restart_clock()
        if self.display is not None:
            self.display.set_picture(demo.width, demo.height, demo.pixel_aspect)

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
        if self.sync is not None:
            self.sync.close()


def play(
    demo: Demo,
    *,
    fullscreen: bool = True,
    scale: int | None = None,
    start: float = 0.0,
    load: Callable[[Path], Demo] = load_demo,
    sync=None,
    exit_at_end: bool = False,
) -> int:
    """Play ``demo`` in a window until Esc, or until its end with ``exit_at_end`` (raises
    NoDisplayError without a screen)."""
    from demokit.player.display import Display
    from demokit.sync.framelog import FrameLog

    def log(line: str) -> None:
        print(line, flush=True)

    runner = Runner(demo)
    display = Display(demo.width, demo.height, demo.pixel_aspect, fullscreen=fullscreen, scale=scale, title=demo.title)
    try:
        prepare(runner, display, log)
        player = Player(
            demo, display=display, runner=runner, start=start, load=load, log=log, sync=sync, exit_at_end=exit_at_end
        )
        frames = FrameLog.from_environment()
        player.log(
            f"start t={player.t!r} screen={display.size[0]}x{display.size[1]} "
            f"scale={display.layout.sx}x{display.layout.sy}"
        )
        period = 1.0 / display.refresh_rate
        deadline = time.monotonic()
        try:
            while player.step(display.poll()):
                frames.presented(player)
                deadline = max(deadline + period, time.monotonic() - period)
                time.sleep(max(0.0, deadline - time.monotonic()))
        finally:
            player.close()
            frames.close()
    finally:
        display.close()
    return 0


def prepare(runner: Runner, display, log: Callable[[str], None]) -> warmup.Prepared:
    """Compile or load every kernel the demo needs before its clock starts; the bar shows
    in the window and on the terminal only when something really compiles.

    A clip whose effect fails here is logged and left to fail (and show its error box) when
    it is drawn, as it would without preparation.
    """
    terminal = warmup.TerminalProgress(sys.stderr, "demokit play")
    demo = runner.demo

    def show(done: int, total: int, what: str) -> None:
        terminal(done, total, what)
        if display is not None:
            pixels, palette = warmup.progress_picture(demo.width, demo.height, done, total)
            display.present(pixels, palette, [warmup.LABEL, f"{done}/{total}  {what}"])
            display.poll()  # keep the window responsive while numba works

    def tolerant(step: warmup.Step) -> warmup.Step:
        def run() -> None:
            try:
                step.run()
            except InputError as e:
                log(f"prepare failed: {e}")

        return warmup.Step(step.label, run)

    prepared = warmup.prepare([tolerant(s) for s in runner.prepare_steps()], show)
    terminal.finish(prepared)
    return prepared
