"""BayesianFusion (eq. 23-25) and ConfidenceFusion (the paper's whole scheme), on crafted arrays
with hand-derived answers."""

import numpy as np
import pytest
from filterpy.common import Saver
from filterpy.kalman import KalmanFilter

from limbtrack.estimators import BayesianFusion, ConfidenceFusion, bayesian_fusion


def test_two_equal_variance_readings_fuse_to_their_mean():
    mu, var = bayesian_fusion(np.array([1.0, 3.0]), np.array([0.5, 0.5]))
    # eq. 24-25 with no prior: mean 2, variance 0.5/2 (exact in binary)
    assert mu == 2.0 and var == 0.25


def test_eq24_25_hand_case_with_prior():
    # x = (1, 2), sigma^2 = (1, 4), prior N(0, 2): info = 1 + 1/4 + 1/2 = 1.75, weighted = 1 + 0.5 + 0 = 1.5
    mu, var = bayesian_fusion(np.array([1.0, 2.0]), np.array([1.0, 4.0]), mu0=0.0, var0=2.0)
    assert mu == pytest.approx(1.5 / 1.75, abs=1e-12) and var == pytest.approx(1 / 1.75, abs=1e-12)


def test_bayesian_fusion_update_equals_a_kalman_update_with_stacked_identity():
    # the information form of eq. 24-25 is algebraically the Kalman update; 1e-10 allows rounding
    rng = np.random.default_rng(0)
    R = np.diag(rng.uniform(1e-4, 4e-4, 6))
    bf = BayesianFusion(n_sensors=2, R=R, x0=[0.1, 0.2, 2.5], P0=0.01)
    kf = KalmanFilter(dim_x=3, dim_z=6)
    kf.x, kf.P, kf.H, kf.R, kf.F, kf.Q = bf.x.copy(), bf.P.copy(), bf.H.copy(), R.copy(), np.eye(3), bf.Q.copy()
    for _ in range(20):
        z = rng.normal([0.1, 0.2, 2.5, 0.1, 0.2, 2.5], 0.02)
        bf.predict()
        kf.predict()
        bf.update(z)
        kf.update(z.reshape(6, 1))
        np.testing.assert_allclose(bf.x, kf.x, atol=1e-10)
        np.testing.assert_allclose(bf.P, kf.P, atol=1e-12)
    assert bf.log_likelihood == pytest.approx(kf.log_likelihood, abs=1e-8)
    assert bf.mahalanobis == pytest.approx(kf.mahalanobis, abs=1e-8)


def test_predict_grows_P_by_q_dt_and_keeps_x():
    bf = BayesianFusion(q=0.2, P0=0.01, x0=[1.0, 2.0, 3.0])
    bf.predict(dt=0.5)
    np.testing.assert_allclose(bf.P, np.eye(3) * (0.01 + 0.1), atol=1e-15)
    np.testing.assert_array_equal(bf.x_prior[:, 0], [1.0, 2.0, 3.0])


def test_a_silent_sensor_is_a_nan_block_and_z_none_skips():
    bf = BayesianFusion(n_sensors=2, R=1e-4, x0=[0, 0, 0], P0=1e6)
    bf.update(np.r_[np.nan, np.nan, np.nan, 1.0, 2.0, 3.0])
    # with a flat prior the single reporting sensor gives the answer (1e-9: prior weight 1e-4/1e6)
    np.testing.assert_allclose(bf.x[:, 0], [1, 2, 3], atol=1e-9)
    before = bf.x.copy()
    bf.update(None)
    np.testing.assert_array_equal(bf.x, before)
    np.testing.assert_array_equal(bf.x_post, before)


@pytest.mark.parametrize("z, msg", [(np.zeros(5), "expected 6 values"), (np.r_[np.nan, 0, 0, 0, 0, 0], "some but not all")])
def test_bayesian_bad_measurements(z, msg):
    with pytest.raises(ValueError, match=msg):
        BayesianFusion().update(z)


def test_bayesian_rejects_non_spd_R():
    with pytest.raises(ValueError, match="positive definite"):
        BayesianFusion(R=-np.eye(6))
    with pytest.raises(ValueError, match="symmetric"):
        BayesianFusion().update(np.zeros(6), R=np.triu(np.ones((6, 6))))


def _ramp_readings(n, jump_at=None, jump=0.3, seed=0):
    rng = np.random.default_rng(seed)
    truth = np.stack([0.005 * np.arange(n)] * 3, axis=1)
    imu = truth + rng.normal(0, 0.001, truth.shape)
    kin = truth + rng.normal(0, 0.003, truth.shape)
    if jump_at is not None:
        kin[jump_at, 0] += jump  # one-frame mis-fit on x
    return truth, imu, kin


def test_confidence_fusion_fuses_when_sensors_agree():
    truth, imu, kin = _ramp_readings(40)
    cf = ConfidenceFusion(x0=truth[0])
    for k in range(40):
        cf.predict()
        cf.update(np.r_[imu[k], kin[k]])
    used = cf.decision_arrays()["used"]
    assert used.shape == (40, 3, 2) and used.all()  # both sensors on every axis, every step


def test_fixed_fallback_follows_the_paper_kinect_alone_on_disagreement():
    truth, imu, kin = _ramp_readings(40, jump_at=30)
    cf = ConfidenceFusion(x0=truth[0], fallback=1)
    for k in range(31):
        cf.predict()
        cf.update(np.r_[imu[k], kin[k]])
    assert list(cf.decisions_.last().used[0]) == [False, True] and cf.x[0, 0] == kin[30, 0]


def test_confidence_fusion_drops_a_jumping_kinect_for_the_imu():
    truth, imu, kin = _ramp_readings(40, jump_at=30)
    cf = ConfidenceFusion(x0=truth[0], method="paper")
    for k in range(40):
        cf.predict()
        cf.update(np.r_[imu[k], kin[k]])
        if k == 30:
            x_at_jump = cf.x[:, 0].copy()
    d = cf.decisions_.records[30]
    # on x the IMU (sensor 0) alone gives the value; y and z still fuse both
    assert list(d.used[0]) == [True, False] and d.used[1:].all()
    assert x_at_jump[0] == pytest.approx(imu[30, 0], abs=1e-12)
    # hysteresis: the Kinect x stays out for recover_samples updates after agreeing again
    valid_x_kinect = cf.decision_arrays()["valid"][30:37, 0, 1]
    assert list(valid_x_kinect) == [False] * 5 + [True] * 2


def test_confidence_fusion_uses_the_imu_alone_while_kinect_is_lost():
    truth, imu, kin = _ramp_readings(20)
    cf = ConfidenceFusion(x0=truth[0])
    for k in range(20):
        cf.predict()
        z = np.r_[imu[k], kin[k]] if k < 10 else np.r_[imu[k], np.full(3, np.nan)]
        cf.update(z)
    assert np.all(cf.decision_arrays()["used"][10:, :, :] == [True, False])
    assert cf.x[0, 0] == pytest.approx(imu[-1, 0], abs=1e-12)


def test_chi2_method_catches_a_one_axis_jump_on_all_axes():
    truth, imu, kin = _ramp_readings(40, jump_at=30)
    cf = ConfidenceFusion(x0=truth[0], method="chi2")
    for k in range(40):
        cf.predict()
        cf.update(np.r_[imu[k], kin[k]])
    d = cf.decisions_.records[30]
    # one decision for all axes: neither sensor supports the other (a mutual disagreement), and
    # the fallback keeps the reading nearest the previous fused value, the IMU, on every axis
    assert d.distances.shape == (1, 2, 2) and not d.valid.any()
    assert d.used[:, 0].all() and not d.used[:, 1].any()


def test_anchored_variant_removes_a_constant_imu_offset():
    truth, imu, kin = _ramp_readings(60)
    offset = np.array([0.1, -0.05, 0.02])
    cf_paper = ConfidenceFusion(x0=truth[0])
    cf_anch = ConfidenceFusion(x0=truth[0], anchor_sensor=0)
    for k in range(60):
        z = np.r_[imu[k] + offset, kin[k] if k < 50 else np.full(3, np.nan)]
        for cf in (cf_paper, cf_anch):
            cf.predict()
            cf.update(z)
    # during the Kinect gap the paper's scheme outputs the offset IMU track; the anchored one
    # re-set the offset while both agreed. Bound 0.01 m: the Kinect noise is 3 mm per sample.
    assert np.abs(cf_paper.x[:, 0] - truth[-1]).max() > 0.04
    assert np.abs(cf_anch.x[:, 0] - truth[-1]).max() < 0.01


def test_anchored_variant_keeps_its_offset_while_the_anchor_is_silent():
    truth, imu, kin = _ramp_readings(40)
    cf = ConfidenceFusion(x0=truth[0], anchor_sensor=0)
    for k in range(40):
        z = np.r_[imu[k] + 0.05 if not 20 <= k < 23 else np.full(3, np.nan), kin[k]]
        cf.predict()
        before = cf.offset_.copy()
        cf.update(z)
        if 20 <= k < 23:  # no anchor reading to re-set the offset from: it stays as it was
            assert np.array_equal(cf.offset_, before)
    assert np.all(np.isfinite(cf.offset_))
    # the offset was learnt before the gap and kept through it; 0.01 m as in the test above
    assert np.abs(cf.x[:, 0] - truth[-1]).max() < 0.01


def test_saver_to_array_over_a_run():
    truth, imu, kin = _ramp_readings(30, jump_at=20)
    for est in (BayesianFusion(x0=truth[0]), ConfidenceFusion(x0=truth[0])):
        saver = Saver(est)
        zs = [np.r_[imu[k], kin[k]] if k % 7 else None for k in range(30)]
        est.batch_filter(zs, saver=saver)
        saver.to_array()
        assert saver.x.shape == (30, 3, 1) and saver.P.shape == (30, 3, 3) and saver.log_likelihood.shape == (30,)


def test_confidence_fusion_rejects_bad_parameters():
    with pytest.raises(ValueError, match="two sensors"):
        ConfidenceFusion(n_sensors=1)
    with pytest.raises(ValueError, match="method"):
        ConfidenceFusion(method="vote")
    with pytest.raises(ValueError, match="stacked identity"):
        ConfidenceFusion().update(np.zeros(6), H=np.ones((6, 3)))


@pytest.mark.parametrize("method", ["paper", "chi2"])
def test_confidence_decisions_equal_the_array_forms_of_eq18_22(method):
    # the filter computes eq. 18-22 on Python floats; every recorded distance and support must be
    # the number the array functions give for the recorded readings and sigmas (no tolerance in
    # the paper method: the same operations; chi2 solves with a Cholesky factor, so 1e-12)
    from limbtrack.estimators.support import distance_matrix, support_matrix

    rng = np.random.default_rng(4)
    truth = np.cumsum(rng.normal(0, 0.003, (80, 3)), axis=0) + [0.1, 0.2, 2.0]
    z = np.concatenate([truth + rng.normal(0, 0.004, truth.shape), truth + rng.normal(0, 0.004, truth.shape),
                        truth + rng.normal(0, 0.004, truth.shape)], axis=1)
    z[30:40, 3:6] += 0.05  # one sensor jumps
    z[50:55, 6:9] = np.nan  # one sensor silent
    cf = ConfidenceFusion(n_sensors=3, method=method, x0=truth[0])
    for row in z:
        cf.predict()
        cf.update(row)
    for rec in cf.decisions_.records:
        reported = np.all(np.isfinite(rec.readings), axis=1)
        filled = np.where(reported[:, None], rec.readings, 0.0)
        spread = rec.sigma if method == "paper" else np.stack([np.diag(s**2) for s in rec.sigma])
        d = distance_matrix(filled, spread, method)
        d = d if method == "paper" else d[None]
        d = np.where(reported[:, None] & reported[None, :], d, np.nan)
        if method == "paper":
            assert np.array_equal(rec.distances, d, equal_nan=True)
        else:
            np.testing.assert_allclose(rec.distances, d, rtol=1e-12, atol=0)
        np.testing.assert_allclose(rec.support_matrix, support_matrix(np.nan_to_num(rec.distances, nan=1.0)),
                                   rtol=0, atol=0)


def test_decision_log_builds_deferred_records_in_order():
    from dataclasses import dataclass

    from limbtrack.estimators.decision_log import DecisionLog

    @dataclass(frozen=True)
    class Rec:
        step: int
        value: float

    log = DecisionLog(Rec)
    log.append_fields(0, 1.5)
    log.append(Rec(1, 2.5))  # an eager record after a deferred one keeps its place
    log.append_fields(2, 3.5)
    assert log.count == 3
    assert [r.step for r in log.records] == [0, 1, 2] and log.last() == Rec(2, 3.5)
    assert np.array_equal(log.arrays()["value"], [1.5, 2.5, 3.5])
    with pytest.raises(TypeError, match="build function"):
        DecisionLog().append_fields(0, 1.0)
