"""One builder of simulated cases, one replay: a harness case written to files gives ``fuse``'s and
``live``'s bytes, and the harness scores the rows the replay released at the IMU times."""

from dataclasses import replace

import numpy as np
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.estimator_runs import run_estimator
from limbtrack.evaluation.fusion_runner import replay, simulated_case
from limbtrack.evaluation.harness_scenarios import synthetic_case
from limbtrack.evaluation.track_sinks import HEADER, track_row
from limbtrack.sensors import ImuRecording, JointStream, read_csv, write_csv
from limbtrack.sensors.calibration_file import Calibration


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The harness's reach-return case with the pipeline's own AHRS, its raw streams written as
    the CSV files ``fuse`` reads and its rotation, gyro bias and rate as a calibration file; the
    case's inputs with the samples read back from those files (9 significant digits, the CSV
    precision), so both paths see the same numbers."""
    d = tmp_path_factory.mktemp("replay-case")
    case = synthetic_case("reach-return", "bmi160", 0, orientation="causal")
    inp = case.inputs
    write_csv(ImuRecording(t=inp.t_imu, acc=inp.imu_acc, gyr=inp.imu_gyr, fs=inp.fs, name="imu"), d / "imu.csv")
    write_csv(JointStream(t=inp.t_kinect, positions=inp.kinect_pos[:, None, :], joints=("WristRight",),
                          state=inp.kinect_state[:, None]), d / "kinect.csv")
    Calibration.given(rotation=inp.earth_to_camera, gyro_bias=inp.gyro_bias, fs=inp.fs).save(d / "cal.json")
    imu, joints = read_csv(d / "imu.csv"), read_csv(d / "kinect.csv")
    read_back = replace(inp, t_imu=imu.t, imu_acc=imu.acc, imu_gyr=imu.gyr, t_kinect=joints.t,
                        kinect_pos=joints.positions[:, 0, :], kinect_state=joints.state[:, 0])
    return d, replace(case, inputs=read_back)


def _cli(d, command, *extra):
    out = d / f"{command}{''.join(extra)}.csv"
    args = [command, "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibration",
            str(d / "cal.json"), "--estimator", "gated-kalman", "--kinect-latency", "0.06", "--out", str(out), *extra]
    if command == "live":
        args += ["--speed", "0", "--status-every", "0"]
    assert main(args) == 0
    return out.read_text().splitlines()


def test_a_harness_case_written_to_files_gives_fuse_and_live_the_harness_rows(written):
    d, case = written
    assert case.alignment == "oracle-orientation, causal AHRS" and case.inputs.kinect_latency == 0.06
    run = replay("gated-kalman", case.inputs)
    rows = [HEADER] + [track_row(s) for s in _samples(run)]
    assert _cli(d, "fuse") == rows  # the same bytes: one pipeline, the same numbers in
    assert _cli(d, "live") == rows
    # the harness scores the rows released at the IMU times: those of fuse --imu-rate-only
    scored = run_estimator("gated-kalman", case).trajectory
    np.testing.assert_array_equal(scored.pos, run.imu_rate_trajectory.pos)
    grid = [HEADER] + [track_row(s) for s, k in zip(_samples(run), run.on_kinect) if not k]
    assert _cli(d, "fuse", "--imu-rate-only") == grid
    assert len(rows) > 1000  # 100 Hz over the 10 s scenario


def _samples(run):
    from limbtrack.tracking import FusedSample

    tr = run.trajectory
    return [FusedSample(t, p, c, s) for t, p, c, s in zip(tr.t, tr.pos, tr.cov, tr.source)]


def test_simulated_case_is_the_harness_builder_with_the_true_orientation():
    """``fusion_runner.simulated_case`` is ``synthetic_case(orientation="oracle")``: the same inputs,
    truth and occlusions (injected ones included)."""
    occ = ((2.0, 2.5),)
    a = simulated_case("reach-return", 0, occlusions=occ)
    b = synthetic_case("reach-return", "bmi160", 0, orientation="oracle", occlusions=occ)
    for field in ("t_imu", "lin_acc", "rest", "imu_pos", "t_kinect", "kinect_state", "imu_acc", "gyro_bias"):
        np.testing.assert_array_equal(getattr(a.inputs, field), getattr(b.inputs, field))
    np.testing.assert_array_equal(a.inputs.kinect_pos, b.inputs.kinect_pos)
    assert a.occlusions == b.occlusions == occ and a.alignment == "true-orientation"
    np.testing.assert_array_equal(a.truth_at(a.inputs.t_imu), b.truth_at(b.inputs.t_imu))
    assert a.inputs.earth_to_camera is None  # no AHRS in the replay: the given linear acceleration


def test_an_unknown_orientation_is_named():
    with pytest.raises(ValueError, match="orientation: expected one of adapter, oracle, causal"):
        synthetic_case("reach-return", "bmi160", 0, orientation="true")
