"""Writing a converted file safely: never over an input, never half a file.

The output is written to a temporary file in the output's own folder and renamed over
the target only once complete (a rename within one folder is atomic), so a failure at
any point leaves nothing behind and an existing file intact.
"""

from __future__ import annotations

from pathlib import Path

from demokit import atomic
from demokit.errors import InputError, UsageError


def check_output(output: Path, inputs: list[Path], force: bool) -> None:
    """Refuse an output that is one of the inputs, that exists (unless ``force``), or that
    is a folder or in none."""
    atomic.refuse_unsafe(output, inputs, force)
    if output.is_dir():
        raise UsageError(f"output {output} is a folder, expected a file name")
    if not output.parent.is_dir():
        raise UsageError(f"folder {output.parent} does not exist")


def write_atomic(output: Path, text: str, encoding: str = "latin-1") -> None:
    """Write ``text`` (its line ends as given) to ``output`` via a temporary file + rename;
    a folder that refuses it (read-only, full disk) is one error line naming the file."""
    try:
        atomic.write_bytes(output, text.encode(encoding, errors="replace"))
    except OSError as e:
        raise InputError(f"cannot write: {e.strerror or e}", output) from None
