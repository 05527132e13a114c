"""Where a relative file name in a script is found: asset folders first, then the script's.

A demo like ``classic1998.yaml`` refers to files the project does not ship; the user names
the folder that holds them (``--assets DIR``, or ``assets:`` in the script), while files
that come with the script (its music) are still found beside it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path


def resolve(name: str | Path, folders: Sequence[Path]) -> Path:
    """The first existing ``folder / name``; when none exists, the one in the last folder.

    Absolute names (and ``~``) are returned as they are. ``folders`` ends with the
    script's own folder, so an error names the place a user would look first.
    """
    p = Path(name).expanduser()
    if p.is_absolute() or not folders:
        return p
    for folder in folders:
        candidate = folder / p
        if candidate.exists():
            return candidate
    return folders[-1] / p
