"""Analyse a music file: its tempo, first beats and onsets, to set a script's tempo: from.

The analysis is the one `{audio: ...}` parameters, `flash: ... on: onsets` and onset
markers use; it is cached (by the file's content hash), so a second run is instant.

Examples:
  demokit analyse music.ogg
  demokit analyse song.xm --beats 16 --onsets 20
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from demokit.audio import cache
from demokit.audio.decode import DecodeError
from demokit.errors import InputError


def _count(text: str) -> int:
    if not text.isdigit() or not 0 <= int(text) <= 10000:
        raise argparse.ArgumentTypeError(f"expected a count from 0 to 10000, got {text!r}")
    return int(text)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("music", type=Path, help="an OGG, WAV, MOD or XM file")
    parser.add_argument("--beats", type=_count, default=8, help="how many beats to list (default 8)")
    parser.add_argument("--onsets", type=_count, default=8, help="how many onsets to list (default 8)")


def suggested_bpm(bpm: float) -> str:
    """The tempo as a script would say it: whole when within 0.05 BPM of it."""
    whole = round(bpm)
    return f"{whole}" if abs(bpm - whole) < 0.05 else f"{bpm:.2f}"


def run(args: argparse.Namespace) -> int:
    path: Path = args.music
    if not path.is_file():
        raise InputError("music file not found", path)
    t0 = time.perf_counter()
    try:
        result = cache.analysis(path)
    except DecodeError as e:
        raise InputError(str(e), path) from None
    seconds = time.perf_counter() - t0

    def shown(t: float) -> str:
        return f"{round(t, 3) + 0.0:.3f}"  # no "-0.000"

    print(f"{path}: {result.duration:.2f} s of music, {len(result.onsets)} onsets (analysed in {seconds:.2f} s)")
    if result.bpm <= 0:
        print("tempo: no steady beat found")
    else:
        beats = result.beats[: args.beats]
        print(f"tempo: {result.bpm:.2f} BPM, first beat at {shown(result.offset)} s")
        print("beats: " + " ".join(map(shown, beats)))
        print(f"script: tempo: {{bpm: {suggested_bpm(result.bpm)}, offset: {max(result.offset, 0.0):.3f}}}")
    print("onsets: " + (" ".join(map(shown, result.onsets[: args.onsets])) or "none"))
    return 0
