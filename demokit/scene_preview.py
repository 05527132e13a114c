"""The window of ``demokit scene``: plays a scene's animation, Space pause, ←/→ step, Esc quit.

Uses pygame directly: the 8-bit framebuffer goes into an 8-bit Surface with the scene's
palette and is scaled to the window. Without a real display (no X11/Wayland session, or
SDL's dummy driver) it refuses with an :class:`InputError` that points to ``-o``.
"""

from __future__ import annotations

import os

from demokit.errors import InputError

#: 3D Studio's default animation rate.
FPS = 30.0
NO_DISPLAY = "no display to open the preview window on; render a frame to a PNG with -o OUT.png instead"


def open_window(width: int, height: int, title: str, allow_dummy: bool = False):
    """Initialise pygame's display and open a window of at least 640 pixels across."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    if os.environ.get("SDL_VIDEODRIVER", "") in ("dummy", "offscreen") and not allow_dummy:
        raise InputError(NO_DISPLAY)
    try:
        pygame.display.init()
        if pygame.display.get_driver() in ("dummy", "offscreen") and not allow_dummy:
            pygame.display.quit()
            raise InputError(NO_DISPLAY)
        scale = max(1, 640 // width)
        screen = pygame.display.set_mode((width * scale, height * scale))
    except pygame.error as e:
        raise InputError(f"{NO_DISPLAY} ({e})") from None
    pygame.display.set_caption(title)
    return screen


def play(renderer, fb, start: float = 0.0, title: str = "demokit scene", allow_dummy: bool = False, max_frames: int | None = None) -> float:
    """Play from ``start`` until Esc (or ``max_frames`` shown, for tests); returns the last frame."""
    import pygame

    screen = open_window(fb.width, fb.height, title, allow_dummy)
    surface = pygame.Surface((fb.width, fb.height), depth=8)
    surface.set_palette([tuple(c) for c in fb.palette])
    first, last = renderer.frame_range
    span = max(last - first, 1)
    frame, paused, shown = float(start), False, 0
    clock = pygame.time.Clock()
    try:
        while max_frames is None or shown < max_frames:
            step = 0
            for event in pygame.event.get():
                if event.type == pygame.QUIT or (event.type == pygame.KEYDOWN and event.key == pygame.K_ESCAPE):
                    return frame
                if event.type == pygame.KEYDOWN and event.key == pygame.K_SPACE:
                    paused = not paused
                elif event.type == pygame.KEYDOWN and event.key in (pygame.K_LEFT, pygame.K_RIGHT):
                    paused = True
                    step += 1 if event.key == pygame.K_RIGHT else -1
            if step:
                frame = first + (round(frame) - first + step) % (span + 1)
            renderer.render(fb, frame)
            pygame.surfarray.blit_array(surface, fb.pixels.T)
            screen.blit(pygame.transform.scale(surface, screen.get_size()), (0, 0))
            pygame.display.set_caption(f"{title}  frame {frame:.1f}{'  (paused)' if paused else ''}")
            pygame.display.flip()
            shown += 1
            dt = clock.tick(60) / 1000.0
            if not paused:
                frame = first + (frame - first + dt * FPS) % span if last > first else first
    finally:
        pygame.display.quit()
    return frame
