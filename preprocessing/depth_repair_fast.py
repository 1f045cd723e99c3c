"""The paper's pixel filter (eq. 16), compiled with numba: bit-identical to
``preprocessing.depth_repair.pixel_filter_reference``.

How it is fast:
- n1 and n2 come from an integral image of the valid-pixel mask, four look-ups per window;
- the mode is only computed at candidates that pass the thresholds, from a histogram of the outer
  window's depths in a table indexed by the depth itself (65,536 uint16 counters, allocated once
  per frame; missing pixels are counted in slot 0, whose key is masked to 0). One pass counts the
  window and keeps the running maximum of the key ``n * 2**16 + (65535 - v)`` (n the count of
  depth v so far, branch-free); a second pass puts the touched slots back to zero. The largest
  key is the largest count and, among the depths with that count, the smallest depth: exactly
  the reference's ``np.unique``/``argmax`` choice (smallest depth among the most frequent);
- a window inside the frame is visited as one flat loop over precomputed unsigned offsets from
  its top-left corner (no bounds to clip, no negative-index check); only windows at the border
  are clipped.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .depth_repair import PixelFilterParams

DEPTH_LEVELS = 1 << 16
"""Distinct uint16 depths: the size of the histogram table."""


@njit(cache=True)
def valid_integral(depth: np.ndarray) -> np.ndarray:
    """Integral image (rows+1, columns+1) int32 of ``depth != 0``: ii[r, c] = valid pixels in [0:r, 0:c]."""
    rows, cols = depth.shape
    ii = np.zeros((rows + 1, cols + 1), np.int32)
    for r in range(rows):
        run = 0
        for c in range(cols):
            run += depth[r, c] != 0
            ii[r + 1, c + 1] = ii[r, c + 1] + run
    return ii


@njit(cache=True)
def box_count(ii: np.ndarray, r: int, c: int, half: int) -> int:
    """Valid pixels in the (2*half+1)-square window centred on (r, c), clipped at the border."""
    rows = ii.shape[0] - 1
    cols = ii.shape[1] - 1
    r0 = max(r - half, 0)
    r1 = min(r + half + 1, rows)
    c0 = max(c - half, 0)
    c1 = min(c + half + 1, cols)
    return ii[r1, c1] - ii[r0, c1] - ii[r1, c0] + ii[r0, c0]


@njit(cache=True)
def _box_count_inside(ii: np.ndarray, r: int, c: int, half: int) -> int:
    """``box_count`` for a window wholly inside the frame (no clipping)."""
    r0, r1, c0, c1 = r - half, r + half + 1, c - half, c + half + 1
    return ii[r1, c1] - ii[r0, c1] - ii[r1, c0] + ii[r0, c0]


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


@njit(cache=True)
def _clipped_window(index: np.ndarray, rows: int, cols: int, r: int, c: int, half: int) -> int:
    """Write the flat indices (uint64) of the (2*half+1)-square window at (r, c), clipped at the
    frame's border, into ``index``; returns how many."""
    k = 0
    for rr in range(max(r - half, 0), min(r + half + 1, rows)):
        for cc in range(max(c - half, 0), min(c + half + 1, cols)):
            index[k] = rr * cols + cc
            k += 1
    return k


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
def _pixel_filter_kernel(
    depth: np.ndarray, region: np.ndarray, inside: np.ndarray, outside: np.ndarray,
) -> np.ndarray:
    """Eq. 16 over the frame (C-contiguous). inside/outside: int64 (4,) = inner, outer, t1, t2.

    At each candidate that passes the thresholds, the outer window's pixels are
    ``flat[corner + offsets[:n]]``: the precomputed offsets from the window's top-left corner when
    the window lies inside the frame, else the flat indices of its clipped part (corner 0). Their
    mode is ``window_mode``'s."""
    rows, cols = depth.shape
    out = depth.copy()
    ii = valid_integral(depth)
    counts = np.zeros(DEPTH_LEVELS, np.uint16)
    flat = depth.ravel()
    in_hi, in_ho, in_t1, in_t2 = inside[0] // 2, inside[1] // 2, inside[2], inside[3]
    out_hi, out_ho, out_t1, out_t2 = outside[0] // 2, outside[1] // 2, outside[2], outside[3]
    in_offsets = window_offsets(in_ho, cols)
    out_offsets = window_offsets(out_ho, cols)
    clipped = np.empty(max(in_offsets.shape[0], out_offsets.shape[0]), np.uint64)
    for r in range(rows):
        for c in range(cols):
            if depth[r, c] != 0:
                continue
            inner = region[r, c]
            if inner:
                hi, ho, t1, t2 = in_hi, in_ho, in_t1, in_t2
            else:
                hi, ho, t1, t2 = out_hi, out_ho, out_t1, out_t2
            if ho <= r < rows - ho and ho <= c < cols - ho:  # the outer window lies inside the frame
                if _box_count_inside(ii, r, c, ho) < t2:
                    if _box_count_inside(ii, r, c, hi) < t1:
                        continue
                offsets = in_offsets if inner else out_offsets
                corner = np.uint64((r - ho) * cols + c - ho)
                n = offsets.shape[0]
            else:
                if box_count(ii, r, c, ho) < t2 and box_count(ii, r, c, hi) < t1:
                    continue
                offsets = clipped
                corner = np.uint64(0)
                n = _clipped_window(clipped, rows, cols, r, c, ho)
            out[r, c] = window_mode(flat, corner, offsets, n, counts)
    return out


def pixel_filter_fast(
    depth: np.ndarray, region: np.ndarray, inside: PixelFilterParams, outside: PixelFilterParams
) -> np.ndarray:
    """Paper eq. 16, compiled. Same arguments and result as ``pixel_filter_reference``.

    depth: (rows, columns) uint16 (already checked); region: (rows, columns) bool. Returns a new
    uint16 array.
    """
    as_vector = lambda p: np.array([p.inner, p.outer, p.t1, p.t2], dtype=np.int64)  # noqa: E731
    return _pixel_filter_kernel(
        np.ascontiguousarray(depth), np.ascontiguousarray(region), as_vector(inside), as_vector(outside),
    )
