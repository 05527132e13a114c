"""demokit: a demoscene framework with a 1998-style software 3D engine."""

from demokit.effect import Context, Effect, Frame, Param
from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.hookspecs import hookimpl

__version__ = "0.1.0"

__all__ = ["Context", "Effect", "Frame", "Framebuffer", "InputError", "Param", "hookimpl", "__version__"]
