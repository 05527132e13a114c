"""The effect API: what a plugin subclasses, and what it is handed each frame.

An effect never reads a clock. It gets a :class:`Frame` with the time in seconds, beats
and clip-local seconds plus its parameters already evaluated at that time, so the same
time always gives the same pixels, in ``play`` and in ``render`` alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from demokit import assets
from demokit import palette as pal
from demokit.framebuffer import Framebuffer

#: Parameter kinds an effect can declare; the script validator checks values against them.
PARAM_TYPES = ("float", "int", "bool", "str", "colour", "choice", "path", "vec3")


@dataclass(frozen=True)
class Param:
    """One declared parameter: its type, default, allowed range or choices, and a doc line.

    ``float``, ``int`` and ``vec3`` (three floats) may be keyframed in a script; the other
    kinds are constants. ``path`` values are resolved next to the script; ``suffixes``
    (lower case, with the dot) lists the file types a path accepts (None: any).
    """

    type: str | type = "float"
    default: Any = None
    min: float | None = None
    max: float | None = None
    choices: tuple[str, ...] | None = None
    doc: str = ""
    suffixes: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        names = {float: "float", int: "int", bool: "bool", str: "str"}
        kind = self.type if isinstance(self.type, str) else names.get(self.type, self.type)
        if kind not in PARAM_TYPES:
            raise ValueError(f"unknown parameter type {self.type!r}; expected one of {', '.join(PARAM_TYPES)}")
        object.__setattr__(self, "type", kind)
        if kind == "choice" and not self.choices:
            raise ValueError("a choice parameter needs choices")
        if self.choices is not None:
            object.__setattr__(self, "choices", tuple(self.choices))

    @property
    def animatable(self) -> bool:
        return self.type in ("float", "int", "vec3")


@dataclass
class Context:
    """What an effect may use while it sets up: sizes, its palette range, asset lookup.

    ``palette`` is a copy of the script's base palette, so an effect can build shading
    tables against the colours other clips will show; ``params`` holds the parameter
    values at the clip's start.
    """

    width: int
    height: int
    palette_range: tuple[int, int] = (0, 255)
    base_dir: Path = field(default_factory=Path.cwd)
    params: dict[str, Any] = field(default_factory=dict)
    palette: np.ndarray = field(default_factory=pal.grey)
    asset_folders: list[Path] = field(default_factory=list)

    def asset(self, name: str | Path) -> Path:
        """Resolve a file name: the asset folders first, then the script's folder."""
        return assets.resolve(name, [*self.asset_folders, self.base_dir])


@dataclass
class Frame:
    """One frame as an effect sees it.

    ``t``: demo time in seconds; ``beat``: demo time in beats (tempo map applied);
    ``local``: seconds since the clip started; ``progress``: 0 at the clip's start, 1 at
    its end; ``params``: every declared parameter evaluated at ``t``;
    ``palette_range``: the (lo, hi) indices this clip owns and may write.
    """

    fb: Framebuffer
    t: float
    beat: float = 0.0
    local: float = 0.0
    progress: float = 0.0
    duration: float = 0.0
    params: dict[str, Any] = field(default_factory=dict)
    palette_range: tuple[int, int] = (0, 255)


class Effect:
    """Base class of every effect. Subclass, set ``name`` and ``params``, write ``draw``.

    ``setup`` runs once per clip instance (load meshes, build textures and shading tables,
    write the clip's palette range); ``draw`` runs every frame and must depend only on the
    frame it is given.
    """

    name: ClassVar[str] = ""
    params: ClassVar[dict[str, Param]] = {}

    def setup(self, ctx: Context) -> None:
        """Prepare assets. The default does nothing."""

    def prepare(self, frame: Frame) -> None:
        """Reach every numba kernel ``draw`` will need, before the demo's clock starts.

        The runner calls it for each clip with frames at a few of the clip's times (its start,
        middle and end, into a scratch framebuffer); the first run compiles the kernels, later
        runs load them from the cache. The default draws the frame, which reaches every kernel
        ``draw`` calls at that time; override it when ``draw`` reaches a kernel only at others.
        """
        self.draw(frame)

    def draw(self, frame: Frame) -> None:  # pragma: no cover - abstract
        raise NotImplementedError(f"effect {self.name!r} does not implement draw()")
