"""Music file → mono float64 samples, decoded by pygame-ce's mixer (OGG, WAV, MOD, XM...).

SDL_mixer already decodes every format the player plays (tracker modules are rendered by
libxmp), so analysis hears exactly what the player plays. Decoding needs the mixer in one
fixed format (44.1 kHz, 16 bit, stereo, what :mod:`demokit.player.clock` asks for); if it is not
running yet it is opened on SDL's dummy driver, so no sound card is needed, and closed
again; if it runs in another format, :class:`MixerBusy` says so.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

#: The mixer format the player opens (demokit.player.clock.open_clock) and decoding uses.
MIXER_RATE = 44100
MIXER_FORMAT = (MIXER_RATE, -16, 2)
#: Analysis sample rate: the mixer's, halved.
RATE = MIXER_RATE // 2
#: Longest music analysed (memory stays bounded: about 21 MB per minute).
MAX_SECONDS = 20 * 60


class DecodeError(Exception):
    """The music cannot be decoded (bad file, unsupported format, too long)."""


class MixerBusy(Exception):
    """The mixer is playing in another format than :data:`MIXER_FORMAT` (a sound card that
    wanted 48 kHz, say): decoding here would give other samples, so it must happen elsewhere."""


def decoder_version() -> str:
    """The SDL_mixer that decodes (its resampler shapes the samples, so caches key on it)."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    return ".".join(map(str, pygame.mixer.get_sdl_mixer_version()))


@contextmanager
def _mixer() -> Iterator[None]:
    """A mixer in :data:`MIXER_FORMAT`: the running one, or one opened on the dummy driver."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    running = pygame.mixer.get_init()
    if running is not None:
        if running != MIXER_FORMAT:
            raise MixerBusy(f"the mixer runs at {running}, analysis needs {MIXER_FORMAT}")
        yield
        return
    saved = os.environ.get("SDL_AUDIODRIVER")
    os.environ["SDL_AUDIODRIVER"] = "dummy"
    try:
        pygame.mixer.init(MIXER_RATE, -16, 2, 1024, allowedchanges=0)
    except pygame.error as e:
        raise DecodeError(f"cannot open the mixer: {e}") from None
    finally:
        if saved is None:
            del os.environ["SDL_AUDIODRIVER"]
        else:
            os.environ["SDL_AUDIODRIVER"] = saved
    try:
        yield
    finally:
        pygame.mixer.quit()


def decode(path: Path) -> np.ndarray:
    """The music as mono float64 samples in -1..1 at :data:`RATE` Hz.

    Stereo is averaged, then a [1, 3, 3, 1]/8 filter and every second sample halve the
    rate (fixed arithmetic, so the result is the same in every process).
    """
    import pygame

    with _mixer():
        try:
            sound = pygame.mixer.Sound(str(path))
        except (pygame.error, FileNotFoundError) as e:
            raise DecodeError(f"cannot decode {path.name}: {e}") from None
        if sound.get_length() > MAX_SECONDS:
            raise DecodeError(f"{path.name} is {sound.get_length():.0f} s long; analysis takes at most {MAX_SECONDS} s")
        pcm = pygame.sndarray.array(sound)
        del sound
    return _halve(pcm)


def _halve(pcm: np.ndarray) -> np.ndarray:
    """Stereo int16 at the mixer rate → mono float64 at :data:`RATE` (the sums are exact
    int32 arithmetic, scaled once at the end)."""
    mono = pcm[:, 0].astype(np.int32)
    mono += pcm[:, 1]
    n = max((len(mono) - 3) // 2, 0)
    y = mono[0 : 2 * n : 2] + 3 * mono[1 : 2 * n + 1 : 2]
    y += 3 * mono[2 : 2 * n + 2 : 2]
    y += mono[3 : 2 * n + 3 : 2]
    return y * (1.0 / (8.0 * 2.0 * 32768.0))
