"""A cache prefetch hint for kernels (``llvm.prefetch``), which numba does not expose.

A triangle walks down the screen one row at a time, so each row starts on cache lines of
the 1/z buffer the hardware prefetcher has not guessed; on a 1920×1080 frame those misses
cost more than the pixels. Asking for the line a few rows ahead hides most of them.
"""

from __future__ import annotations

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic


def element_pointer(context, builder, signature, args):
    """In an intrinsic's code generation: the address of ``arr[i]`` for arguments ``(arr, i, ...)``
    (1-D array, ``0 <= i < len(arr)``: no wraparound, no bounds check)."""
    aryty = signature.args[0]
    ary = context.make_array(aryty)(context, builder, args[0])
    return cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]], wraparound=False, boundscheck=False)


@intrinsic
def prefetch(typingctx, arr, i):
    """Hint that ``arr[i]`` (1-D array, ``0 <= i < len(arr)``) will be written soon."""
    sig = types.void(arr, i)

    def codegen(context, builder, signature, args):
        ptr = element_pointer(context, builder, signature, args)
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]), "llvm.prefetch.p0"
        )
        # rw=1 (write), locality=3 (keep in all cache levels), cache type=1 (data).
        builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 1), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return sig, codegen
