"""Repair metrics (P of eq. 26, MSE of eq. 27, the scores against ground truth) on hand-derived
frames, and the Kinect-shaped hole punching of real frames."""

import numpy as np
import pytest

from limbtrack.preprocessing import mse, repair_table, score_repair, zero_count
from limbtrack.preprocessing.depth_holes import BLOB, EDGE, SHADOW, SPECKLE, punch_holes
from limbtrack.preprocessing.depth_metrics import format_table, outline_band


def test_zero_count_is_eq_26():
    assert zero_count(np.array([[0, 5, 0], [7, 0, 1]], np.uint16)) == 3


def test_mse_is_eq_27():
    i = np.array([[1000, 2000], [0, 4000]], np.uint16)
    k = np.array([[1003, 1996], [0, 4000]], np.uint16)
    assert mse(i, k) == (9 + 16) / 4  # 1/(m n) sum of squared differences, no uint16 wrap-around
    with pytest.raises(ValueError, match="shape"):
        mse(i, k[:1])


def hand_case():
    truth = np.array([[1000, 1000, 2000, 0]], np.uint16)      # the last pixel has no ground truth
    observed = np.array([[1000, 0, 0, 0]], np.uint16)
    repaired = np.array([[1000, 1010, 2150, 1500]], np.uint16)
    return truth, observed, repaired


def test_scores_against_ground_truth():
    s = score_repair(*hand_case())
    assert (s.pixels, s.holes, s.scored, s.filled) == (4, 3, 2, 3)
    assert s.fill_rate == 1.0
    assert s.mae_mm == (10 + 150) / 2
    assert s.rmse_mm == pytest.approx(np.sqrt((10**2 + 150**2) / 2))
    assert s.gross_rate == 0.5       # 150 mm > 100 mm, 10 mm is not
    assert s.valid_changed == 0
    assert (s.zeros_before, s.zeros_after) == (3, 0)


def test_changed_valid_pixels_and_unfilled_holes_are_counted():
    truth, observed, repaired = hand_case()
    repaired = np.array([[999, 0, 2000, 0]], np.uint16)
    s = score_repair(truth, observed, repaired)
    assert s.valid_changed == 1
    assert (s.filled, s.fill_rate, s.zeros_after) == (1, pytest.approx(1 / 3), 2)
    assert s.mae_mm == 0.0


def test_empty_group_gives_nan_scores():
    s = score_repair(*hand_case(), group=np.zeros((1, 4), bool))
    assert s.holes == 0 and np.isnan(s.fill_rate) and np.isnan(s.mae_mm)


def test_table_by_hole_type_and_region():
    truth = np.full((6, 6), 3000, np.uint16)
    observed = truth.copy()
    observed[1, 1] = observed[3, 4] = 0
    hole_type = np.zeros((6, 6), np.uint8)
    hole_type[1, 1], hole_type[3, 4] = 1, 2
    repaired = truth.copy()
    repaired[3, 4] = 3200
    person = np.zeros((6, 6), bool)
    person[3:, 3:] = True
    table = repair_table(truth, observed, repaired, hole_type, roi=(0, 0, 3, 3), person_mask=person, outline_px=1)
    assert list(table) == ["all", "shadow band", "speckle", "roi", "person outline"]
    assert table["shadow band"].mae_mm == 0.0
    assert table["speckle"].mae_mm == 200.0 and table["speckle"].gross_rate == 1.0
    assert table["roi"].holes == 1 and table["roi"].mae_mm == 0.0
    assert table["person outline"].holes == 1  # (3, 4) is on the mask's edge row; (1, 1) is 2 px out
    assert table["person outline"].mae_mm == 200.0
    text = format_table({"x": table})
    assert "speckle" in text and "200.000" in text


def test_outline_band_hugs_the_boundary():
    mask = np.zeros((9, 9), bool)
    mask[2:7, 2:7] = True
    band = outline_band(mask, 1)
    assert band[2, 2] and band[1, 4] and band[6, 4]  # on and just outside the boundary
    assert not band[4, 4] and not band[0, 0]        # deep inside and far outside


def wedding_cake():
    """A 2 m wall with a 1 m box in front (columns 20-39): one foreground edge per row."""
    d = np.full((30, 60), 2000, np.uint16)
    d[5:25, 20:40] = 1000
    d[0, :3] = 0  # a real hole: never labelled
    return d


def test_punched_holes_remove_only_valid_pixels_and_label_them():
    d = wedding_cake()
    p = punch_holes(d, seed=4, focal_px=100.0, baseline_mm=75.0, speckle_fraction=0.02, blob_fraction=0.03)
    np.testing.assert_array_equal(d, wedding_cake())        # input untouched
    np.testing.assert_array_equal(p.truth, d)
    punched = p.hole_type != 0
    assert not np.any(punched & (d == 0))                   # the real hole is not relabelled
    np.testing.assert_array_equal(p.observed[punched], 0)
    np.testing.assert_array_equal(p.observed[~punched], d[~punched])
    assert set(np.unique(p.hole_type)) <= {0, SHADOW, SPECKLE, EDGE, BLOB}


def test_shadow_band_width_is_the_parallax():
    d = wedding_cake()
    p = punch_holes(d, seed=0, focal_px=100.0, baseline_mm=75.0, speckle_fraction=0, blob_fraction=0, edge_p=0)
    # 100 px * 75 mm * (1/1000 - 1/2000) mm^-1 = 3.75 -> 4 px left of the box's left edge.
    shadow = p.hole_type == SHADOW
    for r in range(5, 25):
        np.testing.assert_array_equal(np.flatnonzero(shadow[r]), [16, 17, 18, 19])
    assert not shadow[:5].any() and not shadow[25:].any()
    right = punch_holes(d, seed=0, focal_px=100.0, baseline_mm=75.0, speckle_fraction=0, blob_fraction=0,
                        edge_p=0, shadow_side="right").hole_type == SHADOW
    np.testing.assert_array_equal(np.flatnonzero(right[10]), [40, 41, 42, 43])


def test_punching_is_seeded():
    d = wedding_cake()
    a, b, c = (punch_holes(d, seed=s).hole_type for s in (1, 1, 2))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_nearest_valid_anchor_and_silhouette_interior():
    from limbtrack.evaluation.depth_protocol import nearest_fill, silhouette_interior

    d = np.array([[0, 5, 0, 0, 9]], np.uint16)
    np.testing.assert_array_equal(nearest_fill(d), [[5, 5, 5, 9, 9]])  # distances 1|0|1 vs 2|1|0
    ring = np.zeros((11, 11), np.uint16)
    ring[2:9, 2:9] = 2000
    ring[5, 5] = 0  # a hole inside the silhouette
    inside = silhouette_interior(ring)
    assert inside[5, 5] and inside[2, 2] and not inside[0, 0]
