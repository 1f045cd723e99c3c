"""Polynomial correction (eq. 9-12, with the erratum) and zero-value constraint (eq. 13-15)."""

import numpy as np
import pytest

from limbtrack.preprocessing.drift_correction import (
    correct_displacement,
    correct_velocity,
    polynomial_coefficients,
    zero_value_acceleration,
    zero_value_displacement,
    zero_value_velocity,
)
from limbtrack.preprocessing.imu_integration import naive_integrate, paper_integrate, paper_stages

T = np.linspace(2.0, 6.0, 401)  # starts at 2 s: the formulas use t - t[0]


def _move(t):
    """A rest-to-rest move: x = D(10τ³ - 15τ⁴ + 6τ⁵) (minimum jerk), v, a in closed form."""
    tau = (t - t[0]) / (t[-1] - t[0])
    big_t = t[-1] - t[0]
    d = 0.3
    x = d * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    v = d / big_t * (30 * tau**2 - 60 * tau**3 + 30 * tau**4)
    a = d / big_t**2 * (60 * tau - 180 * tau**2 + 120 * tau**3)
    return x, v, a


def test_constant_bias_removed_exactly_by_eq_12():
    x, v, _ = _move(T)
    b, v0, x0 = 0.05, 0.01, 0.002  # bias m/s², wrong initial velocity and position
    tau = T - T[0]
    v_biased = v + b * tau + v0
    x_biased = x + b * tau**2 / 2 + v0 * tau + x0
    # exact up to float round-off: eq. 11-12 remove any first-order velocity error
    np.testing.assert_allclose(correct_velocity(v_biased, T), v, atol=1e-14)
    np.testing.assert_allclose(correct_displacement(x_biased, v_biased, T), x, atol=1e-14)


def test_coefficients_follow_the_boundary_conditions():
    v = np.array([0.2, 0.5, 0.8])
    x = np.array([0.1, 0.3, 0.6])
    t = np.array([0.0, 1.0, 2.0])
    b1, b2, b3 = polynomial_coefficients(v, x, t)
    assert (b1, b2, b3) == pytest.approx(((0.2 - 0.8) / 2.0, -0.2, -0.1))


def test_erratum_velocity_is_zero_at_both_ends():
    v = np.column_stack([np.linspace(0.3, -0.4, 50), np.full(50, 0.1)])
    vc = correct_velocity(v, np.linspace(0, 1, 50))
    np.testing.assert_allclose(vc[[0, -1]], 0.0, atol=1e-15)
    # the paper's printed eq. 11 (no factor t) would only shift v by a constant: check we do not
    assert not np.allclose(np.diff(vc[:, 0]), np.diff(v[:, 0]))


def test_zero_value_acceleration_rules():
    t = np.arange(6) * 0.01
    acc = np.array([0.05, 0.05, 0.5, 0.05, 0.06, 0.06])
    out = zero_value_acceleration(acc, t, a_limit=0.1, da_limit=10.0)
    # central differences: samples 0, 4, 5 are small and slow (|da/dt| <= 0.5 m/s³) -> 0;
    # sample 2 is large; samples 1, 3 are small but |da/dt| = 22.5, 22 m/s³ > 10 -> kept
    np.testing.assert_array_equal(out, [0.0, 0.05, 0.5, 0.05, 0.0, 0.0])
    assert acc[0] == 0.05  # input untouched


def test_zero_value_velocity_and_displacement_rules():
    vel = np.array([0.01, 0.5, 0.5, 0.01, 0.01])
    acc = np.array([0.0, 0.0, 1.0, 0.0, 0.5])
    np.testing.assert_array_equal(zero_value_velocity(vel, acc, v_limit=0.02, a_limit=0.1), [0, 0.5, 0.5, 0, 0.01])
    pos = np.array([0.0, 0.1, 0.3, 0.35, 0.4])
    # held at sample 3 (slow and still): the step 0.3 -> 0.35 is dropped; sample 4 keeps its step
    np.testing.assert_allclose(zero_value_displacement(pos, vel, acc, v_limit=0.02, a_limit=0.1), [0, 0.1, 0.3, 0.3, 0.35])


def test_paper_method_recovers_a_biased_noise_free_move():
    # rest 1 s, move 2 s, rest 1 s, constant bias: eq. 13 (thresholds above the bias) leaves
    # the bias, the DC bin and eq. 12 remove it; the error left is the FFT's periodic-wrap of
    # a signal whose ends are both zero: tiny.
    fs = 100.0
    t = np.arange(401) / fs
    a = np.zeros_like(t)
    inside = (t >= 1.0) & (t <= 3.0)
    a[inside] = _move(t[inside])[2]
    vel, pos = paper_integrate(t, a + 0.02, fs, a_limit=0.01)
    # 1 mm: the trapezoid-free spectral integral of a 100 Hz sampled smooth move
    assert pos[-1] == pytest.approx(0.3, abs=1e-3)
    _, naive = naive_integrate(t, a + 0.02)
    assert abs(naive[-1] - 0.3) > 0.1  # the bias ruins the naive double integral (0.16 m)


def test_stages_have_the_shape_of_the_input():
    fs = 100.0
    t = np.arange(300) / fs
    acc = np.zeros((300, 3))
    s = paper_stages(t, acc, fs)
    for arr in (s.raw_vel, s.raw_pos, s.poly_vel, s.poly_pos, s.vel, s.pos):
        assert arr.shape == (300, 3)
        assert np.all(arr == 0)
