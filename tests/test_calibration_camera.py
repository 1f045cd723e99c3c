"""Pinhole fit from point-pixel pairs (sensors.camera_fit), on synthetic pairs and on the Kinect v2
SDK's own depth-joint indices of the skip session."""

import numpy as np
import pytest

from limbtrack.sensors import KINECT_V2_DEPTH, CameraIntrinsics, project
from limbtrack.sensors.camera_fit import fit_pinhole
from limbtrack.sensors.datasets import dataset_path
from limbtrack.sensors.loaders._files import read_mat


def test_exact_pairs_give_the_intrinsics_back():
    truth = CameraIntrinsics(width=512, height=424, fx=370.0, fy=368.0, cx=250.0, cy=210.0)
    pts = np.random.default_rng(0).uniform([-1, -1, 1.5], [1, 1, 4], (50, 3))
    intr, rms = fit_pinhole(pts, project(pts, truth), 512, 424)
    for f in ("fx", "fy", "cx", "cy"):
        assert getattr(intr, f) == pytest.approx(getattr(truth, f), abs=1e-9)  # linear LSQ, exact data
    assert rms < 1e-9


def test_bad_pairs_raise():
    with pytest.raises(ValueError, match="at least 3"):
        fit_pinhole(np.full((5, 3), np.nan), np.zeros((5, 2)), 512, 424)
    with pytest.raises(ValueError, match="spread"):
        fit_pinhole(np.tile([0.1, 0.2, 2.0], (5, 1)), np.zeros((5, 2)), 512, 424)


def test_skip_session_sdk_mapping_is_a_pinhole_near_the_v2_preset():
    frames = read_mat(dataset_path("kinect-imu-skip", "data", "metadata_skip.mat"), "skip metadata",
                      squeeze_me=True, struct_as_record=False)["metadata"]
    pts, pix = [], []
    for f in frames:
        if not np.atleast_1d(f.IsBodyTracked)[0]:
            continue
        state = np.asarray(f.JointTrackingState)[:, 0]
        pts.append(np.asarray(f.JointPositions, float)[state == 2, :, 0])
        pix.append(np.asarray(f.DepthJointIndices, float)[state == 2, :, 0])
    intr, rms = fit_pinhole(np.concatenate(pts), np.concatenate(pix), 512, 424)
    # the SDK maps skeleton to depth pixels with its factory intrinsics: a pinhole explains it to
    # a tenth of a pixel (measured 0.07 px over 8438 tracked joints), in the y-up / rows-down
    # convention of sensors.camera; a sign error would leave hundreds of pixels
    assert rms < 0.2
    # this device's focal length is within 1 % of the preset's (measured 366.9 / 367.7 px vs 365.5)
    assert intr.fx == pytest.approx(KINECT_V2_DEPTH.fx, rel=0.01)
    assert intr.fy == pytest.approx(KINECT_V2_DEPTH.fy, rel=0.01)
    # and its principal point a few pixels from the preset's (measured 3.2 and 3.7 px): devices differ
    assert abs(intr.cx - KINECT_V2_DEPTH.cx) < 6 and abs(intr.cy - KINECT_V2_DEPTH.cy) < 6
