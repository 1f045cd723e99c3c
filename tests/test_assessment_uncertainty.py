"""The metric spread of ``assessment.uncertainty`` against a Monte-Carlo over a real fusion filter's noise."""

import numpy as np
import pytest

from limbtrack.assessment import assess_track, gauss_markov_errors, match_by_overlap, metric_spread, segment_movements
from limbtrack.assessment.movement_metrics import METRICS, metric_array
from limbtrack.estimators import KalmanBaseline

from test_assessment import reaches

DT = 0.01


def test_gauss_markov_errors_have_the_stated_sigma_and_correlation():
    k, tau = 400, 0.25
    sigma = np.column_stack([np.full(k, 0.002), np.linspace(0.001, 0.004, k), np.full(k, 0.003)])
    e = gauss_markov_errors(sigma, 1 / DT, tau, 2000, np.random.default_rng(0))
    assert e.shape == (2000, k, 3)
    # 2000 draws: the std of a std estimate is 1/sqrt(2 n) = 1.6 %, so 5 %
    assert np.allclose(e.std(axis=0) / sigma, 1.0, atol=0.05)
    u = e / sigma
    lag1 = np.mean(u[:, 1:] * u[:, :-1]) / np.mean(u**2)
    assert lag1 == pytest.approx(np.exp(-DT / tau), abs=0.01)  # phi = exp(-dt / tau) = 0.961
    white = gauss_markov_errors(sigma, 1 / DT, 0.0, 2000, np.random.default_rng(1)) / sigma
    assert abs(np.mean(white[:, 1:] * white[:, :-1])) < 0.01


def kalman_track(truth: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A fused track: ``estimators.KalmanBaseline`` driven by a noisy, biased accelerometer at 100 Hz
    (white 0.1 m/s², constant bias 0.05 m/s² per axis) and corrected by 3 mm Kinect positions at 33 Hz;
    returns positions and 1-sigma (K, 3) m."""
    rng = np.random.default_rng(seed)
    acc = np.gradient(np.gradient(truth, DT, axis=0), DT, axis=0)
    kf = KalmanBaseline(dt=DT, accel_std=0.1, meas_std=0.003, estimate_bias=True, x0=truth[0], bias_std0=0.05)
    bias = 0.05 * rng.standard_normal(3)
    pos, sig = np.zeros_like(truth), np.zeros_like(truth)
    for k in range(truth.shape[0]):
        kf.predict(acc[k] + bias + 0.1 * rng.standard_normal(3))
        if k % 3 == 0:
            kf.update(truth[k] + 0.003 * rng.standard_normal(3))
        pos[k], sig[k] = kf.position, np.sqrt(np.diag(kf.position_cov))
    return pos, sig


def test_spread_matches_a_monte_carlo_over_the_filter_noise():
    t, truth, _ = reaches(n=4)
    nominal = assess_track(t, truth).movements[["start_s", "end_s"]].to_numpy()
    runs, normalised = [], []
    for seed in range(40):  # the reference: the same session tracked 40 times with fresh sensor noise
        pos, sig = kalman_track(truth, seed)
        normalised.append((pos - truth) / sig)
        intervals, values = metric_array(segment_movements(t, pos))
        row = np.full((len(nominal), len(METRICS)), np.nan)
        for i, j in match_by_overlap(nominal, intervals):
            row[i] = values[j]
        runs.append(row)
    runs = np.array(runs)
    assert np.isfinite(runs[:, :, 0]).mean() == 1.0  # every reach found in every run
    mc = np.nanmedian(np.nanstd(runs, axis=0, ddof=1), axis=0)
    # the filter's own error correlation time: the 1/e lag of its normalised error (about 0.16 s)
    u = np.concatenate(normalised, axis=0)[:, 0].reshape(40, -1)[:, 100:]
    acf = [np.mean(u[:, :-lag] * u[:, lag:]) / np.mean(u * u) for lag in range(1, 100)]
    tau = DT * (1 + int(np.argmax(np.array(acf) < np.exp(-1))))
    assert 0.05 < tau < 0.5

    def model(tau_s):
        out = []
        for rep in range(2):  # the spread from single tracks, as a user has them
            pos, sig = kalman_track(truth, 1000 + rep)
            out.append(np.nanmedian(metric_spread(t, pos, sig, nominal, correlation_time_s=tau_s, n_draws=40).std, axis=0))
        return np.mean(out, axis=0)

    spread, spread_white = model(tau), model(0.0)
    # a metric the Monte-Carlo never saw vary has no ratio: the number of velocity peaks, one in every run
    # of every reach. The draws around one track, which already holds one error realisation, put a second
    # peak into a few of them (median spread about 0.3): an overstated spread of a threshold metric,
    # the cautious side, but still well under one peak
    peaks = METRICS.index("n_velocity_peaks")
    assert mc[peaks] == 0 and 0 <= spread[peaks] < 0.5
    varied = mc > 0
    assert varied.sum() == len(METRICS) - 1
    ratio = {m: a / c for m, a, c, v in zip(METRICS, spread, mc, varied) if v}
    white = {m: a / c for m, a, c, v in zip(METRICS, spread_white, mc, varied) if v}
    # 40 runs x 4 reaches and 2 x 40 draws: each spread is known to about +-10 %; the model's exponential
    # correlation is rougher than the filter's IMU-integrated error, which costs up to 1.35x here: so a
    # factor of 1.5 either way for the continuous metrics
    for name in ("path_length_m", "peak_speed_mps", "ldlj"):
        assert 1 / 1.5 <= ratio[name] <= 1.5, (name, ratio[name])
    # duration and SPARC also go through the movement's own cut-off (segmentation step 5, from the band
    # edge of its velocity, a threshold crossing that rises with the noise): draws around a track that
    # already holds one error realisation raise that edge, and so the cut-off, more than fresh tracks do,
    # and the onsets and spectra of the draws carry more noise (with one 6 Hz filter for every movement
    # these ratios measured 1.36 and 1.43; with the movement's cut-off 1.57 and 1.50): 1.7, an overstated
    # spread (the cautious side)
    for name in ("duration_s", "sparc"):
        assert 1 / 1.5 <= ratio[name] <= 1.7, (name, ratio[name])
    # independent per-sample draws with the same sigma are mostly removed by the 6 Hz filter: they
    # understate the spread of the path length, the peak speed and SPARC (measured 0.5-0.7)
    for name in ("path_length_m", "peak_speed_mps", "sparc"):
        assert white[name] < 0.8 and white[name] < ratio[name] - 0.2, (name, white[name], ratio[name])
