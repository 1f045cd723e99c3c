"""Plausibility checks on every input path, each refusal naming the problem and its fix.

Units (time in ms or µs, gyro in deg/s at any speed), displacements beyond an arm's reach,
masked-background depth frames, an IMU without rests, and files told by their content.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.preprocessing.depth_checks import removed_background
from limbtrack.sensors import (
    ImuRecording,
    JointStream,
    broad_trial_path,
    dataset_path,
    load_broad,
    load_utd_mhad_depth,
    load_utd_mhad_trial,
    read_csv,
    shipped_utd_mhad_trials,
    simulate_imu,
    write_csv,
)
from limbtrack.sensors.model import Motion
from limbtrack.sensors.validation import DEG_PER_S_SCALE_LIMIT, MAX_PLAUSIBLE_RATE, tilt_rate_scale

from cli_subprocess import one_error_line, run



@pytest.fixture(scope="module")
def wrist_raise() -> ImuRecording:
    return simulate_imu(make_scenario("wrist-raise").motion, "bmi160", seed=0)[0]


def slowed(motion: Motion, factor: float) -> Motion:
    """The same path ``factor`` times slower: t·k, v/k, a/k², ω/k (a physically consistent motion)."""
    return Motion(t=motion.t * factor, pos=motion.pos, vel=motion.vel / factor, acc=motion.acc / factor**2,
                  quat=motion.quat, gyr=motion.gyr / factor, joints=motion.joints, name=f"{motion.name} slow")


# --- time in milliseconds or microseconds --------------------------------------------------------

@pytest.mark.parametrize("scale, unit", [(1e3, "milliseconds"), (1e6, "microseconds")])
def test_times_in_ms_or_us_are_refused_naming_both_readings(wrist_raise, scale, unit):
    with pytest.raises(ValueError, match=r"t: the median sample interval is .*(divide by 1000 for ms, by 1e6 for µs)"):
        ImuRecording(t=wrist_raise.t * scale, acc=wrist_raise.acc, gyr=wrist_raise.gyr)
    # the message gives the true 100 Hz under the right reading: 100 Hz as ms, or as µs
    try:
        ImuRecording(t=wrist_raise.t * scale, acc=wrist_raise.acc, gyr=wrist_raise.gyr)
    except ValueError as err:
        reading = "as milliseconds it is 100 Hz" if unit == "milliseconds" else "as microseconds 100 Hz"
        assert reading in str(err)
    with pytest.raises(ValueError, match="Convert the times to seconds"):
        JointStream(t=np.arange(10) * 33.3, positions=np.full((10, 1, 3), 2.0), joints=["WristRight"])


def test_imu_track_refuses_a_csv_in_milliseconds(wrist_raise, tmp_path):
    src = tmp_path / "imu_ms.csv"
    frame = wrist_raise.to_frame()
    frame["t"] *= 1000.0
    frame.to_csv(src, index=False)
    line = one_error_line(run("imu-track", str(src), "--out", str(tmp_path / "o.csv")), "imu-track")
    assert "imu_ms.csv: t: " in line and "milliseconds" in line and not (tmp_path / "o.csv").exists()


# --- gyro in deg/s at any speed --------------------------------------------------------------------

def test_gyro_in_deg_per_s_is_caught_on_a_slow_motion_the_peak_test_misses():
    motion = slowed(make_scenario("wrist-raise").motion, 3.0)
    imu = simulate_imu(motion, "bmi160", seed=1)[0]  # rad/s: accepted
    deg = np.rad2deg(imu.gyr)
    assert np.abs(deg).max() < MAX_PLAUSIBLE_RATE  # 22 deg/s at the peak: the old peak test would pass it
    k, r, _ = tilt_rate_scale(imu.acc, imu.gyr, imu.t)
    # the simulated rad/s rate explains the tilt change of the gravity direction: k near 1, within 15 %
    # (the unslowed wrist-raise gives 0.93: the 0.1 s averaging and the linear acceleration bias k low)
    assert abs(k - 1.0) < 0.15 and r > 0.9
    with pytest.raises(ValueError, match=r"gyr: the rates are 5\d times the turn of gravity.*deg/s.*deg2rad"):
        ImuRecording(t=imu.t, acc=imu.acc, gyr=deg)


def test_every_shipped_recording_in_rad_per_s_passes_and_determined_fits_read_rad(wrist_raise):
    recordings = [load_broad(broad_trial_path(n))[0] for n in (14, 16, 21, 24, 27)]
    recordings += [load_utd_mhad_trial(stem)[0] for stem in shipped_utd_mhad_trials()]
    recordings.append(wrist_raise)
    determined = 0
    for rec in recordings:  # built without error (the check ran in the constructor); re-fit to see the margins
        k, r, _ = tilt_rate_scale(rec.acc, rec.gyr, rec.t)
        if abs(r) >= 0.4:
            determined += 1
            assert abs(k) > 3 * DEG_PER_S_SCALE_LIMIT, (rec.name, k, r)  # rad/s sits well above the limit
    assert determined >= 10  # informative on a good share of them (14 of 37 when written)


# --- beyond an arm's reach -------------------------------------------------------------------------

def test_paper_method_on_a_broad_trial_is_refused_with_the_reason(tmp_path):
    out = tmp_path / "b.csv"
    line = one_error_line(run("imu-track", str(broad_trial_path(14)), "--method", "paper", "--out", str(out)),
                          "imu-track")
    # the optical truth of trial 14 stays within 0.87 m of its start; the paper track runs off by tens of metres
    assert "beyond an arm's reach (--max-reach 2 m)" in line and "anchors the velocity only at" in line
    assert "--method zupt uses" in line and not out.exists()


# --- masked-background depth frames and UTD depth clips --------------------------------------------

@pytest.fixture(scope="module")
def utd_frame(tmp_path_factory) -> Path:
    clip = load_utd_mhad_depth(dataset_path("utd-mhad", "Depth", "a9_s1_t1_depth.mat"))
    path = tmp_path_factory.mktemp("depth") / "utd_frame.png"
    assert cv2.imwrite(str(path), clip[30])
    return path


def test_repair_depth_keeps_a_removed_background(utd_frame, tmp_path):
    depth = cv2.imread(str(utd_frame), cv2.IMREAD_UNCHANGED)
    background = removed_background(depth)
    assert background is not None and background.mean() > 0.85  # UTD-MHAD keeps only the person
    out = tmp_path / "kept.png"
    result = run("repair-depth", str(utd_frame), "--method", "improved", "--out", str(out))
    assert result.returncode == 0 and "removed background" in result.stdout and "--fill-background" in result.stdout
    repaired = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert (repaired[background] == 0).all()  # no streak painted into the cut-out background
    valid = depth > 0
    np.testing.assert_array_equal(repaired[valid], depth[valid])  # valid pixels untouched
    assert ((repaired > 0) & ~valid).sum() > 0  # holes inside the person are still repaired
    filled = tmp_path / "filled.png"
    assert run("repair-depth", str(utd_frame), "--method", "improved", "--fill-background",
               "--out", str(filled)).returncode == 0
    assert (cv2.imread(str(filled), cv2.IMREAD_UNCHANGED)[background] > 0).all()  # what the mask protects from


def test_a_raw_kinect_frame_has_no_removed_background():
    raw = cv2.imread(str(dataset_path("rgbd-frames", "TestData", "RGBD", "depth", "00000.png")), cv2.IMREAD_UNCHANGED)
    assert 0.1 < (raw == 0).mean() < 0.2 and removed_background(raw) is None


def test_a_utd_depth_clip_is_named_with_the_fix(tmp_path):
    clip = dataset_path("utd-mhad", "Depth", "a9_s1_t1_depth.mat")
    line = one_error_line(run("repair-depth", str(clip), "--out", str(tmp_path / "o.png")), "repair-depth")
    assert "is a MATLAB .mat file" in line and "UTD-MHAD depth clip" in line and "load_utd_mhad_depth" in line


# --- files told by their content --------------------------------------------------------------------

def test_imu_track_tells_mat_image_and_csv_apart(tmp_path, capsys, wrist_raise):
    inertial = dataset_path("utd-mhad", "Inertial", f"{shipped_utd_mhad_trials()[0]}_inertial.mat")
    out = str(tmp_path / "o.csv")
    assert main(["imu-track", str(inertial), "--format", "csv", "--out", out]) == 2
    assert "is a MATLAB .mat file, not csv data; use --format utd-mhad" in capsys.readouterr().err
    csv = write_csv(wrist_raise, tmp_path / "imu.csv")
    assert main(["imu-track", str(csv), "--format", "broad", "--out", out]) == 2
    assert "is a text table (CSV), not broad data; use --format csv" in capsys.readouterr().err
    png = tmp_path / "image.png"
    cv2.imwrite(str(png), np.zeros((4, 4), np.uint16))
    assert main(["imu-track", str(png), "--out", out]) == 2
    assert "is a PNG image, not an IMU recording" in capsys.readouterr().err


def test_read_csv_names_a_mat_file_a_semicolon_table_and_truncation(tmp_path, wrist_raise):
    inertial = dataset_path("utd-mhad", "Inertial", f"{shipped_utd_mhad_trials()[0]}_inertial.mat")
    with pytest.raises(ValueError, match=r"is a MATLAB \.mat file \(v5\), not a CSV table.*--format utd-mhad"):
        read_csv(inertial)
    semi = tmp_path / "semi.csv"
    wrist_raise.to_frame().to_csv(semi, sep=";", index=False)
    with pytest.raises(ValueError, match="is semicolon-separated.*sep=';'"):
        read_csv(semi)
    kinect = tmp_path / "kinect.csv"
    lines = ["t,joint,x,y,z,state"] + [f"{i / 30:.4f},{j},0.1,0.2,2.0,2" for i in range(4) for j in ("A", "B", "C")]
    kinect.write_text("\n".join(lines[:-1]) + "\n")  # the last frame lost its last joint row
    with pytest.raises(ValueError, match=r"the last frame \(t = 0.1 s, ending at line 12\) lacks the rows of C: "
                                         r"the file looks truncated"):
        read_csv(kinect)
    gap = tmp_path / "gap.csv"
    gap.write_text("\n".join(lines[:5] + lines[6:]) + "\n")  # frame 1 (lines 5-7) without joint B
    with pytest.raises(ValueError, match=r"gap.csv: the frame at t = 0.0333 s \(line 6\) has no row for B; every"):
        read_csv(gap)
    cut = tmp_path / "cut.csv"
    cut.write_text("t,ax,ay,az,gx,gy,gz\n0,0,0,9.8,0,0,0\n0.01,0,0,9.8,0,0,0\n0.02,0,0,9.8,0")
    with pytest.raises(ValueError, match=r"the last line \(4\) is cut short: the file looks truncated"):
        read_csv(cut)
    hole = tmp_path / "hole.csv"
    hole.write_text("t,ax,ay,az,gx,gy,gz\n0,0,0,9.8,0,0,0\n0.01,0,,9.8,0,0,0\n0.02,0,0,9.8,0,0,0\n")
    with pytest.raises(ValueError, match=r"line 3 has no value for ay"):
        read_csv(hole)


def test_imu_track_names_the_shipped_files_that_hold_no_imu(tmp_path, capsys):
    out = str(tmp_path / "o.csv")
    cases = {
        dataset_path("kinect-imu-skip", "data", "metadata_skip.mat"): "the skip session's Kinect metadata",
        dataset_path("utd-mhad", "Skeleton", f"{shipped_utd_mhad_trials()[0]}_skeleton.mat"): "a UTD-MHAD skeleton",
        dataset_path("utd-mhad", "Depth", "a9_s1_t1_depth.mat"): "a UTD-MHAD depth clip",
    }
    for path, what in cases.items():
        assert main(["imu-track", str(path), "--out", out]) == 2
        assert f"is {what}" in capsys.readouterr().err


def test_a_track_file_in_milliseconds_is_refused(tmp_path):
    track = tmp_path / "track.csv"
    t = np.arange(50) * 10.0  # 100 Hz in ms
    track.write_text("t,x,y,z\n" + "".join(f"{v:g},0.1,0.2,0.3\n" for v in t))
    with pytest.raises(ValueError, match=r"track.csv: t: the median sample interval is 10.*recorded track.*"
                                         r"as milliseconds it is 100 Hz"):
        read_csv(track)
    sparse = tmp_path / "sparse.csv"  # a 1 Hz reference track in seconds is fine
    sparse.write_text("t,x,y,z\n0,0,0,0\n1,0,0,0\n2,0,0,0\n")
    assert len(read_csv(sparse)) == 3


def test_zupt_drift_on_broad_14_is_blamed_on_its_longest_motion(tmp_path):
    """SOURCE.md: trial 14 rests at 0-42.1, 72.6-81.6, 103.4-113.6, 133.5-144.3 and 165.3-193.9 s, so its
    longest motion is 42.1-72.6 s = 30.5 s; the detector trims its margins (0.05 s) off each rest."""
    line = one_error_line(run("imu-track", str(broad_trial_path(14)), "--out", str(tmp_path / "z.csv")), "imu-track")
    assert "beyond an arm's reach" in line and "the longest motion between them lasts 31 s" in line


def test_rest_runs_counts_rests_and_the_longest_motion():
    from limbtrack.evaluation.commands.imu_track import rest_runs

    t = np.arange(10) * 0.5
    rest = np.array([1, 1, 0, 0, 0, 1, 0, 1, 1, 0], dtype=bool)  # motions 1.0-2.0 s (3 samples), 3.0, 4.5 s
    assert rest_runs(rest, t) == (3, 1.0)
    assert rest_runs(np.zeros(4, dtype=bool), t[:4]) == (0, 1.5)
