"""Option values several commands share (not a command itself: the name starts with _)."""

from __future__ import annotations

import argparse
import re

from demokit.errors import UsageError
from demokit.raster import threads


def parse_size(text: str, limit: int = 16384) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` (``640x480``, ``640X480``) with each side in 1..limit; UsageError otherwise."""
    m = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not m or not (1 <= int(m[1]) <= limit and 1 <= int(m[2]) <= limit):
        raise UsageError(f"--size {text!r}: expected WxH such as 640x480, width and height 1..{limit}")
    return int(m[1]), int(m[2])


def scale_factor(text: str) -> int:
    """A whole-number pixel scale 1..64 (argparse type)."""
    if not text.isdigit() or not 1 <= int(text) <= 64:
        raise argparse.ArgumentTypeError(f"expected a whole number from 1 to 64, got {text!r}")
    return int(text)


def add_threads(parser: argparse.ArgumentParser) -> None:
    """``--threads N`` (default ``DEMOKIT_THREADS``, else every core): the rasterizer's thread
    count, set when the command line is parsed, so a command adds it with this one call."""
    parser.add_argument(
        "--threads",
        type=_threads,
        default=threads.ENV,  # a string default goes through ``type`` too: the variable is checked
        metavar="N",
        help=f"threads to draw each frame with (default: ${threads.ENV}, else every core); same picture for any N",
    )


def _threads(text: str) -> int:
    try:
        return threads.configure(None if text == threads.ENV else threads.parse(text, "--threads"))
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None
