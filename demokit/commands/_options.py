"""Option values several commands share (not a command itself: the name starts with _)."""

from __future__ import annotations

import re

from demokit.errors import UsageError


def parse_size(text: str, limit: int = 16384) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` (``640x480``, ``640X480``) with each side in 1..limit; UsageError otherwise."""
    m = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not m or not (1 <= int(m[1]) <= limit and 1 <= int(m[2]) <= limit):
        raise UsageError(f"--size {text!r}: expected WxH such as 640x480, width and height 1..{limit}")
    return int(m[1]), int(m[2])
