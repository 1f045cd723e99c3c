"""The paper's pixel filter (eq. 16), compiled with numba: bit-identical to
``preprocessing.depth_repair.pixel_filter_reference``.

How it is fast:
- the frame is padded with missing pixels (zeros) on every side, by the outer window's half and,
  on the right, by the width of a vector load, so no window needs clipping: a pixel beyond the
  border counts as missing, which is what the reference's clipped windows mean;
- n1 and n2 come from an integral image of the padded valid mask (``cv2.integral``), four
  look-ups per window at offsets that are the same for every pixel;
- the candidates (zeros that reach T1 or T2) are found 16 pixels at a time by vector code
  (``preprocessing.filter_candidates_vector``), into one list per parameter set (inside and
  outside the region of interest), without a branch per pixel;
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

from .pixel_filter_params import PixelFilterParams
from .filter_candidates_vector import BLOCK, candidate_block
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


@njit(cache=True)
def _corner_offsets(half: int, pad: int, stride: int) -> tuple:
    """The four integral-image offsets of a (2*half+1)-square window (bottom-right, top-right,
    bottom-left, top-left), relative to the flat index of its centre less ``pad * stride + pad``
    (so that all are non-negative)."""
    lo, hi = pad - half, pad + half + 1
    return (hi * stride + hi, lo * stride + hi, hi * stride + lo, lo * stride + lo)


@njit(cache=True, boundscheck=False)
def _candidates(
    padded: np.ndarray, region: np.ndarray, ii: np.ndarray, inside: np.ndarray, outside: np.ndarray,
    pad: int, rows: int, cols: int,
) -> tuple:
    """The zeros that eq. 16 fills, split by parameter set: (inside list, outside list), uint64
    ``(i << 32) | p`` with i the flat index in the frame and p in ``padded``. region: the frame's
    region mask, uint8; ii: the integral image of ``padded != 0`` with its stride; inside/outside:
    int64 (4,) = inner, outer, t1, t2."""
    stride = padded.shape[1]
    windows = np.empty(17, np.int64)
    for w, half in enumerate((inside[0] // 2, inside[1] // 2, outside[0] // 2, outside[1] // 2)):
        windows[4 * w:4 * w + 4] = _corner_offsets(half, pad, stride)
    windows[16] = pad * stride + pad
    thresholds = np.array([inside[2], inside[3], outside[2], outside[3]], np.int64)
    flat, region_flat, ii_flat = padded.ravel(), region.ravel(), ii.ravel()
    chosen_in = np.empty(rows * cols + BLOCK, np.uint64)
    chosen_out = np.empty(rows * cols + BLOCK, np.uint64)
    n_in = 0
    n_out = 0
    for r in range(rows):
        p = (r + pad) * stride + pad
        i = r * cols
        for c in range(0, cols, BLOCK):
            n_in, n_out = candidate_block(flat, p + c, region_flat, i + c, ii_flat, windows, thresholds,
                                          min(BLOCK, cols - c), chosen_in, n_in, chosen_out, n_out)
    return chosen_in[:n_in], chosen_out[:n_out]


@njit(cache=True, boundscheck=False)
def _fill_modes(
    flat: np.ndarray, out: np.ndarray, candidates: np.ndarray, half: int, stride: int, counts: np.ndarray, increment: int,
) -> None:
    """out[i] = the mode of the (2*half+1)-square window of the padded frame ``flat`` (``stride``
    columns) centred on p, for each candidate ``(i << 32) | p``; out is the flat unpadded frame."""
    side = 2 * half + 1
    back = np.uint64(half * stride + half)
    offsets = window_offsets(half, stride)
    vector = side <= VECTOR_SIDES[-1]
    low = np.uint64(0xFFFFFFFF)
    for k in range(candidates.shape[0]):
        i = candidates[k] >> np.uint64(32)
        corner = (candidates[k] & low) - back
        if vector:
            out[i] = square_window_mode(flat, corner, stride, side, increment)
        else:
            out[i] = window_mode(flat, corner, offsets, side * side, counts)


@njit(cache=True, boundscheck=False)
def _pixel_filter_kernel(
    depth: np.ndarray, padded: np.ndarray, region: np.ndarray, ii: np.ndarray, inside: np.ndarray,
    outside: np.ndarray, pad: int, increment: int,
) -> np.ndarray:
    """Eq. 16. depth: (rows, columns) uint16; padded: depth with ``pad`` zeros on every side and
    ``pad + BLOCK`` on the right; region: (rows, columns) uint8; ii: (rows + 2*pad + 1, padded
    columns) int32 integral image of ``padded != 0`` (its last column dropped); inside/outside:
    int64 (4,)."""
    rows, cols = depth.shape
    stride = padded.shape[1]
    chosen_in, chosen_out = _candidates(padded, region, ii, inside, outside, pad, rows, cols)
    out = depth.copy()
    flat, out_flat = padded.ravel(), out.ravel()
    counts = np.zeros(DEPTH_LEVELS, np.uint16)
    _fill_modes(flat, out_flat, chosen_out, outside[1] // 2, stride, counts, increment)
    _fill_modes(flat, out_flat, chosen_in, inside[1] // 2, stride, counts, increment)
    return out


def pixel_filter_fast(
    depth: np.ndarray, region: np.ndarray, inside: PixelFilterParams, outside: PixelFilterParams
) -> np.ndarray:
    """Paper eq. 16, compiled. Same arguments and result as ``pixel_filter_reference``.

    depth: (rows, columns) uint16 (already checked); region: (rows, columns) bool. Returns a new
    uint16 array.
    """
    depth = np.ascontiguousarray(depth)
    pad = max(inside.outer, outside.outer) // 2
    # room on the right for the 16-pixel candidate blocks and the vector row loads of the mode
    right = pad + max(BLOCK, row_load_lanes(max(inside.outer, outside.outer)))
    padded = cv2.copyMakeBorder(depth, pad, pad, pad, right, cv2.BORDER_CONSTANT, value=0)
    # int32 (rows + 1, columns) with the padded frame's own stride: the last column is padding
    ii = cv2.integral((padded != 0).view(np.uint8)[:, :-1])
    as_vector = lambda p: np.array([p.inner, p.outer, p.t1, p.t2], dtype=np.int64)  # noqa: E731
    region = np.ascontiguousarray(region, dtype=bool).view(np.uint8)
    return _pixel_filter_kernel(depth, padded, region, ii, as_vector(inside), as_vector(outside), pad, 1)
