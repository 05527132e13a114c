"""Where a relative file name in a script is found: asset folders first, then the script's.

A demo like ``classic1998.yaml`` refers to files the project does not ship; the user names
the folder that holds them (``--assets DIR``, or ``assets:`` in the script), while files
that come with the script (its music) are still found beside it.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Lookup:
    """One resolved name: as written, the folder it was found in (None: absolute), the result."""

    name: str
    folder: Path | None
    path: Path


_recorders: ContextVar[tuple[list[Lookup], ...]] = ContextVar("asset_recorders", default=())


@contextmanager
def recording() -> Iterator[list[Lookup]]:
    """Collect every :func:`resolve` made in the block, so ``demokit pack`` ships exactly those files."""
    found: list[Lookup] = []
    token = _recorders.set((*_recorders.get(), found))
    try:
        yield found
    finally:
        _recorders.reset(token)


def resolve(name: str | Path, folders: Sequence[Path]) -> Path:
    """The first existing ``folder / name``; when none exists, the one in the last folder.

    Absolute names (and ``~``) are returned as they are. ``folders`` ends with the
    script's own folder, so an error names the place a user would look first.
    """
    p = Path(name).expanduser()
    if p.is_absolute() or not folders:
        return _record(name, None, p)
    for folder in folders:
        candidate = folder / p
        if candidate.exists():
            return _record(name, folder, candidate)
    return _record(name, folders[-1], folders[-1] / p)


def _record(name: str | Path, folder: Path | None, path: Path) -> Path:
    for found in _recorders.get():
        found.append(Lookup(str(name), folder, path))
    return path
