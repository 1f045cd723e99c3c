"""The candidates of the paper's pixel filter (eq. 16), 16 pixels at a time, for the compiled fast
filter (``preprocessing.depth_repair_fast``): which zero pixels reach T1 or T2.

``candidate_block(...)`` tests the 16 pixels of one row that start at flat index ``p`` of a padded
frame (``i`` in the unpadded one) and appends the candidates among them, as ``(i << 32) | p``
(uint64), to the list of their parameter set: inside the region of interest or outside it. A pixel
is a candidate when it is 0 and n1 >= T1 or n2 >= T2 for its set, n1 and n2 its inner- and
outer-window counts of valid pixels from an integral image with the padded frame's stride (four
loads per window; the integral's columns beyond the frame must exist). Only the first ``lanes``
pixels are tested (the end of a row).

Generated as LLVM IR by a numba intrinsic: the compare of the 16 depths with 0, the 16 window
counts of each of the four windows, the threshold tests and the append (``llvm.masked.compressstore``:
the chosen lanes stored one after the other) are each one vector operation instead of a loop
with a branch per pixel. LLVM lowers them to what the CPU has (on CPUs without AVX-512 the append
becomes a short sequence of scalar stores), so the result is the same on every machine.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

BLOCK = 16
"""Pixels tested per call; each candidate list needs this many slots of room past its end."""

_I1, _I8, _I16, _I32, _I64 = ir.IntType(1), ir.IntType(8), ir.IntType(16), ir.IntType(32), ir.IntType(64)


def _vector(ty: ir.IntType, values: list[int]) -> ir.Constant:
    return ir.Constant(ir.VectorType(ty, len(values)), [ir.Constant(ty, v) for v in values])


def _splat(builder: ir.IRBuilder, scalar: ir.Value) -> ir.Value:
    vector = builder.insert_element(ir.Constant(ir.VectorType(scalar.type, BLOCK), None), scalar, ir.Constant(_I32, 0))
    return builder.shuffle_vector(vector, vector, _vector(_I32, [0] * BLOCK))


@intrinsic
def candidate_block(typingctx, depth, p, region, i, ii, windows, thresholds, lanes,  # noqa: ANN001, ANN201
                    inside, n_inside, outside, n_outside):
    """numba intrinsic; returns (n_inside, n_outside) after the append.

    depth: the padded frame, flat uint16; p: the block's first pixel in it; region: the unpadded
    region mask, flat uint8 (read only for the first ``lanes`` pixels); i: the block's first
    pixel in it; ii: the integral image of ``depth != 0``, flat int32, with ``depth``'s stride;
    windows: int64 (17,) = for the inside inner, inside outer, outside inner and outside outer
    window in turn, the four integral offsets (bottom-right, top-right, bottom-left, top-left)
    from ``p - windows[16]``; thresholds: int64 (4,) = inside T1, T2, outside T1, T2; lanes: pixels
    to test (<= 16); inside, outside: uint64 candidate lists with ``n_inside`` and ``n_outside``
    entries and at least ``BLOCK`` more slots."""
    signature = types.UniTuple(types.int64, 2)(depth, p, region, i, ii, windows, thresholds, lanes,
                                               inside, n_inside, outside, n_outside)

    def codegen(context, builder, sig, args):  # noqa: ANN001, ANN202
        def data(k: int) -> ir.Value:
            return context.make_array(sig.args[k])(context, builder, args[k]).data

        def integer(k: int) -> ir.Value:
            return context.cast(builder, args[k], sig.args[k], types.int64)

        def load(base: ir.Value, index: ir.Value, ty: ir.IntType, n: int | None = None) -> ir.Value:
            address = builder.gep(base, [index], inbounds=True, source_etype=ty)
            return builder.load(address, typ=ty if n is None else ir.VectorType(ty, n), align=1)

        depth_at, region_at, ii_at, windows_at, thresholds_at = data(0), data(2), data(4), data(5), data(6)
        p_, i_, lanes_ = integer(1), integer(3), integer(7)
        in_lane = builder.icmp_signed("<", _vector(_I32, list(range(BLOCK))), _splat(builder, builder.trunc(lanes_, _I32)))
        missing = builder.icmp_unsigned("==", load(depth_at, p_, _I16, BLOCK), _vector(_I16, [0] * BLOCK))
        masked_load = cgutils.get_or_insert_function(builder.module, ir.FunctionType(
            ir.VectorType(_I8, BLOCK), [ir.PointerType(), _I32, ir.VectorType(_I1, BLOCK), ir.VectorType(_I8, BLOCK)]),
            f"llvm.masked.load.v{BLOCK}i8.p0")
        region_block = builder.call(masked_load, [builder.gep(region_at, [i_], inbounds=True, source_etype=_I8),
                                                  ir.Constant(_I32, 1), in_lane, _vector(_I8, [0] * BLOCK)])
        in_region = builder.icmp_unsigned("!=", region_block, _vector(_I8, [0] * BLOCK))
        base = builder.sub(p_, load(windows_at, ir.Constant(_I64, 16), _I64))

        def count(window: int) -> ir.Value:
            corners = [load(ii_at, builder.add(base, load(windows_at, ir.Constant(_I64, 4 * window + k), _I64)), _I32, BLOCK)
                       for k in range(4)]
            return builder.add(builder.sub(builder.sub(corners[0], corners[1]), corners[2]), corners[3])

        def reaches(window: int) -> ir.Value:
            threshold = builder.trunc(load(thresholds_at, ir.Constant(_I64, window), _I64), _I32)
            return builder.icmp_signed(">=", count(window), _splat(builder, threshold))

        candidate = builder.and_(missing, in_lane)
        chosen = (builder.and_(builder.and_(candidate, in_region), builder.or_(reaches(0), reaches(1))),
                  builder.and_(builder.and_(candidate, builder.not_(in_region)), builder.or_(reaches(2), reaches(3))))
        index = _vector(_I64, list(range(BLOCK)))
        packed = builder.or_(builder.shl(builder.add(_splat(builder, i_), index), _vector(_I64, [32] * BLOCK)),
                             builder.add(_splat(builder, p_), index))
        append = cgutils.get_or_insert_function(builder.module, ir.FunctionType(
            ir.VoidType(), [ir.VectorType(_I64, BLOCK), ir.PointerType(), ir.VectorType(_I1, BLOCK)]),
            f"llvm.masked.compressstore.v{BLOCK}i64")
        popcount = cgutils.get_or_insert_function(builder.module, ir.FunctionType(_I16, [_I16]), "llvm.ctpop.i16")
        counts = []
        for mask, (list_at, n) in zip(chosen, ((data(8), integer(9)), (data(10), integer(11)))):
            builder.call(append, [packed, builder.gep(list_at, [n], inbounds=True, source_etype=_I64), mask])
            counts.append(builder.add(n, builder.zext(builder.call(popcount, [builder.bitcast(mask, _I16)]), _I64)))
        return context.make_tuple(builder, sig.return_type, counts)

    return signature, codegen
