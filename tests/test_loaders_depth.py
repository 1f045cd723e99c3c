"""Depth-frame readers on the shipped RGB-D frames; raw pixel values were read by hand with
cv2.imread(path, cv2.IMREAD_UNCHANGED) (PNG) and with numpy '<u2' after the 17-byte header (NYU)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from limbtrack import sensors
from limbtrack.sensors.loaders import depth_frames


def frame(*parts: str):
    return sensors.dataset_path("rgbd-frames", "TestData", "RGBD", *parts)


def test_tum_counts_to_mm():
    depth = sensors.read_tum_depth(frame("other_formats", "TUM_depth.png"))
    assert depth.shape == (480, 640) and depth.dtype == np.uint16
    assert depth[240, 320] == 2184  # raw 10920 = 2.184 m at 1/5000 m
    assert depth[100, 100] == 2241  # raw 11205
    assert depth[10, 14] == 8849  # raw 44244 = 8848.8 mm, rounded to the nearest mm
    assert depth[0, 0] == 0  # a hole stays 0
    valid = depth[depth > 0]
    assert (valid.min(), valid.max()) == (1464, 9331)  # SOURCE.md: 1.46-9.33 m
    assert round(float(np.mean(depth == 0)), 3) == 0.192  # SOURCE.md: 19.2% zeros


def test_sun_bit_rotation():
    depth = sensors.read_sun_depth(frame("other_formats", "SUN_depth.png"))
    assert depth.dtype == np.uint16
    assert depth[100, 100] == 2286  # raw 18288 = 0b0100011101110000 -> >> 3 = 2286
    assert depth[82, 309] == 8212  # raw 161 = 0b10100001: 161 >> 3 = 20, low bit 1 -> + 2**13
    valid = depth[depth > 0]
    assert (valid.min(), valid.max()) == (1057, 9870)  # SOURCE.md range
    assert round(float(np.mean(depth == 0)), 3) == 0.182


def test_sun_rotation_is_a_pure_function():
    raw = np.array([161, 18288, 0, 0xFFFF], dtype=np.uint16)
    before = raw.copy()
    assert depth_frames.sun_to_mm(raw).tolist() == [8212, 2286, 0, 0xFFFF]
    np.testing.assert_array_equal(raw, before)


def test_plain_mm_frames():
    depth = sensors.read_depth_png(frame("depth", "00000.png"))
    assert depth[240, 320] == 2195
    valid = depth[depth > 0]
    assert (valid.min(), valid.max()) == (955, 2702)  # SOURCE.md: 955-2702 mm


def test_nyu_little_endian_disparity():
    raw = depth_frames.read_nyu_disparity(frame("other_formats", "NYU_depth.pgm"))
    assert raw.shape == (480, 640)
    assert raw[240, 320] == 977  # bytes 209, 3 little-endian (big-endian would read 53507)
    assert (raw.min(), raw.max()) == (839, 2047)  # SOURCE.md: range 839-2047, 2047 invalid
    depth = sensors.read_nyu_depth(frame("other_formats", "NYU_depth.pgm"))
    assert depth[240, 320] == round(1000 * 351.3 / (1092.5 - 977))  # 3041.6 mm -> 3042
    assert round(float(np.mean(depth == 0)), 3) == 0.072  # SOURCE.md: 7.2% invalid
    p1, p99 = np.percentile(depth[depth > 0], [1, 99])
    assert p1 == pytest.approx(1470, abs=10) and p99 == pytest.approx(6330, abs=10)  # SOURCE.md: 1.47-6.33 m, 2 decimals


def test_colour_image_rejected():
    with pytest.raises(ValueError, match="uint8 image with 3 channel.*expected a 16-bit single-channel"):
        sensors.read_depth_png(frame("other_formats", "TUM_color.png"))


def test_8bit_png_rejected(tmp_path):
    path = tmp_path / "gray8.png"
    cv2.imwrite(str(path), np.zeros((4, 4), np.uint8))
    with pytest.raises(ValueError, match="uint8 image with 1 channel"):
        sensors.read_tum_depth(path)


def test_missing_empty_and_truncated(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        sensors.read_depth_png(tmp_path / "none.png")
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="the file is empty"):
        sensors.read_depth_png(empty)
    cut = tmp_path / "cut.png"
    cut.write_bytes(frame("other_formats", "TUM_depth.png").read_bytes()[:200])
    with pytest.raises(ValueError, match="cannot be decoded"):
        sensors.read_depth_png(cut)
    cut_pgm = tmp_path / "cut.pgm"
    cut_pgm.write_bytes(frame("other_formats", "NYU_depth.pgm").read_bytes()[:1000])
    with pytest.raises(ValueError, match="may be truncated"):
        sensors.read_nyu_depth(cut_pgm)


def test_unknown_encoding():
    with pytest.raises(ValueError, match="encoding: 'kinect' is not one of"):
        sensors.read_depth_png(frame("depth", "00000.png"), "kinect")


def test_round_trip_through_a_written_png(tmp_path):
    # a mm image written by OpenCV reads back unchanged
    data = np.array([[0, 1, 65535], [1234, 4500, 800]], dtype=np.uint16)
    path = tmp_path / "mm.png"
    cv2.imwrite(str(path), data)
    np.testing.assert_array_equal(sensors.read_depth_png(path, "mm"), data)
