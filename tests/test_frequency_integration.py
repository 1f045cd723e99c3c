"""Frequency-domain double integration (paper eq. 3-6) against closed-form integrals."""

import numpy as np
import pytest

from limbtrack.preprocessing.frequency_integration import band_pass, frequency_integrate

FS = 100.0
N = 1000  # 10 s: bin spacing 0.1 Hz


def test_sinusoid_integrates_in_closed_form():
    # a = A sin(ωt) on whole periods: v = -A/ω cos(ωt), s = -A/ω² sin(ωt) (both zero-mean)
    t = np.arange(N) / FS
    w = 2 * np.pi * 1.3  # 13 bins: exactly periodic over the record
    acc = 2.0 * np.sin(w * t)
    v, s = frequency_integrate(acc, FS)
    # tolerance: FFT round-off only (1e-12 of the 1.5 m/s amplitude)
    np.testing.assert_allclose(v, -2.0 / w * np.cos(w * t), atol=1e-12)
    np.testing.assert_allclose(s, -2.0 / w**2 * np.sin(w * t), atol=1e-12)


def test_band_pass_removes_components_outside_the_band():
    t = np.arange(N) / FS
    w_in, w_out = 2 * np.pi * 1.0, 2 * np.pi * 20.0
    acc = np.stack([np.sin(w_in * t) + np.sin(w_out * t), np.cos(w_in * t)], axis=1)
    v, s = frequency_integrate(acc, FS, f_min=0.5, f_max=5.0)
    # the 20 Hz term is cut by H(k) (eq. 6); only the 1 Hz term is integrated (round-off tolerance)
    np.testing.assert_allclose(s[:, 0], -np.sin(w_in * t) / w_in**2, atol=1e-12)
    np.testing.assert_allclose(v[:, 1], np.sin(w_in * t) / w_in, atol=1e-12)


def test_constant_bias_falls_in_the_dc_bin_and_is_removed():
    t = np.arange(N) / FS
    w = 2 * np.pi * 0.5
    v, s = frequency_integrate(np.sin(w * t) + 0.3, FS)
    v0, s0 = frequency_integrate(np.sin(w * t), FS)
    np.testing.assert_allclose(v, v0, atol=1e-12)  # DC has no integral: H(0) = 0
    np.testing.assert_allclose(s, s0, atol=1e-12)


def test_band_pass_mask():
    h = band_pass(N, FS, f_min=1.0, f_max=2.0)
    freq = np.arange(N // 2 + 1) * FS / N
    assert h.shape == (N // 2 + 1,)
    assert np.array_equal(h == 1, (freq >= 1.0 - 1e-9) & (freq <= 2.0 + 1e-9))
    assert band_pass(N, FS)[0] == 0 and band_pass(N, FS)[1:].all()


@pytest.mark.parametrize(
    "n, kwargs, message",
    [
        (5, {}, "too short"),
        (100, {"f_min": 0.2}, "record at least 5 s"),  # 1 s resolves only 1 Hz
        (1000, {"f_min": 3.0, "f_max": 2.0}, "f_min <= f_max"),
        (1000, {"f_min": 1.01, "f_max": 1.05}, "no frequency bin"),
    ],
)
def test_bad_band_or_too_short_raises(n, kwargs, message):
    with pytest.raises(ValueError, match=message):
        frequency_integrate(np.zeros(n), FS, **kwargs)


def test_input_not_modified():
    acc = np.sin(np.arange(N) / FS)
    before = acc.copy()
    frequency_integrate(acc, FS)
    assert np.array_equal(acc, before)
