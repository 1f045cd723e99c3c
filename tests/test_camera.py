"""Camera models: presets, projection sign convention, round trip, bad input."""

import numpy as np
import pytest

from limbtrack.sensors.camera import KINECT_V1_DEPTH, KINECT_V2_DEPTH, CameraIntrinsics, back_project, in_image, project


def test_hand_derived_pixel_v2():
    # A point 0.5 m right, 0.25 m up, 2 m ahead: u = 254.878 + 365.456*0.25 = 346.242,
    # v = 205.395 - 365.456*0.125 = 159.713 (up in space = smaller row index).
    uv = project(np.array([0.5, 0.25, 2.0]), KINECT_V2_DEPTH)
    np.testing.assert_allclose(uv, [346.242, 159.713], atol=1e-9)  # exact arithmetic, float rounding only


def test_sign_convention_rows_grow_downward():
    pts = np.array([[0.0, 0.3, 2.0], [0.0, -0.3, 2.0], [0.3, 0.0, 2.0], [-0.3, 0.0, 2.0]])
    uv = project(pts, KINECT_V2_DEPTH)
    assert uv[0, 1] < KINECT_V2_DEPTH.cy < uv[1, 1]  # above the axis -> upper rows
    assert uv[3, 0] < KINECT_V2_DEPTH.cx < uv[2, 0]  # camera +x -> larger column


def test_v1_matches_sdk_skeleton_to_depth_mapping():
    # SDK 1.8: x_px = x * 285.63 / z + 160, y_px = -y * 285.63 / z + 120 at 320x240.
    x, y, z = 0.4, -0.2, 2.5
    uv = project(np.array([[x, y, z]]), KINECT_V1_DEPTH)[0]
    np.testing.assert_allclose(uv, [x * 285.63 / z + 160, -y * 285.63 / z + 120], atol=1e-9)


def test_round_trip_both_presets():
    rng = np.random.default_rng(3)
    for intr in (KINECT_V1_DEPTH, KINECT_V2_DEPTH):
        pts = np.column_stack([rng.uniform(-1, 1, 200), rng.uniform(-1, 1, 200), rng.uniform(0.5, 4.5, 200)])
        uv = project(pts, intr)
        back = back_project(uv[:, 0], uv[:, 1], pts[:, 2], intr)
        np.testing.assert_allclose(back, pts, atol=1e-12)  # exact inverse up to float rounding
        uv2 = project(back, intr)
        np.testing.assert_allclose(uv2, uv, atol=1e-9)


def test_fields_of_view_match_specifications():
    h, v = KINECT_V2_DEPTH.fov_deg
    # Microsoft states 70.6 x 60 deg; the factory intrinsics give 70.0 x 60.2 (a device differs by ~1 deg).
    assert abs(h - 70.6) < 1.0 and abs(v - 60.0) < 1.0
    h1, v1 = KINECT_V1_DEPTH.fov_deg
    # SDK 1.8 states 58.5 x 45.6 deg for its nominal focal length (45.6 vs 45.7 from 240 rows: < 0.3 deg).
    assert abs(h1 - 58.5) < 0.3 and abs(v1 - 45.6) < 0.3


def test_scaled_halves_the_640_lens():
    full = CameraIntrinsics(640, 480, 571.26, 571.26, 319.5, 239.5)
    half = full.scaled(0.5)
    assert (half.width, half.height) == (320, 240)
    assert half.fx == pytest.approx(285.63) and half.cx == pytest.approx(159.5) and half.cy == pytest.approx(119.5)
    # the same 3-D point lands on the same place of the scene: (u + 0.5) halves
    p = np.array([0.3, 0.2, 2.0])
    np.testing.assert_allclose((project(p, full) + 0.5) * 0.5 - 0.5, project(p, half), atol=1e-9)


def test_pixel_rays_back_project_every_pixel():
    rays = KINECT_V2_DEPTH.pixel_rays()
    assert rays.shape == (424, 512, 3)
    v, u = 10, 500
    np.testing.assert_allclose(2.0 * rays[v, u], back_project(u, v, 2.0, KINECT_V2_DEPTH)[0], atol=1e-12)


def test_zero_depth_is_nan_not_the_origin():
    out = back_project([10, 20], [30, 40], [0.0, 1.5], KINECT_V2_DEPTH)
    assert np.all(np.isnan(out[0])) and np.all(np.isfinite(out[1]))


def test_in_image():
    uv = np.array([[0, 0], [511.4, 423.4], [511.6, 10], [-0.6, 5], [5, 424]])
    assert in_image(uv, KINECT_V2_DEPTH).tolist() == [True, True, False, False, False]


def test_caller_arrays_unchanged():
    pts = np.array([[0.1, 0.2, 2.0]])
    keep = pts.copy()
    project(pts)
    back_project(pts[:, 0], pts[:, 1], pts[:, 2])
    np.testing.assert_array_equal(pts, keep)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: project(np.array([[0.0, 0.0, -1.0]])), "behind the camera"),
        (lambda: project(np.zeros((4, 2))), "shape"),
        (lambda: project(np.array([[np.nan, 0, 1.0]])), "NaN"),
        (lambda: back_project([1.0], [1.0], [-2.0]), ">= 0"),
        (lambda: CameraIntrinsics(512, 424, -365.0, 365.0, 256, 212), "positive"),
        (lambda: CameraIntrinsics(512.5, 424, 365.0, 365.0, 256, 212), "whole number"),
        (lambda: CameraIntrinsics(512, 424, 365.0, 365.0, 256, 212, min_depth=5, max_depth=4), "min_depth"),
        (lambda: KINECT_V2_DEPTH.scaled(0.3), "whole image size"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_one_pixel_is_lifted_as_the_array_form_lifts_it():
    # the scalar path computes on Python floats: every value must be the array form's, bit for bit
    rng = np.random.default_rng(7)
    u, v = rng.uniform(0, 512, 200), rng.uniform(0, 424, 200)
    d = np.where(rng.random(200) < 0.2, 0.0, rng.uniform(0.5, 4.5, 200))  # some holes
    many = back_project(u, v, d, KINECT_V2_DEPTH)
    one = np.vstack([back_project(u[i], v[i], float(d[i]), KINECT_V2_DEPTH) for i in range(200)])
    assert one.shape == (200, 3)
    np.testing.assert_array_equal(one, many)  # NaN rows (holes) compare equal too
    for bad_u, bad_d, word in ((np.nan, 1.0, "finite"), (10.0, -1.0, ">= 0"), (10.0, np.nan, ">= 0")):
        with pytest.raises(ValueError, match=word):
            back_project(bad_u, 5.0, bad_d)
        with pytest.raises(ValueError, match=word):
            back_project(np.array([bad_u]), np.array([5.0]), np.array([bad_d]))
