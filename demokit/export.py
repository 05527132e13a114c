"""Write a demo's frames at a fixed rate: one PNG, a folder of numbered 8-bit PNGs, or a video.

The only module that runs ffmpeg (the binary bundled with imageio-ffmpeg): raw RGB frames
go down a pipe, the music is muxed in from the render's start. Frame k is drawn at
``start + k / fps`` by the same ``Runner.render`` the player uses, so a render is
reproducible and equals what the player shows at that time; frames drawn by worker
processes (:mod:`demokit.farm`) are the same frames. ``--size`` scales the palette
indices nearest-neighbour before the palette lookup: pixels stay crisp.

Outputs never replace an input, and replace an existing output only with ``force``.
Nothing is half-written: a video goes to a temporary file beside the target, a folder
of frames to a temporary folder beside it, and either is renamed into place only when
complete, so a failure keeps the old output as it was.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Generator, Iterator
from contextlib import closing, contextmanager
from pathlib import Path
from typing import IO, Protocol

import numpy as np

from demokit import atomic, pngio
from demokit.errors import InputError, UsageError
from demokit.framebuffer import Framebuffer
from demokit.script import at_size

#: Video suffix → (video codec arguments, audio codec arguments) for ffmpeg.
VIDEO_FORMATS: dict[str, tuple[list[str], list[str]]] = {
    ".mp4": (
        ["-c:v", "libx264", "-preset", "veryfast", "-crf", "16", "-pix_fmt", "yuv420p", "-movflags", "+faststart"],
        ["-c:a", "aac", "-b:a", "192k"],
    ),
    ".mkv": (["-c:v", "libx264", "-preset", "veryfast", "-crf", "16", "-pix_fmt", "yuv420p"], ["-c:a", "flac"]),
    ".webm": (
        ["-c:v", "libvpx-vp9", "-crf", "24", "-b:v", "0", "-pix_fmt", "yuv420p"],
        ["-c:a", "libopus", "-b:a", "160k"],
    ),
}
#: An -o with this suffix is one picture, not a folder.
IMAGE_SUFFIX = ".png"
FRAME_NAME = "frame_{:06d}.png"
FRAME_PATTERN = re.compile(r"^frame_\d{6}\.png$")


class FrameWriter(Protocol):
    """Takes frames at the demo's size; scales each to the output size itself."""

    def write(self, pixels: np.ndarray, palette: np.ndarray) -> None: ...
    def close(self) -> None: ...
    def abort(self) -> None: ...


def frame_count(start: float, end: float, fps: float) -> int:
    """Frames in [start, end) at ``fps``: frame k shows ``start + k / fps``."""
    return max(0, math.ceil((end - start) * fps - 1e-9))


def scale_nearest(image: np.ndarray, width: int, height: int) -> np.ndarray:
    """``image`` (H×W indices, or H×W×3 colours) resized to ``width``×``height`` by nearest
    neighbour (pixel centres). Columns first, then whole rows: two ``take`` copies, 15× faster
    at 1920×1080 than one two-dimensional fancy index, with the same result."""
    h, w = image.shape[:2]
    if (w, h) == (width, height):
        return image
    rows = ((2 * np.arange(height) + 1) * h) // (2 * height)
    cols = ((2 * np.arange(width) + 1) * w) // (2 * width)
    return np.take(np.take(image, cols, axis=1), rows, axis=0)


def check_output(out: Path, inputs: list[Path], force: bool = False) -> None:
    """UsageError unless writing ``out`` is safe (see the module docstring)."""
    suffix = out.suffix.lower()
    if suffix in VIDEO_FORMATS or suffix == IMAGE_SUFFIX:
        if out.is_dir():
            raise UsageError(
                f"-o {out}: is a folder; a {'picture' if suffix == IMAGE_SUFFIX else 'video'} needs a file name"
            )
        atomic.refuse_unsafe(out, inputs, force)
        return
    atomic.refuse_unsafe(out, inputs, force=True)
    if out.exists() and not out.is_dir():
        raise UsageError(
            f"-o {out}: is a file; use a folder name for PNG frames, a {IMAGE_SUFFIX} name for one picture "
            f"or a {'/'.join(VIDEO_FORMATS)} name for video"
        )
    if out.is_dir() and any(out.iterdir()):
        foreign = [p.name for p in out.iterdir() if not (FRAME_PATTERN.match(p.name) and p.is_file())]
        if foreign or any(atomic.same_file(p, q) for p in out.iterdir() for q in inputs):
            raise UsageError(
                f"-o {out}: folder is not empty and not an earlier render ({', '.join(sorted(foreign)[:3]) or 'holds an input'}); choose an empty or new folder"
            )
        if not force:
            raise UsageError(f"-o {out}: holds the frames of an earlier render; add --force to replace them")


class PngFolder:
    """Numbered 8-bit palette PNGs (``frame_000000.png`` …), filled in a folder beside the
    target and swapped in by :meth:`close`, so a failure part-way keeps an earlier render."""

    def __init__(self, folder: Path, width: int, height: int) -> None:
        self.folder, self.index, self.size = folder, 0, (width, height)
        self.tmp = atomic.folder_beside(folder)

    def write(self, pixels: np.ndarray, palette: np.ndarray) -> None:
        png = pngio.encode_indexed(scale_nearest(pixels, *self.size), palette)
        (self.tmp / FRAME_NAME.format(self.index)).write_bytes(png)
        self.index += 1

    def close(self) -> None:
        atomic.swap_folder(self.tmp, self.folder)

    def abort(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


class PngFile:
    """One 8-bit palette PNG, written (atomically) by :meth:`close`."""

    def __init__(self, path: Path, width: int, height: int) -> None:
        self.path, self.size = path, (width, height)
        self.data: bytes | None = None

    def write(self, pixels: np.ndarray, palette: np.ndarray) -> None:
        if self.data is not None:
            raise ValueError(f"{self.path} is one picture; a second frame has no place in it")
        self.data = pngio.encode_indexed(scale_nearest(pixels, *self.size), palette)

    def close(self) -> None:
        if self.data is not None:
            atomic.write_bytes(self.path, self.data)

    def abort(self) -> None:
        """Nothing is on disk before :meth:`close`."""


def ffmpeg_exe() -> str:
    """The ffmpeg binary bundled with imageio-ffmpeg (InputError naming the fix without it)."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise InputError(
            "video output needs imageio-ffmpeg, a demokit dependency: pip install imageio-ffmpeg (or render PNG frames to a folder)"
        ) from None
    return imageio_ffmpeg.get_ffmpeg_exe()


def _widen_pipe(pipe) -> None:
    """Let a few frames queue in the pipe (Linux; 64 KB by default is a third of one 320×200
    frame), so drawing the next frame overlaps with ffmpeg encoding the last one."""
    try:
        import fcntl

        fcntl.fcntl(pipe.fileno(), getattr(fcntl, "F_SETPIPE_SZ", 1031), 1 << 20)
    except (ImportError, OSError):
        pass


class VideoFile:
    """A video through an ffmpeg pipe; ``music`` (from ``music_start`` seconds) muxed in."""

    def __init__(
        self,
        path: Path,
        width: int,
        height: int,
        fps: float,
        music: Path | None = None,
        music_start: float = 0.0,
        duration: float | None = None,
    ) -> None:
        video_args, audio_args = VIDEO_FORMATS[path.suffix.lower()]
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
        os.close(fd)
        self.path, self.tmp, self.width, self.height = path, Path(tmp), width, height
        cmd = [
            ffmpeg_exe(),
            "-y",
            "-loglevel",
            "error",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
            f"{width}x{height}",
            "-framerate",
            f"{fps:g}",
            "-i",
            "pipe:0",
        ]
        if music is not None:
            cmd += ["-ss", f"{music_start:.6f}", "-i", str(music), "-map", "0:v:0", "-map", "1:a:0"] + audio_args
        cmd += video_args + ["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]
        if duration is not None:
            cmd += ["-t", f"{duration:.6f}"]
        self._log: IO[bytes] = tempfile.TemporaryFile()
        # A session of its own: a hang-up or Ctrl+C reaches only demokit, which then stops
        # ffmpeg and removes the temporary file (see abort).
        self._proc = subprocess.Popen(
            cmd + [str(self.tmp)],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=self._log,
            start_new_session=True,
        )
        _widen_pipe(self._proc.stdin)

    def write(self, pixels: np.ndarray, palette: np.ndarray) -> None:
        try:
            # Colours first (at the demo's size), then scaled: 3 bytes a pixel are copied
            # whole rows at a time instead of looked up once per output pixel.
            rgb = np.ascontiguousarray(scale_nearest(palette[pixels], self.width, self.height))
            self._proc.stdin.write(rgb.data)  # type: ignore[union-attr]
        except BrokenPipeError:
            self._fail()

    def close(self) -> None:
        try:
            self._proc.stdin.close()  # type: ignore[union-attr]
        except BrokenPipeError:
            pass
        if self._proc.wait() != 0:
            self._fail()
        atomic.publish(self.tmp, self.path)
        self._log.close()

    def _fail(self) -> None:
        self._proc.wait()
        self._log.seek(0)
        lines = self._log.read().decode("utf-8", "replace").strip().splitlines()
        self.abort()
        raise InputError(f"ffmpeg failed: {lines[-1] if lines else f'exit code {self._proc.returncode}'}", self.path)

    def abort(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()
        self.tmp.unlink(missing_ok=True)
        self._log.close()


def open_output(
    out: Path, width: int, height: int, fps: float, music: Path | None, start: float, duration: float
) -> FrameWriter:
    """A video writer for a video suffix, one PNG for ``.png``, a PNG folder for anything else."""
    if out.suffix.lower() in VIDEO_FORMATS:
        return VideoFile(out, width, height, fps, music, start, duration)
    if out.suffix.lower() == IMAGE_SUFFIX:
        return PngFile(out, width, height)
    return PngFolder(out, width, height)


@contextmanager
def writing(out: Path) -> Iterator[None]:
    """Report a failing write to ``out`` (no folder, read-only, disk full) as one InputError."""
    try:
        yield
    except OSError as e:
        raise atomic.write_error(e, out) from None


class Progress:
    """``42% |########        | 252/600  58.1 fps  ETA 0:06`` redrawn on a terminal; elsewhere
    (a log, CI) the same line once every ``every`` seconds, so long renders show they live."""

    def __init__(
        self,
        total: int,
        stream: IO[str] = sys.stderr,
        now: Callable[[], float] = time.monotonic,
        width: int = 30,
        every: float = 10.0,
    ) -> None:
        self.total, self.stream, self.now, self.width = total, stream, now, width
        self.tty = stream.isatty()
        self.every = 0.1 if self.tty else every
        self._t0 = now()
        self._shown = self._t0

    def line(self, done: int) -> str:
        elapsed = self.now() - self._t0
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else 0.0
        frac = done / self.total if self.total else 1.0
        bar = "#" * int(frac * self.width)
        m, s = divmod(int(round(eta)), 60)
        return f"{frac:4.0%} |{bar:<{self.width}}| {done}/{self.total}  {rate:5.1f} fps  ETA {m}:{s:02d}"

    def update(self, done: int) -> None:
        if (self.tty and done == self.total) or self.now() - self._shown >= self.every:
            self._shown = self.now()
            self.stream.write("\r" + self.line(done) if self.tty else self.line(done) + "\n")
            self.stream.flush()

    def finish(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def frame_time(start: float, k: int, fps: float) -> float:
    """The time frame ``k`` of a render from ``start`` shows (as :class:`FixedClock` counts it)."""
    return start + k / fps


def drawn_frames(
    runner, fps: float, start: float, first: int, count: int
) -> Generator[tuple[np.ndarray, np.ndarray], None, None]:
    """Frames ``first`` … ``first + count - 1`` of a render, drawn here: (pixels, palette) each,
    at the demo's own size. The framebuffer is reused: copy what you keep."""
    fb = Framebuffer(runner.demo.width, runner.demo.height)
    for k in range(first, first + count):
        runner.render(frame_time(start, k, fps), fb)
        yield fb.pixels, fb.palette


def render(
    demo,
    out: Path,
    *,
    fps: float = 60.0,
    start: float = 0.0,
    end: float | None = None,
    size: tuple[int, int] | None = None,
    scale: int = 1,
    force: bool = False,
    jobs: int | None = None,
    scheduler: str | None = None,
    progress: IO[str] | None = None,
) -> int:
    """Render ``demo`` frames [start, end) to ``out``; returns the number of frames written.
    Frames are drawn at ``size`` (default: the script's) and written ``scale`` times larger.

    With ``jobs`` or ``scheduler`` the frames are drawn by worker processes (a local Dask
    cluster of ``jobs`` workers, or the cluster at ``scheduler``) and come back in order:
    the output is the same as drawn here. ``progress`` is the stream for the progress bar
    (the command passes stderr; None draws none).
    """
    end = demo.duration if end is None else end
    if not end > start:
        raise UsageError(f"nothing to render: the end ({end:g}s) is not after the start ({start:g}s)")
    out = Path(out)
    check_output(out, list(demo.watch_files) + [demo.path], force)
    demo = at_size(demo, size)
    width, height = demo.width * scale, demo.height * scale
    n = frame_count(start, end, fps)
    if out.suffix.lower() == IMAGE_SUFFIX and n != 1:
        raise UsageError(
            f"-o {out}: one picture, but {start:g}s to {end:g}s holds {n} frames at {fps:g} fps; "
            "give --at TIME, or a folder name for frames"
        )
    if jobs is None and scheduler is None:
        from demokit import warmup
        from demokit.runner import Runner

        runner = Runner(demo)
        warmup.on_terminal(runner.prepare_steps(start, end), progress, "demokit render")
        frames = drawn_frames(runner, fps, start, 0, n)
    else:
        from demokit.farm import farmed_frames

        frames = farmed_frames(demo, fps, start, n, jobs, scheduler)
    with writing(out):
        writer = open_output(out, width, height, fps, demo.music, start, n / fps)
    bar = Progress(n, progress) if progress is not None else None
    try:
        with closing(frames):
            for k, (pixels, palette) in enumerate(frames):
                with writing(out):
                    writer.write(pixels, palette)
                if bar:
                    bar.update(k + 1)
        with writing(out):
            writer.close()
    except BaseException:
        writer.abort()
        raise
    finally:
        if bar:
            bar.finish()
    return n
