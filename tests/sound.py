"""Test sound files made on the spot."""

import wave
from pathlib import Path

import numpy as np


def write_tone(path: Path, seconds: float = 2.0, rate: int = 22050) -> Path:
    """A 440 Hz mono 16-bit WAV of ``seconds``."""
    t = np.arange(int(seconds * rate)) / rate
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes((np.sin(2 * np.pi * 440 * t) * 8000).astype("<i2").tobytes())
    return path
