"""UTD-MHAD loader on the shipped files; expected numbers were read by hand from the .mat files
with scipy.io.loadmat (d_iner, d_skel, d_depth) and from Skeleton_joint_order.txt."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import scipy.io

from limbtrack import sensors
from limbtrack.sensors.loaders import utd_mhad

G = 9.80665
# d_iner holds 6-decimal values; the loader multiplies them by exact constants, so float64
# round-off (~1e-15 relative) is the only difference: 1e-12 relative is ample and still exact.
EXACT = dict(rtol=1e-12, atol=0.0)


@pytest.fixture(scope="module")
def a9():
    return sensors.load_utd_mhad_trial("a9_s1_t1")


def test_first_sample_converted_to_si(a9):
    imu, _ = a9
    # a9_s1_t1_inertial.mat, d_iner[0] = [-0.945313, -0.368164, -0.078857 g, -19.29771, 1.648855, -8.061069 deg/s]
    np.testing.assert_allclose(imu.acc[0], np.array([-0.945313, -0.368164, -0.078857]) * G, **EXACT)
    np.testing.assert_allclose(imu.gyr[0], np.deg2rad([-19.29771, 1.648855, -8.061069]), **EXACT)


def test_imu_rate_and_duration(a9):
    imu, _ = a9
    assert len(imu) == 210  # d_iner is (210, 6)
    assert imu.fs == 50.0
    np.testing.assert_allclose(np.diff(imu.t), 0.02, rtol=1e-9)  # t = i / 50 exactly, up to float spacing
    assert imu.t[0] == 0.0 and imu.t[-1] == pytest.approx(209 / 50, abs=1e-12)
    assert not imu.saturated.any()  # peaks of this trial: 1.98 g and 612 deg/s, far from the clip


def test_skeleton_times_from_trial_duration_not_30hz(a9):
    imu, joints = a9
    assert joints.positions.shape == (81, 20, 3)  # d_skel is (20, 3, 81)
    # T = span of the IMU times = 209 / 50 = 4.18 s over 81 frames: t_k = k * 4.18 / 81
    assert imu.duration == pytest.approx(4.18, abs=1e-12)
    np.testing.assert_allclose(joints.t, np.arange(81) * 4.18 / 81, rtol=0, atol=1e-12)
    assert joints.fs == pytest.approx(81 / 4.18, rel=1e-9)  # 19.38 fps, not 30
    assert joints.t[-1] == pytest.approx(80 / 81 * imu.duration, abs=1e-12)


def test_joint_names_and_wrist_value(a9):
    _, joints = a9
    assert len(joints.joints) == 20
    assert joints.joints[:4] == ("Head", "ShoulderCenter", "Spine", "HipCenter")
    assert joints.index("WristRight") == 10  # 11. right_wrist in Skeleton_joint_order.txt
    assert joints.joints[-1] == "FootRight"
    # d_skel[10, :, 0] of a9_s1_t1_skeleton.mat
    np.testing.assert_allclose(
        joints.positions[0, 10], [0.1339530199766159, -0.3074241876602173, 2.874549627304077], rtol=0, atol=0
    )
    assert (joints.state == sensors.TRACKED).all()


def test_saturation_flags_on_clipping_trial():
    imu, _ = sensors.load_utd_mhad_trial("a15_s2_t1")
    # d_iner rows 66, 67, 68 of a15_s2_t1 read acc x = -8.0 g (count -32768); no gyro axis clips
    assert np.flatnonzero(imu.saturated).tolist() == [66, 67, 68]
    np.testing.assert_allclose(imu.acc[[66, 67, 68], 0], -8.0 * G, **EXACT)


def test_gyro_clip_flagged():
    imu, _ = sensors.load_utd_mhad_trial("a12_s2_t1")
    # row 79: gyro y = -1000.549618 deg/s (count -32768); acc peaks at 7.43 g, below the clip
    assert np.flatnonzero(imu.saturated).tolist() == [79]
    assert imu.gyr[79, 1] == pytest.approx(np.deg2rad(-1000.549618), rel=1e-12)


def test_saturation_mask_threshold_is_one_count_from_full_scale():
    acc = np.array([[7.9997, 0, 0], [7.9995, 0, 0], [0, 0, -8.0]])  # 32766.8, 32765.9, -32768 counts
    gyr = np.zeros((3, 3))
    assert utd_mhad.saturation_mask(acc, gyr).tolist() == [True, False, True]
    gyr2 = np.array([[1000.519, 0, 0], [999.9, 0, 0], [0, 0, 0]])  # 32767.0 and 32746.7 counts
    assert utd_mhad.saturation_mask(np.zeros((3, 3)), gyr2).tolist() == [True, False, False]


def test_every_shipped_trial_loads_with_consistent_streams():
    stems = sensors.shipped_utd_mhad_trials()
    assert len(stems) == 31 and "a9_s1_t1" in stems
    rates = []
    for stem in stems:
        imu, joints = sensors.load_utd_mhad_trial(stem)
        action, _, _ = utd_mhad.parse_stem(stem)
        assert utd_mhad.imu_placement(action) == "right wrist"
        assert joints.t[-1] < imu.t[-1]
        rates.append(joints.fs)
    # SOURCE.md: the effective skeleton rate over the dataset is 14.6-21.0 fps, taking T = N / 50;
    # with T = (N - 1) / 50 the rate is higher by a factor N / (N - 1) <= 1.01 (N >= 107)
    assert 14.6 <= min(rates) and max(rates) <= 21.0 * 1.01


def test_depth_clip_frame_first_in_mm():
    clip = sensors.load_utd_mhad_depth(utd_mhad.utd_mhad_paths("a9_s1_t1").depth)
    assert clip.shape == (81, 240, 320) and clip.dtype == np.uint16  # d_depth is (240, 320, 81)
    assert clip[40, 133, 160] == 2765 and clip[40, 120, 160] == 2810  # d_depth[133, 160, 40], [120, 160, 40]
    assert np.count_nonzero(clip[40]) == 6022
    valid = clip[clip > 0]
    assert 2274 <= valid.min() and valid.max() <= 3293  # SOURCE.md: 2274-3293 mm over the 4 clips
    assert 0.85 < np.mean(clip == 0) < 0.97  # background removed: about 92% zeros


def test_missing_file_names_the_available_trials(tmp_path):
    with pytest.raises(FileNotFoundError, match="trials available there: .*a9_s1_t1"):
        sensors.load_utd_mhad_trial("a9_s9_t9")
    with pytest.raises(FileNotFoundError, match="no such file"):
        sensors.load_utd_mhad(tmp_path / "x_inertial.mat", tmp_path / "x_skeleton.mat")


def test_mismatched_pair():
    a9, a3 = utd_mhad.utd_mhad_paths("a9_s1_t1"), utd_mhad.utd_mhad_paths("a3_s1_t1")
    with pytest.raises(ValueError, match=r"different trials \(a9_s1_t1 vs a3_s1_t1\)"):
        sensors.load_utd_mhad(a9.inertial, a3.skeleton)


def test_bad_stem():
    with pytest.raises(ValueError, match="expected a UTD-MHAD stem"):
        sensors.load_utd_mhad_trial("a9-s1-t1")


def test_wrong_variable(tmp_path):
    paths = utd_mhad.utd_mhad_paths("a9_s1_t1")
    wrong = tmp_path / "w_inertial.mat"
    scipy.io.savemat(wrong, {"acc": np.zeros((5, 6))})
    with pytest.raises(ValueError, match=r"no variable 'd_iner' \(found \['acc'\]\)"):
        sensors.load_utd_mhad(wrong, paths.skeleton)


def test_wrong_shape(tmp_path):
    paths = utd_mhad.utd_mhad_paths("a9_s1_t1")
    bad = tmp_path / "b_inertial.mat"
    scipy.io.savemat(bad, {"d_iner": np.zeros((5, 4))})
    with pytest.raises(ValueError, match=r"'d_iner' has shape \(5, 4\)"):
        sensors.load_utd_mhad(bad, paths.skeleton)


def test_truncated_and_empty_files(tmp_path):
    paths = utd_mhad.utd_mhad_paths("a9_s1_t1")
    data = paths.skeleton.read_bytes()
    cut = tmp_path / "cut_skeleton.mat"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="cannot be read as a MATLAB .mat file.*truncated"):
        sensors.load_utd_mhad(paths.inertial, cut)
    empty = tmp_path / "e_inertial.mat"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="the file is empty"):
        sensors.load_utd_mhad(empty, paths.skeleton)


def test_joint_order_file_beside_the_skeleton_is_used(tmp_path):
    paths = utd_mhad.utd_mhad_paths("a9_s1_t1")
    shutil.copy(paths.skeleton, tmp_path / paths.skeleton.name)
    (tmp_path / "Skeleton_joint_order.txt").write_text("1. head;\n2. neck;\n")
    with pytest.raises(ValueError, match="expected 20 numbered joints"):
        sensors.load_utd_mhad(paths.inertial, tmp_path / paths.skeleton.name)


def test_inputs_not_modified():
    paths = utd_mhad.utd_mhad_paths("a9_s1_t1")
    before = paths.inertial.read_bytes(), paths.skeleton.read_bytes()
    imu, _ = sensors.load_utd_mhad(paths.inertial, paths.skeleton)
    assert (paths.inertial.read_bytes(), paths.skeleton.read_bytes()) == before
    assert not imu.acc.flags.writeable


@pytest.mark.parametrize("stem", ["a1_s1_t1", "a3_s1_t1", "a9_s1_t1", "a16_s1_t1"])
def test_depth_clip_has_one_frame_per_skeleton_frame(stem):
    paths = utd_mhad.utd_mhad_paths(stem)
    clip = sensors.load_utd_mhad_depth(paths.depth)
    _, joints = sensors.load_utd_mhad(paths.inertial, paths.skeleton)
    assert clip.shape == (len(joints), 240, 320)  # SOURCE.md: F equals the skeleton frame count


def test_depth_clip_bad_inputs(tmp_path):
    wrong = tmp_path / "w_depth.mat"
    scipy.io.savemat(wrong, {"d_depth": np.zeros((240, 320, 2), dtype=np.float64)})
    with pytest.raises(ValueError, match="expected uint16 \\(240, 320, F\\) millimetres"):
        sensors.load_utd_mhad_depth(wrong)
    with pytest.raises(FileNotFoundError, match="no such file"):
        sensors.load_utd_mhad_depth(tmp_path / "none_depth.mat")
