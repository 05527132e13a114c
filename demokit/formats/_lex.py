"""Lexical pieces shared by the text parsers: number syntax, line numbers, keyed fields.

The parsers read whole files with a few regex passes; these helpers serve the slow path
that runs only once something is wrong and has to be pinned to a line and column.
"""

from __future__ import annotations

import functools
import math
import re

import numpy as np

from demokit.errors import InputError

#: A decimal number as C's printf writes it, with an optional exponent. No inf, nan or "_".
#: The digits after the point belong to the point (``\d+(?:\.\d*)?``, not ``\d+\.?\d*``):
#: otherwise a run of n digits matches in n ways, and a line of long numbers that fails to
#: match (a damaged VUE line) is tried in n to the power of its numbers ways.
NUM = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
INT = r"[-+]?\d+"
NUM_RE = re.compile(NUM)
INT_RE = re.compile(INT)
_TOKEN = re.compile(r"\S*")
#: Whole numbers with more digits than this cannot be a count or an index; int_array caps them
#: (numpy's int64 conversion would overflow on 2**63).
_MAX_DIGITS = 15


def normalise_newlines(text: str) -> str:
    """CRLF and lone CR become LF; a DOS end-of-file mark (Ctrl-Z) is dropped."""
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text.rstrip("\x1a")


def line_at(text: str, offset: int, first_line: int = 1) -> tuple[int, int]:
    """(line, column), both 1-based, of ``offset`` in ``text`` whose offset 0 is on ``first_line``."""
    line = first_line + text.count("\n", 0, offset)
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, column


def number(token: str, what: str, line: int, column: int, integer: bool = False) -> float | int:
    """``token`` as a number, or an InputError saying what was expected where."""
    pattern = INT_RE if integer else NUM_RE
    kind = "a whole number" if integer else "a number"
    if pattern.fullmatch(token):
        if integer and len(token.lstrip("+-")) > _MAX_DIGITS:
            raise InputError(f"{what}: {token[:20]}… ({len(token)} digits) is too large", line=line, column=column)
        value = int(token) if integer else float(token)
        if not math.isfinite(value):
            raise InputError(f"{what}: {token[:20]} is too large, expected a finite number", line=line, column=column)
        return value
    if not token:
        raise InputError(f"{what}: expected {kind}, the line ends here (truncated file?)", line=line, column=column)
    raise InputError(f"{what}: expected {kind}, got {token!r}", line=line, column=column)


@functools.cache
def _key_re(key: str) -> re.Pattern[str]:
    return re.compile(rf"[ \t]*{re.escape(key)}[ \t]*[:=][ \t]*", re.IGNORECASE)


def keyed_numbers(
    text: str, line: int, start: int, keys: tuple[str, ...], what: str, integer: bool = False
) -> tuple[list, int]:
    """Read ``KEY: value`` (or ``KEY=value``) pairs in this order from ``text[start:]``.

    Returns the values and the offset after the last one. The space after the colon
    is optional; a missing key or a bad value raises an InputError at its column.
    """
    values: list = []
    pos = start
    for key in keys:
        m = _key_re(key).match(text, pos)
        if m is None:
            rest = text[pos:].strip()
            got = f"got {rest[:30]!r}" if rest else "the line ends here (truncated file?)"
            column = pos + 1 + len(text[pos:]) - len(text[pos:].lstrip())
            raise InputError(f"{what}: expected {key}: followed by a number, {got}", line=line, column=column)
        token_match = _TOKEN.match(text, m.end())
        assert token_match is not None, "the token pattern also matches the empty string"
        token = token_match.group()
        values.append(number(token, f"{what}, {key}", line, m.end() + 1, integer))
        pos = m.end() + len(token)
    return values, pos


def value_column(text: str, key: str) -> int:
    """1-based column of the value after ``KEY:`` (or ``KEY=``) in a line, 1 when the key is absent."""
    m = re.search(rf"\b{re.escape(key)}[ \t]*[:=][ \t]*", text, re.IGNORECASE)
    return m.end() + 1 if m else 1


def int_array(digits: np.ndarray) -> np.ndarray:
    """Strings of digits as int64; a string too long for any index becomes 10**15, which every
    range check then refuses (the message quotes the text, not this stand-in)."""
    digits = np.asarray(digits, dtype=str)
    too_long = np.char.str_len(digits) > _MAX_DIGITS
    if too_long.any():
        digits = np.where(too_long, "1" + "0" * _MAX_DIGITS, digits)
    return digits.astype(np.int64)


def last_content_line(text: str) -> int:
    """The number of the last line that is not blank (1 for an empty text)."""
    return text.rstrip().count("\n") + 1


def hint_truncation(error: InputError, last_line: int) -> InputError:
    """A problem on the last line of a file most likely means the file was cut off: say so."""
    if error.line != last_line or "truncated" in error.message:
        return error
    return InputError(error.message + " (truncated file?)", error.file, error.line, error.column)
