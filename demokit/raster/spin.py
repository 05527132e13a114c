"""Waiting for another thread without sleeping: a short busy wait outside the GIL.

Waking a sleeping thread costs tens of microseconds here (more on a virtual machine whose
idle core has to be woken), and a frame hands bands to helpers and waits for them once per
batch: several times per millisecond. :func:`wait_change` polls one int64 of a shared array
with an acquiring atomic load and the CPU's spin-wait hint, for at most a given number of
time-stamp-counter ticks, inside compiled code that has released the GIL; :func:`park`
first marks the thread as idle, so whoever waits for it finds the GIL free.
"""

from __future__ import annotations

import platform
import time
from functools import cache

import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from demokit.jit import kernel
from demokit.raster.atomic import load_acquire, store_release

_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")


@intrinsic
def _ticks(typingctx):
    """The CPU's time-stamp counter (``llvm.readcyclecounter``; 0 where the CPU has none)."""
    sig = types.int64()

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(i64, []), "llvm.readcyclecounter")
        return builder.call(fn, [])

    return sig, codegen


@intrinsic
def _relax(typingctx):
    """The spin-wait hint (``pause`` on x86, which also frees the core's other hardware thread)."""
    sig = types.void()

    def codegen(context, builder, signature, args):
        if _X86:
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(ir.VoidType(), []), "llvm.x86.sse2.pause"
            )
            builder.call(fn, [])
        return context.get_dummy_value()

    return sig, codegen


@kernel
def ticks() -> int:
    """The time-stamp counter, from Python (for calibration)."""
    return _ticks()


@kernel
def wait_change(flags, i, old, limit) -> int:
    """Poll ``flags[i]`` until it differs from ``old`` or ``limit`` counter ticks have
    passed; the last value read."""
    start = _ticks()
    while True:
        value = load_acquire(flags, i)
        if value != old or _ticks() - start > limit:
            return value
        _relax()


@kernel
def park(mark, j, value, flags, i, old, started, limit) -> int:
    """``mark[j] = value``, then :func:`wait_change` on ``flags[i]``; once that changed, on
    ``started[0]`` until it is not 0. The store happens after the GIL is released: a thread
    waiting for the mark can take the GIL at once. The second wait keeps this thread out
    of the GIL until the thread that changed the flag has released it (``started`` is set
    from compiled code): taking a GIL that is held means sleeping until it is handed over,
    tens of microseconds on a virtual machine."""
    store_release(mark, j, value)
    now = wait_change(flags, i, old, limit)
    if now != old:
        wait_change(started, 0, 0, limit)
    return now


@cache
def ticks_per_second() -> float:
    """Time-stamp counter ticks per second, measured once (0 where the counter does not run)."""
    ticks()  # compiled or loaded before the clock starts
    t0, c0 = time.perf_counter(), ticks()
    time.sleep(0.005)
    t1, c1 = time.perf_counter(), ticks()
    return max(c1 - c0, 0) / (t1 - t0)


def ticks_for(seconds: float) -> int:
    """``seconds`` in counter ticks; 0 (do not spin) where the counter does not run."""
    return int(seconds * ticks_per_second())


def new_flags(n: int) -> np.ndarray:
    """``n`` shared int64 slots for :func:`wait_change`."""
    return np.zeros(n, dtype=np.int64)
