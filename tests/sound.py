"""Test sound files made on the spot."""

import struct
import wave
from pathlib import Path

import numpy as np


def write_wav(path: Path, samples: np.ndarray, rate: int = 22050) -> Path:
    """Float samples in -1..1 as a mono 16-bit WAV."""
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes((np.clip(samples, -1, 1) * 32767).astype("<i2").tobytes())
    return path


def write_tone(path: Path, seconds: float = 2.0, rate: int = 22050) -> Path:
    """A 440 Hz mono 16-bit WAV of ``seconds``."""
    t = np.arange(int(seconds * rate)) / rate
    return write_wav(path, np.sin(2 * np.pi * 440 * t) * (8000 / 32767), rate)


def clicks(bpm: float, seconds: float = 20.0, start: float = 0.5, rate: int = 22050) -> tuple[np.ndarray, np.ndarray]:
    """A click track: 20 ms decaying 1 kHz blips every beat from ``start``; (samples, click times)."""
    x = np.zeros(int(seconds * rate))
    times = np.arange(start, seconds - 0.2, 60.0 / bpm)
    t = np.arange(int(0.02 * rate)) / rate
    click = 0.5 * np.sin(2 * np.pi * 1000 * t) * np.exp(-t / 0.005)
    for s in times:
        i = int(round(s * rate))
        x[i : i + len(click)] += click
    return x, times


def write_click_mod(path: Path, patterns: int = 2) -> Path:
    """A 4-channel ProTracker module: a blip on every 4th row of channel 1 (default speed 6
    at 125 BPM: 4 rows a beat, so clicks at 125 BPM, the first at 0 s)."""
    n = 2000
    t = np.arange(n)
    blip = (np.sin(2 * np.pi * t * 0.02) * np.exp(-t / 400) * 127).astype(np.int8)
    header = b"clicks".ljust(20, b"\0")
    header += b"blip".ljust(22, b"\0") + struct.pack(">HBBHH", n // 2, 0, 64, 0, 1)
    header += (b"\0" * 22 + struct.pack(">HBBHH", 0, 0, 0, 0, 1)) * 30
    header += bytes([patterns, 127]) + bytes(range(patterns)).ljust(128, b"\0") + b"M.K."
    note = bytes([0x01, 0xAC, 0x10, 0x00])  # sample 1, period 428 (C-2)
    rows = [note if r % 4 == 0 else b"\0\0\0\0" for r in range(64)]
    pattern = b"".join(row + b"\0" * 12 for row in rows)
    path.write_bytes(header + pattern * patterns + blip.tobytes())
    return path


def write_click_xm(path: Path, patterns: int = 2) -> Path:
    """A FastTracker 2 module with the same blips as :func:`write_click_mod` (speed 6,
    125 BPM, a note every 4th row: clicks at 125 BPM from 0 s)."""
    n = 2000
    t = np.arange(n)
    blip = (np.sin(2 * np.pi * t * 0.02) * np.exp(-t / 400) * 127).astype(np.int8)
    delta = np.diff(blip.astype(np.int16), prepend=0).astype(np.int8)  # XM samples are delta-coded
    header = b"Extended Module: " + b"clicks".ljust(20, b"\0") + b"\x1a" + b"demokit tests".ljust(20, b"\0")
    header += struct.pack("<HIHHHHHHHH", 0x0104, 276, patterns, 0, 2, patterns, 1, 1, 6, 125)
    header += bytes(range(patterns)).ljust(256, b"\0")
    rows = b"".join(
        (bytes([0x83, 49, 1]) if r % 4 == 0 else b"\x80") + b"\x80"  # C-4 instrument 1 on channel 1
        for r in range(64)
    )
    pattern = struct.pack("<IBHH", 9, 0, 64, len(rows)) + rows
    instrument = struct.pack("<I22sBHI", 243, b"blip", 0, 1, 40) + bytes(96) + bytes(96) + bytes(14) + bytes(4)
    sample = struct.pack("<IIIBbBBbB22s", n, 0, 0, 64, 0, 0, 128, 0, 0, b"blip")
    path.write_bytes(header + pattern * patterns + instrument + sample + delta.tobytes())
    return path
