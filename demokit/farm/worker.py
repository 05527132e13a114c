"""What runs on a worker: open the shipped demo once, then draw the chunks asked for."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from demokit.errors import InputError, InputErrors
from demokit.export import drawn_frames
from demokit.farm import wire
from demokit.pack import open_archive
from demokit.runner import Runner
from demokit.script import at_size, load_demo

#: The demo this worker process set up last, by archive digest and size (one at a time: a
#: worker serves one render after another, never keeping old demos in memory).
_opened: dict[tuple[str, tuple[int, int]], tuple[Runner, tempfile.TemporaryDirectory]] = {}
#: Where this worker unpacked the demo it opened last (error lines name it as DEMO_FOLDER).
_unpacked: list[Path] = []

#: Stands for the script's folder in error lines: the client puts its own folder back, so
#: a message names the user's file, not the worker's temporary copy of it.
DEMO_FOLDER = "\x00demo-folder"


@dataclass
class Chunk:
    """Frames ``first ..`` of ``shape`` as (packed pixels, palette) pairs (:mod:`.wire`),
    or the input errors that stopped them.

    Errors travel as lines, not exceptions: they are the user's mistake, the same on every
    worker, so Dask must not retry them, and they must print as they would locally.
    """

    first: int
    shape: tuple[int, int]
    frames: list[tuple[bytes, np.ndarray]] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)

    def unpacked(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The frames as (pixels, palette), as the serial render draws them."""
        return [(wire.unpack(data, self.shape), palette) for data, palette in self.frames]


def _runner(archive: bytes, digest: str, size: tuple[int, int]) -> Runner:
    key = (digest, size)
    if key not in _opened:
        for _, folder in _opened.values():
            folder.cleanup()
        _opened.clear()
        folder = tempfile.TemporaryDirectory(prefix="demokit-farm-", dir=_scratch(), ignore_cleanup_errors=True)
        script = open_archive(archive, Path(folder.name))  # checked as `demokit pack` does
        _unpacked[:] = [script.parent]
        _opened[key] = (Runner(at_size(load_demo(script), size)), folder)
    return _opened[key][0]


def _scratch() -> str | None:
    """The Dask worker's own directory (None outside a worker: the system temp folder).

    Dask removes it when the worker closes, and a worker that was killed has it removed
    by the next worker that starts on the machine; a folder of our own in the system temp
    folder would be left behind by every killed worker, a full copy of the demo each time.
    """
    from distributed import get_worker

    try:
        return get_worker().local_directory
    except ValueError:
        return None


def render_chunk(
    archive: bytes, digest: str, size: tuple[int, int], fps: float, start: float, first: int, count: int
) -> Chunk:
    """Draw frames ``first .. first + count - 1`` of a render from ``start`` at ``fps``, at ``size``."""
    chunk = Chunk(first, (size[1], size[0]))
    try:
        frames = drawn_frames(_runner(archive, digest, size), fps, start, first, count)
        chunk.frames = [(wire.pack(pixels), palette.copy()) for pixels, palette in frames]
    except InputErrors as e:
        chunk.errors = _lines(e.errors)
    except InputError as e:
        chunk.errors = _lines([e])
    return chunk


def _lines(errors: list[InputError]) -> list[str]:
    lines = [str(e) for e in errors]
    if not _unpacked:
        return lines
    return [line.replace(str(_unpacked[0]), DEMO_FOLDER) for line in lines]
