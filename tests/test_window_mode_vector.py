"""The vector window mode against the plain ``np.unique`` mode, window by window, on frames built
to make its hard cases common: ties between several depths, all-distinct depths (every one ties),
all-zero windows, the largest uint16 depths, and a window whose only valid depth is in its last
lane."""

import numpy as np
import pytest
from numba import njit

from limbtrack.preprocessing.depth_repair import window_mode
from limbtrack.preprocessing.window_mode_vector import VECTOR_SIDES, row_load_lanes, square_window_mode


def _every_window(frame, side):
    """square_window_mode at every top-left corner whose row loads stay inside ``frame``."""
    return _modes(frame, side, row_load_lanes(side) if side in VECTOR_SIDES else side)


@njit(cache=False)
def _modes(frame, side, reach):
    rows, cols = frame.shape
    flat = frame.ravel()
    out = np.full((rows - side + 1, cols - reach + 1), -2, np.int64)
    for r in range(out.shape[0]):
        for c in range(out.shape[1]):
            out[r, c] = square_window_mode(flat, r * cols + c, cols, side, 1)
    return out


def _expected(frame, side, shape):
    return np.array([[window_mode(frame[r:r + side, c:c + side]) for c in range(shape[1])]
                     for r in range(shape[0])])


@pytest.mark.parametrize("side", VECTOR_SIDES)
@pytest.mark.parametrize("kind", ["ties", "distinct", "sparse", "extremes"])
def test_vector_mode_equals_the_unique_mode_in_every_window(side, kind):
    rng = np.random.default_rng(side * 10 + len(kind))
    shape = (side + 12, row_load_lanes(side) + 14)
    if kind == "ties":  # four depths: most windows tie between two or more of them
        frame = rng.choice(np.array([800, 801, 1500, 4000], np.uint16), size=shape)
    elif kind == "distinct":  # all-distinct windows: the smallest depth wins
        frame = rng.permutation(np.arange(1, shape[0] * shape[1] + 1, dtype=np.uint16)).reshape(shape)
    elif kind == "sparse":  # mostly missing: all-zero windows and single valid pixels
        frame = rng.integers(1, 6, shape).astype(np.uint16)
        frame[rng.random(shape) >= 1.5 / side**2] = 0  # about 1.5 valid pixels per window
    else:  # the top of the range: the key's low half is 65535 - depth = 0
        frame = rng.choice(np.array([0, 1, 65534, 65535], np.uint16), size=shape)
    got = _every_window(frame, side)
    np.testing.assert_array_equal(got, _expected(frame, side, got.shape))
    if kind == "sparse":
        assert np.any(got == 0) and np.any(got > 0)  # both cases occurred


@pytest.mark.parametrize("side", VECTOR_SIDES)
def test_the_last_lane_of_a_window_counts(side):
    cols = row_load_lanes(side) + 2
    frame = np.zeros((side, cols), np.uint16)
    frame[side - 1, side - 1] = 4321  # the side²-th value: lane side² - 1
    frame[0, side] = 99  # just right of the window's first row: read, never counted
    assert _every_window(frame, side)[0, 0] == 4321


def test_sides_beyond_the_vector_sides_are_declined():
    frame = np.ones((13, 16), np.uint16)
    assert _every_window(frame, 13)[0, 0] == -1

