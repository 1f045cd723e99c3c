"""``limbtrack fuse``: CSV in, fused t,x,y,z,sx,sy,sz,source out, against the simulated truth; bad input."""

import numpy as np
import pandas as pd
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.sensors import Trajectory, read_csv, write_csv
from limbtrack.sensors.imu_sim import simulate_imu
from limbtrack.sensors.kinect_sim import default_camera_pose, simulate_kinect
from limbtrack.sensors.orientation import earth_frame_imu
from limbtrack.preprocessing.rotations import to_rotation

from sim_recordings import write_recording


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuse")
    scenario, imu_truth = write_recording(d, "z-line-occlusion", 2)
    pose = default_camera_pose()
    truth = Trajectory(t=scenario.motion.t, pos=pose.to_camera(np.array(scenario.motion.pos)))
    # the rotation an IMU-camera calibration would give: the AHRS's earth frame (heading of the
    # first rest, no magnetometer) to the true earth frame at the first sample, then to the camera
    adapter_q0 = np.array(earth_frame_imu(read_csv(d / "imu.csv")).quat[0])
    align = (to_rotation(np.array(imu_truth.quat[0])) * to_rotation(adapter_q0).inv()).as_matrix()
    rotation = ",".join(f"{v:.12g}" for v in (np.array(pose.rotation) @ align).ravel())
    return d, truth, rotation


@pytest.mark.parametrize("estimator", ["bayesian", "confidence", "kalman", "gated-kalman"])
def test_fuse_writes_t_x_y_z_near_the_truth(recorded, estimator, capsys):
    d, truth, rotation = recorded
    out = d / f"{estimator}.csv"
    before = (d / "imu.csv").read_bytes(), (d / "kinect.csv").read_bytes()
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--estimator", estimator,
               "--calibrate", "none", "--rotation", rotation, "--kinect-latency", "0.06", "--out", str(out)])
    assert rc == 0 and "written" in capsys.readouterr().out
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["t", "x", "y", "z", "sx", "sy", "sz", "source"]
    assert set(frame["source"]) <= {"both", "imu", "kinect", "none"} and (frame[["sx", "sy", "sz"]] > 0).all().all()
    fused = read_csv(out)
    err = np.linalg.norm(fused.pos - truth.at(fused.t), axis=1)
    # within 0.2 m RMS for every estimator: the plain Kalman filter follows the Kinect's confident
    # 0.15-0.4 m jumps in the occlusion (as the Kinect alone does); the others reject them
    assert np.sqrt(np.mean(err**2)) < (0.2 if estimator == "kalman" else 0.06)
    assert ((d / "imu.csv").read_bytes(), (d / "kinect.csv").read_bytes()) == before


def test_gated_kalman_through_the_cli_is_accurate(recorded):
    d, truth, rotation = recorded
    out = d / "g.csv"
    main(["fuse", "--estimator", "gated-kalman", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "none",
          "--rotation", rotation, "--kinect-latency", "0.06", "--out", str(out)])
    fused = read_csv(out)
    err = np.linalg.norm(fused.pos - truth.at(fused.t), axis=1)
    # the adapter's orientation and rests, a 6 mm Kinect: 2 cm RMS bounds it with margin
    assert np.sqrt(np.mean(err**2)) < 0.02


@pytest.fixture(scope="module")
def unsynchronised(tmp_path_factory):
    """A reach-and-return (about 10.5 s of varied motion) whose IMU clock runs 0.237 s ahead of
    the Kinect's and whose earth frame is unknown to the command: what --calibrate auto is for."""
    d = tmp_path_factory.mktemp("fuse-auto")
    scenario = make_scenario("reach-return", repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)
    imu, _ = simulate_imu(scenario.motion, "bmi160", fs=100.0, seed=0)
    joints, ktruth = simulate_kinect(scenario.motion, "v2", seed=1)
    shifted = type(imu)(t=imu.t + 0.237, acc=imu.acc, gyr=imu.gyr, name="imu")
    write_csv(shifted, d / "imu.csv")
    write_csv(joints, d / "kinect.csv")
    pose = default_camera_pose()
    truth = Trajectory(t=scenario.motion.t, pos=pose.to_camera(np.array(scenario.motion.pos)))
    return d, truth, ktruth.latency


def test_calibrate_auto_recovers_clock_and_frame(unsynchronised, capsys):
    d, truth, latency = unsynchronised
    out = d / "auto.csv"
    rc = main(["fuse", "--estimator", "gated-kalman", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "auto",
               "--out", str(out)])
    printed = capsys.readouterr().out
    assert rc == 0 and "calibration offset" in printed
    # the IMU clock is 0.237 s ahead and the Kinect stamps frames 60 ms after capture, so the
    # offset that puts the IMU on the Kinect's stamps is -0.237 + 0.060 s (5 ms: the target)
    offset_ms = float(printed.split("calibration offset")[1].split("ms")[0])
    assert offset_ms == pytest.approx(1e3 * (latency - 0.237), abs=5.0)
    fused = read_csv(out)
    # output times are the Kinect's stamps: the true position is the one captured `latency` earlier
    err = np.linalg.norm(fused.pos - truth.at(fused.t - latency), axis=1)
    # 2 cm RMS: the bound of the shared-clock, known-rotation run above, which auto must match
    assert np.sqrt(np.nanmean(err**2)) < 0.02


def test_calibrate_auto_refuses_data_that_cannot_determine_it(recorded, capsys):
    d, _, _ = recorded  # z-line-occlusion: motion along one axis leaves the rotation about it open
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "auto",
               "--out", str(d / "x.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and "unreliable" in err and "--calibrate none --rotation" in err
    assert not (d / "x.csv").exists()


def test_calibrate_auto_refuses_a_given_rotation_or_latency(recorded, capsys):
    d, _, rotation = recorded
    for extra, msg in ((["--rotation", rotation], "only used with --calibrate none"),
                       (["--kinect-latency", "0.06"], "already holds the latency")):
        rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "auto",
                   *extra, "--out", str(d / "x.csv")])
        assert rc == 2 and msg in capsys.readouterr().err


@pytest.mark.parametrize("rotation, msg", [("1,0,0,0,1,0,0,0", "nine"), ("2,0,0,0,1,0,0,0,1", "not a rotation")])
def test_bad_rotation(recorded, rotation, msg, capsys):
    d, _, _ = recorded
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "none",
               "--rotation", rotation, "--out", str(d / "x.csv")])
    assert rc == 2 and msg in capsys.readouterr().err


def test_swapped_files_and_missing_file(recorded, capsys):
    d, _, _ = recorded
    rc = main(["fuse", "--imu", str(d / "kinect.csv"), "--kinect", str(d / "imu.csv"), "--out", str(d / "x.csv")])
    assert rc == 2 and "not an IMU file" in capsys.readouterr().err
    rc = main(["fuse", "--imu", str(d / "nope.csv"), "--kinect", str(d / "kinect.csv"), "--out", str(d / "x.csv")])
    assert rc == 2 and "no such file" in capsys.readouterr().err


def test_unknown_joint(recorded, capsys):
    d, _, _ = recorded
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--joint", "Tail",
               "--out", str(d / "x.csv")])
    assert rc == 2 and "'Tail' is not in the Kinect file" in capsys.readouterr().err


def test_calibrate_none_without_a_rotation_is_refused(recorded, capsys):
    d, _, _ = recorded
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "none",
               "--out", str(d / "x.csv")])
    assert rc == 2 and "give the earth-to-camera rotation with --rotation" in capsys.readouterr().err
    assert not (d / "x.csv").exists()


@pytest.fixture(scope="module")
def wrist_raise(tmp_path_factory):
    d = tmp_path_factory.mktemp("wrist-raise")
    scenario = make_scenario("wrist-raise", 0)
    imu, _ = simulate_imu(scenario.motion, seed=0)
    joints, _ = simulate_kinect(scenario.motion, occlusions=scenario.occlusions, seed=0)
    write_csv(imu, d / "imu.csv")
    write_csv(joints, d / "kinect.csv")
    return d


def test_a_wrong_rotation_is_reported_with_its_likely_cause(wrist_raise, capsys):
    # issue 16: identity instead of the camera's rotation on a simulated wrist-raise (345 mm from
    # the truth, measured; its Kinect alone is within 10 mm): rc 0 but a warning naming the cause
    d = wrist_raise
    # (gated-kalman: it follows the IMU between fixes; a fault-tolerant estimator may ride on the Kinect)
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "none",
               "--estimator", "gated-kalman", "--rotation", "identity", "--out", str(d / "wrong.csv")])
    err = capsys.readouterr().err
    assert rc == 0 and "from its own Kinect input" in err and "wrong IMU-to-camera rotation" in err


def test_the_warning_judges_the_imu_rate_rows_alone(wrist_raise, capsys):
    # the rows that Kinect frames release at their arrival sit on the fixes and the check
    # interpolates the track at the fixes' times, so it reads the IMU-rate rows only. kalman with
    # the identity rotation (measured: 34 mm on the IMU-rate rows, 31 mm with the arrival rows too,
    # against a 29 mm bound): the warning quotes the IMU-rate figure, to the mm it prints
    from limbtrack.evaluation.commands.fuse import kinect_disagreement

    d = wrist_raise
    joints = read_csv(d / "kinect.csv")
    figures = {}
    for name, extra in (("rows_all", []), ("rows_imu", ["--imu-rate-only"])):
        rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "none",
                   "--estimator", "kalman", "--rotation", "identity", *extra, "--out", str(d / f"{name}.csv")])
        err = capsys.readouterr().err
        assert rc == 0 and "from its own Kinect input" in err
        figures[name] = int(err.split("the fused track is ")[1].split(" mm")[0])
    imu_rows = 1e3 * kinect_disagreement(read_csv(d / "rows_imu.csv"), joints, "WristRight")[0]
    all_rows = 1e3 * kinect_disagreement(read_csv(d / "rows_all.csv"), joints, "WristRight")[0]
    assert figures["rows_all"] == figures["rows_imu"] == round(imu_rows)
    assert abs(all_rows - imu_rows) > 1.5  # the arrival rows would have lowered the figure


def test_the_default_calibrates_and_does_not_warn(wrist_raise, capsys):
    d = wrist_raise
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--estimator", "gated-kalman",
               "--out", str(d / "auto.csv")])
    captured = capsys.readouterr()
    assert rc == 0 and "calibration offset" in captured.out and "warning" not in captured.err


def test_a_right_rotation_gives_no_warning(recorded, capsys):
    d, _, rotation = recorded
    rc = main(["fuse", "--estimator", "gated-kalman", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibrate", "none",
               "--rotation", rotation, "--kinect-latency", "0.06", "--out", str(d / "right.csv")])
    assert rc == 0 and "warning" not in capsys.readouterr().err


def test_fuse_reads_the_shipped_utd_mhad_format(tmp_path, capsys):
    from limbtrack.sensors.loaders.utd_mhad import utd_mhad_paths

    paths = utd_mhad_paths("a9_s1_t1")
    rc = main(["fuse", "--estimator", "gated-kalman", "--format", "utd-mhad", "--imu", str(paths.inertial), "--kinect", str(paths.skeleton),
               "--calibrate", "none", "--rotation", "kinect-default", "--out", str(tmp_path / "utd.csv")])
    assert rc == 0
    fused = read_csv(tmp_path / "utd.csv")
    assert len(fused) > 100 and fused.source is not None


def test_a_mat_file_given_as_csv_is_named(tmp_path, capsys):
    from limbtrack.sensors.loaders.utd_mhad import utd_mhad_paths

    paths = utd_mhad_paths("a9_s1_t1")
    rc = main(["fuse", "--imu", str(paths.inertial), "--kinect", str(paths.skeleton), "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and str(paths.inertial) in err and "utd-mhad" in err
