"""One analysis per music file: in memory for this process, on disk across processes.

The key is the SHA-256 of the file's bytes plus the analysis version and the SDL_mixer
version that decoded it, so an edited file, a new analysis or another decoder never
reuses stale numbers. Files are ``.npz`` (raw arrays: float32 and float64 round-trip
exactly) in ``platformdirs.user_cache_dir("demokit")/audio``, written atomically, so
parallel renders can share one. An unreadable cache file is analysed again.
"""

from __future__ import annotations

import hashlib
import io
import os
import subprocess
import sys
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import platformdirs

from demokit import atomic
from demokit.audio import decode
from demokit.audio.analysis import Analysis, analyse

#: Bump when the analysis changes its numbers.
VERSION = 2
_FIELDS = ("band_power", "band_edges", "onsets")
_SCALARS = ("bpm", "offset", "duration")
#: Analyses kept in memory (a player reloading an edited music file adds one each time).
MEMORY = 4
_memory: dict[str, Analysis] = {}


def cache_dir() -> Path:
    return Path(platformdirs.user_cache_dir("demokit")) / "audio"


def key(path: Path) -> str:
    """The file's content hash with the analysis and decoder versions."""
    digest = hashlib.sha256()
    digest.update(f"demokit-audio-{VERSION}-sdlmixer-{decode.decoder_version()}\n".encode())
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _read(file: Path) -> Analysis | None:
    try:
        with np.load(file, allow_pickle=False) as data:
            return Analysis(
                band_power=data["band_power"],
                band_edges=data["band_edges"],
                onsets=data["onsets"],
                bpm=float(data["bpm"]),
                offset=float(data["offset"]),
                duration=float(data["duration"]),
            )
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return None


def _write(file: Path, result: Analysis) -> None:
    arrays: dict[str, Any] = {name: getattr(result, name) for name in _FIELDS}
    arrays.update({name: np.float64(getattr(result, name)) for name in _SCALARS})
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    try:
        file.parent.mkdir(parents=True, exist_ok=True)
        atomic.write_bytes(file, buffer.getvalue())
    except OSError:
        pass  # a read-only cache only costs time


def _analyse_elsewhere(path: Path, file: Path) -> Analysis:
    """Analyse in a new process with its own mixer (this one plays in another format), and
    read the result from the cache it writes."""
    code = "import sys, pathlib; from demokit.audio import cache; cache.analysis(pathlib.Path(sys.argv[1]))"
    env = dict(os.environ, SDL_AUDIODRIVER="dummy", PYGAME_HIDE_SUPPORT_PROMPT="1")
    try:
        proc = subprocess.run(
            [sys.executable, "-c", code, str(path)], env=env, capture_output=True, text=True, timeout=600
        )
    except subprocess.TimeoutExpired:
        raise decode.DecodeError(f"analysing {path.name} took over 10 minutes") from None
    result = _read(file)
    if result is None and proc.returncode == 0:
        raise decode.DecodeError(f"the mixer plays in another format and {file.parent} is not writable")
    if result is None:
        last = (proc.stderr.strip().splitlines() or ["the analysis process failed"])[-1]
        raise decode.DecodeError(last.split(": ", 1)[-1] if "Error: " in last else last)
    return result


def analysis(path: Path) -> Analysis:
    """The analysis of the music at ``path`` (DecodeError when it cannot be decoded)."""
    try:
        k = key(path)
    except OSError as e:
        raise decode.DecodeError(f"cannot read {path.name}: {e.strerror or e}") from None
    if k in _memory:
        return _memory[k]
    file = cache_dir() / f"{k}.npz"
    result = _read(file)
    if result is None:
        try:
            result = analyse(decode.decode(path))
            _write(file, result)
        except decode.MixerBusy:
            result = _analyse_elsewhere(path, file)
    _memory[k] = result
    while len(_memory) > MEMORY:
        del _memory[next(iter(_memory))]
    return result
