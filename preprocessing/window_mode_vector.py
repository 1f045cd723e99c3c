"""The mode of a small square window of uint16 depths by vector compares, for compiled (numba)
loops: the inner step of the fast pixel filter (paper eq. 16, ``preprocessing.depth_repair_fast``).

``square_window_mode(flat, corner, stride, side, increment)`` returns the mode of the non-zero
values of the ``side`` x ``side`` window whose top-left pixel is ``flat[corner]`` and whose rows
lie ``stride`` elements apart, the smallest value among the most frequent (the tie-break of
``preprocessing.depth_repair.window_mode``), 0 when every value is 0, and -1 for a side it does not
handle (``VECTOR_SIDES``), which the caller then counts another way.

How: the window's values are gathered into 32-lane vectors of uint16 (``row_load_lanes(side)``
values read per row, so up to that many minus ``side`` values to the right of each window row are
read and ignored: the caller pads its frame). For each of the side² values, one compare against
every lane adds 1 to the count of each equal lane; the key ``count * 2**16 + (65535 - value)``
(0 for a zero) is largest for the largest count and, among equal counts, the smallest value; its
maximum over the lanes gives the mode. Against a table of 65,536 counters (count, then clear) it
costs side² x ceil(side²/32) compares instead of a load, store and compare per value, and has no
store-to-load dependency between equal depths; ``python benchmarks/window_mode.py`` times both,
per window, in one run.

The vector code is generated as LLVM IR by a numba intrinsic: LLVM lowers the 32-lane vectors to
what the CPU has (AVX-512: one register; AVX2 or NEON: several), so the result is the same on every
machine. ``increment`` must be 1 and must reach the compiled loop as a run-time value (an argument of the
outermost compiled function): LLVM then keeps each compare-and-add a masked add, while a constant 1
lets it widen every compare mask to a vector first, which spills registers and made 9x9 windows
2.7x slower in that benchmark.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

LANES = 32
"""uint16 lanes per vector (512 bits)."""

VECTOR_SIDES = (3, 5, 7, 9, 11)
"""Window sides ``square_window_mode`` computes; larger windows cost more compares than a table."""

_I16, _I32, _I64 = ir.IntType(16), ir.IntType(32), ir.IntType(64)


def row_load_lanes(side: int) -> int:
    """Values read per window row: the smallest power of two >= ``side`` (at least 4)."""
    lanes = 4
    while lanes < side:
        lanes *= 2
    return lanes


def _splat(builder: ir.IRBuilder, scalar: ir.Value, lanes: int) -> ir.Value:
    """A vector of ``lanes`` copies of ``scalar``."""
    vector = builder.insert_element(ir.Constant(ir.VectorType(scalar.type, lanes), None), scalar, ir.Constant(_I32, 0))
    return builder.shuffle_vector(vector, vector, ir.Constant(ir.VectorType(_I32, lanes), [0] * lanes))


def _constant(ty: ir.IntType, lanes: int, value: int) -> ir.Constant:
    return ir.Constant(ir.VectorType(ty, lanes), [ir.Constant(ty, value)] * lanes)


def _gather_chunks(builder: ir.IRBuilder, rows: list[ir.Value], side: int, load: int) -> list[ir.Value]:
    """The window's side² values, row by row, in 32-lane vectors; lanes past side² hold 0."""
    n = side * side
    widen = ir.Constant(ir.VectorType(_I32, LANES), [k if k < load else load for k in range(LANES)])
    zero_row = _constant(_I16, load, 0)
    chunks = []
    for m in range((n + LANES - 1) // LANES):
        chunk = _constant(_I16, LANES, 0)
        for dr, row in enumerate(rows):
            lanes = [k for k in range(LANES) if LANES * m + k < n and (LANES * m + k) // side == dr]
            if not lanes:
                continue
            wide = builder.shuffle_vector(row, zero_row, widen)
            pick = [LANES + (LANES * m + k) % side if k in lanes else k for k in range(LANES)]
            chunk = builder.shuffle_vector(chunk, wide, ir.Constant(ir.VectorType(_I32, LANES), pick))
        chunks.append(chunk)
    return chunks


@intrinsic(prefer_literal=True)
def _window_mode_literal(typingctx, flat, corner, stride, side, increment):  # noqa: ANN001, ANN202
    """numba intrinsic: ``square_window_mode`` for a literal ``side`` (see the module docstring).
    flat: 1-D C-contiguous uint16 array; corner, stride: integers; increment: integer 1."""
    if not isinstance(side, types.IntegerLiteral) or side.literal_value not in VECTOR_SIDES:
        return None
    s = side.literal_value
    n = s * s
    load = row_load_lanes(s)
    signature = types.int64(flat, corner, stride, side, increment)

    def codegen(context, builder, sig, args):  # noqa: ANN001, ANN202
        base = context.make_array(sig.args[0])(context, builder, args[0]).data
        start = context.cast(builder, args[1], sig.args[1], types.int64)
        step = context.cast(builder, args[2], sig.args[2], types.int64)
        one = builder.trunc(context.cast(builder, args[4], sig.args[4], types.int64), _I16)
        row_start = [builder.add(start, builder.mul(step, ir.Constant(_I64, dr))) for dr in range(s)]

        def element(index: ir.Value, ty: ir.Type) -> ir.Value:
            return builder.load(builder.gep(base, [index], inbounds=True, source_etype=_I16), typ=ty, align=2)

        rows = [element(i, ir.VectorType(_I16, load)) for i in row_start]
        chunks = _gather_chunks(builder, rows, s, load)
        ones = _splat(builder, one, LANES)
        counts = [_constant(_I16, LANES, 0) for _ in chunks]
        for j in range(n):  # one value at a time against every lane: counts stay in registers
            value = _splat(builder, element(builder.add(row_start[j // s], ir.Constant(_I64, j % s)), _I16), LANES)
            for m, chunk in enumerate(chunks):
                equal = builder.icmp_unsigned("==", chunk, value)
                counts[m] = builder.select(equal, builder.add(counts[m], ones), counts[m])
        wide = ir.VectorType(_I32, LANES)
        best = None
        for chunk, count in zip(chunks, counts):
            key = builder.or_(builder.shl(builder.zext(count, wide), _constant(_I32, LANES, 16)),
                              builder.sub(_constant(_I32, LANES, 65535), builder.zext(chunk, wide)))
            key = builder.select(builder.icmp_unsigned("!=", chunk, _constant(_I16, LANES, 0)), key,
                                 _constant(_I32, LANES, 0))
            best = key if best is None else builder.select(builder.icmp_unsigned(">", key, best), key, best)
        reduce_max = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(_I32, [wide]), f"llvm.vector.reduce.umax.v{LANES}i32")
        top = builder.call(reduce_max, [best])
        mode = builder.sub(ir.Constant(_I32, 65535), builder.and_(top, ir.Constant(_I32, 0xFFFF)))
        mode = builder.select(builder.icmp_unsigned("==", top, ir.Constant(_I32, 0)), ir.Constant(_I32, 0), mode)
        return builder.zext(mode, _I64)

    return signature, codegen


@njit(cache=True, inline="always")
def square_window_mode(flat: np.ndarray, corner: int, stride: int, side: int, increment: int) -> int:
    """Mode of the non-zero values of the side x side window at ``flat[corner]`` (rows ``stride``
    apart; ``row_load_lanes(side)`` values are read per row), ties to the smallest value; 0 when all
    are 0; -1 when ``side`` is not in ``VECTOR_SIDES``. ``increment`` must be 1 (see the module
    docstring). flat: 1-D C-contiguous uint16; corner, stride, side, increment: integers."""
    if side == 5:
        return _window_mode_literal(flat, corner, stride, 5, increment)
    if side == 9:
        return _window_mode_literal(flat, corner, stride, 9, increment)
    if side == 3:
        return _window_mode_literal(flat, corner, stride, 3, increment)
    if side == 7:
        return _window_mode_literal(flat, corner, stride, 7, increment)
    if side == 11:
        return _window_mode_literal(flat, corner, stride, 11, increment)
    return -1
