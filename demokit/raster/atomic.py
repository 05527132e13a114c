"""Atomic loads, stores and adds on int64 array slots, for threads that share a batch
without the GIL (numba exposes no atomics on the CPU)."""

from __future__ import annotations

from numba.core import types
from numba.extending import intrinsic

from demokit.raster.prefetch import element_pointer


@intrinsic
def load_acquire(typingctx, arr, i):
    """``arr[i]`` of an int64 array, read with an acquiring atomic load (never hoisted out of a loop)."""
    sig = types.int64(arr, i)

    def codegen(context, builder, signature, args):
        return builder.load_atomic(element_pointer(context, builder, signature, args), "acquire", 8)

    return sig, codegen


@intrinsic
def store_release(typingctx, arr, i, value):
    """``arr[i] = value`` for an int64 array, as a releasing atomic store."""
    sig = types.void(arr, i, value)

    def codegen(context, builder, signature, args):
        builder.store_atomic(args[2], element_pointer(context, builder, signature, args), "release", 8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def fetch_add(typingctx, arr, i, value):
    """``arr[i] += value`` for an int64 array as one atomic step; the value before it."""
    sig = types.int64(arr, i, types.int64)

    def codegen(context, builder, signature, args):
        return builder.atomic_rmw("add", element_pointer(context, builder, signature, args), args[2], "seq_cst")

    return sig, codegen
