"""Confidence distance (eq. 18-21), the 3-D chi-square distance, support (eq. 22), the support
matrix and the failure hysteresis, against hand-derived values."""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.stats import chi2, norm

from limbtrack.estimators.confidence import (
    RollingStd,
    confidence_distance,
    confidence_distance_3d,
    rolling_std,
)
from limbtrack.estimators.support import FailureHysteresis, distance_matrix, sensor_support, support, support_matrix


def test_distance_equals_twice_the_integral_of_eq18():
    # eq. 18: d_ij = 2 * integral from x_i to x_j of N(x; x_i, sigma_i); quad is accurate to ~1e-12
    x_i, x_j, s = 0.3, 0.345, 0.02
    integral, _ = quad(lambda x: norm.pdf(x, x_i, s), x_i, x_j)
    assert confidence_distance(x_i, x_j, s) == pytest.approx(2 * integral, abs=1e-10)


def test_distance_one_sigma_apart_is_0_6827_and_asymmetric():
    # erf(1/sqrt(2)) = 0.682689...: the mass within one sigma
    assert confidence_distance(0.0, 1.0, 1.0) == pytest.approx(0.682689492, abs=1e-9)
    # d_ji uses sigma_j: the same pair seen by a noisier sensor is closer
    assert confidence_distance(1.0, 0.0, 2.0) < confidence_distance(0.0, 1.0, 1.0)


def test_3d_distance_reduces_to_eq21_in_one_dimension():
    # chi-square CDF with 1 dof of u^2/sigma^2 is erf(|u|/(sqrt 2 sigma)); both are closed forms
    for u in (0.001, 0.01, 0.05):
        d3 = confidence_distance_3d(np.array([0.0]), np.array([u]), np.array([[0.02**2]]))
        assert d3 == pytest.approx(confidence_distance(0.0, u, 0.02), abs=1e-12)


def test_3d_distance_is_not_fooled_by_a_jump_on_one_axis():
    # a 4-sigma jump on x only: the mean of the per-axis distances is diluted to about 1/3, the 3-D one is near 1
    sigma = 0.01
    x_i, x_j = np.zeros(3), np.array([0.04, 0.0, 0.0])
    per_axis = confidence_distance(x_i, x_j, sigma)
    d3 = confidence_distance_3d(x_i, x_j, np.eye(3) * sigma**2)
    assert per_axis.mean() == pytest.approx((1 - 2 * norm.sf(4)) / 3, abs=1e-9)
    assert d3 == pytest.approx(chi2.cdf(16.0, 3), abs=1e-12)
    assert d3 > 0.99 > 0.34 > per_axis.mean()


def test_distance_rejects_zero_sigma_nan_and_non_spd():
    with pytest.raises(ValueError, match="> 0"):
        confidence_distance(0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="NaN"):
        confidence_distance(np.nan, 1.0, 1.0)
    with pytest.raises(ValueError, match="positive definite"):
        confidence_distance_3d(np.zeros(3), np.ones(3), -np.eye(3))
    with pytest.raises(ValueError, match="symmetric"):
        confidence_distance_3d(np.zeros(2), np.ones(2), np.array([[1.0, 0.5], [0.0, 1.0]]))


def test_support_eq22_at_its_breakpoints_and_between():
    e1, e, e2 = 0.2, 0.5, 0.9
    d = np.array([0.0, 0.2, 0.35, 0.5, 0.7, 0.9, 1.0])
    # hand values: (e - 0.35)/(e - e1) = 0.5 -> 1/2 + 1/2 sqrt(0.5); (0.7 - e)/(e2 - e) = 0.5 -> 1/2 - 1/2 sqrt(0.5)
    expected = [1.0, 1.0, 0.5 + 0.5 * np.sqrt(0.5), 0.5, 0.5 - 0.5 * np.sqrt(0.5), 0.0, 0.0]
    np.testing.assert_allclose(support(d, e1, e, e2), expected, atol=1e-12)
    assert np.all(np.diff(support(np.linspace(0, 1, 101), e1, e, e2)) <= 0)  # never increases with distance


def test_support_rejects_bad_thresholds():
    with pytest.raises(ValueError, match="eps1 < eps < eps2"):
        support(0.3, 0.5, 0.4, 0.9)


def test_support_matrix_and_sensor_support_for_three_sensors():
    readings = np.array([[0.0, 0, 0], [0.001, 0, 0], [0.2, 0, 0]])
    sigma = np.full((3, 3), 0.01)
    d = distance_matrix(readings, sigma, "paper")
    assert d.shape == (3, 3, 3)
    r = support_matrix(d[0], 0.6, 0.8, 0.95)
    # sensors 0 and 1 are 0.1 sigma apart (d = 0.08 < eps1): full support; sensor 2 is 20 sigma away: none
    np.testing.assert_allclose(r, [[1, 1, 0], [1, 1, 0], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(sensor_support(r), [0.5, 0.5, 0.0], atol=1e-12)
    d3 = distance_matrix(readings, np.stack([np.eye(3) * 1e-4] * 3), "chi2")
    assert d3.shape == (3, 3) and d3[0, 2] > 0.999 and np.all(np.diag(d3) == 0)


def test_hysteresis_fails_at_once_and_recovers_after_n_agreeing_samples():
    h = FailureHysteresis(2, threshold=0.5, recover_samples=3)
    supports = [(1, 1), (1, 0.2), (1, 0.9), (1, 0.9), (1, 0.1), (1, 0.9), (1, 0.9), (1, 0.9), (1, 0.9)]
    flags = [h.update(np.array(s, dtype=float))[1] for s in supports]
    assert flags == [True, False, False, False, False, False, False, True, True]


def test_hysteresis_marks_a_silent_sensor_failed():
    h = FailureHysteresis(2, recover_samples=2)
    assert list(h.update(np.ones(2), available=np.array([True, False]))) == [True, False]


def test_rolling_std_batch_equals_streaming_and_numpy():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(50, 3))
    batch = rolling_std(x, 10, sigma_floor=0.0)
    r = RollingStd(10)
    stream = np.array([r.update(row) for row in x])
    np.testing.assert_allclose(stream, batch, atol=1e-12)  # the same population std, rounding only
    np.testing.assert_allclose(batch[20], x[11:21].std(axis=0), atol=1e-12)
    assert np.all(rolling_std(np.zeros(5), 3, sigma_floor=0.002) == 0.002)


def test_scalar_support_is_eq22_bit_for_bit():
    from limbtrack.estimators.support import support_value

    eps1, eps, eps2 = 0.6, 0.8, 0.95
    d = np.concatenate([np.linspace(0.0, 1.0, 2001), [eps1, eps, eps2, np.nextafter(eps, 0), np.nextafter(eps, 1)]])
    scalar = np.array([support_value(float(v), eps1, eps, eps2) for v in d])
    # the per-update form must give the very numbers of the array form (same operations): no tolerance
    assert np.array_equal(scalar, support(d, eps1, eps, eps2))


@pytest.mark.parametrize("dim", [1, 3])
def test_rolling_std_stream_equals_numpy_std_of_its_window_bit_for_bit(dim):
    rng = np.random.default_rng(11)
    x = rng.normal(2.0, 0.01, size=(40, dim))  # readings near 2 m: a running sum would lose digits here
    r = RollingStd(9, sigma_floor=0.0)
    buf = np.zeros((9, dim))
    for k, row in enumerate(x):
        buf[k % 9] = row
        # the same two-pass sums over the same ring as np.std: no tolerance
        assert np.array_equal(r.update(row), np.std(buf[: min(k + 1, 9)], axis=0))
    r.reset()
    assert r.push([1.0] * dim) == [0.0] * dim  # one sample after a reset: σ = 0


def test_hysteresis_step_on_lists_matches_update():
    a, b = FailureHysteresis(3, recover_samples=2), FailureHysteresis(3, recover_samples=2)
    rng = np.random.default_rng(2)
    for supp in rng.uniform(0, 1, size=(50, 3)):
        assert list(a.update(supp)) == b.step([bool(v >= 0.5) for v in supp])
    assert list(a.valid_) == list(b.valid_)
