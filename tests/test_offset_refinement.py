"""evaluation.offset_refinement: the IMU-to-Kinect clock offset refined by the fusion's innovations."""

import json
import re
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from limbtrack.estimators.decision_log import DecisionLog
from limbtrack.estimators.gated_kalman import GateDecision
from limbtrack.evaluation.fault_metrics import clear_view, kinect_clear_error
from limbtrack.evaluation.fusion_runner import replay
from limbtrack.evaluation.cli import main
from limbtrack.evaluation.harness_scenarios import broad_case, synthetic_case
from limbtrack.evaluation.metrics import paired
from limbtrack.evaluation.estimator_runs import EstimatorResult
from limbtrack.evaluation.offset_refinement import innovation_score, refine_offset, shifted
from limbtrack.sensors.calibration_file import Calibration


def logged(*records):
    log = DecisionLog()
    for r in records:
        log.append(r)
    return SimpleNamespace(decisions_=log)


def test_score_caps_each_judged_frame_at_the_gate_and_skips_the_rest():
    gate = 16.27
    est = logged(GateDecision(1, "accept", 1.0, gate, 1.0, 2), GateDecision(2, "soft", 2.0, gate, 3.0, 2),
                 GateDecision(3, "reject", 30.0, gate, np.inf, 2), GateDecision(4, "skip-state", np.nan, gate, np.inf, 0),
                 GateDecision(5, "zero-velocity", 0.5, gate, 1.0, -1))
    # by hand: (1 + 2 + min(30, 16.27)) / 3; the skipped frame and the zero-velocity update are no Kinect judgement
    assert innovation_score(est) == pytest.approx((1.0 + 2.0 + gate) / 3)


def test_score_refuses_an_estimator_without_gate_decisions():
    with pytest.raises(ValueError, match="robust or gated-kalman"):
        innovation_score(SimpleNamespace())
    with pytest.raises(ValueError, match="judged no Kinect frame"):
        innovation_score(logged(GateDecision(1, "skip-state", np.nan, 16.0, np.inf, 0)))


@pytest.fixture(scope="module")
def reach():
    return synthetic_case("reach-return", "mpu6050", 0)


@pytest.mark.parametrize("error", [0.015, -0.015])
def test_a_clock_off_by_one_and_a_half_imu_periods_is_found(reach, error):
    # the simulated IMU shares the Kinect's clock, so the right shift is -error; 2 ms is a fifth of
    # the 10 ms walk step (the parabola's vertex; measured 0.56 ms both ways)
    inputs = shifted(reach.inputs, error)
    found = refine_offset("robust", inputs)
    assert found.shift == pytest.approx(-error, abs=0.002)
    assert found.step == pytest.approx(0.01)
    assert not found.at_edge
    assert found.score_at_shift < found.score_before
    np.testing.assert_array_equal(inputs.t_imu, reach.inputs.t_imu + error)  # the caller's inputs are kept


def test_a_right_clock_stays_within_the_step_after_four_replays(reach):
    # three steps (0 is best), then the parabola's vertex, kept only as it scores no worse than 0
    found = refine_offset("robust", reach.inputs)
    assert sorted(found.shifts[:3].tolist()) == pytest.approx([-0.01, 0.0, 0.01])
    assert found.shifts.size == 4 and abs(found.shifts[3]) < 0.005
    assert abs(found.shift) < 0.002
    assert found.score_at_shift <= found.score_before


def test_the_walk_stops_at_max_steps(reach):
    found = refine_offset("robust", shifted(reach.inputs, 0.05), max_steps=2)
    assert found.at_edge and found.shift == pytest.approx(-0.02)


def test_bad_settings_are_refused(reach):
    with pytest.raises(ValueError, match="step must be a positive"):
        refine_offset("robust", reach.inputs, step=0.0)
    with pytest.raises(ValueError, match="max_steps must be >= 1"):
        refine_offset("robust", reach.inputs, max_steps=0)
    with pytest.raises(ValueError, match="keeps no gate decisions"):
        refine_offset("kalman", reach.inputs)


def test_a_real_imu_clock_7_ms_off_is_recovered_on_broad_16():
    # BROAD 16 (real IMU, accelerations to 97 m/s²): 7 ms of clock error takes robust's clear view
    # from 0.8x to 2.6x the Kinect's; refined, the clock is back within 2 ms of the case's (measured
    # 0.2 ms) and the clear view within 10 % of the case's
    case = broad_case(16, 0)
    assert "refined by" in case.alignment
    params = case.extras["robust_params"]
    kinect = kinect_clear_error(case)

    def clear(inputs):
        p = paired(case, EstimatorResult("robust", replay("robust", inputs, **params).trajectory))
        return float(np.sqrt(np.mean(np.sum(p.error[clear_view(case.occlusions, p.t)] ** 2, axis=1)))) / kinect

    off = shifted(case.inputs, -0.007)
    found = refine_offset("robust", off, **params)
    assert found.shift == pytest.approx(0.007, abs=0.002)
    base, refined, broken = clear(case.inputs), clear(shifted(off, found.shift)), clear(off)
    assert broken > 2 * base
    assert refined < 1.1 * base


@pytest.fixture(scope="module")
def reach_files(tmp_path_factory):
    from sim_recordings import calibrate, write_recording

    d = tmp_path_factory.mktemp("refine")
    write_recording(d, "reach-return", 0)
    cal = Calibration.load(calibrate(d))
    replace(cal, offset=cal.offset + 0.015).save(d / "late.json")
    return d, cal


def refined_ms(text: str) -> float:
    """The offset (ms) a ``--refine-offset`` run printed."""
    return float(re.search(r"innovations by [-+0-9.]+ ms to ([-+0-9.]+) ms", text).group(1))


def test_fuse_refines_a_calibration_file_15_ms_off_back_to_the_fit(reach_files, capsys):
    d, cal = reach_files
    files = ["--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv")]
    before = (d / "late.json").read_bytes()
    assert main(["fuse", *files, "--calibration", str(d / "late.json"), "--refine-offset", "--out", str(d / "a.csv")]) == 0
    late = refined_ms(capsys.readouterr().out)
    assert main(["fuse", *files, "--calibration", str(d / "cal.json"), "--refine-offset", "--out", str(d / "b.csv")]) == 0
    right = refined_ms(capsys.readouterr().out)
    # both end at the same clock: 2 ms, a fifth of the 10 ms walk step (measured 0.0 ms apart), and
    # within 2 ms of the fit's own offset (the simulated streams' clock; measured 0.6 ms)
    assert late == pytest.approx(right, abs=2.0)
    assert right == pytest.approx(1e3 * cal.offset, abs=2.0)
    assert (d / "late.json").read_bytes() == before  # the input file is not written


def test_calibrate_writes_the_refined_offset_and_its_shift(reach_files, capsys):
    d, cal = reach_files
    out = d / "refined.json"
    assert main(["calibrate", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--refine-offset",
                 "--out", str(out)]) == 0
    assert "refined by robust's innovations" in capsys.readouterr().out
    written = Calibration.load(out)
    assert written.offset == pytest.approx(cal.offset + written.offset_refined_s, abs=1e-12)
    assert abs(written.offset_refined_s) < 0.002
    data = json.loads(out.read_text())
    del data["offset_refined_s"]  # a file written before the field: not refined
    assert Calibration.from_dict(data).offset_refined_s is None
    data["offset_refined_s"] = "soon"
    with pytest.raises(ValueError, match="offset_refined_s: must be a finite number of seconds or null"):
        Calibration.from_dict(data)


@pytest.mark.parametrize("fault", ["kinect-swap", "kinect-jumps", "imu-tap"])
def test_faults_in_the_recording_do_not_pick_the_clock(fault):
    # the faults family's reach-return with a wrist swap, Kinect jumps or IMU taps, its IMU clock
    # 15 ms late: the gate-capped score is found within 2 ms (measured 0.2, 0.7 and 0.1 ms)
    from limbtrack.evaluation.fault_scenarios import fault_case

    case = fault_case(fault, 0)
    found = refine_offset("robust", shifted(case.inputs, 0.015), **case.extras.get("robust_params", {}))
    assert found.shift == pytest.approx(-0.015, abs=0.002)
