"""Typed pointers from integer addresses, for compiled code that reads buffers listed in a
table (numba intrinsics; they compile to one ``inttoptr`` each).

The numba dispatcher type-checks and unboxes every array argument on every call from Python,
so a hot entry with many buffers passes one int64 table of their addresses instead
(:func:`chainsat.dynamics.articulated.rhs_at`); whoever builds the table keeps the buffers
alive.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic


@intrinsic
def f64_at(typingctx, address):
    """The float64 pointer at integer ``address`` (use with ``numba.carray``)."""
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.DoubleType().as_pointer())
    return types.CPointer(types.float64)(types.int64), codegen


@intrinsic
def i64_at(typingctx, address):
    """The int64 pointer at integer ``address`` (use with ``numba.carray``)."""
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(64).as_pointer())
    return types.CPointer(types.int64)(types.int64), codegen
