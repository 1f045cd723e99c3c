"""The improved depth repair (``repair_depth(..., method="improved")``): fills every hole and never
changes a valid pixel.

It addresses the three weaknesses of the paper's pixel filter (eq. 16): a mode of millimetre
depths decided by its tie-break, shadow bands filled with foreground depth, and large holes left
open. Three stages, each writing only pixels that are still 0:

1. **Shadow-aware row rule** (reads the observed depths). The emitter sits beside the sensor
   along the image rows, so a Kinect shadow band is a run of missing pixels on one side of a
   foreground edge (``shadow_side``: "left" for an emitter at camera +x) that shows the
   background, and its width is the parallax ``parallax_px_m * (1/z_near - 1/z_far)`` px
   (``parallax_px_m`` = focal length in px times the emitter-sensor baseline in m).
   - A zero run along a row whose far neighbour lies on the shadow side and whose neighbours
     differ by a jump (more than ``jump_mm`` or ``jump_rel`` of the nearer depth, even after each
     is carried across the run along its own row slope) gets the background depth (extrapolated
     along the background's row slope over ``slope_px``) on as many pixels as the parallax
     predicts (``+ shadow_margin_px``), and the foreground depth on the ``edge_px`` pixels next to
     the foreground; pixels in between are left to stage 2.
   - A gap between two foreground parts whose silhouettes recede toward it (a zero run between
     similar depths, both sides sloping away by at least ``MIN_RECEDE_MM_PX``) that is as wide as
     the shadow of its occluder on the background beyond the shadow-side part gets that
     background depth (``_gap_shadow``): the space between two legs, fully in shadow.
2. **Depth-binned mode with a background preference** (reads the frame after stage 1). At a hole
   with at least ``min_support`` valid pixels in its ``window`` x ``window`` neighbourhood
   (``window_roi`` inside the region of interest), the depths vote for ``bin_mm`` depth bins with
   weight 1/distance⁴; a cluster is a bin with its two neighbours. The most voted cluster wins,
   ties go to the farther cluster, and a farther cluster also wins when its vote reaches
   ``background_share`` of the best (1.0, the default, keeps the preference to ties: a stronger
   preference raised the error at edge dropouts in our evaluation). The fill is the cluster's
   weighted least-squares plane in inverse depth (exact for a planar surface, whose 1/z is linear
   in the pixel coordinates), or the cluster's weighted mean depth when the plane is ill-posed or
   predicts a depth far outside the cluster's range.
3. **Fill of everything left.** Each remaining pixel takes the depth of the nearer of its nearest
   valid-or-filled pixels along its row and along its column (a column distance counting twice,
   ``COLUMN_DISTANCE_WEIGHT``), repeated until no zero is left: every pixel gets a depth because
   the frame holds at least one.
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit

from .depth_checks import check_odd_window

SHADOW_SIDES = {"left": 1, "right": -1}
"""``shadow_side`` names -> the kernel's code (the side of the foreground edge the band lies on)."""

MIN_RECEDE_MM_PX = 2.0
"""mm per px: the slope toward a run that marks a foreground part's silhouette in the gap rule."""

COLUMN_DISTANCE_WEIGHT = 2
"""Stage 3 prefers row neighbours: a floor or a frontal wall keeps its depth along a row, and
shadow bands run along rows. (Measured on the rendered frames: weight 2 halves the error of an
unweighted row/column choice; on the punched real frames it costs 2.5 mm of MAE.)"""

KINECT_PARALLAX_PX_M = 365.456 * 0.075
"""px·m: Kinect v2 depth focal length (365.456 px) times a 75 mm emitter-sensor baseline."""


@njit(cache=True)
def _clipped_box_count(ii: np.ndarray, r: int, c: int, half: int) -> int:
    """Valid pixels in the (2*half+1)-square window centred on (r, c), clipped at the border, from
    ``ii``, the (rows+1, columns+1) integral image of the valid mask."""
    rows = ii.shape[0] - 1
    cols = ii.shape[1] - 1
    r0 = max(r - half, 0)
    r1 = min(r + half + 1, rows)
    c0 = max(c - half, 0)
    c1 = min(c + half + 1, cols)
    return ii[r1, c1] - ii[r0, c1] - ii[r1, c0] + ii[r0, c0]


@njit(cache=True, inline="always")
def _is_jump(a: int, b: int, jump_mm: int, jump_rel: float) -> bool:
    return abs(a - b) > max(jump_mm, jump_rel * min(a, b))


@njit(cache=True, inline="always")
def _row_slope(row: np.ndarray, anchor: int, step: int, slope_px: int) -> float:
    """Depth change per pixel in direction ``step`` at the valid ``row[anchor]``, from the pixel
    ``slope_px`` behind it; 0 when that pixel is missing or lies across a jump."""
    back = anchor - step * slope_px
    if slope_px <= 0 or back < 0 or back >= row.shape[0] or row[back] == 0:
        return 0.0
    d0 = np.int64(row[anchor])
    d_back = np.int64(row[back])
    if abs(d_back - d0) > 0.01 * d0 * slope_px + 5:
        return 0.0
    return (d0 - d_back) / slope_px


@njit(cache=True, inline="always")
def _run_is_jump(row: np.ndarray, a: int, b: int, jump_mm: int, jump_rel: float, slope_px: int) -> bool:
    """Whether the zero run [a, b) of ``row`` separates two surfaces: its neighbours differ by a
    jump even after each is carried across the run along its own row slope."""
    left = np.int64(row[a - 1])
    right = np.int64(row[b])
    if not _is_jump(left, right, jump_mm, jump_rel):
        return False
    span = b - a + 1
    from_left = left + _row_slope(row, a - 1, 1, slope_px) * span
    from_right = right + _row_slope(row, b, -1, slope_px) * span
    return _is_jump(from_left, right, jump_mm, jump_rel) and _is_jump(left, from_right, jump_mm, jump_rel)


@njit(cache=True, inline="always")
def _extrapolated(row: np.ndarray, anchor: int, step: int, offset: int, slope_px: int) -> int:
    """Depth ``offset`` pixels beyond the valid ``row[anchor]`` in direction ``step`` (+-1), from
    the slope over ``slope_px`` pixels behind the anchor; the anchor's depth when those pixels are
    missing or lie across a jump."""
    n = row.shape[0]
    back = anchor - step * slope_px
    d0 = np.int64(row[anchor])
    if slope_px > 0 and 0 <= back < n and row[back] != 0:
        d_back = np.int64(row[back])
        if abs(d_back - d0) <= 0.01 * d0 * slope_px + 5:
            value = d0 + (d0 - d_back) * offset / slope_px
            return max(1, min(65535, int(round(value))))
    return d0


@njit(cache=True, inline="always")
def _gap_shadow(
    row: np.ndarray, out_row: np.ndarray, a: int, b: int, side: int, parallax_px_m: float,
    jump_mm: int, jump_rel: float, search_px: int,
) -> None:
    """A zero run [a, b) between two similar (foreground) depths that is as wide (within -1..+3 px,
    at least 3 px) as the shadow its occluder (the neighbour away from the shadow side) casts on
    the background found by crossing the foreground part on the shadow side (at least 3 and at
    most ``search_px`` contiguous valid pixels, then at most one run of holes) to its far edge:
    a gap between two foreground parts, showing the background in shadow. Its shadow part
    (centred in the run) gets that background depth."""
    n = row.shape[0]
    # both sides must recede toward the run (convex silhouettes), unlike a hole in one surface
    if _row_slope(row, a - 1, 1, 2) < MIN_RECEDE_MM_PX or _row_slope(row, b, -1, 2) < MIN_RECEDE_MM_PX:
        return
    near = np.int64(row[b]) if side == 1 else np.int64(row[a - 1])
    step = -1 if side == 1 else 1
    k = a - 1 if side == 1 else b
    prev = np.int64(row[k])
    length = 1  # contiguous valid foreground pixels crossed
    far = 0
    while True:  # cross the foreground part on the shadow side
        k += step
        if k < 0 or k >= n or length > search_px:
            return
        v = np.int64(row[k])
        if v == 0:
            break
        if _is_jump(v, prev, jump_mm, jump_rel):
            far = v
            break
        prev = v
        length += 1
    if far == 0:  # stopped at a hole (the part's own shadow or edge): the depth beyond it
        while 0 <= k < n and row[k] == 0:
            k += step
        if k < 0 or k >= n:
            return
        v = np.int64(row[k])
        if _is_jump(v, prev, jump_mm, jump_rel):
            far = v
    if length < 3:
        return
    if far == 0 or far <= near:
        return
    width = int(round(parallax_px_m * 1000.0 * (1.0 / near - 1.0 / far)))
    extra = (b - a) - width
    if width < 3 or extra < -1 or extra > 3:
        return
    lead = max(extra, 0) // 2
    for k in range(a + lead, min(a + lead + width, b)):
        out_row[k] = far


@njit(cache=True, inline="always")
def _row_zero_runs(flat: np.ndarray, row0: int, cols: int, marks: np.ndarray, runs: np.ndarray) -> int:
    """The zero runs of the row ``flat[row0:row0 + cols]`` as the columns where zero and non-zero
    alternate (a pixel before column 0 counts as non-zero): run k is [runs[2k], runs[2k+1]),
    the last one ending at ``cols`` if it reaches the end; returns the number of entries
    (twice the runs). ``marks``, ``runs``: (cols + 1,) uint8 and int64 work space. The changes
    are marked in one pass the compiler vectorises, then listed without a branch."""
    ucols = np.uint64(cols)
    urow0 = np.uint64(row0)
    marks[0] = flat[urow0] == 0
    for c in range(np.uint64(1), ucols):
        marks[c] = (flat[urow0 + c] == 0) != (flat[urow0 + c - np.uint64(1)] == 0)
    n = np.uint64(0)
    for c in range(ucols):
        runs[n] = c
        n += np.uint64(marks[c])
    runs[n] = cols
    return np.int64(n + (n & np.uint64(1)))


@njit(cache=True)
def _shadow_rule(
    depth: np.ndarray, out: np.ndarray, side: int, parallax_px_m: float, margin_px: int,
    edge_px: int, jump_mm: int, jump_rel: float, slope_px: int, gap_search_px: int,
) -> None:
    """Stage 1 (writes only zeros of ``out``)."""
    rows, cols = depth.shape
    edges = np.empty(cols + 1, np.int64)
    marks = np.empty(cols + 1, np.uint8)
    flat = depth.ravel()
    for r in range(rows):
        row = depth[r]
        n_edges = _row_zero_runs(flat, r * cols, cols, marks, edges)
        for e in range(0, n_edges, 2):
            a = edges[e]
            b = edges[e + 1]  # zero run [a, b)
            if a == 0 or b == cols:
                continue
            left = np.int64(row[a - 1])
            right = np.int64(row[b])
            if _run_is_jump(row, a, b, jump_mm, jump_rel, slope_px):
                if (side == 1) != (left > right):  # the far neighbour must be on the shadow side
                    continue
                far, near = max(left, right), min(left, right)
                width = int(round(parallax_px_m * 1000.0 * (1.0 / near - 1.0 / far))) + margin_px
                width = min(width, b - a)
                for i in range(b - a):
                    to_near = b - a - i  # pixels from this one to the near neighbour
                    if i < width:
                        value = (_extrapolated(row, a - 1, 1, i + 1, slope_px) if side == 1
                                 else _extrapolated(row, b, -1, i + 1, slope_px))
                    elif to_near <= edge_px:
                        value = (_extrapolated(row, b, -1, to_near, slope_px) if side == 1
                                 else _extrapolated(row, a - 1, 1, to_near, slope_px))
                    else:
                        continue
                    out[r, a + i if side == 1 else b - 1 - i] = value
            elif b - a >= 2 and not _is_jump(left, right, jump_mm, jump_rel):
                _gap_shadow(row, out[r], a, b, side, parallax_px_m, jump_mm, jump_rel, gap_search_px)


@njit(cache=True, error_model="numpy")
def _cluster_fill(
    s0: float, sx: float, sy: float, sxx: float, sxy: float, syy: float,
    t0: float, tx: float, ty: float, sv: float, lo: float, hi: float, n: int,
) -> int:
    """Weighted least-squares plane 1/z = a + b*dr + c*dc through n members (from their weighted
    sums: s* of the offsets, t* of 1/z, sv of z), evaluated at the centre (a); the weighted mean
    depth sv/s0 when the plane is ill-posed or predicts a depth more than half the members' depth
    span [lo, hi] outside it. Written without a branch on the data: both candidates are computed
    and the plane test selects one (a division by an ill-posed determinant gives inf or nan, which
    the test rejects; hence the numpy error model, which returns them instead of raising)."""
    mean = sv / s0
    # Cramer's rule on [[s0 sx sy] [sx sxx sxy] [sy sxy syy]] [a b c]' = [t0 tx ty]'
    m00 = sxx * syy - sxy * sxy
    m01 = sx * syy - sxy * sy
    m02 = sx * sxy - sxx * sy
    det = s0 * m00 - sx * m01 + sy * m02
    inv_a = (t0 * m00 - sx * (tx * syy - sxy * ty) + sy * (tx * sxy - sxx * ty)) / det
    z = 1.0 / inv_a
    slack = 0.5 * (hi - lo) + 1.0
    plane = (n >= 4) & (det > 1e-9 * s0 * s0 * s0) & (inv_a > 0) & (lo - slack <= z) & (z <= hi + slack)
    return max(1, min(65535, int(round(z if plane else mean))))


BLOCK = 64
"""Stage-2 holes fitted together: their sums run side by side in the lanes of vector registers
(each hole's own sums in its own lane, in the same order as one at a time)."""


@njit(cache=True)
def _window_terms(half: int, cols: int, half_max: int, weight: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A square window's neighbours (every pixel but the centre, row by row): (size,) uint64 flat
    offsets from the window's top-left corner in a C-contiguous frame of ``cols`` columns
    (unsigned: the compiled loops then index without a negative-index check), and (8, size)
    float64 rows dr, dc, w, w*dr, w*dc, w*dr*dr, w*dr*dc, w*dc*dc (w: the 1/distance^4 weight),
    each product evaluated left to right."""
    side = 2 * half + 1
    size = side * side - 1
    offsets = np.empty(size, np.uint64)
    terms = np.empty((8, size), np.float64)
    k = 0
    for dr in range(-half, half + 1):
        for dc in range(-half, half + 1):
            if dr == 0 and dc == 0:
                continue
            x = float(dr)
            y = float(dc)
            w = weight[dr + half_max, dc + half_max]
            offsets[k] = (dr + half) * cols + dc + half
            terms[0, k] = x
            terms[1, k] = y
            terms[2, k] = w
            terms[3, k] = w * x
            terms[4, k] = w * y
            terms[5, k] = w * x * x
            terms[6, k] = w * x * y
            terms[7, k] = w * y * y
            k += 1
    return offsets, terms


@njit(cache=True, inline="always")
def _vote(bins: np.ndarray, weights: np.ndarray, n: int, votes: np.ndarray, background_share: float) -> int:
    """The bin of the winning cluster among ``n`` valid neighbours (their bins and weights, in
    neighbour order): the cluster (a bin with its two neighbours) with the most vote (each
    neighbour votes its weight for its bin), ties to the farther, and a farther one when its vote
    reaches ``background_share`` of the best. ``votes`` is all zeros on entry and on return."""
    for i in range(n):
        votes[bins[i]] += weights[i]
    best_bin = -1
    best_vote = -1.0
    for i in range(n):  # without a branch on the votes
        b = bins[i]
        k = votes[b - 1] + votes[b] + votes[b + 1]
        better = (k > best_vote) | ((k == best_vote) & (b > best_bin))
        best_vote = k if better else best_vote
        best_bin = b if better else best_bin
    chosen = best_bin
    if background_share < 1.0:
        for i in range(n):
            b = bins[i]
            farther = (b > chosen + 1) & (votes[b - 1] + votes[b] + votes[b + 1] >= background_share * best_vote)
            chosen = b if farther else chosen
    for i in range(n):
        votes[bins[i]] = 0.0
    return chosen


@njit(cache=True)
def _fit_block(
    src: np.ndarray, dst: np.ndarray, rs: np.ndarray, cs: np.ndarray, nb: int, half: int,
    offsets: np.ndarray, terms: np.ndarray, bin_recip: int, votes: np.ndarray, background_share: float,
    z: np.ndarray, bins: np.ndarray, acc: np.ndarray, b_lo: np.ndarray, b_hi: np.ndarray, chosen: np.ndarray,
    one_weights: np.ndarray, one_bins: np.ndarray,
) -> None:
    """Stage 2 for ``nb`` <= ``BLOCK`` holes (rows ``rs``, columns ``cs``) with enough support,
    all with the window of half-side ``half`` (neighbour tables ``offsets``, ``terms``): writes
    their fills into ``dst`` (flat). z, bins: (size * BLOCK,) work space, neighbour-major; acc:
    (13 * BLOCK,); b_lo, b_hi, chosen: (BLOCK,); one_bins, one_weights: (size,).

    Each hole's lane of a loop over the holes does what a loop over its neighbours would, in the
    same order; a neighbour outside the chosen cluster adds +-0.0 to the sums, which leaves them
    unchanged (a sum started at 0.0 is never -0.0)."""
    rows, cols = src.shape
    flat = src.ravel()
    size = np.uint64(offsets.shape[0])
    blk = np.uint64(BLOCK)
    unb = np.uint64(nb)
    far = np.int64(1) << 40  # above every bin
    for j in range(unb):
        b_lo[j] = far
        b_hi[j] = -1
    for j in range(unb):
        r = rs[j]
        c = cs[j]
        if half <= r < rows - half and half <= c < cols - half:  # the window lies inside the frame
            corner = np.uint64((r - half) * cols + c - half)
            for k in range(size):
                z[k * blk + j] = flat[corner + offsets[k]]
        else:  # pixels beyond the border count as missing
            for k in range(size):
                rr = r + np.int64(terms[0, k])
                cc = c + np.int64(terms[1, k])
                z[k * blk + j] = src[rr, cc] if 0 <= rr < rows and 0 <= cc < cols else 0
    for k in range(size):
        for j in range(unb):
            v = z[k * blk + j]
            b = ((v * bin_recip) >> 32) + 1  # v // bin_mm + 1, see _binned_mode
            bins[k * blk + j] = b
            b_lo[j] = min(b_lo[j], b if v != 0 else far)
            b_hi[j] = max(b_hi[j], b)  # v = 0 has bin 1 <= every valid bin
    for j in range(unb):
        if b_hi[j] - b_lo[j] <= 1:
            chosen[j] = b_lo[j]  # one cluster holds every depth: the vote cannot change the members
        else:
            n = np.uint64(0)
            for k in range(size):  # the valid neighbours, listed without a branch
                one_bins[n] = bins[k * blk + j]
                one_weights[n] = terms[2, k]
                n += np.uint64(z[k * blk + j] != 0)
            chosen[j] = _vote(one_bins, one_weights, n, votes, background_share)
    for q in range(np.uint64(10)):
        for j in range(unb):
            acc[q * blk + j] = 0.0
    for j in range(unb):
        acc[np.uint64(10) * blk + j] = 65535.0
        acc[np.uint64(11) * blk + j] = 0.0
        acc[np.uint64(12) * blk + j] = 0.0
    for k in range(size):
        x = terms[0, k]
        y = terms[1, k]
        w = terms[2, k]
        wx = terms[3, k]
        wy = terms[4, k]
        wxx = terms[5, k]
        wxy = terms[6, k]
        wyy = terms[7, k]
        for j in range(unb):
            v = z[k * blk + j]
            member = (v != 0) & (abs(bins[k * blk + j] - chosen[j]) <= 1)
            zf = float(v) if member else 1.0
            wi = w / zf
            acc[j] += w if member else 0.0
            acc[blk + j] += wx if member else 0.0
            acc[np.uint64(2) * blk + j] += wy if member else 0.0
            acc[np.uint64(3) * blk + j] += wxx if member else 0.0
            acc[np.uint64(4) * blk + j] += wxy if member else 0.0
            acc[np.uint64(5) * blk + j] += wyy if member else 0.0
            acc[np.uint64(6) * blk + j] += wi if member else 0.0
            acc[np.uint64(7) * blk + j] += wi * x if member else 0.0
            acc[np.uint64(8) * blk + j] += wi * y if member else 0.0
            acc[np.uint64(9) * blk + j] += w * zf if member else 0.0
            acc[np.uint64(10) * blk + j] = min(acc[np.uint64(10) * blk + j], zf if member else 65535.0)
            acc[np.uint64(11) * blk + j] = max(acc[np.uint64(11) * blk + j], zf if member else 0.0)
            acc[np.uint64(12) * blk + j] += 1.0 if member else 0.0
    fills = b_lo  # free again
    for j in range(unb):
        fills[j] = _cluster_fill(
            acc[j], acc[blk + j], acc[np.uint64(2) * blk + j], acc[np.uint64(3) * blk + j],
            acc[np.uint64(4) * blk + j], acc[np.uint64(5) * blk + j], acc[np.uint64(6) * blk + j],
            acc[np.uint64(7) * blk + j], acc[np.uint64(8) * blk + j], acc[np.uint64(9) * blk + j],
            acc[np.uint64(10) * blk + j], acc[np.uint64(11) * blk + j], np.int64(acc[np.uint64(12) * blk + j]))
    for j in range(unb):
        dst[rs[j] * cols + cs[j]] = fills[j]


@njit(cache=True)
def _binned_mode(
    src: np.ndarray, out: np.ndarray, region: np.ndarray, ii: np.ndarray, half_in: int, half_out: int,
    min_support: int, bin_mm: int, background_share: float,
) -> None:
    """Stage 2: fills zeros of ``out`` from the depths of ``src`` (the frame after stage 1, with
    the same zeros); ``ii`` is the (rows+1, columns+1) integral image of ``src != 0``."""
    rows, cols = src.shape
    votes = np.zeros(65535 // bin_mm + 3, np.float64)
    # v // bin_mm as (v * ceil(2**32 / bin_mm)) >> 32, without a division. Exact for every uint16
    # v and bin_mm b in [1, 65535]: the product exceeds v / b by v * e / (b * 2**32), where
    # e = ceil(2**32 / b) * b - 2**32 < b, which is below 1 / b because v * e < 2**16 * 2**16.
    bin_recip = ((1 << 32) + bin_mm - 1) // bin_mm
    half_max = max(half_in, half_out)
    side = 2 * half_max + 1
    weight = np.zeros((side, side), np.float64)  # 1/distance^4 by offset
    for i in range(side):
        for j in range(side):
            d2 = (i - half_max) ** 2 + (j - half_max) ** 2
            if d2 > 0:
                weight[i, j] = 1.0 / (d2 * d2)
    size_max = side * side - 1
    offsets_out, terms_out = _window_terms(half_out, cols, half_max, weight)
    offsets_in, terms_in = _window_terms(half_in, cols, half_max, weight)
    window_offsets, window_terms = (offsets_out, offsets_in), (terms_out, terms_in)  # by g (1: inside the region)
    z = np.empty(size_max * BLOCK, np.int64)
    bins = np.empty(size_max * BLOCK, np.int64)
    acc = np.empty(13 * BLOCK, np.float64)
    b_lo = np.empty(BLOCK, np.int64)
    b_hi = np.empty(BLOCK, np.int64)
    chosen = np.empty(BLOCK, np.int64)
    one_weights = np.empty(size_max, np.float64)
    one_bins = np.empty(size_max, np.int64)
    # holes waiting for a fit, per window (0: outside the region, 1: inside)
    wait_r = np.empty((2, BLOCK), np.int64)
    wait_c = np.empty((2, BLOCK), np.int64)
    waiting = np.zeros(2, np.int64)
    halves = np.array([half_out, half_in])
    holes = np.empty(cols, np.uint64)
    marks = np.empty(cols, np.uint8)
    flat = src.ravel()
    dst = out.ravel()
    inside = region.ravel().view(np.uint8)
    ii_flat = ii.ravel()
    icols = np.uint64(cols + 1)
    ucols = np.uint64(cols)
    for r in range(rows):
        row0 = np.uint64(r) * ucols
        for c in range(ucols):  # the row's holes: marked in a vectorised pass, listed without a branch
            marks[c] = flat[row0 + c] == 0
        n_holes = np.uint64(0)
        for c in range(ucols):
            holes[n_holes] = c
            n_holes += np.uint64(marks[c])
        for q in range(n_holes):
            uc = holes[q]
            c = np.int64(uc)
            g = np.int64(inside[row0 + uc])
            n = waiting[g]
            wait_r[g, n] = r
            wait_c[g, n] = c
            half = halves[g]
            if half <= r < rows - half and half <= c < cols - half:  # the window lies inside the frame
                top = np.uint64(r - half) * icols
                bottom = np.uint64(r + half + 1) * icols
                c0 = np.uint64(c - half)
                c1 = np.uint64(c + half + 1)
                support = ii_flat[bottom + c1] - ii_flat[top + c1] - ii_flat[bottom + c0] + ii_flat[top + c0]
            else:
                support = _clipped_box_count(ii, r, c, half)
            waiting[g] = n + (support >= min_support)  # kept only with enough support
            if waiting[g] == BLOCK:  # (the count passed at run time, not BLOCK: one compiled _fit_block)
                _fit_block(src, dst, wait_r[g], wait_c[g], waiting[g], halves[g], window_offsets[g], window_terms[g],
                           bin_recip, votes, background_share, z, bins, acc, b_lo, b_hi, chosen, one_weights, one_bins)
                waiting[g] = 0
    for g in range(2):  # the holes still waiting
        _fit_block(src, dst, wait_r[g], wait_c[g], waiting[g], halves[g], window_offsets[g], window_terms[g],
                   bin_recip, votes, background_share, z, bins, acc, b_lo, b_hi, chosen, one_weights, one_bins)


@njit(cache=True)
def _nearest_cross_round(img: np.ndarray) -> bool:
    """One round of ``_nearest_cross``, in place: every zero of ``img`` whose row or column holds
    a non-zero pixel gets the depth of the nearest one along its row (ties to the left) unless
    the nearest one along its column (ties upward) is strictly closer, a column distance counting
    ``COLUMN_DISTANCE_WEIGHT`` times a row distance. Distances and depths are those of ``img``
    at the start of the round (the pixels filled in this round are not used as sources).
    Returns whether a zero is left.

    The frame is swept in row order, so the rows below the current one are still as they were at
    the start. Per column, ``below`` is the row of the next non-zero pixel below the current
    vertical run of zeros (found by scanning down once per run), and ``above`` the row of the
    last non-zero pixel above it (-1: none); ``last_zero`` is the row of the column's last zero."""
    rows, cols = img.shape
    weight = COLUMN_DISTANCE_WEIGHT
    below = np.full(cols, -1, np.int64)
    above = np.full(cols, -1, np.int64)
    last_zero = np.full(cols, -2, np.int64)
    left = False
    edges = np.empty(cols + 1, np.int64)
    marks = np.empty(cols + 1, np.uint8)
    flat = img.ravel()
    for r in range(rows):
        row = img[r]
        n_edges = _row_zero_runs(flat, r * cols, cols, marks, edges)
        for e in range(0, n_edges, 2):
            a = edges[e]
            b = edges[e + 1]  # zero run [a, b) of the row; row[a - 1] and row[b] are not written below
            for k in range(a, b):
                d_start = k - a + 1 if a > 0 else cols + 1
                d_end = b - k if b < cols else cols + 1
                dist = min(d_start, d_end)
                value = 0
                if dist <= cols:
                    value = row[a - 1] if d_start <= d_end else row[b]
                else:
                    dist = (rows + cols + 2) * weight  # no source along the row
                if last_zero[k] != r - 1:  # a new vertical run of zeros starts here
                    above[k] = r - 1
                    down = r + 1
                    while down < rows and img[down, k] == 0:
                        down += 1
                    below[k] = down
                last_zero[k] = r
                up = above[k]
                down = below[k]
                c_start = r - up if up >= 0 else rows + 1
                c_end = down - r if down < rows else rows + 1
                d_col = min(c_start, c_end) * weight
                if d_col <= rows * weight and d_col < dist:
                    value = img[up, k] if c_start <= c_end else img[down, k]
                row[k] = value
                left = left or value == 0
    return left


@njit(cache=True)
def _nearest_cross(img: np.ndarray) -> None:
    """Fill every zero of ``img`` in place with the depth of the nearer of its nearest non-zero
    pixels along its row and along its column, a column distance counting
    ``COLUMN_DISTANCE_WEIGHT`` times a row distance; repeated until no zero is left (a pixel whose
    row and column are both empty is reached in the next round)."""
    while _nearest_cross_round(img):
        pass


def improved_repair(
    depth: np.ndarray,
    region: np.ndarray,
    shadow_side: str = "left",
    parallax_px_m: float = KINECT_PARALLAX_PX_M,
    shadow_margin_px: int = 0,
    edge_px: int = 1,
    jump_mm: int = 100,
    jump_rel: float = 0.03,
    slope_px: int = 3,
    gap_search_px: int = 40,
    window: int = 3,
    window_roi: int = 5,
    min_support: int = 4,
    bin_mm: int = 50,
    background_share: float = 1.0,
) -> np.ndarray:
    """The improved repair; see the module docstring for the three stages.

    depth: (rows, columns) uint16 depths in mm, 0 = missing (checked by ``repair_depth``).
    region: (rows, columns) bool, where ``window_roi`` replaces ``window`` in stage 2.
    shadow_side: "left" or "right" of a foreground edge, the side the shadow band lies on.
    parallax_px_m: focal length (px) times emitter-sensor baseline (m); 0 turns off the shadow
        fill (stage 1 then only gives the ``edge_px`` pixels of a jump run the foreground depth).
    shadow_margin_px: pixels added to (or, negative, taken from) the predicted shadow width.
    edge_px: pixels of a shadow run next to its foreground neighbour that take the foreground
        depth (the edge dropout of a time-of-flight pixel straddling the jump).
    jump_mm, jump_rel: two depths differ by a jump when |a - b| > max(jump_mm, jump_rel * min(a, b)).
    slope_px: background pixels behind the run's neighbour that give the row slope in stage 1
        (0 = constant background depth).
    gap_search_px: how far along the row (shadow side) stage 1 looks for the background behind a
        gap between two foreground parts (0 disables the gap rule).
    window, window_roi: odd side (px) of the stage-2 neighbourhood outside / inside the region.
    min_support: valid neighbours stage 2 needs; fewer leave the hole to stage 3.
    bin_mm: depth bin width of stage 2 (mm).
    background_share: a farther cluster whose vote reaches this fraction of the best vote wins
        (1.0 = only on ties).

    Returns a new uint16 array of the same shape with no zero left; valid pixels are unchanged.
    """
    if shadow_side not in SHADOW_SIDES:
        raise ValueError(f"shadow_side: {shadow_side!r} is unknown; choose one of {', '.join(SHADOW_SIDES)}")
    half_out = check_odd_window(window, "window") // 2
    half_in = check_odd_window(window_roi, "window_roi") // 2
    for name, value, low, high in (("jump_mm", jump_mm, 0, 65535), ("slope_px", slope_px, 0, 64),
                                   ("bin_mm", bin_mm, 1, 65535), ("min_support", min_support, 1, 65535),
                                   ("shadow_margin_px", shadow_margin_px, -8, 64), ("edge_px", edge_px, 0, 64),
                                   ("gap_search_px", gap_search_px, 0, 4096)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or not low <= value <= high:
            raise ValueError(f"{name}: expected an integer in [{low}, {high}], got {value!r}")
    for name, value, high in (("jump_rel", jump_rel, 1.0), ("background_share", background_share, 1.0),
                              ("parallax_px_m", parallax_px_m, 1000.0)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= float(value) <= high:
            raise ValueError(f"{name}: expected a number in [0, {high}], got {value!r}")
    depth = np.ascontiguousarray(depth)
    out = depth.copy()
    _shadow_rule(depth, out, SHADOW_SIDES[shadow_side], float(parallax_px_m), int(shadow_margin_px), int(edge_px),
                 int(jump_mm), float(jump_rel), int(slope_px), int(gap_search_px))
    src = out.copy()
    valid_count = cv2.integral((src != 0).view(np.uint8))  # int32 (rows+1, columns+1): [r, c] = valid pixels in [0:r, 0:c]
    _binned_mode(src, out, np.ascontiguousarray(region, dtype=bool), valid_count, half_in, half_out, int(min_support),
                 int(bin_mm), float(background_share))
    _nearest_cross(out)
    return out
