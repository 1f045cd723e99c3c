"""The faults scenario family: each fault is where it is said to be, the truth is untouched, the
fault metrics are right on hand-built errors, and RobustFusion recovers from an IMU tap."""

import numpy as np
import pytest
from dataclasses import replace

from limbtrack.evaluation.estimator_runs import EstimatorResult, run_estimator
from limbtrack.evaluation.fault_metrics import clear_view, fault_metrics, kinect_clear_error
from limbtrack.evaluation.fault_scenarios import FAULT_WINDOW, FAULTS, LOSS_S, fault_case
from limbtrack.evaluation.harness_scenarios import build_case, synthetic_case
from limbtrack.sensors import Trajectory


@pytest.fixture(scope="module")
def base():
    return synthetic_case("reach-return", "bmi160", 0)


def test_every_fault_is_in_its_window_and_the_truth_is_untouched(base):
    a, b = FAULT_WINDOW
    for fault in FAULTS:
        case = fault_case(fault, 0)
        assert case.scenario == f"faults-{fault}" and case.group == "faults"
        np.testing.assert_array_equal(case.truth_pos, base.truth_pos)
        (start, end), = case.extras["faults"]
        assert start == a and end >= a
        inp, ref = case.inputs, base.inputs
        if fault.startswith("kinect"):
            changed = ~np.all((inp.kinect_pos == ref.kinect_pos) | (np.isnan(inp.kinect_pos) & np.isnan(ref.kinect_pos)), axis=1)
            changed |= inp.kinect_state != ref.kinect_state
            t = inp.t_kinect[changed]
            limit = a + LOSS_S if fault == "kinect-loss" else b
        elif fault in ("imu-drop", "imu-clock-jump"):
            t = np.setdiff1d(ref.t_imu, inp.t_imu)  # stamps lost or moved
            limit = b if fault == "imu-drop" else ref.t_imu[-1] + 1
        else:
            changed = np.any(inp.imu_acc != ref.imu_acc, axis=1)
            t = inp.t_imu[changed]
            limit = b
        assert t.size > 0, fault
        assert t.min() >= a - 1e-9 and t.max() < limit + 1e-9, fault


def test_clear_view_and_kinect_error_by_hand(base):
    t = np.array([4.0, 5.0, 5.4, 6.0, 6.6, 7.2])
    # window 5.0-6.0 plus the 0.5 s after it: 5.0, 5.4, 6.0 inside, 6.6 and 7.2 and 4.0 outside
    np.testing.assert_array_equal(clear_view(((5.0, 6.0),), t), [True, False, False, False, True, True])
    # the Kinect's clear-view error of a case whose positions are the truth plus exactly 3 mm on x
    inp = base.inputs
    t_cap = inp.t_kinect - inp.kinect_latency
    exact = replace(base, inputs=replace(inp, kinect_pos=base.truth_at(t_cap) + [0.003, 0.0, 0.0]),
                    artefact=np.zeros_like(base.artefact))
    assert kinect_clear_error(exact, ()) == pytest.approx(0.003, rel=1e-9)


def test_fault_metrics_on_a_hand_built_track():
    case = fault_case("kinect-loss", 0)
    kin = kinect_clear_error(case, case.extras["faults"])
    t = case.inputs.t_imu[case.inputs.t_imu >= 1.0]
    start, end = case.extras["faults"][0]
    # the truth plus 0.5x the Kinect's error everywhere, and 10x of it from the loss's start to 0.3 s after its end
    offset = np.where((t >= start) & (t < end + 0.3), 10.0, 0.5) * kin
    traj = Trajectory(t=t, pos=case.truth_at(t) + offset[:, None] * [1.0, 0.0, 0.0])
    m = fault_metrics(case, EstimatorResult("x", traj))
    assert m["clear_view_ratio"] == pytest.approx(0.5, rel=1e-6)  # clear view starts 0.5 s after: all 0.5x
    assert m["recover_s"] == pytest.approx(0.3, abs=0.011)         # to one IMU period (10 ms)


def test_robust_recovers_from_taps_gated_kalman_does_not():
    case = build_case("faults-imu-tap", 0)
    robust = fault_metrics(case, run_estimator("robust", case))
    gated = fault_metrics(case, run_estimator("gated-kalman", case))
    # issue 13 targets: back within 2x the Kinect's clear-view error 0.5 s after the fault,
    # never above 1.1x kinect-hold over a tracked 2 s window
    assert robust["recover_s"] <= 0.5 and robust["worst_window_ratio"] <= 1.1
    assert robust["clear_view_ratio"] < 0.9
    assert gated["recover_s"] > 0.5  # the taps integrated: what the detector is for


@pytest.mark.parametrize("fault", ["kinect-swap", "kinect-other-person"])
def test_robust_does_not_follow_the_wrong_wrist(fault):
    # the Kinect's own stream jumps to another joint for 1.5 s, tracked: robust bridges on the IMU
    # (the run began with a jump, so it re-anchors only after reanchor_after_jump frames) and is
    # on the true wrist when the fault ends; gated-kalman follows the wrong wrist and back
    case = build_case(f"faults-{fault}", 0)
    robust = fault_metrics(case, run_estimator("robust", case))
    gated = fault_metrics(case, run_estimator("gated-kalman", case))
    assert robust["recover_s"] <= 0.5 and robust["worst_window_ratio"] <= 1.1  # issue 13's targets
    assert robust["clear_view_ratio"] < 0.9
    assert gated["worst_window_ratio"] > 1.1  # the fault is a real one for a filter without the rule


def test_unknown_fault_is_named():
    with pytest.raises(ValueError, match="imu-tap"):
        fault_case("imu-knock", 0)
