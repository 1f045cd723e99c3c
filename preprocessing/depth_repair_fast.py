"""The paper's pixel filter (eq. 16), compiled with numba: bit-identical to
``preprocessing.depth_repair.pixel_filter_reference``.

How it is fast:
- the frame is padded with missing pixels (zeros) on every side, by the outer window's half and,
  on the right, by the width of a vector row load, so no window needs clipping: a pixel beyond the
  border counts as missing, which is what the reference's clipped windows mean;
- n1 and n2 come from an integral image of the padded valid mask (``cv2.integral``), four
  look-ups per window at offsets that are the same for every candidate;
- the zero pixels are listed without a branch, then tested against T1/T2 into one list per
  parameter set (inside and outside the region of interest);
- the mode of a window of up to 11x11 pixels is ``preprocessing.window_mode_vector``'s (vector
  compares); a larger window's is counted in a table indexed by the depth itself (65,536 uint16
  counters; ``window_mode``). Both take the smallest depth among the most frequent, exactly the
  reference's ``np.unique``/``argmax`` choice;
- every index in the compiled loops is unsigned (numba then omits its negative-index check).
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit

from .depth_repair import PixelFilterParams
from .window_mode_vector import row_load_lanes, square_window_mode, VECTOR_SIDES

DEPTH_LEVELS = 1 << 16
"""Distinct uint16 depths: the size of the histogram table."""


@njit(cache=True)
def window_offsets(half: int, cols: int) -> np.ndarray:
    """(2*half+1)**2 uint64 offsets, row by row, of a square window's pixels from its top-left
    corner in a C-contiguous frame of ``cols`` columns (unsigned: the compiled loops index
    without a negative-index check)."""
    side = 2 * half + 1
    offsets = np.empty(side * side, np.uint64)
    k = 0
    for dr in range(side):
        for dc in range(side):
            offsets[k] = dr * cols + dc
            k += 1
    return offsets


@njit(cache=True, boundscheck=False)
def window_mode(flat: np.ndarray, corner: np.uint64, offsets: np.ndarray, n: int, counts: np.ndarray) -> int:
    """Mode of the non-zero values ``flat[corner + offsets[:n]]``, the smallest value among the
    most frequent; 0 when all are zero. ``counts`` (65,536 uint16) must be all zero and is left so.

    One pass counts each value in the table and keeps the largest key ``count * 2**16 + (65535 -
    v)`` seen so far (a value's key only grows as it is counted, so the running maximum is the
    maximum over the final counts: the largest count, then the smallest depth); zeros get key 0.
    The maximum is taken without a branch. A second pass puts the touched slots back to zero."""
    best = np.int64(0)
    for k in range(n):
        v = flat[corner + offsets[k]]
        count = counts[v] + np.uint16(1)
        counts[v] = count
        key = ((np.int64(count) << 16) | (65535 - np.int64(v))) * np.int64(v != 0)
        step = key - best
        best += step & ~(step >> 63)
    for k in range(n):
        counts[flat[corner + offsets[k]]] = 0
    return 0 if best == 0 else 65535 - (best & 0xFFFF)


@njit(cache=True, boundscheck=False)
def _zero_pixels(padded: np.ndarray, pad: int, rows: int, cols: int) -> np.ndarray:
    """Flat indices (uint64, row order) into ``padded`` of the zero pixels of the frame it holds at
    rows and columns ``pad`` to ``pad + rows`` / ``pad + cols``; listed without a branch."""
    stride = padded.shape[1]
    flat = padded.ravel()
    zeros = np.empty(rows * cols, np.uint64)
    n = np.uint64(0)
    for r in range(pad, pad + rows):
        start = np.uint64(r * stride + pad)
        for p in range(start, start + np.uint64(cols)):
            zeros[n] = p
            n += np.uint64(flat[p] == 0)
    return zeros[:n]


@njit(cache=True)
def _corner_offsets(half: int, pad: int, stride: int) -> tuple:
    """The four integral-image offsets (uint64) of a (2*half+1)-square window, relative to the
    flat index of its centre less ``pad * stride + pad`` (so that all are non-negative)."""
    lo, hi = pad - half, pad + half + 1
    return (np.uint64(hi * stride + hi), np.uint64(lo * stride + hi), np.uint64(hi * stride + lo), np.uint64(lo * stride + lo))


@njit(cache=True, boundscheck=False, inline="always")
def _window_count(ii: np.ndarray, base: np.uint64, offsets: tuple) -> int:
    """Valid pixels of a window: ``ii`` the flat integral image, ``base`` the centre less the shift."""
    return ii[base + offsets[0]] - ii[base + offsets[1]] - ii[base + offsets[2]] + ii[base + offsets[3]]


@njit(cache=True, boundscheck=False)
def _candidates(
    zeros: np.ndarray, region: np.ndarray, ii: np.ndarray, pad: int, stride: int,
    inside: np.ndarray, outside: np.ndarray,
) -> tuple:
    """The zeros that eq. 16 fills, split by parameter set: (inside list, outside list), uint64 flat
    indices. region: the padded region mask (flat uint8); ii: the flat integral image (stride
    columns); inside/outside: int64 (4,) = inner, outer, t1, t2."""
    shift = np.uint64(pad * stride + pad)
    in_inner, in_outer = _corner_offsets(inside[0] // 2, pad, stride), _corner_offsets(inside[1] // 2, pad, stride)
    out_inner, out_outer = _corner_offsets(outside[0] // 2, pad, stride), _corner_offsets(outside[1] // 2, pad, stride)
    in_t1, in_t2, out_t1, out_t2 = inside[2], inside[3], outside[2], outside[3]
    chosen_in = np.empty(zeros.shape[0], np.uint64)
    chosen_out = np.empty(zeros.shape[0], np.uint64)
    n_in = np.uint64(0)
    n_out = np.uint64(0)
    for k in range(zeros.shape[0]):
        p = zeros[k]
        base = p - shift
        if region[p]:  # the region is a block of rows and columns: this branch is well predicted
            chosen_in[n_in] = p
            n_in += np.uint64((_window_count(ii, base, in_inner) >= in_t1) | (_window_count(ii, base, in_outer) >= in_t2))
        else:
            chosen_out[n_out] = p
            n_out += np.uint64((_window_count(ii, base, out_inner) >= out_t1) | (_window_count(ii, base, out_outer) >= out_t2))
    return chosen_in[:n_in], chosen_out[:n_out]


@njit(cache=True, boundscheck=False)
def _fill_modes(
    flat: np.ndarray, out: np.ndarray, candidates: np.ndarray, half: int, stride: int, counts: np.ndarray, increment: int,
) -> None:
    """out[p] = the mode of the (2*half+1)-square window of ``flat`` centred on each candidate p
    (flat, padded frames of ``stride`` columns)."""
    side = 2 * half + 1
    back = np.uint64(half * stride + half)
    offsets = window_offsets(half, stride)
    vector = side <= VECTOR_SIDES[-1]
    for k in range(candidates.shape[0]):
        p = candidates[k]
        corner = p - back
        if vector:
            out[p] = square_window_mode(flat, corner, stride, side, increment)
        else:
            out[p] = window_mode(flat, corner, offsets, side * side, counts)


@njit(cache=True, boundscheck=False)
def _pixel_filter_kernel(
    padded: np.ndarray, region: np.ndarray, ii: np.ndarray, inside: np.ndarray, outside: np.ndarray,
    pad: int, rows: int, cols: int, increment: int,
) -> np.ndarray:
    """Eq. 16 on the padded frame; returns the padded result. padded: (rows + 2*pad, columns +
    2*pad + load) uint16; region: the same shape, uint8; ii: (rows + 2*pad + 1, padded columns)
    int32 integral image of ``padded != 0`` (its last column dropped); inside/outside: int64 (4,)."""
    stride = padded.shape[1]
    flat = padded.ravel()
    zeros = _zero_pixels(padded, pad, rows, cols)
    chosen_in, chosen_out = _candidates(zeros, region.ravel(), ii.ravel(), pad, stride, inside, outside)
    out = padded.copy()
    counts = np.zeros(DEPTH_LEVELS, np.uint16)
    _fill_modes(flat, out.ravel(), chosen_out, outside[1] // 2, stride, counts, increment)
    _fill_modes(flat, out.ravel(), chosen_in, inside[1] // 2, stride, counts, increment)
    return out


def pixel_filter_fast(
    depth: np.ndarray, region: np.ndarray, inside: PixelFilterParams, outside: PixelFilterParams
) -> np.ndarray:
    """Paper eq. 16, compiled. Same arguments and result as ``pixel_filter_reference``.

    depth: (rows, columns) uint16 (already checked); region: (rows, columns) bool. Returns a new
    uint16 array.
    """
    rows, cols = depth.shape
    pad = max(inside.outer, outside.outer) // 2
    right = pad + row_load_lanes(max(inside.outer, outside.outer))  # room for the vector row loads
    border = dict(top=pad, bottom=pad, left=pad, right=right, borderType=cv2.BORDER_CONSTANT, value=0)
    padded = cv2.copyMakeBorder(np.ascontiguousarray(depth), **border)
    padded_region = cv2.copyMakeBorder(np.ascontiguousarray(region).view(np.uint8), **border)
    # int32 (rows + 1, columns) with the padded frame's own stride: the last column is padding
    ii = cv2.integral((padded != 0).view(np.uint8)[:, :-1])
    as_vector = lambda p: np.array([p.inner, p.outer, p.t1, p.t2], dtype=np.int64)  # noqa: E731
    out = _pixel_filter_kernel(padded, padded_region, ii, as_vector(inside), as_vector(outside), pad, rows, cols, 1)
    return out[pad:pad + rows, pad:pad + cols].copy()
