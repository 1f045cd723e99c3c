"""The improved repair: hand-derived shadow, gap, binned-mode and plane cases; every hole filled,
no valid pixel changed, the input untouched; accuracy against ground truth on a rendered frame."""

import numpy as np
import pytest

from limbtrack.evaluation.depth_protocol import REPAIRS, evaluate, synthetic_frames
from limbtrack.preprocessing import repair_depth
from limbtrack.preprocessing.depth_repair_improved import KINECT_PARALLAX_PX_M

P = KINECT_PARALLAX_PX_M  # 365.456 px * 0.075 m = 27.41 px m


def rows_of(row, n=3):
    return np.tile(np.asarray(row, np.uint16), (n, 1))


def test_shadow_band_gets_background_for_the_parallax_width_and_the_edge_pixel_foreground():
    # Background 4000 mm left of a foreground 2000 mm: width = 27.41 * 1000 * (1/2000 - 1/4000)
    # = 6.85 -> 7 px of background; the 8th pixel, next to the foreground, is its edge dropout.
    d = rows_of([4000] * 6 + [0] * 8 + [2000] * 6)
    out = repair_depth(d, "improved", parallax_px_m=P)
    np.testing.assert_array_equal(out, rows_of([4000] * 13 + [2000] * 7))
    # The mirrored scene with the emitter on the other side gives the mirrored repair.
    mirrored = repair_depth(np.ascontiguousarray(d[:, ::-1]), "improved", parallax_px_m=P, shadow_side="right")
    np.testing.assert_array_equal(mirrored, out[:, ::-1])


def test_run_on_the_non_shadow_side_is_split_between_its_neighbours():
    # Foreground left, background right: not a shadow for an emitter at +x. Stage 2 (3x3 window,
    # >= 4 valid neighbours) fills none of it (the run's end pixels see 2 or 3 valid neighbours);
    # stage 3 gives each pixel its nearest depth along the row: columns 6-9 -> 2000, 10-13 -> 4000.
    d = rows_of([2000] * 6 + [0] * 8 + [4000] * 6)
    out = repair_depth(d, "improved", parallax_px_m=P)
    np.testing.assert_array_equal(out, rows_of([2000] * 10 + [4000] * 10))


def test_gap_between_two_receding_silhouettes_shows_the_background():
    left_leg = [2440, 2445, 2450, 2455, 2460, 2470]      # recedes toward the gap by 7.5 mm/px
    right_leg = left_leg[::-1]
    # The left leg's own shadow (4 px: 27.41 * 1000 * (1/2440 - 1/4000) = 4.38) lies on its left;
    # the 5-px gap is the right leg's shadow on the wall: 27.41 * 1000 * (1/2470 - 1/4000) = 4.2
    # -> 4 px of wall, placed from the run's start (extra 1 px: lead 0).
    row = [4000] * 5 + [0] * 4 + left_leg + [0] * 5 + right_leg + [4000] * 5
    out = repair_depth(rows_of(row), "improved", parallax_px_m=P)
    np.testing.assert_array_equal(out[:, 5:9], 4000)
    np.testing.assert_array_equal(out[:, 15:19], 4000)


def test_hole_in_a_flat_strip_is_not_taken_for_a_gap():
    # Same layout on a flat strip: nothing recedes toward the run, so it is a hole in one surface.
    row = [4000] * 5 + [0] * 4 + [2470] * 6 + [0] * 5 + [2470] * 6 + [4000] * 5
    out = repair_depth(rows_of(row), "improved", parallax_px_m=P)
    np.testing.assert_array_equal(out[:, 15:20], 2470)


def test_binned_mode_ties_go_to_the_farther_cluster_and_background_share_widens_the_preference():
    d = np.zeros((5, 5), np.uint16)
    d[:, :2] = 1000
    d[:, 3:] = 3000  # a symmetric neighbourhood: the two clusters' votes tie at every hole
    np.testing.assert_array_equal(repair_depth(d, "improved")[:, 2], 3000)
    d[:, 4] = 1000   # in a 5x5 window the near cluster (columns 0, 1, 4) outvotes the far one (3)
    np.testing.assert_array_equal(repair_depth(d, "improved", window=5)[:, 2], 1000)
    # The far cluster's vote is w(1) against w(1) + 2 w(2) > 1/3 of it: a share of 0.3 prefers it.
    np.testing.assert_array_equal(repair_depth(d, "improved", window=5, background_share=0.3)[:, 2], 3000)


def test_plane_fit_in_inverse_depth_is_exact_on_a_tilted_plane():
    r, c = np.mgrid[0:21, 0:21]
    true = 1.0 / (1 / 2000 + 1e-6 * r + 2e-6 * c)  # mm; a plane's 1/z is linear in the pixel
    d = np.round(true).astype(np.uint16)
    holes = [(10, 10), (5, 6), (5, 7), (6, 6), (6, 7)]
    for h in holes:
        d[h] = 0
    out = repair_depth(d, "improved")
    for h in holes:
        # Tolerance 1 mm: the observed depths are rounded to the mm before the fit and the fill
        # is rounded again.
        assert abs(int(out[h]) - true[h]) <= 1.0, (h, out[h], true[h])


@pytest.mark.parametrize("seed", range(6))
def test_fills_everything_and_changes_no_valid_pixel(seed):
    rng = np.random.default_rng(seed)
    d = rng.integers(400, 8000, (37, 53)).astype(np.uint16)
    d[rng.random(d.shape) < [0.05, 0.3, 0.6, 0.9, 0.97, 0.99][seed]] = 0
    d[seed, seed] = 1234  # at least one valid pixel
    before = d.copy()
    out = repair_depth(d, "improved", roi=(5, 5, 30, 30))
    np.testing.assert_array_equal(d, before)
    assert out.dtype == np.uint16 and out.shape == d.shape
    assert np.count_nonzero(out == 0) == 0
    np.testing.assert_array_equal(out[d != 0], d[d != 0])


def test_single_valid_pixel_fills_the_frame_with_it():
    d = np.zeros((7, 9), np.uint16)
    d[3, 4] = 2500
    np.testing.assert_array_equal(repair_depth(d, "improved"), np.full((7, 9), 2500))


def test_accuracy_on_a_rendered_kinect_v2_frame():
    frames = synthetic_frames(1)
    tables = evaluate({k: REPAIRS[k] for k in ("paper-fast", "improved", "nearest")}, frames)
    improved, nearest = tables["improved"], tables["nearest"]
    assert improved["all"].fill_rate == 1.0
    assert improved["all"].valid_changed == 0
    # The targets: shadow bands within 100 mm on average (an isotropic fill is off by the
    # wall-to-person distance, ~1.5 m, there), and no worse than nearest-valid fill on the pixels
    # the paper's filter fills.
    assert improved["shadow band"].mae_mm <= 100.0
    assert nearest["shadow band"].mae_mm > 400.0
    assert improved["paper-filled"].mae_mm <= nearest["paper-filled"].mae_mm


@pytest.mark.parametrize("kwargs, message", [
    ({"shadow_side": "up"}, "shadow_side"),
    ({"window": 4}, "odd"),
    ({"window_roi": 1}, "between 3"),
    ({"jump_rel": 1.5}, "jump_rel"),
    ({"background_share": -0.1}, "background_share"),
    ({"bin_mm": 0}, "bin_mm"),
    ({"min_support": 2.5}, "min_support"),
    ({"parallax_px_m": "v2"}, "parallax_px_m"),
    ({"implementation": "fast"}, "unknown parameter"),
])
def test_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        repair_depth(np.ones((5, 5), np.uint16), "improved", **kwargs)
