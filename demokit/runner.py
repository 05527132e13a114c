"""The runner: one instance of each clip's effect, and a frame drawn from a time.

``render(t, fb)`` depends on ``t`` only: it resets the framebuffer (background index,
depth, the script's base palette), lets every clip active at ``t`` draw in layer order
with its parameters evaluated at ``t``, then applies the palette events in script order.
The player and the renderer both call it, so their frames are identical.

A plugin's fault (an exception or ``sys.exit()`` in its setup or draw) becomes an
:class:`InputError` naming the clip, its effect and, for a draw, the time.
:meth:`Runner.prepare_steps` are the steps that reach every kernel before playback
(see :mod:`demokit.warmup`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from demokit import assets
from demokit.effect import Context, Effect, Frame
from demokit.errors import InputError, InputErrors
from demokit.framebuffer import Framebuffer
from demokit.plugins import PLUGIN_FAULTS
from demokit.script import Demo
from demokit.timeline import Clip, Timeline
from demokit.warmup import Step

#: Where in a clip :meth:`Runner.prepare_steps` and a reload's check draw: its start, middle and end.
SAMPLES = (0.0, 0.5, 1.0)


def _clip_error(clip: Clip, message: str) -> InputError:
    file, line, column = clip.where or (None, None, None)
    return InputError(f"clip {clip.name!r} ({clip.effect}): {message}", file, line, column)


def _fault(clip: Clip, what: str, error: BaseException) -> InputError:
    """A plugin's exception as the clip's error; its own positioned InputError stays as it is,
    but a file it could not find is named at the clip, with the ``--assets`` folder it needs."""
    if isinstance(error, InputError) and error.file is not None:
        if Path(error.file).exists():
            return error
        return _clip_error(clip, f"{error.file}: {error.message}{assets.missing_hint(error.file)}")
    detail = error.message if isinstance(error, InputError) else f"{type(error).__name__}: {error}"
    return _clip_error(clip, f"{what}: {detail}")


def sample_times(clip: Clip, frame_step: float = 1.0 / 60.0) -> list[float]:
    """The clip's start, middle and last frame (``SAMPLES``), each once."""
    last = max(clip.start, clip.end - frame_step)
    return sorted({min(clip.start + f * clip.duration, last) for f in SAMPLES})


class Runner:
    """Effects of a demo, set up once, drawn at any time."""

    def __init__(self, demo: Demo) -> None:
        self.demo = demo
        self.timeline = Timeline(demo.clips)
        self.effects: dict[str, Effect] = {}
        errors: list[InputError] = []
        for clip in demo.clips:
            try:
                self.effects[clip.name] = self._setup(clip)
            except InputErrors as e:  # a file the effect reads (a key file) reports all its mistakes
                errors.extend(_fault(clip, "effect setup failed", err) for err in e.errors)
            except PLUGIN_FAULTS as e:  # a plugin's bug must name the clip, not crash the player
                errors.append(_fault(clip, "effect setup failed", e))
        if errors:
            raise InputErrors(errors)

    def _setup(self, clip: Clip) -> Effect:
        effect = self.demo.registry.effects[clip.effect].cls()
        ctx = Context(
            self.demo.width,
            self.demo.height,
            clip.palette_range,
            self.demo.path.parent,
            clip.values(clip.start_beat),
            self.demo.palette.copy(),
            list(self.demo.assets),
        )
        effect.setup(ctx)
        return effect

    def active(self, t: float) -> list[str]:
        """Names of the clips active at ``t``, in drawing order."""
        return [c.name for c in self.timeline.active(t)]

    def render(self, t: float, fb: Framebuffer) -> None:
        """Draw demo time ``t`` (seconds) into ``fb``: pixels and palette."""
        demo = self.demo
        if fb.size != (demo.width, demo.height):
            raise ValueError(f"framebuffer is {fb.width}x{fb.height}, the demo is {demo.width}x{demo.height}")
        fb.clear(demo.background)
        fb.clear_z()
        fb.palette[:] = demo.palette
        beat = demo.tempo.beats(t)
        for clip, params in self.timeline.evaluate(t, beat):
            lo, hi = clip.palette_range
            outside = fb.palette.copy()
            try:
                self.effects[clip.name].draw(_frame(fb, clip, t, beat, params))
            except PLUGIN_FAULTS as e:
                raise _fault(clip, f"effect draw failed at t={t:.3f}s", e) from None
            fb.palette[:lo] = outside[:lo]  # a clip owns only its palette range
            fb.palette[hi + 1 :] = outside[hi + 1 :]
        palette = fb.palette
        for event in demo.palette_events:
            palette = event.apply(palette, t, beat)
        fb.palette[:] = palette

    def prepare_steps(self, start: float = 0.0, end: float = math.inf) -> list[Step]:
        """One step per clip shown in [start, end): its effect's ``prepare`` at the clip's sample
        times in that range (the first time it is shown when none is)."""
        fb = Framebuffer(self.demo.width, self.demo.height)
        steps = []
        for clip in self.demo.clips:
            if clip.start < end and clip.end > start:
                times = [t for t in sample_times(clip) if start <= t < end] or [max(clip.start, start)]
                steps.append(Step(f"{clip.effect} {clip.name!r}", self._preparer(clip, fb, times)))
        return steps

    def _preparer(self, clip: Clip, fb: Framebuffer, times: list[float]):
        def run() -> None:
            fb.palette[:] = self.demo.palette
            for t in times:
                beat = self.demo.tempo.beats(t)
                try:
                    self.effects[clip.name].prepare(_frame(fb, clip, t, beat, clip.values(beat)))
                except PLUGIN_FAULTS as e:
                    raise _fault(clip, f"effect draw failed at t={t:.3f}s (preparing its kernels)", e) from None

        return run


def _frame(fb: Framebuffer, clip: Clip, t: float, beat: float, params: dict[str, Any]) -> Frame:
    local = t - clip.start
    return Frame(fb, t, beat, local, local / clip.duration, clip.duration, params, clip.palette_range)
