"""The window of ``demokit scene``: plays a scene's animation, Space pause, ←/→ step, Esc quit.

It shows frames through the player's :class:`~demokit.player.display.Display` (crisp integer
scaling, the same key names), with the frame number in the overlay. Without a real
display, an SDL headless driver included, it refuses with an :class:`InputError` that
points to ``-o``: an invisible preview window would only hang.
"""

from __future__ import annotations

import os
import time

from demokit.engine.playback import CLIP_FPS
from demokit.errors import InputError

#: Frames shown per second by the preview loop.
REFRESH = 60.0
NO_DISPLAY = "no display to open the preview window on; render a frame to a PNG with -o OUT.png instead"


def open_display(width: int, height: int, title: str):
    """A window for ``width``×``height`` frames, or InputError when there is no screen."""
    from demokit.player.display import HEADLESS_DRIVERS, Display, NoDisplayError

    if os.environ.get("SDL_VIDEODRIVER", "").lower() in HEADLESS_DRIVERS:
        raise InputError(NO_DISPLAY)
    try:
        return Display(width, height, fullscreen=False, title=title)
    except NoDisplayError as e:
        raise InputError(f"{NO_DISPLAY} ({e})") from None


def step_frame(frame: float, first: int, last: int, steps: int) -> float:
    """``steps`` whole frames on from ``frame``, wrapping around the animation."""
    return first + (round(frame) - first + steps) % (last - first + 1)


def play(drawer, fb, display, start: float = 0.0, max_frames: int | None = None) -> float:
    """Play from ``start`` until Esc or the window closes (or ``max_frames`` shown, for
    tests); returns the last frame shown."""
    first, last = drawer.frame_range
    frame, paused, shown = float(start), False, 0
    before = time.monotonic()
    while max_frames is None or shown < max_frames:
        steps = 0
        for key in display.poll():
            if key in ("quit", "escape"):
                return frame
            if key == "space":
                paused = not paused
            elif key in ("left", "right"):
                paused = True
                steps += 1 if key == "right" else -1
        if steps:
            frame = step_frame(frame, first, last, steps)
        drawer.draw(fb, frame)
        display.present(fb.pixels, fb.palette, [f"frame {frame:.1f}" + ("  (paused)" if paused else "")])
        shown += 1
        time.sleep(max(0.0, 1.0 / REFRESH - (time.monotonic() - before)))
        now = time.monotonic()
        if not paused and last > first:
            frame = first + (frame - first + (now - before) * CLIP_FPS) % (last - first)
        before = now
    return frame
