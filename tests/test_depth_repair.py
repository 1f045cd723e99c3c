"""The paper's pixel filter (eq. 16): hand-derived neighbourhoods, the pinned tie-break, the
variable parameters, bit-identity of the fast form with the reference, and bad input."""

import numpy as np
import pytest

from limbtrack.preprocessing import PixelFilterParams, repair_depth
from limbtrack.preprocessing.depth_repair import window_mode
from limbtrack.sensors.datasets import dataset_path
from limbtrack.sensors.loaders.depth_frames import load_utd_mhad_depth, read_depth_png

SMALL = PixelFilterParams(inner=3, outer=5, t1=3, t2=10)
"""3x3 / 5x5 windows, fill when >= 3 of the 8 inner or >= 10 of the 24 outer neighbours are valid."""


def both(depth, roi=None, **params):
    """Repair with both implementations; they must agree exactly, then return the result."""
    fast = repair_depth(depth, "paper", roi, implementation="fast", **params)
    ref = repair_depth(depth, "paper", roi, implementation="reference", **params)
    np.testing.assert_array_equal(fast, ref)
    return fast


def test_inner_count_reaches_t1_and_the_mode_is_taken_from_the_outer_window():
    d = np.zeros((5, 5), np.uint16)
    d[1, 1] = d[1, 2] = 1000  # inner window of the centre: 1000, 1000, 1200 -> n1 = 3 = T1
    d[1, 3] = 1200
    d[0, 0] = d[4, 4] = 1200  # outer ring adds two more 1200: n2 = 5 < T2
    out = both(d, outside=SMALL)
    # Outer depths {1000 x2, 1200 x3}: the mode is 1200, although the inner window's is 1000.
    assert out[2, 2] == 1200
    # (4, 0): inner window rows 3-4, cols 0-1 holds nothing (n1 = 0); its clipped outer window
    # rows 2-4, cols 0-2 holds nothing either (n2 = 0): it stays 0.
    assert out[4, 0] == 0


def test_outer_count_alone_reaches_t2():
    d = np.zeros((5, 5), np.uint16)
    d[0, :] = 2000  # 5 on the top row
    d[4, :] = 2100  # 5 on the bottom row
    d[1, 1] = 2100  # one more in the inner window: n1 = 1 < 3, n2 = 11 >= 10
    out = both(d, outside=SMALL)
    assert out[2, 2] == 2100  # {2000 x5, 2100 x6}


def test_neither_count_reaches_its_threshold_so_nothing_changes():
    d = np.zeros((7, 7), np.uint16)
    # Five valid pixels at least 3 apart: any 3x3 window holds at most 1 (n1 <= 1 < 3) and any
    # 5x5 window at most 2 (n2 <= 2 < 10), so no candidate is filled.
    d[0, 0], d[0, 6], d[6, 0], d[6, 6], d[3, 3] = 900, 901, 902, 903, 904
    np.testing.assert_array_equal(both(d, outside=SMALL), d)


def test_a_single_missing_pixel_takes_the_most_frequent_neighbour():
    d = np.full((5, 5), 1500, np.uint16)
    d[:, 3:] = 1600  # 10 pixels of 1600 against 14 of 1500 around the centre
    d[2, 2] = 0
    assert both(d, outside=SMALL)[2, 2] == 1500


def test_tie_break_takes_the_smallest_of_the_most_frequent_depths():
    # Pinned rule: among the depths with the largest count, the smallest (nearest) wins.
    d = np.zeros((5, 5), np.uint16)
    d[0, :3] = 1500   # 3 x 1500
    d[4, :3] = 1400   # 3 x 1400
    d[1, 1] = 1600    # 1 x 1600; n1 = 1, n2 = 7
    low = PixelFilterParams(inner=3, outer=5, t1=1, t2=24)
    assert both(d, outside=low)[2, 2] == 1400
    # All-distinct depths: every one is "most frequent", so the minimum is taken.
    distinct = np.arange(1000, 1025, dtype=np.uint16).reshape(5, 5)
    distinct[2, 2] = 0
    assert both(distinct, outside=SMALL)[2, 2] == 1000
    assert window_mode(np.array([7, 3, 3, 7, 0, 0], np.uint16)) == 3
    assert window_mode(np.zeros(4, np.uint16)) == 0


def test_border_windows_are_clipped():
    d = np.zeros((4, 4), np.uint16)
    d[0, 1] = d[1, 0] = d[1, 1] = 800  # the corner's clipped 3x3 window: 3 valid of 3 neighbours
    out = both(d, outside=SMALL)
    assert out[0, 0] == 800


def test_region_of_interest_uses_its_own_windows_and_thresholds():
    d = np.zeros((9, 9), np.uint16)
    d[0, 0:9:2] = 3000  # 5 valid pixels on the top row, 4 rows above the centre
    d[8, 0:9:2] = 3000  # and 5 on the bottom row
    inside = PixelFilterParams(inner=3, outer=9, t1=8, t2=10)   # 9x9: n2 = 10 at the centre
    outside = PixelFilterParams(inner=3, outer=5, t1=8, t2=10)  # 5x5 sees none of them
    roi = (4, 4, 5, 5)  # only the centre pixel
    out = both(d, roi=roi, inside=inside, outside=outside)
    assert out[4, 4] == 3000
    assert out[4, 3] == 0  # same neighbourhood but outside the region
    # A boolean mask gives the same result as the rectangle.
    mask = np.zeros(d.shape, bool)
    mask[4, 4] = True
    np.testing.assert_array_equal(both(d, roi=mask, inside=inside, outside=outside), out)


def test_valid_pixels_unchanged_input_unmodified_output_new():
    rng = np.random.default_rng(3)
    d = rng.integers(500, 4500, (30, 40)).astype(np.uint16)
    d[rng.random(d.shape) < 0.3] = 0
    before = d.copy()
    out = repair_depth(d)
    np.testing.assert_array_equal(d, before)
    assert out.dtype == np.uint16 and out.shape == d.shape and out is not d
    np.testing.assert_array_equal(out[d != 0], d[d != 0])
    d.setflags(write=False)  # read-only input works too
    np.testing.assert_array_equal(repair_depth(d), out)


@pytest.mark.parametrize("case", range(40))
def test_fast_is_bit_identical_to_reference_on_random_frames(case):
    rng = np.random.default_rng(100 + case)
    rows, cols = int(rng.integers(8, 41)), int(rng.integers(8, 51))
    if case % 2:  # few distinct depths: many ties
        d = rng.choice(np.array([800, 801, 1500, 4000], np.uint16), size=(rows, cols))
    else:
        d = rng.integers(1, 65535, (rows, cols), endpoint=True).astype(np.uint16)
    d[rng.random(d.shape) < rng.uniform(0.05, 0.9)] = 0
    d[0, 0] = 1  # never all zero
    inner_in, inner_out = (int(x) for x in rng.choice([3, 5], 2))
    inside = PixelFilterParams(inner_in, inner_in + 2 * int(rng.integers(1, 4)), 1 + int(rng.integers(8)), 1 + int(rng.integers(20)))
    outside = PixelFilterParams(inner_out, inner_out + 2, 1 + int(rng.integers(8)), 1 + int(rng.integers(20)))
    x0, y0 = int(rng.integers(cols - 1)), int(rng.integers(rows - 1))
    roi = None if case % 5 == 0 else (x0, y0, int(rng.integers(x0 + 1, cols + 1)), int(rng.integers(y0 + 1, rows + 1)))
    both(d, roi=roi, inside=inside, outside=outside)


@pytest.mark.parametrize("case", range(6))
def test_fast_is_bit_identical_to_reference_with_windows_beyond_the_vector_sides(case):
    """Outer windows of 13 and 15 px take the counting table instead of the vector mode."""
    rng = np.random.default_rng(300 + case)
    rows, cols = int(rng.integers(10, 40)), int(rng.integers(10, 50))
    d = rng.choice(np.array([800, 801, 1500, 4000], np.uint16), size=(rows, cols))
    d[rng.random(d.shape) < rng.uniform(0.2, 0.9)] = 0
    d[-1, -1] = 7  # never all zero
    inside = PixelFilterParams(5, 13 + 2 * (case % 2), 1 + case, 10 + 5 * case)
    outside = PixelFilterParams(3, 9 + 2 * (case % 3), 1 + case, 5 + 3 * case)
    both(d, roi=(cols // 4, rows // 4, cols, rows), inside=inside, outside=outside)


@pytest.mark.parametrize("path, encoding, roi", [
    ("TestData/RGBD/other_formats/TUM_depth.png", "tum", (200, 100, 450, 400)),
    ("TestData/RGBD/other_formats/SUN_depth.png", "sun", (100, 50, 400, 300)),
])
def test_fast_is_bit_identical_to_reference_on_real_frames(path, encoding, roi):
    depth = read_depth_png(dataset_path("rgbd-frames", path), encoding)
    out = both(depth, roi=roi)
    assert np.count_nonzero(out == 0) < np.count_nonzero(depth == 0)


def test_fast_is_bit_identical_to_reference_on_a_utd_mhad_silhouette():
    clip = load_utd_mhad_depth(dataset_path("utd-mhad", "Depth", "a1_s1_t1_depth.mat"))
    both(clip[len(clip) // 2], roi=(100, 20, 220, 240))


@pytest.mark.parametrize("depth, message", [
    (np.ones((4, 4), np.float32), "float"),
    (np.ones((4, 4), np.uint8), "8-bit"),
    (np.ones((4, 4), np.int16), "signed"),
    (np.ones((4, 4), bool), "mask"),
    (np.ones((4, 4, 2), np.uint16), "2-D"),
    (np.ones(4, np.uint16), "2-D"),
    (np.zeros((4, 4), np.uint16), "every pixel is 0"),
    ([[1, 2], [3, 4]], "numpy array"),
])
def test_bad_frames(depth, message):
    with pytest.raises(ValueError, match=message):
        repair_depth(depth)


@pytest.mark.parametrize("roi", [(0, 0, 11, 5), (-1, 0, 3, 3), (3, 3, 3, 4), (0, 0, 2), (0.5, 0, 2, 2)])
def test_bad_regions(roi):
    with pytest.raises(ValueError, match="roi"):
        repair_depth(np.ones((10, 10), np.uint16), roi=roi)


@pytest.mark.parametrize("kwargs, message", [
    ({"inner": 4, "outer": 7, "t1": 1, "t2": 1}, "odd"),
    ({"inner": 3, "outer": 6, "t1": 1, "t2": 1}, "odd"),
    ({"inner": 1, "outer": 5, "t1": 1, "t2": 1}, "between 3"),
    ({"inner": 5, "outer": 5, "t1": 1, "t2": 1}, "smaller"),
    ({"inner": 3, "outer": 5, "t1": 9, "t2": 1}, r"t1.*\[1, 8\]"),
    ({"inner": 3, "outer": 5, "t1": 1, "t2": 0}, "t2"),
    ({"inner": 3.0, "outer": 5, "t1": 1, "t2": 1}, "integer"),
])
def test_bad_windows_and_thresholds(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PixelFilterParams(**kwargs)


def test_bad_method_and_parameters():
    d = np.ones((5, 5), np.uint16)
    with pytest.raises(ValueError, match="method"):
        repair_depth(d, method="median")
    with pytest.raises(ValueError, match="unknown parameter"):
        repair_depth(d, inner=3)
    with pytest.raises(ValueError, match="PixelFilterParams"):
        repair_depth(d, inside=(3, 5, 1, 1))
    with pytest.raises(ValueError, match="implementation"):
        repair_depth(d, implementation="gpu")
