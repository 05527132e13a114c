"""Write the default demo's music from code: a small tracker song synthesised with numpy.

    python tools/make_music.py                       # demos/music.ogg (or .wav without Vorbis)
    python tools/make_music.py -o /tmp/song.wav      # any .wav or .ogg path

Like a tracker module, the song is patterns of rows (4 rows per beat, 16 per bar) on a
few channels, and an order list saying which pattern each channel plays in each bar.
Instruments are formulas: a sine kick with a falling pitch, noise snare and hi-hat, a
filtered saw bass, a square-wave arpeggio lead with an echo, and a detuned saw pad.
Everything is deterministic (seeded noise), so the file is the same on every machine.
The tempo (125 BPM) and length (48 bars) match ``demos/default.yaml``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import wave
from pathlib import Path

import numpy as np

from demokit import atomic
from demokit.jit import kernel

RATE = 22050
BPM = 125.0
ROWS_PER_BEAT = 4
ROWS_PER_BAR = 16
ROW = RATE * 60.0 / BPM / ROWS_PER_BEAT  # samples per row
BARS = 48
NOTE_NAMES = {"C": 0, "C#": 1, "D": 2, "D#": 3, "E": 4, "F": 5, "F#": 6, "G": 7, "G#": 8, "A": 9, "A#": 10, "B": 11}

#: The chords of the four-bar loop (Am F C G), as note names; roots first.
CHORDS = [("A2", "C3", "E3"), ("F2", "A2", "C3"), ("C3", "E3", "G3"), ("G2", "B2", "D3")]

#: Drum patterns: one character per row, ``x`` hit, ``.`` nothing.
DRUMS = {
    "kick": "x...x...x...x...",
    "kick_fill": "x...x...x.x.x.xx",
    "snare": "....x.......x...",
    "snare_fill": "....x.......x.xx",
    "hat": "..x...x...x...x.",
    "hat16": "x.x.xxx.x.x.xxx.",
}

#: The order list: for each section (bars), the channels that play.
SECTIONS = [
    (0, 4, ("pad",)),  # title: pad alone
    (4, 8, ("pad", "hat", "bass")),  # tunnel
    (8, 12, ("kick", "hat", "bass", "pad")),
    (12, 20, ("kick", "snare", "hat", "bass", "lead")),  # rotozoom
    (20, 28, ("pad", "hat", "lead_soft")),  # water: breakdown
    (28, 36, ("kick", "snare", "hat16", "bass", "lead", "pad")),  # envmap, phong
    (36, 44, ("kick", "snare", "hat", "bass", "pad")),  # scene
    (44, 48, ("pad",)),  # credits
]


def freq(note: str) -> float:
    """``A2`` → 110 Hz (equal temperament, A4 = 440)."""
    name, octave = note[:-1], int(note[-1])
    return 440.0 * 2.0 ** ((NOTE_NAMES[name] + 12 * (octave + 1) - 69) / 12.0)


def envelope(n: int, attack: float, decay: float) -> np.ndarray:
    """Linear attack over ``attack`` s, then exponential decay with time constant ``decay`` s."""
    t = np.arange(n) / RATE
    att = np.clip(t / attack, 0.0, 1.0) if attack > 0 else np.ones(n)
    return att * np.exp(-np.maximum(t - attack, 0.0) / decay)


@kernel
def _one_pole(x, a):
    out = np.empty_like(x)
    acc = 0.0
    for i in range(len(x)):
        acc = (1.0 - a) * x[i] + a * acc
        out[i] = acc
    return out


def lowpass(x: np.ndarray, cutoff: float) -> np.ndarray:
    """One-pole low-pass filter (a recursive filter, so a numba loop)."""
    return _one_pole(np.ascontiguousarray(x, dtype=np.float64), float(np.exp(-2.0 * np.pi * cutoff / RATE)))


def saw(f: float, n: int, phase: float = 0.0) -> np.ndarray:
    return 2.0 * np.mod(np.arange(n) * f / RATE + phase, 1.0) - 1.0


def kick(rng: np.random.Generator) -> np.ndarray:
    n = int(0.35 * RATE)
    t = np.arange(n) / RATE
    pitch = 48.0 + 110.0 * np.exp(-t / 0.03)
    return np.sin(2 * np.pi * np.cumsum(pitch) / RATE) * envelope(n, 0.001, 0.12)


def snare(rng: np.random.Generator) -> np.ndarray:
    n = int(0.25 * RATE)
    noise = rng.uniform(-1, 1, n)
    tone = np.sin(2 * np.pi * 185.0 * np.arange(n) / RATE)
    return (0.7 * (noise - lowpass(noise, 800.0)) + 0.4 * tone) * envelope(n, 0.001, 0.06)


def hat(rng: np.random.Generator) -> np.ndarray:
    n = int(0.06 * RATE)
    noise = rng.uniform(-1, 1, n)
    return np.diff(noise, prepend=0.0) * 0.5 * envelope(n, 0.0005, 0.015)


def bass(note: str, rows: float) -> np.ndarray:
    n = int(rows * ROW)
    f = freq(note)
    raw = 0.6 * saw(f, n) + 0.4 * saw(f * 1.005, n, 0.3)
    return lowpass(raw, 600.0) * envelope(n, 0.003, 0.18) * 1.6


def lead(note: str, rows: float, soft: bool) -> np.ndarray:
    n = int(rows * ROW)
    f = freq(note)
    square = np.sign(np.sin(2 * np.pi * f * np.arange(n) / RATE) + 0.2)
    tone = lowpass(square, 1800.0 if soft else 3500.0)
    return tone * envelope(n, 0.002, 0.09 if soft else 0.12) * (0.18 if soft else 0.25)


def pad(chord: tuple[str, ...], rows: float) -> np.ndarray:
    n = int(rows * ROW)
    out = np.zeros(n)
    for k, note in enumerate(chord):
        f = freq(note) * 2.0
        for detune, phase in ((0.997, 0.1 * k), (1.003, 0.5 + 0.1 * k)):
            out += saw(f * detune, n, phase)
    t = np.arange(n) / RATE
    shape = np.clip(t / 0.4, 0, 1) * np.clip((n / RATE - t) / 0.3, 0, 1)
    return lowpass(out, 900.0) * shape * 0.06


class Song:
    """A float mix buffer with 'play this sound at row r' in it."""

    def __init__(self, bars: int):
        self.mix = np.zeros(int(bars * ROWS_PER_BAR * ROW) + RATE)

    def put(self, row: float, sound: np.ndarray, gain: float = 1.0) -> None:
        start = int(round(row * ROW))
        end = min(start + len(sound), len(self.mix))
        self.mix[start:end] += gain * sound[: end - start]


def drum_channel(song: Song, bar: int, pattern: str, sound: np.ndarray, gain: float) -> None:
    for r, c in enumerate(pattern):
        if c == "x":
            song.put(bar * ROWS_PER_BAR + r, sound, gain)


def compose(bars: int = BARS, seed: int = 1998) -> np.ndarray:
    """The whole song as float samples in -1..1."""
    rng = np.random.default_rng(seed)
    drums = {"kick": kick(rng), "snare": snare(rng), "hat": hat(rng)}
    song = Song(bars)
    for first, end, channels in SECTIONS:
        for bar in range(first, min(end, bars)):
            chord = CHORDS[bar % 4]
            fill = bar % 4 == 3
            row0 = bar * ROWS_PER_BAR
            if "kick" in channels:
                drum_channel(song, bar, DRUMS["kick_fill" if fill and bar % 8 == 7 else "kick"], drums["kick"], 0.9)
            if "snare" in channels:
                drum_channel(song, bar, DRUMS["snare_fill" if fill else "snare"], drums["snare"], 0.5)
            for h in ("hat", "hat16"):
                if h in channels:
                    drum_channel(song, bar, DRUMS[h], drums["hat"], 0.35)
            if "bass" in channels:
                root = chord[0][:-1] + str(int(chord[0][-1]) - 1)
                octave = chord[0]
                for r, note in enumerate([root, root, octave, root, root, octave, root, octave]):
                    song.put(row0 + 2 * r, bass(note, 2), 0.5)
            for name in ("lead", "lead_soft"):
                if name in channels:
                    notes = [n[:-1] + str(int(n[-1]) + 2) for n in chord]
                    order = [0, 1, 2, 1, 0, 2, 1, 2, 0, 1, 2, 0, 2, 1, 0, 1]
                    for r, k in enumerate(order):
                        tone = lead(notes[k], 1.5, name == "lead_soft")
                        song.put(row0 + r, tone)
                        song.put(row0 + r + 3, tone, 0.35)  # the echo, three rows later
            if "pad" in channels:
                song.put(row0, pad(chord, ROWS_PER_BAR + 2))
    mix = np.tanh(song.mix * 1.2)
    return mix / max(np.abs(mix).max(), 1e-9) * 0.84


def write_wav(path: Path, samples: np.ndarray) -> None:
    data = np.clip(np.rint(samples * 32767), -32768, 32767).astype("<i2")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(RATE)
        w.writeframes(data.tobytes())


def ffmpeg() -> str | None:
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    return imageio_ffmpeg.get_ffmpeg_exe()


def write(path: Path, samples: np.ndarray) -> Path:
    """Write ``samples`` to ``path`` (.wav, or .ogg through ffmpeg's Vorbis encoder), atomically."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".wav":
        with atomic.replacing(path, ".wav") as tmp:
            write_wav(tmp, samples)
        return path
    exe = ffmpeg()
    if exe is None:
        raise SystemExit("writing OGG needs imageio-ffmpeg (pip install imageio-ffmpeg); use -o FILE.wav")
    with tempfile.TemporaryDirectory() as work, atomic.replacing(path, ".ogg") as tmp:
        wav = Path(work) / "music.wav"
        write_wav(wav, samples)
        subprocess.run(
            [
                exe,
                "-v",
                "error",
                "-y",
                "-i",
                str(wav),
                "-c:a",
                "libvorbis",
                "-q:a",
                "2",
                "-map_metadata",
                "-1",
                "-fflags",
                "+bitexact",
                str(tmp),
            ],
            check=True,
        )
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = Path(__file__).resolve().parents[1] / "demos" / "music.ogg"
    parser.add_argument("-o", "--output", type=Path, default=default, help="a .ogg or .wav file (default: %(default)s)")
    parser.add_argument("--bars", type=int, default=BARS, help="song length in bars (default: %(default)s)")
    args = parser.parse_args(argv)
    out = write(args.output, compose(args.bars))
    print(f"wrote {out} ({args.bars} bars at {BPM:g} BPM, {args.bars * ROWS_PER_BAR * ROW / RATE:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
