"""One error type for bad input, so the CLI can print it as one line and exit 1."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass
class InputError(Exception):
    """Bad input from a user's file: where it is, and what was expected.

    Formats as ``file:line:column: message`` (line and column only where known),
    the shape compilers and linters use, so editors can jump to it.
    """

    message: str
    file: str | Path | None = None
    line: int | None = None
    column: int | None = None

    def __post_init__(self) -> None:
        super().__init__(str(self))

    def __str__(self) -> str:
        where = [str(self.file)] if self.file is not None else []
        if self.line is not None:
            where.append(str(self.line))
            if self.column is not None:
                where.append(str(self.column))
        return ":".join(where + [" " + self.message]) if where else self.message

    def at(self, file: str | Path) -> InputError:
        """The same error attributed to ``file`` (parsers do not know their file name)."""
        return InputError(self.message, file, self.line, self.column)


class InputErrors(Exception):
    """Several input errors reported together (a script is checked as a whole)."""

    def __init__(self, errors: list[InputError]):
        self.errors = list(errors)
        super().__init__("\n".join(str(e) for e in self.errors))


class UsageError(Exception):
    """Bad command-line usage (exit code 2)."""
