"""Time offset by cross-correlation (preprocessing.time_offset), on signals with known shifts."""

import numpy as np
import pytest

from limbtrack.preprocessing.time_offset import estimate_time_offset, grid_acceleration, parabolic_vertex, resample_on_grid


def _smooth_signal(seed: int, duration: float = 12.0, fs: float = 200.0):
    """A random band-limited signal f(t) (content below ~1 Hz), as a callable on any times."""
    rng = np.random.default_rng(seed)
    freqs = rng.uniform(0.1, 1.0, 12)
    phases = rng.uniform(0, 2 * np.pi, 12)
    amps = rng.uniform(0.5, 1.0, 12)
    return lambda t: np.sum(amps[:, None] * np.sin(2 * np.pi * freqs[:, None] * np.asarray(t)[None, :] + phases[:, None]), axis=0)


def test_parabolic_vertex_of_an_exact_parabola():
    # y = -(x - 0.3)^2 sampled at -1, 0, 1: the vertex is at 0.3 exactly
    y = [-(x - 0.3) ** 2 for x in (-1, 0, 1)]
    assert parabolic_vertex(*y) == pytest.approx(0.3, abs=1e-12)
    assert parabolic_vertex(0.0, 0.0, 0.0) == 0.0  # flat: no interior maximum


@pytest.mark.parametrize("offset", [0.1234, -0.4567, 0.0])
def test_recovers_a_known_sub_step_offset(offset):
    f = _smooth_signal(1)
    t_a = np.arange(0, 12, 1 / 30)          # a 30 Hz stream
    t_b = np.arange(0.003, 12, 1 / 100)     # a 100 Hz stream on another clock
    x_a, x_b = f(t_a), 2.5 * f(t_b + offset)  # b stamps an event 'offset' s earlier; any scale
    fit = estimate_time_offset(t_a, x_a, t_b, x_b, max_lag=1.0, dt=0.01)
    # 1 ms = a tenth of the 10 ms grid step: the parabolic refinement must resolve sub-step shifts
    # of noise-free smooth signals at least this well (the only error is linear interpolation)
    assert fit.offset == pytest.approx(offset, abs=1e-3)
    assert fit.reliable and fit.peak > 0.99


def test_noisy_signals_with_gaps_still_within_5_ms():
    f = _smooth_signal(2)
    rng = np.random.default_rng(3)
    t_a = np.arange(0, 12, 1 / 30)
    x_a = f(t_a) + rng.normal(0, 0.3, t_a.size)
    x_a[100:110] = np.nan                   # a dropout in the reference stream
    t_b = np.arange(0, 12, 1 / 100)
    x_b = f(t_b + 0.0871) + rng.normal(0, 0.3, t_b.size)
    fit = estimate_time_offset(t_a, x_a, t_b, x_b, max_lag=1.0, dt=0.01, cutoff=1.5)
    # 5 ms: the calibration target; noise of 0.3 against a signal of RMS ~2 at 1.5 Hz bandwidth
    assert fit.offset == pytest.approx(0.0871, abs=5e-3)
    assert fit.reliable


def test_periodic_signal_is_flagged_ambiguous():
    # a pure 1 Hz sine repeats every 1 s: lags 1 s apart fit equally well within a ±1.5 s search
    t = np.arange(0, 12, 0.01)
    fit = estimate_time_offset(t, np.sin(2 * np.pi * t), t, np.sin(2 * np.pi * (t + 0.2)), max_lag=1.5, cutoff=None)
    assert not fit.reliable
    assert any("ambiguous" in p for p in fit.problems)


def test_unrelated_signals_are_flagged():
    rng = np.random.default_rng(4)
    t = np.arange(0, 12, 0.01)
    fit = estimate_time_offset(t, rng.normal(size=t.size), t, rng.normal(size=t.size), cutoff=1.0)
    assert not fit.reliable
    assert fit.peak < 0.5


def test_offset_outside_the_search_is_flagged_at_edge():
    f = _smooth_signal(5)
    t = np.arange(0, 12, 0.01)
    fit = estimate_time_offset(t, f(t), t, f(t + 0.8), max_lag=0.3, cutoff=None)
    assert fit.at_edge and not fit.reliable


def test_disjoint_streams_raise():
    t = np.arange(0, 5, 0.01)
    with pytest.raises(ValueError, match="overlap"):
        estimate_time_offset(t, np.sin(t), t + 100.0, np.sin(t), max_lag=1.0)


def test_inputs_are_not_modified():
    f = _smooth_signal(6)
    t = np.arange(0, 12, 0.01)
    x = f(t)
    x[5] = np.nan
    before = x.copy()
    estimate_time_offset(t, x, t, f(t + 0.05))
    np.testing.assert_array_equal(x, before)


def test_grid_acceleration_of_a_bump_and_gap_guard():
    # a reach that starts and ends at rest: p(t) = A exp(-u^2 / 2), u = (t - 6) / s, with
    # p'' = A (u^2 - 1) exp(-u^2 / 2) / s^2; its spectrum (width 1 / (2 pi s) = 0.16 Hz) lies
    # far below the 1 Hz cutoff
    t = np.arange(0, 12, 1 / 30)
    amp, width = 0.3, 1.0
    pos = np.zeros((t.size, 3))
    pos[:, 1] = amp * np.exp(-0.5 * ((t - 6) / width) ** 2)
    pos[90:96] = np.nan                      # a 0.2 s gap at 3 s, on the rising slope
    g = grid_acceleration(t, pos, 0.01, 1.0)
    good = g.valid
    assert good.sum() > 600  # 12 s at 100 Hz minus 2 s of ends and 2.2 s around the gap
    u = (g.t[good] - 6) / width
    expected = amp * (u**2 - 1) * np.exp(-0.5 * u**2) / width**2
    # 1 % of the 0.3 m/s² peak: the linear interpolation of 30 Hz samples bridging the gap,
    # spread by the filter past the 1 s guard, is what remains (measured 0.08 %)
    np.testing.assert_allclose(g.values[good, 1], expected, atol=0.01 * amp / width**2)
    # within 1/cutoff = 1 s of the gap's ends nothing is valid
    assert not np.any(good & (g.t > 2.0) & (g.t < 4.2))


def test_resample_marks_long_gaps_invalid():
    t = np.arange(0, 2, 0.1)
    x = np.arange(t.size, dtype=float)
    x[5:12] = np.nan                          # 0.7 s gap
    g = resample_on_grid(t, x, 0.01)
    assert not g.valid[(g.t > 0.6) & (g.t < 1.0)].any()
    np.testing.assert_allclose(g.values[g.t <= 0.4 + 1e-9], g.t[g.t <= 0.4 + 1e-9] * 10, atol=1e-9)
