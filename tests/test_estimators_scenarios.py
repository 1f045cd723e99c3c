"""Every estimator over whole simulated scenarios: filterpy's Saver, the single-sensor baselines,
the accuracy ordering the fusion should deliver, the decision record, and the runner's bad input."""

from dataclasses import replace

import numpy as np
import pytest

from limbtrack.evaluation.fusion_runner import (
    ESTIMATOR_NAMES,
    camera_frame_inputs,
    imu_only,
    kinect_only,
    run_fusion,
    simulated_case,
)
from limbtrack.sensors import JointStream


@pytest.fixture(scope="module")
def occlusion_case():
    return simulated_case("z-line-occlusion", 1, orientation="oracle")


def _errors(case, traj):
    return np.linalg.norm(traj.pos - case.truth_at(traj.t), axis=1)


def _in(t, intervals):
    mask = np.zeros(t.size, dtype=bool)
    for a, b in intervals:
        mask |= (t >= a) & (t <= b)
    return mask


@pytest.mark.parametrize("name", ESTIMATOR_NAMES)
def test_whole_scenario_under_saver(occlusion_case, name):
    run = run_fusion(name, occlusion_case.inputs, saver=True)
    run.saver.to_array()
    n = len(run.trajectory)
    assert run.saver.x.shape[0] == n and run.saver.P.shape[0] == n
    assert np.all(np.isfinite(run.saver.x))


def test_gated_kalman_beats_the_kinect_during_the_occlusion_and_outside(occlusion_case):
    case = occlusion_case
    gated = run_fusion("gated-kalman", case.inputs).trajectory
    held = kinect_only(case.inputs, "hold", t=gated.t)
    occ = _in(gated.t, case.occlusions)
    rms = lambda e, m: float(np.sqrt(np.mean(e[m] ** 2)))
    e_g, e_k = _errors(case, gated), _errors(case, held)
    assert occ.any() and rms(e_g, occ) <= 0.5 * rms(e_k, occ)
    assert rms(e_g, ~occ) <= rms(e_k, ~occ)


def test_gated_kalman_records_its_rejections_during_the_occlusion(occlusion_case):
    run = run_fusion("gated-kalman", occlusion_case.inputs)
    est = run.estimator
    kinds = {d.action for d in est.decisions_.records}
    assert {"accept", "zero-velocity"} <= kinds
    assert run.decision_t.shape == (est.decisions_.count,)
    refused = np.array([d.action in ("reject", "skip-state") for d in est.decisions_.records])
    # the refused Kinect samples arrive during the occlusion (widened by the 60 ms Kinect latency
    # and 0.1 s for the simulator's spontaneous inferred episodes, which are rare outside it)
    widened = tuple((a - 0.1, b + 0.16) for a, b in occlusion_case.occlusions)
    assert refused.sum() > 0 and _in(run.decision_t[refused], widened).mean() > 0.8


def test_confidence_fusion_records_kinect_failures(occlusion_case):
    run = run_fusion("confidence", occlusion_case.inputs)
    arrays = run.estimator.decision_arrays()
    assert arrays["used"].shape[1:] == (3, 2)
    # somewhere in the occlusion the Kinect is left out on at least one axis
    assert (~arrays["used"][:, :, 1]).any()


def test_baselines_on_the_same_grid(occlusion_case):
    inputs = occlusion_case.inputs
    held, interp, imu = kinect_only(inputs, "hold"), kinect_only(inputs, "interpolate"), imu_only(inputs)
    assert len(held) == len(interp) == len(imu)
    np.testing.assert_array_equal(held.t, imu.t)
    with pytest.raises(ValueError, match="hold"):
        kinect_only(inputs, "nearest")


def test_kinect_latency_compensation_helps_in_motion(occlusion_case):
    case = occlusion_case
    with_comp = run_fusion("gated-kalman", case.inputs).trajectory
    without = run_fusion("gated-kalman", replace(case.inputs, kinect_latency=0.0)).trajectory
    motion = ~_in(with_comp.t, case.occlusions) & (with_comp.t > 1.0) & (with_comp.t < 3.0)
    rms = lambda tr: np.sqrt(np.mean(_errors(case, tr)[motion] ** 2))
    assert rms(with_comp) < rms(without)


class _Earth:
    def __init__(self, t, lin_acc, rest):
        self.t, self.lin_acc, self.rest = t, lin_acc, rest


def _tiny_inputs(state_value=2, t_kin=None):
    t = np.arange(100) * 0.01
    earth = _Earth(t, np.zeros((100, 3)), np.ones(100, dtype=bool))
    t_kin = np.arange(30) / 30 if t_kin is None else t_kin
    pos = np.tile([[[0.1, 0.2, 2.0]]], (t_kin.size, 1, 1))
    state = np.full((t_kin.size, 1), state_value)
    if state_value == 0:
        pos = np.full_like(pos, np.nan)
    return earth, JointStream(t=t_kin, positions=pos, joints=("WristRight",), state=state)


def test_a_kinect_that_never_reports_is_an_error():
    earth, joints = _tiny_inputs(state_value=0)
    with pytest.raises(ValueError, match="never tracks"):
        camera_frame_inputs(earth, joints)


def test_streams_that_do_not_overlap_are_an_error():
    earth, joints = _tiny_inputs(t_kin=10.0 + np.arange(30) / 30)
    with pytest.raises(ValueError, match="do not overlap"):
        camera_frame_inputs(earth, joints)


def test_imu_time_going_backwards_and_nan_are_errors():
    earth, joints = _tiny_inputs()
    earth.t = earth.t.copy()
    earth.t[50] = earth.t[10]
    with pytest.raises(ValueError, match="strictly"):
        camera_frame_inputs(earth, joints)
    earth, joints = _tiny_inputs()
    earth.lin_acc[5, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        camera_frame_inputs(earth, joints)


def test_still_wrist_stays_put_for_every_estimator():
    # a motionless IMU and a constant Kinect fix: every estimator must output the fix (1e-9 m)
    earth, joints = _tiny_inputs()
    inputs = camera_frame_inputs(earth, joints)
    for name in ESTIMATOR_NAMES:
        traj = run_fusion(name, inputs).trajectory
        np.testing.assert_allclose(traj.pos, np.tile([0.1, 0.2, 2.0], (len(traj), 1)), atol=1e-9)


def test_unknown_estimator():
    earth, joints = _tiny_inputs()
    with pytest.raises(ValueError, match="gated-kalman"):
        run_fusion("particle", camera_frame_inputs(earth, joints))


def test_offline_rts_smoothing_beats_the_filter(occlusion_case):
    from limbtrack.evaluation.fusion_runner import run_offline

    case = occlusion_case
    for name in ("kalman", "gated-kalman"):
        filtered, _ = run_offline(name, case.inputs, smooth=False)
        smoothed, _ = run_offline(name, case.inputs)
        rms = lambda tr: np.sqrt(np.mean(_errors(case, tr) ** 2))
        assert rms(smoothed) < 0.8 * rms(filtered)  # the future fixes bridge the occlusion
    with pytest.raises(ValueError, match="RTS"):
        run_offline("bayesian", case.inputs)


def test_an_imu_that_never_reports_is_an_error():
    earth, joints = _tiny_inputs()
    earth.t, earth.lin_acc, earth.rest = earth.t[:1], earth.lin_acc[:1], earth.rest[:1]
    with pytest.raises(ValueError, match="never reported"):
        camera_frame_inputs(earth, joints)


def test_kinect_lost_for_good_leaves_the_imu_to_carry_on():
    # the joint is tracked for 0.3 s, then never again: documented behaviour is IMU-only
    # prediction to the end (a still IMU: the estimate stays at the last fix within 1 mm)
    earth, joints = _tiny_inputs()
    state = np.where(np.arange(30)[:, None] < 10, 2, 0)
    pos = np.where(state[:, :, None] == 2, joints.positions, np.nan)
    lost = JointStream(t=joints.t, positions=pos, joints=joints.joints, state=state)
    traj = run_fusion("gated-kalman", camera_frame_inputs(earth, lost)).trajectory
    assert traj.t[-1] == pytest.approx(0.99) and np.abs(traj.pos[-1] - [0.1, 0.2, 2.0]).max() < 1e-3
