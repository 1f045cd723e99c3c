"""``limbtrack calibrate`` and the calibration file: written once, reused by fuse; bad files name the field."""

import json

import numpy as np
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.sensors import write_csv
from limbtrack.sensors.calibration_file import CALIBRATION_VERSION, Calibration
from limbtrack.sensors.imu_sim import simulate_imu
from limbtrack.sensors.kinect_sim import default_camera_pose, simulate_kinect


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """A reach-and-return whose IMU clock runs 0.237 s ahead of the Kinect's (tests/test_fuse_cli.py's case)."""
    d = tmp_path_factory.mktemp("calibrate")
    sc = make_scenario("reach-return", repetitions=3, rest_before=0.8, rest_between=0.5, rest_after=0.6)
    imu, _ = simulate_imu(sc.motion, "bmi160", fs=100.0, seed=0)
    joints, ktruth = simulate_kinect(sc.motion, "v2", seed=1)
    write_csv(type(imu)(t=imu.t + 0.237, acc=imu.acc, gyr=imu.gyr, name="imu"), d / "imu.csv")
    write_csv(joints, d / "kinect.csv")
    return d, ktruth.latency


def test_calibrate_writes_a_versioned_file_fuse_reuses(session, capsys):
    d, latency = session
    rc = main(["calibrate", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--out", str(d / "cal.json")])
    assert rc == 0 and "written to" in capsys.readouterr().out
    data = json.loads((d / "cal.json").read_text())
    assert data["format"] == "limbtrack-calibration" and data["version"] == CALIBRATION_VERSION
    for key in ("offset_s", "rotation", "acc_bias_mps2", "acc_bias_std_mps2", "gyro_bias_radps", "rotation_std_deg",
                "rotation_bound_deg", "problems", "fs_hz"):
        assert key in data
    cal = Calibration.load(d / "cal.json")
    # the offset that puts the IMU on the Kinect's stamps: -0.237 s + the Kinect's latency (5 ms, the
    # calibration's target). The earth frame's heading is the AHRS's own (no magnetometer), so only
    # its vertical is known: earth up (z) must land on camera up within the stated 95 % bound
    assert cal.offset == pytest.approx(latency - 0.237, abs=0.005)
    up_cam = np.asarray(default_camera_pose().rotation) @ [0.0, 0.0, 1.0]
    angle = np.degrees(np.arccos(np.clip(up_cam @ cal.rotation @ [0.0, 0.0, 1.0], -1, 1)))
    assert cal.reliable and angle < cal.rotation_bound_deg and cal.fs == pytest.approx(100.0)  # fs from the CSV times
    # the file round-trips exactly
    again = Calibration.from_dict(cal.to_dict())
    np.testing.assert_array_equal(again.rotation, cal.rotation)
    assert again.offset == cal.offset and np.array_equal(again.gyro_bias, cal.gyro_bias)
    rc = main(["fuse", "--estimator", "gated-kalman", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"),
               "--calibration", str(d / "cal.json"), "--out", str(d / "fused.csv")])
    assert rc == 0 and "calibration offset" not in capsys.readouterr().out  # no re-estimation


def _write(path, data):
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("edit, field", [
    (lambda d: d.pop("rotation"), "'rotation'"),
    (lambda d: d.pop("offset_s"), "'offset_s'"),
    (lambda d: d.update(version=99), "'version'"),
    (lambda d: d.update(format="other"), "'format'"),
    (lambda d: d.update(rotation=[[2, 0, 0], [0, 1, 0], [0, 0, 1]]), "rotation"),
    (lambda d: d.update(offset_s="soon"), "'offset_s'"),
    (lambda d: d.update(gyro_bias_radps=[0, 0]), "gyro_bias_radps"),
    (lambda d: d.update(fs_hz=-5), "fs_hz"),
])
def test_a_malformed_file_names_the_field(tmp_path, edit, field):
    data = Calibration.given(fs=100.0).to_dict()
    edit(data)
    with pytest.raises(ValueError, match=field):
        Calibration.load(_write(tmp_path / "bad.json", data))


def test_missing_and_non_json_files(tmp_path, session, capsys):
    with pytest.raises(FileNotFoundError, match="limbtrack calibrate"):
        Calibration.load(tmp_path / "nope.json")
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(ValueError, match="not a JSON calibration file"):
        Calibration.load(tmp_path / "x.json")
    d, _ = session
    bad = Calibration.given(fs=100.0).to_dict()
    bad.pop("gyro_bias_radps")
    rc = main(["fuse", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibration",
               str(_write(tmp_path / "bad.json", bad)), "--out", str(tmp_path / "o.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and "'gyro_bias_radps' is missing" in err and not (tmp_path / "o.csv").exists()


def test_require_reliable_refuses_data_that_cannot_determine_it(tmp_path, capsys):
    # z-line-occlusion: motion along one axis leaves the rotation about it open
    sc = make_scenario("z-line-occlusion", 2)
    imu, _ = simulate_imu(sc.motion, seed=2)
    joints, _ = simulate_kinect(sc.motion, occlusions=sc.occlusions, seed=2)
    write_csv(imu, tmp_path / "imu.csv")
    write_csv(joints, tmp_path / "kinect.csv")
    args = ["calibrate", "--imu", str(tmp_path / "imu.csv"), "--kinect", str(tmp_path / "kinect.csv"),
            "--out", str(tmp_path / "cal.json")]
    rc = main(args + ["--require-reliable"])
    assert rc == 2 and "unreliable" in capsys.readouterr().err and not (tmp_path / "cal.json").exists()
    rc = main(args)  # without it: written, flagged, with a warning
    assert rc == 0 and "flagged" in capsys.readouterr().err
    assert not Calibration.load(tmp_path / "cal.json").reliable
