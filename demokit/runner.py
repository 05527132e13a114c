"""The runner: one instance of each clip's effect, and a frame drawn from a time.

``render(t, fb)`` depends on ``t`` only: it resets the framebuffer (background index,
depth, the script's base palette), lets every clip active at ``t`` draw in layer order
with its parameters evaluated at ``t``, then applies the palette events in script order.
The player and the renderer both call it, so their frames are identical.
"""

from __future__ import annotations

from demokit.effect import Context, Effect, Frame
from demokit.errors import InputError, InputErrors
from demokit.framebuffer import Framebuffer
from demokit.script import Demo
from demokit.timeline import Clip, Timeline


def _clip_error(clip: Clip, message: str) -> InputError:
    file, line, column = clip.where or (None, None, None)
    return InputError(f"clip {clip.name!r} ({clip.effect}): {message}", file, line, column)


class Runner:
    """Effects of a demo, set up once, drawn at any time."""

    def __init__(self, demo: Demo) -> None:
        self.demo = demo
        self.timeline = Timeline(demo.clips)
        self.effects: dict[str, Effect] = {}
        errors = []
        for clip in demo.clips:
            try:
                self.effects[clip.name] = self._setup(clip)
            except InputError as e:
                errors.append(e if e.file is not None else _clip_error(clip, e.message))
            except Exception as e:  # a plugin's bug must name the clip, not crash the player
                errors.append(_clip_error(clip, f"effect setup failed: {type(e).__name__}: {e}"))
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
            local = t - clip.start
            lo, hi = clip.palette_range
            outside = fb.palette.copy()
            self.effects[clip.name].draw(
                Frame(fb, t, beat, local, local / clip.duration, clip.duration, params, clip.palette_range)
            )
            fb.palette[:lo] = outside[:lo]  # a clip owns only its palette range
            fb.palette[hi + 1 :] = outside[hi + 1 :]
        palette = fb.palette
        for event in demo.palette_events:
            palette = event.apply(palette, t, beat)
        fb.palette[:] = palette
