"""KalmanBaseline: the same numbers as a bare filterpy KalmanFilter, the filterpy contract
(Saver, IMMEstimator), guards against filterpy 2.0.0's regressions, RTS smoothing, bad input,
and a one-hour run keeping P symmetric positive definite."""

import numpy as np
import pytest
from filterpy.common import Saver
from filterpy.kalman import IMMEstimator, KalmanFilter

from limbtrack.estimators import KalmanBaseline, rts_smooth


def _bare_copy(kf: KalmanBaseline) -> KalmanFilter:
    bare = KalmanFilter(dim_x=kf.dim_x, dim_z=3, dim_u=3)
    bare.x, bare.P, bare.F, bare.B, bare.Q, bare.H, bare.R = (a.copy() for a in (kf.x, kf.P, kf.F, kf.B, kf.Q, kf.H, kf.R))
    return bare


def _circle(n, dt=0.01, seed=0, bias=(0.0, 0.0, 0.0)):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    pos = np.stack([0.3 * np.cos(t), 0.3 * np.sin(t), 2.0 + 0.1 * t], axis=1)
    vel = np.stack([-0.3 * np.sin(t), 0.3 * np.cos(t), 0.1 + 0 * t], axis=1)
    acc = np.stack([-0.3 * np.cos(t), -0.3 * np.sin(t), 0 * t], axis=1)
    us = acc + rng.normal(0, 0.05, acc.shape) + np.asarray(bias)
    zs = pos + rng.normal(0, 0.01, pos.shape)
    return t, pos, vel, us, zs


@pytest.mark.parametrize("estimate_bias", [False, True])
def test_same_numbers_as_bare_filterpy(estimate_bias):
    kf = KalmanBaseline(dt=0.01, estimate_bias=estimate_bias, x0=[0.3, 0.0, 2.0])
    bare = _bare_copy(kf)
    _, _, _, us, zs = _circle(200)
    for k in range(200):
        kf.predict(u=us[k])
        bare.predict(u=us[k].reshape(3, 1))
        if k % 3 == 0:
            kf.update(zs[k])  # 1-D z: reshaped by the class
            bare.update(zs[k].reshape(3, 1))
    # identical equations; 1e-12 allows a different order of float operations
    np.testing.assert_allclose(kf.x, bare.x, atol=1e-12)
    np.testing.assert_allclose(kf.P, bare.P, atol=1e-12)
    assert kf.log_likelihood == pytest.approx(bare.log_likelihood, abs=1e-9)
    assert kf.mahalanobis == pytest.approx(bare.mahalanobis, abs=1e-9)


def test_model_matrices_hand_derived():
    dt, sa, sb = 0.02, 0.3, 0.05
    kf = KalmanBaseline(dt=dt, accel_std=sa, estimate_bias=True, bias_walk=sb)
    F1 = np.array([[1, dt, -dt**2 / 2], [0, 1, -dt], [0, 0, 1]])
    B1 = np.array([[dt**2 / 2], [dt], [0]])
    Q1 = sa**2 * B1 @ B1.T + np.diag([0, 0, sb**2 * dt])
    for M, M1 in ((kf.F, F1), (kf.B, B1), (kf.Q, Q1)):
        np.testing.assert_allclose(M, np.kron(np.eye(3), M1), atol=1e-15)


def test_H_picks_each_position_once():
    # filterpy 2.0.0's kinematic_kf(dim_z > 1) puts every position in every row of H; ours must not
    for eb in (False, True):
        kf = KalmanBaseline(estimate_bias=eb)
        assert np.array_equal(kf.H.sum(axis=1), np.ones(3)) and np.array_equal(kf.H @ np.arange(kf.dim_x), kf.pos_index)


def test_one_dimensional_z_with_explicit_H_is_reshaped():
    # filterpy 2.0.0 leaves a 1-D z unreshaped when H is passed, so z - Hx broadcasts to (3, 3)
    kf1 = KalmanBaseline(estimate_bias=False, x0=[0.1, 0.2, 0.3])
    kf2 = KalmanBaseline(estimate_bias=False, x0=[0.1, 0.2, 0.3])
    z = np.array([0.12, 0.18, 0.33])
    kf1.update(z, H=kf1.H.copy())
    kf2.update(z.reshape(3, 1))
    assert kf1.x.shape == (6, 1) and kf1.y.shape == (3, 1)
    np.testing.assert_allclose(kf1.x, kf2.x, atol=1e-15)


def test_batch_filter_with_one_dimensional_zs_matches_the_sequential_run():
    # filterpy 2.0.0's batch_filter passes H explicitly, which breaks 1-D z; ours must not depend on it
    _, _, _, us, zs = _circle(90)
    z_list = [zs[k] if k % 3 == 0 else None for k in range(90)]
    kf_b = KalmanBaseline(estimate_bias=False, x0=zs[0])
    means, covs, _, _ = kf_b.batch_filter(z_list, us=us)
    kf_s = KalmanBaseline(estimate_bias=False, x0=zs[0])
    for k in range(90):
        kf_s.predict(u=us[k])
        kf_s.update(z_list[k])
    assert means.shape == (90, 6, 1) and covs.shape == (90, 6, 6)
    np.testing.assert_allclose(means[-1], kf_s.x, atol=1e-15)


def test_variable_dt_one_step_equals_two_half_steps():
    # constant-acceleration kinematics are exact: p + v 2dt + u (2dt)^2/2 either way (1e-15: rounding)
    a, b = KalmanBaseline(x0=[0, 0, 0]), KalmanBaseline(x0=[0, 0, 0])
    a.x[a.vel_index, 0] = b.x[b.vel_index, 0] = [0.1, -0.2, 0.3]
    u = np.array([1.0, 2.0, -3.0])
    a.predict(u=u, dt=0.02)
    b.predict(u=u, dt=0.01)
    b.predict(u=u, dt=0.01)
    np.testing.assert_allclose(a.x, b.x, atol=1e-15)


def test_bias_state_learns_a_constant_acceleration_bias():
    bias = np.array([0.2, -0.1, 0.15])
    _, pos, _, us, zs = _circle(3000, bias=bias)
    # a constant bias: a slow bias walk; the data's 1 cm fix noise
    kf = KalmanBaseline(estimate_bias=True, bias_walk=0.005, meas_std=0.01, x0=zs[0])
    kf.x[kf.vel_index, 0] = [0.0, 0.3, 0.1]
    kf.batch_filter([zs[k] if k % 3 == 0 else None for k in range(3000)], us=us)
    # 30 s of 1 cm fixes at 33 Hz pin the bias to a few hundredths of a m/s² (bound 0.03)
    np.testing.assert_allclose(kf.x[kf.bias_index, 0], bias, atol=0.03)


def test_rts_matches_filterpy_without_control_and_improves_with_it():
    _, pos, _, us, zs = _circle(600)
    z_list = [zs[k] if k % 3 == 0 else None for k in range(600)]
    kf = KalmanBaseline(estimate_bias=False, x0=zs[0])
    kf.x[kf.vel_index, 0] = [0.0, 0.3, 0.1]
    means, covs, _, _ = kf.batch_filter(z_list)
    bare = _bare_copy(kf)
    xs_fp, Ps_fp, _, _ = bare.rts_smoother(means, covs, Fs=kf.Fs_, Qs=kf.Qs_)
    xs, Ps, _ = rts_smooth(means, covs, kf.Fs_, kf.Qs_)
    # the same recursion without a control term; 1e-9 allows solve() against inv()
    np.testing.assert_allclose(xs, xs_fp, atol=1e-9)
    np.testing.assert_allclose(Ps, Ps_fp, atol=1e-9)
    kf = KalmanBaseline(x0=zs[0])
    kf.x[kf.vel_index, 0] = [0.0, 0.3, 0.1]
    means, covs, _, _ = kf.batch_filter(z_list, us=us)
    xs, _, _, _ = kf.rts_smoother(means, covs)
    rmse = lambda m: np.sqrt(np.mean(np.sum((m[:, kf.pos_index, 0] - pos) ** 2, axis=1)))
    assert rmse(xs) < 0.8 * rmse(means)  # smoothing uses the future fixes too


def test_saver_and_to_array_over_a_run():
    _, _, _, us, zs = _circle(120)
    kf = KalmanBaseline(estimate_bias=True, x0=zs[0])
    saver = Saver(kf)
    kf.batch_filter([zs[k] if k % 3 == 0 else None for k in range(120)], us=us, saver=saver)
    saver.to_array()
    assert saver.x.shape == (120, 9, 1) and saver.P.shape == (120, 9, 9) and saver.position.shape == (120, 3)


def test_runs_inside_filterpy_imm():
    t, pos, _, us, zs = _circle(300)
    filters = [KalmanBaseline(accel_std=0.05, meas_std=0.01, estimate_bias=False, x0=zs[0]),
               KalmanBaseline(accel_std=1.0, meas_std=0.01, estimate_bias=False, x0=zs[0])]
    for f in filters:
        f.x[f.vel_index, 0] = [0.0, 0.3, 0.1]
    imm = IMMEstimator(filters, np.array([0.5, 0.5]), np.array([[0.95, 0.05], [0.05, 0.95]]))
    errs = []
    for k in range(300):
        imm.predict(us[k].reshape(3, 1))
        imm.update(zs[k].reshape(3, 1))
        errs.append(np.linalg.norm(imm.x[filters[0].pos_index, 0] - pos[k]))
    assert imm.x.shape == (6, 1) and imm.mu.sum() == pytest.approx(1.0, abs=1e-12)
    # the input noise (0.05 m/s²) is closest to the first model, which must win
    assert imm.mu[0] > imm.mu[1]
    # IMM error well below the 1 cm measurement noise after convergence
    assert np.sqrt(np.mean(np.square(errs[100:]))) < 0.01


@pytest.mark.parametrize("z, msg", [
    (np.zeros(2), "expected 3 values"),
    (np.zeros((3, 3)), "expected 3 values"),
    (np.array([0.0, np.nan, 0.0]), "NaN"),
])
def test_bad_measurements(z, msg):
    with pytest.raises(ValueError, match=msg):
        KalmanBaseline().update(z)


def test_bad_covariances_and_time_steps():
    kf = KalmanBaseline()
    with pytest.raises(ValueError, match="positive definite"):
        kf.update(np.zeros(3), R=np.diag([1e-4, -1e-4, 1e-4]))
    with pytest.raises(ValueError, match="symmetric"):
        kf.update(np.zeros(3), R=np.array([[1e-4, 1e-5, 0], [0, 1e-4, 0], [0, 0, 1e-4]]))
    for dt in (0.0, -0.01, np.nan):
        with pytest.raises(ValueError, match="time step"):
            kf.predict(dt=dt)
    with pytest.raises(ValueError, match="NaN"):
        kf.predict(u=[0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match="accel_std"):
        KalmanBaseline(accel_std=0.0)


def test_inputs_not_modified():
    z, u = np.array([0.1, 0.2, 0.3]), np.array([1.0, 0.0, 0.0])
    zc, uc = z.copy(), u.copy()
    kf = KalmanBaseline()
    kf.predict(u=u)
    kf.update(z)
    np.testing.assert_array_equal(z, zc)
    np.testing.assert_array_equal(u, uc)


def _covariance_loop(kf: KalmanBaseline, periods: int, gap: tuple[int, int], P: np.ndarray) -> np.ndarray:
    """The filter's covariance recursion alone, one Kinect period (three IMU steps) at a time:
    three predictions folded into ``F³ P F³ᵀ + (F²QF²ᵀ + FQFᵀ + Q)``, then a fix (the Joseph form
    of the class's update) unless the period lies in ``gap``. The class's own F, Q, H, R."""
    F, Q, H, R, I = kf.F, kf.Q, kf.H, kf.R, np.eye(kf.dim_x)
    F3 = F @ F @ F
    Q3 = F @ F @ Q @ F.T @ F.T + F @ Q @ F.T + Q
    for k in range(periods):
        P = F3 @ P @ F3.T + Q3
        P = (P + P.T) * 0.5
        if not gap[0] <= k < gap[1]:
            K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
            I_KH = I - K @ H
            P = I_KH @ P @ I_KH.T + K @ R @ K.T
            P = (P + P.T) * 0.5
    return P


def test_one_hour_at_100_hz_keeps_P_symmetric_positive_definite():
    # the cheap loop is first checked against the class itself over 30 s including a 10 s gap
    # (rtol 1e-9: the same algebra, with the three predictions folded together) ...
    kf = KalmanBaseline(estimate_bias=True)
    P0 = kf.P.copy()
    for k in range(3000):
        kf.predict()
        kf.update(np.zeros(3) if k % 3 == 2 and not 1500 <= k < 2500 else None)
    np.testing.assert_allclose(_covariance_loop(kf, 1000, (500, 833), P0), kf.P, rtol=1e-9, atol=1e-15)
    # ... then run for one hour at 100 Hz (120 000 Kinect periods) with a ten-minute outage
    P = _covariance_loop(kf, 120_000, (40_000, 58_000), P0)
    assert np.array_equal(P, P.T)
    assert np.linalg.eigvalsh(P).min() > 0
    np.linalg.cholesky(P)
