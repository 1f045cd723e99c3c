"""``limbtrack fuse`` / ``calibrate`` on the shipped formats (``--format broad|skip|utd-mhad``), in
subprocesses, against each recording's own truth; and the messages when a stream is missing.

- BROAD holds an IMU and optical truth but no Kinect: the joints come from a CSV. Here the CSV is
  the optical position sampled at 30 Hz with 5 mm of seeded noise per axis (a Kinect-like stream in
  the optical frame), and the fused track is checked against the optical truth at 285.7 Hz.
- The skip session's phone sits on the trunk; its fusable joint is SpineBase, the only truth is
  the session's own Kinect.
"""

from __future__ import annotations


import numpy as np
import pandas as pd
import pytest
from scipy.io import loadmat, savemat

from limbtrack.evaluation.commands.fuse import DISAGREEMENT_FACTOR, kinect_disagreement
from limbtrack.sensors import Trajectory, broad_trial_path, dataset_path, read_csv
from limbtrack.sensors.loaders import BROAD_VARIABLES, load_broad_trial, load_skip_session
from limbtrack.sensors.loaders.utd_mhad import utd_mhad_paths

from cli_subprocess import one_error_line, run

SKIP_IMU = dataset_path("kinect-imu-skip", "data", "accgyro_skip.mat")
KINECT_NOISE = 0.005
"""m per axis, the noise added to the optical positions to make the BROAD joint CSV (about a Kinect
v2's at 2-3 m)."""
BROAD_WINDOW = (20.0, 80.0)
"""s of BROAD trial 21 cut into the test's trial file: 16 s of its first rest, then 44 s of its
fast combined motion (a whole trial runs about 30 s through the live pipeline)."""


@pytest.fixture(scope="module")
def broad_files(tmp_path_factory):
    """(trial .mat cut to ``BROAD_WINDOW``, its joint CSV, the optical truth of the cut)."""
    d = tmp_path_factory.mktemp("broad")
    source = broad_trial_path(21)
    contents = loadmat(source, squeeze_me=True)
    fs = float(contents["sampling_rate"])
    keep = slice(int(BROAD_WINDOW[0] * fs), int(BROAD_WINDOW[1] * fs))
    cut = {v: (contents[v] if v == "sampling_rate" else contents[v][keep]) for v in BROAD_VARIABLES}
    mat = d / "21_cut.mat"
    savemat(mat, cut)
    trial = load_broad_trial(mat)
    truth = trial.truth  # t = index / fs from the cut's first sample, gaps left out
    rng = np.random.default_rng(21)
    t = np.arange(truth.t[0], truth.t[-1], 1 / 30)
    pos = np.stack([np.interp(t, truth.t, truth.pos[:, a]) for a in range(3)], axis=1)
    pos = pos + rng.normal(0.0, KINECT_NOISE, pos.shape)
    joints = d / "joints.csv"
    pd.DataFrame({"t": t, "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2]}).to_csv(joints, index=False)
    return mat, joints, truth


def error_against(track: Trajectory, truth: Trajectory) -> np.ndarray:
    """(K,) m, the distance of ``track`` (interpolated) from each truth sample inside its span."""
    inside = (truth.t >= track.t[0]) & (truth.t <= track.t[-1])
    at = np.stack([np.interp(truth.t[inside], track.t, track.pos[:, a]) for a in range(3)], axis=1)
    return np.linalg.norm(at - truth.pos[inside], axis=1)


def test_broad_imu_fused_with_joints_from_a_csv_follows_the_optical_truth(broad_files, tmp_path):
    mat, joints, truth = broad_files
    out = tmp_path / "fused.csv"
    result = run("fuse", "--format", "broad", "--imu", str(mat), "--kinect", str(joints), "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "warning" not in result.stderr
    # both streams are on the trial's clock: the calibration's offset is a few IMU samples at most
    offset_ms = float(result.stdout.split("calibration offset ")[1].split(" ms")[0])
    assert abs(offset_ms) < 20.0, result.stdout  # 20 ms: below the 33 ms of one joint frame
    err = error_against(read_csv(out), truth)
    assert err.size > 0.9 * truth.t.size
    # a fusion of 5 mm-per-axis fixes (8.7 mm in 3-D) with the IMU sits closer to the truth than one
    # fix: its median error below the fixes' 3-D noise
    assert np.median(err) < np.sqrt(3) * KINECT_NOISE, np.median(err)
    print(f"BROAD 21 cut, fuse --format broad: offset {offset_ms:+.1f} ms, 3-D error against the optical truth "
          f"median {1e3 * np.median(err):.1f} mm, RMS {1e3 * np.sqrt(np.mean(err ** 2)):.1f} mm")


def test_broad_without_a_joint_csv_says_what_is_missing(broad_files, tmp_path):
    mat, _, _ = broad_files
    line = one_error_line(run("fuse", "--format", "broad", "--imu", str(mat), "--out", str(tmp_path / "x.csv")), "fuse")
    assert "--kinect" in line and "BROAD holds no Kinect" in line


def test_broad_with_a_mat_file_as_joints_is_refused(broad_files, tmp_path):
    mat, _, _ = broad_files
    skeleton = utd_mhad_paths("a9_s1_t1").skeleton
    line = one_error_line(run("calibrate", "--format", "broad", "--imu", str(mat), "--kinect", str(skeleton),
                              "--out", str(tmp_path / "c.json")), "calibrate")
    assert str(skeleton) in line and "MATLAB" in line and "CSV" in line
    assert not (tmp_path / "c.json").exists()


@pytest.fixture(scope="module")
def skip_fused(tmp_path_factory):
    out = tmp_path_factory.mktemp("skip") / "fused.csv"
    result = run("fuse", "--format", "skip", "--imu", str(SKIP_IMU), "--calibrate", "none",
                 "--rotation", "kinect-default", "--imu-rate-only", "--out", str(out))
    return result, out


def test_skip_session_fuses_the_trunk_imu_with_spine_base(skip_fused):
    result, out = skip_fused
    assert result.returncode == 0, result.stderr
    session = load_skip_session()
    fused = read_csv(out)
    # the clock: every output (--imu-rate-only: no rows at the Kinect frames' arrival) is at an IMU
    # time moved onto the Kinect's time base by the wall-clock offset (tolerance: the CSV's 9
    # significant digits)
    phone = session.imu_with_gyro_interpolated_onto_acc_times().t - session.wall_clock_offset
    nearest = np.min(np.abs(fused.t[:, None] - phone[None, :]), axis=1)
    assert np.max(nearest) < 1e-6
    assert fused.t[0] < 1.0 and fused.t[-1] > session.joints.t[-1]  # from the first fixes to the IMU's end
    # the joint: SpineBase by default; the IMU-rate track stays with it: median distance within
    # fuse's own disagreement bound (DISAGREEMENT_FACTOR x the Kinect's 3-D noise), so no warning
    # (a rotation guessed, not calibrated: the session cannot determine one, see the next test)
    distance, noise = kinect_disagreement(fused, session.joints, "SpineBase")
    assert distance < DISAGREEMENT_FACTOR * noise, (distance, noise)
    print(f"skip session, fuse --format skip: median distance from SpineBase {1e3 * distance:.1f} mm, bound "
          f"{DISAGREEMENT_FACTOR:g} x {1e3 * noise:.1f} mm")
    assert "warning" not in result.stderr


def test_skip_session_auto_calibration_is_refused_with_the_reasons(tmp_path):
    line = one_error_line(run("fuse", "--format", "skip", "--imu", str(SKIP_IMU), "--out", str(tmp_path / "x.csv")), "fuse")
    assert "calibration is unreliable: " in line and "--calibrate none --rotation" in line
    assert not (tmp_path / "x.csv").exists()


def test_utd_mhad_finds_its_skeleton_and_csv_needs_both(tmp_path):
    paths = utd_mhad_paths("a9_s1_t1")
    out = tmp_path / "utd.csv"
    result = run("fuse", "--format", "utd-mhad", "--imu", str(paths.inertial), "--calibrate", "none",
                 "--rotation", "kinect-default", "--out", str(out))
    assert result.returncode == 0, result.stderr
    # the skeleton found beside the inertial file (in ../Skeleton) is the one given explicitly
    given = tmp_path / "given.csv"
    result = run("fuse", "--format", "utd-mhad", "--imu", str(paths.inertial), "--kinect", str(paths.skeleton),
                 "--calibrate", "none", "--rotation", "kinect-default", "--out", str(given))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes() == given.read_bytes()
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors import simulate_imu, write_csv

    write_csv(simulate_imu(make_scenario("x-move").motion, seed=0)[0], tmp_path / "imu.csv")
    line = one_error_line(run("fuse", "--imu", str(tmp_path / "imu.csv"), "--out", str(tmp_path / "y.csv")), "fuse")
    assert "--kinect: missing" in line and "joint CSV" in line


def test_imu_track_reads_the_skip_session_on_a_uniform_grid(tmp_path):
    # the phone delivers stretches at 50 Hz and at 12.6 Hz; imu-track integrates it on a 50 Hz grid
    # over the gyro's span (naive: the phone on a skipping trunk has no still moment for zupt)
    out = tmp_path / "skip.csv"
    result = run("imu-track", str(SKIP_IMU), "--method", "naive", "--max-reach", "1e6", "--out", str(out))
    assert result.returncode == 0, result.stderr
    track = read_csv(out)
    phone = load_skip_session().imu_with_gyro_interpolated_onto_acc_times().t  # acc times inside the gyro's span
    assert np.allclose(np.diff(track.t), 0.02, atol=1e-6)  # 1e-6: the CSV's 9 significant digits
    # the grid covers the phone's span: its first and last points within one grid step of its ends
    assert 0 <= track.t[0] - phone[0] < 0.02 and 0 <= phone[-1] - track.t[-1] < 0.02
    line = one_error_line(run("imu-track", str(SKIP_IMU), "--out", str(tmp_path / "z.csv")), "imu-track")
    assert "--method zupt needs a rest" in line and "limbtrack fuse" in line



def test_an_imu_file_that_contradicts_the_format_is_named(tmp_path, capsys):
    from limbtrack.evaluation.cli import main
    from limbtrack.sensors import simulate_imu, write_csv
    from limbtrack.evaluation.scenarios import make_scenario

    csv = tmp_path / "imu.csv"
    write_csv(simulate_imu(make_scenario("x-move").motion, seed=0)[0], csv)
    trial = utd_mhad_paths("a9_s1_t1")
    metadata = dataset_path("kinect-imu-skip", "data", "metadata_skip.mat")
    for args, said in (
        (["--format", "skip", "--imu", str(csv)], "is a text table (CSV), not the skip session's accgyro_*.mat; use --format csv"),
        (["--format", "csv", "--imu", str(trial.inertial), "--kinect", str(csv)], "is a MATLAB .mat file, not an IMU CSV"),
        (["--format", "utd-mhad", "--imu", str(trial.skeleton)], "is a UTD-MHAD skeleton (Kinect joints), not an IMU recording"),
        (["--format", "skip", "--imu", str(metadata)], "is the skip session's Kinect metadata, not an IMU recording"),
    ):
        assert main(["fuse", *args, "--out", str(tmp_path / "x.csv")]) == 2
        err = capsys.readouterr().err
        assert said in err and err.count("\n") == 1, err
    assert not (tmp_path / "x.csv").exists()


def test_a_thigh_worn_utd_mhad_trial_is_not_fused_with_the_wrist(tmp_path):
    # actions 22-27 wore the IMU on the right thigh: the file name tells it (here a wrist trial's
    # files renamed as action 22, so the check, not the data, decides)
    import shutil

    from limbtrack.evaluation.commands.recordings import check_utd_mhad_joint

    paths = utd_mhad_paths("a9_s1_t1")
    (tmp_path / "Inertial").mkdir()
    (tmp_path / "Skeleton").mkdir()
    imu = tmp_path / "Inertial" / "a22_s1_t1_inertial.mat"
    shutil.copy(paths.inertial, imu)
    shutil.copy(paths.skeleton, tmp_path / "Skeleton" / "a22_s1_t1_skeleton.mat")
    out = tmp_path / "x.csv"
    line = one_error_line(run("fuse", "--format", "utd-mhad", "--imu", str(imu), "--out", str(out)), "fuse")
    assert "right thigh" in line and "--joint KneeRight" in line and not out.exists()
    check_utd_mhad_joint(imu, "KneeRight")  # a thigh joint passes
    check_utd_mhad_joint(paths.inertial, "WristRight")  # a wrist action with the wrist passes
    check_utd_mhad_joint(tmp_path / "renamed.mat", "WristRight")  # no UTD-MHAD name: not checked
