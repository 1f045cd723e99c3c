"""GatedKalman: chi-square gating (hard, soft, re-acquisition), Kinect state as a prior on R,
zero-velocity pseudo-measurements, and the decision record."""

import copy

import numpy as np
import pytest
from filterpy.common import Saver
from filterpy.kalman import IMMEstimator
from scipy.stats import chi2

from limbtrack.estimators import GatedKalman, KalmanBaseline
from limbtrack.estimators.gated_kalman import ACTIONS


def _settled(**kw) -> GatedKalman:
    """A filter at rest at the origin after 2 s of 1 cm fixes."""
    kf = GatedKalman(x0=[0.0, 0.0, 0.0], **kw)
    rng = np.random.default_rng(0)
    for k in range(200):
        kf.predict(u=np.zeros(3))
        if k % 3 == 0:
            kf.update(rng.normal(0, 0.01, 3), state=2)
    return kf


def test_gate_threshold_is_the_chi2_quantile():
    assert GatedKalman(gate_probability=0.99).threshold == pytest.approx(chi2.ppf(0.99, 3), abs=1e-12)


def test_hard_gate_rejects_a_jump_and_keeps_the_state():
    kf = _settled(gate="hard")
    x_before = kf.x.copy()
    kf.update(np.array([0.3, 0.0, 0.0]), state=2)  # a confident 30 cm mis-fit
    d = kf.decisions_.last()
    assert d.action == "reject" and d.m2 > d.threshold and d.r_scale == np.inf
    np.testing.assert_array_equal(kf.x, x_before)


def test_soft_gate_inflates_R_so_the_update_is_bounded():
    kf = _settled(gate="soft")
    ungated = copy.deepcopy(kf)
    x_before = kf.position
    S_before = kf.H @ kf.P @ kf.H.T + kf.R
    z = np.array([0.3, 0.0, 0.0])
    m2 = float((z - x_before) @ np.linalg.solve(S_before, z - x_before))
    kf.update(z, state=2)
    d = kf.decisions_.last()
    assert d.action == "inflate" and d.r_scale == pytest.approx(m2 / kf.threshold, rel=1e-9)
    # the same fix without the gate moves x by the full gain; the inflated R shrinks the step by
    # about the inflation factor (m2/threshold > 10 here)
    KalmanBaseline.update(ungated, z)
    step_soft = kf.position[0] - x_before[0]
    step_full = ungated.position[0] - x_before[0]
    assert d.r_scale > 10 and 0 < step_soft < step_full / 5


def test_reacquires_after_consecutive_rejections():
    kf = _settled(gate="hard", reacquire_after=3)
    for i in range(4):  # a lasting offset, fresh noise on each sample
        kf.update(np.array([0.3 + 0.001 * i, 0.0, 0.0]), state=2)
    assert [d.action for d in kf.decisions_.records[-4:]] == ["reject"] * 3 + ["reacquire"]
    assert kf.position[0] > 0.0


def test_state_prior_on_R():
    a, b = _settled(), _settled()
    z = np.array([0.02, 0.0, 0.0])
    a.update(z, state=2)
    b.update(z, state=1)  # inferred: R times inferred_scale, so a smaller step
    assert 0 < b.position[0] - 0.0 < a.position[0]
    c = _settled()
    x = c.x.copy()
    c.update(z, state=0)
    assert c.decisions_.last().action == "skip-state"
    np.testing.assert_array_equal(c.x, x)
    with pytest.raises(ValueError, match="state"):
        c.update(z, state=5)


def test_zero_velocity_update_pulls_velocity_to_zero():
    kf = GatedKalman(x0=[0, 0, 0], vel_std0=0.5)
    kf.x[kf.vel_index, 0] = [0.2, -0.1, 0.05]
    for _ in range(20):
        kf.predict()
        kf.update_zero_velocity()
    # sigma 0.01 m/s pseudo-measurements at 100 Hz: velocity below 2 mm/s after 0.2 s
    assert np.abs(kf.x[kf.vel_index, 0]).max() < 0.002
    assert kf.decisions_.last().action == "zero-velocity"


def test_decision_arrays_for_plotting():
    kf = _settled()
    kf.update(np.array([0.3, 0.0, 0.0]), state=2)
    kf.update_zero_velocity()
    arr = kf.decision_arrays()
    n = kf.decisions_.count
    assert all(v.shape == (n,) for v in arr.values())
    assert ACTIONS[arr["action"][-2]] == "reject" and ACTIONS[arr["action"][-1]] == "zero-velocity"
    assert np.all(np.diff(arr["step"]) >= 0)


def test_batch_filter_with_states_and_rests_and_saver():
    n = 90
    zs = [np.zeros(3) if k % 3 == 0 else None for k in range(n)]
    states = np.where(np.arange(n) % 9 == 0, 1, 2)
    rests = np.arange(n) < 30
    kf = GatedKalman(x0=[0, 0, 0])
    saver = Saver(kf)
    kf.batch_filter(zs, us=np.zeros((n, 3)), states=states, rests=rests, saver=saver)
    saver.to_array()
    actions = [d.action for d in kf.decisions_.records]
    assert actions.count("zero-velocity") == 30 and saver.x.shape == (n, 9, 1)
    with pytest.raises(ValueError, match="one per step"):
        kf.batch_filter(zs, states=states[:10])


def test_gated_filters_inside_imm():
    filters = [GatedKalman(accel_std=0.05, x0=[0, 0, 0]), GatedKalman(accel_std=1.0, x0=[0, 0, 0])]
    imm = IMMEstimator(filters, np.array([0.5, 0.5]), np.array([[0.9, 0.1], [0.1, 0.9]]))
    rng = np.random.default_rng(2)
    for _ in range(100):
        imm.predict(np.zeros((3, 1)))
        imm.update(rng.normal(0, 0.01, (3, 1)))
    assert imm.x.shape == (9, 1) and np.all(np.isfinite(imm.P)) and imm.mu.sum() == pytest.approx(1.0, abs=1e-12)


def test_bad_parameters():
    for kw, msg in (({"gate": "maybe"}, "gate"), ({"gate_probability": 1.0}, "gate_probability"),
                    ({"reacquire_after": 0}, "reacquire_after"), ({"zupt_std": -1.0}, "zupt_std")):
        with pytest.raises(ValueError, match=msg):
            GatedKalman(**kw)


def test_a_repeated_position_is_skipped_as_stale():
    kf = _settled()
    z = np.array([0.01, 0.0, 0.0])
    kf.update(z, state=1)
    x = kf.x.copy()
    kf.update(z.copy(), state=1)  # the tracker repeating its last output
    assert kf.decisions_.last().action == "stale"
    np.testing.assert_array_equal(kf.x, x)
    keep = _settled(skip_repeats=False)
    keep.update(z, state=1)
    keep.update(z.copy(), state=1)
    assert keep.decisions_.last().action == "accept"
