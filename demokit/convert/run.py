"""One conversion, start to finish: pick the importer, read, write the output safely.

Shared by ``demokit convert`` and ``tools/convert3d.py``. Everything is read and
converted in memory first; only a complete result is written (see :mod:`.output`).
"""

from __future__ import annotations

from pathlib import Path

from demokit.convert.asc_writer import write_asc
from demokit.convert.importers import Imported, Options, importer_for
from demokit.convert.output import check_output, write_atomic
from demokit.convert.vue_writer import write_vue
from demokit.errors import InputError, UsageError
from demokit.formats.model import MAX_FPS

WRITERS = {".vue": "an animation", ".asc": "a scene of meshes"}


def format_output(imported: Imported, suffix: str, source: str) -> str:
    """The output text for ``suffix`` (.vue or .asc)."""
    if suffix == ".vue":
        if imported.vue is None:
            raise UsageError(f"{source} holds no animation to write as .vue")
        return write_vue(imported.vue)
    if suffix == ".asc":
        if imported.scene is None:
            raise UsageError(f"{source} holds no meshes to write as .asc; write a .vue instead")
        return write_asc(imported.scene)
    raise UsageError(f"output {suffix or 'without a suffix'}: expected " + " or ".join(WRITERS))


def convert(inputs: list[Path], output: Path, force: bool = False, fps: float | None = None) -> list[str]:
    """Convert ``inputs`` into ``output``; returns the importer's notes for the user."""
    if not inputs:
        raise UsageError("no input files")
    if fps is not None and not 0 < fps <= MAX_FPS:
        raise UsageError(f"--fps {fps:g}: expected frames per second above 0 and at most {MAX_FPS:g}")
    check_output(output, inputs, force)
    importer = importer_for(inputs)
    imported = importer.read(inputs, Options(fps=fps))
    try:
        text = format_output(imported, output.suffix.lower(), ", ".join(str(p) for p in inputs[:2]))
    except InputError as e:
        if e.file is not None:
            raise
        raise InputError(f"{e.message} (converting to {output})", inputs[0]) from None
    write_atomic(output, text)
    return imported.notes
