"""Write outputs all at once: a temporary file beside the target, renamed over it at the end.

A failure (bad input found half-way, ffmpeg dying, Ctrl+C) leaves no half-written file,
and the finished file gets the permissions a plain ``open()`` would give (mkstemp's
files are private, 0600). Folders work the same way: a new one is filled beside the
target and swapped in when complete. One rule for every output: never an input, and
never replacing something that exists unless the user said ``--force``.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from demokit.errors import InputError, UsageError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def replacing(path: str | Path, suffix: str = ".tmp") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` when the block succeeds."""
    path = Path(path)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        publish(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def publish(tmp: Path, path: Path) -> None:
    """Give a finished temporary file ordinary permissions and rename it to ``path``."""
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, path)


def write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with replacing(path) as tmp:
        tmp.write_bytes(data)


def same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name one file (through links too): an output must never be an input."""
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def refuse_unsafe(out: Path, inputs: Sequence[Path], force: bool) -> None:
    """UsageError if ``out`` is one of ``inputs`` (never allowed) or exists and ``force`` is off."""
    for p in inputs:
        if same_file(out, p):
            raise UsageError(f"-o {out}: is also an input ({p}); refusing to overwrite an input")
    if (out.exists() or out.is_symlink()) and not force:
        raise UsageError(f"-o {out}: already exists; add --force to replace it")


def write_error(error: OSError, out: Path) -> InputError:
    """One clear line for an output that cannot be written (no folder, read-only, disk full)."""
    if error.errno == errno.ENOENT:
        return InputError(f"cannot write here: folder {out.parent} does not exist", out)
    reasons = {
        errno.EROFS: "the file system is read-only",
        errno.EACCES: "permission denied",
        errno.EPERM: "permission denied",
        errno.ENOSPC: "no space left on the device",
        errno.EDQUOT: "disk quota exceeded",
    }
    return InputError(f"cannot write: {reasons.get(error.errno or 0, error.strerror or str(error))}", out)


def folder_beside(path: Path) -> Path:
    """A new private folder next to ``path`` (same file system, so it can be renamed onto it)."""
    return Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}."))


def swap_folder(new: Path, path: Path) -> None:
    """Put the complete folder ``new`` where ``path`` is; the old ``path`` (if any) goes only then."""
    os.chmod(new, 0o777 & ~_umask())
    if path.is_dir() and any(path.iterdir()):
        old = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.old."))
        os.replace(path, old)
        os.replace(new, path)
        shutil.rmtree(old)
    else:
        os.replace(new, path)
