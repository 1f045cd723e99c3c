"""Input checks shared by the depth-repair methods and their metrics.

Every check raises ``ValueError`` whose message names the problem and the fix; none modifies the
caller's array.
"""

from __future__ import annotations

from typing import Sequence, Union

import numpy as np

MASKED_BACKGROUND_FRACTION = 0.5
"""Share of a frame that zero pixels connected to its border must cover for the frame to count as
background-removed (the person cut out, everything else set to 0, as in UTD-MHAD: 90-93 % of
its frames). A raw Kinect frame has 10-30 % holes (13 % on the shipped RGB-D frames), most of them
small and inside the scene."""

RoiLike = Union[tuple[int, int, int, int], np.ndarray, None]
"""A region of interest: ``(x0, y0, x1, y1)`` pixel bounds (columns x0..x1-1, rows y0..y1-1, the
half-open ranges of Python slicing), a boolean mask of the frame's shape, or None (no region)."""


def check_depth_frame(depth: np.ndarray, name: str = "depth") -> np.ndarray:
    """Check that ``depth`` is a 2-D uint16 depth map with at least one valid (non-zero) pixel.

    Returns ``depth`` itself (no copy); raises ``ValueError`` naming the problem and the fix.
    """
    if not isinstance(depth, np.ndarray):
        raise ValueError(
            f"{name}: expected a numpy array of uint16 depths, got {type(depth).__name__}; "
            "wrap it with np.asarray(..., dtype=np.uint16)"
        )
    if depth.dtype != np.uint16:
        kind = depth.dtype.kind
        if kind == "f":
            fix = ("float depths are not Kinect raw depth; convert to integer millimetres with "
                   "np.round(depth_m * 1000).astype(np.uint16) (holes as 0, not NaN)")
        elif depth.dtype == np.uint8:
            fix = ("an 8-bit image is a rendering, not a depth map; read the 16-bit PNG with "
                   "cv2.imread(path, cv2.IMREAD_UNCHANGED)")
        elif kind == "i":
            fix = ("signed depths are not allowed (a depth is never negative); check for negative "
                   "values, then cast with depth.astype(np.uint16)")
        elif kind == "b":
            fix = "a boolean array is a mask, not a depth map"
        else:
            fix = "pass 16-bit unsigned depths (uint16, 0 = missing)"
        raise ValueError(f"{name}: dtype is {depth.dtype}, expected uint16; {fix}")
    if depth.ndim != 2:
        hint = " (squeeze the channel axis with depth[..., 0])" if depth.ndim == 3 and depth.shape[-1] == 1 else ""
        raise ValueError(
            f"{name}: expected a 2-D (rows, columns) depth map, got shape {depth.shape}; pass one "
            f"frame at a time{hint}"
        )
    if depth.size == 0:
        raise ValueError(f"{name}: the frame is empty (shape {depth.shape}); pass a non-empty depth map")
    if depth.max() == 0:  # uint16: the same test as not depth.any(), a quarter of its time
        raise ValueError(
            f"{name}: every pixel is 0 (missing), so there is no depth to repair from; check that the "
            "frame was read with its units (cv2.IMREAD_UNCHANGED) and is not a blank capture"
        )
    return depth


def removed_background(depth: np.ndarray, fraction: float = MASKED_BACKGROUND_FRACTION) -> np.ndarray | None:
    """The removed background of a masked depth frame, or None for a raw frame.

    ``depth`` (H, W) uint16, 0 = missing. The background is the zero pixels 4-connected to the
    frame's border; when they cover at least ``fraction`` of the frame it was cut out on purpose
    (not a sensor hole) and is returned as an (H, W) bool mask, to be left at 0 by a repair.
    """
    import cv2

    zero = (np.asarray(depth) == 0).astype(np.uint8)
    if zero.mean() < fraction:
        return None
    _, labels = cv2.connectedComponents(zero, connectivity=4)
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    border = border[border > 0]
    background = np.isin(labels, border)
    return background if background.mean() >= fraction else None


def roi_mask(roi: object, shape: tuple[int, int]) -> np.ndarray:
    """A boolean (rows, columns) mask of the region of interest ``roi`` (see ``RoiLike``).

    None gives an all-False mask (no region). A tuple must satisfy 0 <= x0 < x1 <= columns and
    0 <= y0 < y1 <= rows. Raises ``ValueError`` otherwise.
    """
    rows, cols = shape
    if roi is None:
        return np.zeros(shape, dtype=bool)
    if isinstance(roi, np.ndarray) and roi.dtype == bool:
        if roi.shape != tuple(shape):
            raise ValueError(
                f"roi: a mask must have the frame's shape {tuple(shape)}, got {roi.shape}"
            )
        return roi.copy()
    if not isinstance(roi, (tuple, list, np.ndarray)) or len(roi) != 4:
        raise ValueError(
            f"roi: expected (x0, y0, x1, y1) pixel bounds or a boolean mask of shape {tuple(shape)}, got {roi!r}"
        )
    values = list(roi)
    if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in values):
        raise ValueError(f"roi: bounds must be integers (pixels), got {roi!r}")
    x0, y0, x1, y1 = (int(v) for v in values)
    if not (0 <= x0 < x1 <= cols and 0 <= y0 < y1 <= rows):
        raise ValueError(
            f"roi: ({x0}, {y0}, {x1}, {y1}) is not inside the {cols}x{rows} frame; it needs "
            f"0 <= x0 < x1 <= {cols} and 0 <= y0 < y1 <= {rows} (x are columns, y rows, x1/y1 exclusive)"
        )
    mask = np.zeros(shape, dtype=bool)
    mask[y0:y1, x0:x1] = True
    return mask


def check_odd_window(size: object, name: str, minimum: int = 3, maximum: int = 255) -> int:
    """Check a square window's side length: an odd integer in [minimum, maximum]; returns it."""
    if not isinstance(size, (int, np.integer)) or isinstance(size, bool):
        raise ValueError(f"{name}: window size must be an odd integer number of pixels, got {size!r}")
    size = int(size)
    if size < minimum or size > maximum or size % 2 == 0:
        raise ValueError(
            f"{name}: window size {size} is invalid; it must be odd (the candidate pixel is the centre) "
            f"and between {minimum} and {maximum}, e.g. {max(minimum, size + 1 if size % 2 == 0 else minimum)}"
        )
    return size


def check_count_threshold(value: object, name: str, window: int) -> int:
    """Check a count threshold for a ``window`` x ``window`` neighbourhood around a missing pixel.

    The centre is missing, so at most ``window**2 - 1`` neighbours can be valid; a threshold must
    lie in [1, window**2 - 1] or it can never (or always, without any depth to take) be met.
    """
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
        raise ValueError(f"{name}: threshold must be an integer pixel count, got {value!r}")
    value = int(value)
    top = window * window - 1
    if not 1 <= value <= top:
        raise ValueError(
            f"{name}: threshold {value} is outside [1, {top}], the possible counts of valid "
            f"neighbours in a {window}x{window} window around a missing pixel"
        )
    return value


def check_same_shape(arrays: Sequence[np.ndarray], names: Sequence[str]) -> None:
    """Raise ``ValueError`` unless every array has the shape of the first."""
    first = arrays[0].shape
    for arr, name in zip(arrays[1:], names[1:]):
        if arr.shape != first:
            raise ValueError(f"{name}: shape {arr.shape} differs from {names[0]}'s {first}; pass frames of one size")
