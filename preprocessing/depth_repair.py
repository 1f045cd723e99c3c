"""Kinect depth repair: the paper's variable-parameter pixel filter (section 2.2, eq. 16) and the
improved repair, behind one entry point, ``repair_depth``.

The pixel filter (eq. 16), for a depth map D (rows, columns) of uint16 depths with 0 = missing::

    S(u,v) = D(u,v)   if D(u,v) != 0                      (valid pixels are never changed)
           = 0        if D(u,v) == 0 and n1 < T1 and n2 < T2
           = M        if D(u,v) == 0 and (n1 >= T1 or n2 >= T2)

n1 and n2 are the numbers of non-zero pixels in the inner and outer square windows centred on the
candidate (windows are clipped at the frame border; pixels beyond it count as missing), T1 and T2
their thresholds, and M the mode of the non-zero depths of the *original* frame D in the outer
window (every output pixel is computed from D, never from already-repaired pixels, as eq. 16
defines S from D alone). The paper's text says "more than the threshold" where eq. 16 says
n >= T; we follow eq. 16, and read its "(n1 >= T1) or (n2 >= T2)" as one condition joined with
D = 0, as the text does.

**Tie-break of the mode (pinned):** at millimetre resolution several depths often share the
largest count (with all-distinct depths, every one of them is "most frequent"). The filter then
takes the **smallest depth** among the most frequent values, i.e. the nearest surface. The paper
does not say; this rule is deterministic, cheap and is what both implementations compute.

**Variable parameters:** candidates inside the region of interest (where the person is) use the
``inside`` windows and thresholds (larger windows, lower thresholds: better repair), candidates
outside use ``outside`` (smaller, higher: faster). The paper gives no sizes; the defaults below are
ours. With ``roi=None`` there is no region and every candidate uses ``outside``.

Two implementations compute eq. 16: ``pixel_filter_reference`` (plain numpy, one candidate at a
time, obviously correct) and ``preprocessing.depth_repair_fast.pixel_filter_fast`` (numba), which
the tests prove bit-identical to it.
"""

from __future__ import annotations

import functools
import inspect
from typing import Callable

import numpy as np

from .depth_checks import RoiLike, check_depth_frame, roi_mask
from .pixel_filter_params import PixelFilterParams

METHODS = ("paper", "improved")
"""Names accepted by ``repair_depth(method=...)``."""


PAPER_INSIDE = PixelFilterParams(inner=5, outer=9, t1=8, t2=20)
"""Default parameters inside the region of interest: 5x5 / 9x9 windows, fill when at least 8 of
the 24 inner or 20 of the 80 outer neighbours are valid (a third / a quarter)."""

PAPER_OUTSIDE = PixelFilterParams(inner=3, outer=5, t1=4, t2=12)
"""Default parameters outside the region of interest: 3x3 / 5x5 windows, fill when at least 4 of
the 8 inner or 12 of the 24 outer neighbours are valid (half)."""


def window_mode(values: np.ndarray) -> int:
    """Mode of the non-zero ``values`` (any shape, uint16), ties broken to the smallest depth.

    Returns 0 if there is no non-zero value. ``np.unique`` sorts ascending and ``argmax`` returns
    the first maximum, which is the smallest of the most frequent depths.
    """
    valid = values[values != 0]
    if valid.size == 0:
        return 0
    depths, counts = np.unique(valid, return_counts=True)
    return int(depths[np.argmax(counts)])


def pixel_filter_reference(
    depth: np.ndarray, region: np.ndarray, inside: PixelFilterParams, outside: PixelFilterParams
) -> np.ndarray:
    """Paper eq. 16, one candidate at a time: the plain reference implementation.

    depth: (rows, columns) uint16, 0 = missing (already checked). region: (rows, columns) bool,
    True where the ``inside`` parameters apply. Returns a new uint16 array of the same shape.
    """
    rows, cols = depth.shape
    out = depth.copy()
    for r, c in zip(*np.nonzero(depth == 0)):
        params = inside if region[r, c] else outside
        hi, ho = params.inner // 2, params.outer // 2
        inner = depth[max(r - hi, 0): min(r + hi + 1, rows), max(c - hi, 0): min(c + hi + 1, cols)]
        outer = depth[max(r - ho, 0): min(r + ho + 1, rows), max(c - ho, 0): min(c + ho + 1, cols)]
        n1 = int(np.count_nonzero(inner))
        n2 = int(np.count_nonzero(outer))
        if n1 >= params.t1 or n2 >= params.t2:
            out[r, c] = window_mode(outer)
    return out


def repair_depth(
    depth: np.ndarray,
    method: str = "paper",
    roi: RoiLike = None,
    **params: object,
) -> np.ndarray:
    """Repair the missing (zero) pixels of a Kinect depth frame.

    depth: (rows, columns) uint16 depth map, 0 = missing (any unit; millimetres for Kinect).
    method: "paper" (the variable-parameter pixel filter, eq. 16) or "improved" (binned,
        background-preferring modes with a shadow-aware row rule and a fill of everything left;
        see ``preprocessing.depth_repair_improved``).
    roi: region of interest, ``(x0, y0, x1, y1)`` (columns x0..x1-1, rows y0..y1-1) or a boolean
        mask of the frame's shape; None = no region.
    params, method "paper": ``inside`` and ``outside`` (``PixelFilterParams``, defaults
        ``PAPER_INSIDE`` / ``PAPER_OUTSIDE``) and ``implementation`` ("fast", the default, or
        "reference"; both give bit-identical results). Method "improved": see
        ``preprocessing.depth_repair_improved.improved_repair``.

    Returns a new uint16 array of the same shape; valid pixels keep their values and the input is
    never modified. Raises ``ValueError`` for a bad dtype, shape, all-zero frame, region or
    parameter.
    """
    if method not in METHODS:
        raise ValueError(f"method: {method!r} is unknown; choose one of {', '.join(METHODS)}")
    check_depth_frame(depth)
    region = roi_mask(roi, depth.shape)
    if method == "paper":
        repair = _paper
    else:
        from .depth_repair_improved import improved_repair as repair
    known = _parameter_names(repair)
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for method {method!r}; valid ones are {list(known)}")
    return repair(depth, region, **params)


@functools.lru_cache(maxsize=None)
def _parameter_names(repair: Callable[..., np.ndarray]) -> tuple[str, ...]:
    """The keyword parameters of a repair method besides ``depth`` and ``region`` (read once)."""
    return tuple(name for name in inspect.signature(repair).parameters if name not in ("depth", "region"))


def _paper(
    depth: np.ndarray,
    region: np.ndarray,
    inside: PixelFilterParams = PAPER_INSIDE,
    outside: PixelFilterParams = PAPER_OUTSIDE,
    implementation: str = "fast",
) -> np.ndarray:
    for name, value in (("inside", inside), ("outside", outside)):
        if not isinstance(value, PixelFilterParams):
            raise ValueError(
                f"{name}: expected a PixelFilterParams(inner, outer, t1, t2), got {type(value).__name__}"
            )
    if implementation == "reference":
        return pixel_filter_reference(depth, region, inside, outside)
    if implementation == "fast":
        from .depth_repair_fast import pixel_filter_fast

        return pixel_filter_fast(depth, region, inside, outside)
    raise ValueError(f"implementation: {implementation!r} is unknown; choose 'fast' or 'reference'")
