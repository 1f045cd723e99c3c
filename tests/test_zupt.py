"""ZUPT integration against closed-form moves, its edge rules, and the streaming form."""

import numpy as np
import pytest

from limbtrack.preprocessing.zupt import StreamingZupt, rest_intervals, zupt_integrate

FS = 100.0
G = 9.81


def _min_jerk(t, t0, dur, dist):
    """Minimum-jerk move of ``dist`` (3,) m starting at ``t0`` for ``dur`` s: (pos, vel, acc)."""
    tau = np.clip((t - t0) / dur, 0, 1)[:, None]
    inside = ((t >= t0) & (t <= t0 + dur))[:, None]
    pos = dist * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    vel = inside * dist / dur * (30 * tau**2 - 60 * tau**3 + 30 * tau**4)
    acc = inside * dist / dur**2 * (60 * tau - 180 * tau**2 + 120 * tau**3)
    return pos, vel, acc


def _two_moves(n=700):
    t = np.arange(n) / FS
    p1, v1, a1 = _min_jerk(t, 1.0, 1.5, np.array([0.3, 0.0, 0.0]))
    p2, v2, a2 = _min_jerk(t, 4.0, 1.5, np.array([0.0, -0.2, 0.1]))
    rest = ((t < 1.0) | ((t > 2.5) & (t < 4.0)) | (t > 5.5))
    return t, p1 + p2, v1 + v2, a1 + a2, rest


def test_rest_intervals():
    np.testing.assert_array_equal(rest_intervals(np.array([1, 1, 0, 0, 1, 0, 1], bool)), [[0, 2], [4, 5], [6, 7]])
    assert rest_intervals(np.zeros(4, bool)).shape == (0, 2)


def test_constant_bias_is_removed_exactly():
    t, pos, vel, acc, rest = _two_moves()
    v_est, p_est = zupt_integrate(t, acc + np.array([0.05, -0.03, 0.02]), rest)
    # tolerance 0.1 mm: trapezoid integration of a 1.5 s minimum-jerk move sampled at 100 Hz
    np.testing.assert_allclose(p_est, pos, atol=1e-4)
    np.testing.assert_allclose(v_est, vel, atol=1e-3)


def test_bias_that_changes_between_rests_is_interpolated():
    t, pos, _, acc, rest = _two_moves()
    bias = 0.05 * t[:, None] * np.array([1.0, 0.5, -0.5]) / t[-1]  # linear in time
    _, p_est = zupt_integrate(t, acc + bias, rest)
    # the rest means sample the linear bias at the rest centres, the interpolation between them
    # is exact for a linear bias; 0.1 mm as above
    np.testing.assert_allclose(p_est, pos, atol=1e-4)


def test_recording_that_starts_and_ends_in_motion():
    t, pos, _, acc, rest = _two_moves()
    cut = slice(150, 520)  # from mid-first-move to mid-second-move
    _, p_est = zupt_integrate(t[cut], acc[cut], rest[cut])
    # the edges are dead-reckoned from the adjacent rest (backwards at the start): exact for a
    # bias-free signal up to the trapezoid error (0.1 mm)
    np.testing.assert_allclose(p_est, pos[cut] - pos[cut][0], atol=1e-4)
    assert not rest[cut][0] and not rest[cut][-1]


def test_no_rest_raises():
    t = np.arange(100) / FS
    with pytest.raises(ValueError, match="no rest"):
        zupt_integrate(t, np.zeros((100, 3)), np.zeros(100, bool))


def test_bad_shapes_raise():
    t = np.arange(10) / FS
    with pytest.raises(ValueError, match="lin_acc"):
        zupt_integrate(t, np.zeros((10, 2)), np.ones(10, bool))
    with pytest.raises(ValueError, match="rest"):
        zupt_integrate(t, np.zeros((10, 3)), np.ones(9, bool))


def test_streaming_matches_batch_at_rests_with_bounded_delay():
    t, pos, _, acc, _ = _two_moves()
    rng = np.random.default_rng(0)
    bias = np.array([0.02, -0.01, 0.03])
    lin = acc + bias + rng.normal(0, 0.005, acc.shape)
    body_acc = lin + np.array([0.0, 0.0, G])  # flat sensor: body = earth axes
    gyr = rng.normal(0, 0.001, acc.shape)
    stream = StreamingZupt(FS)
    out = [stream.update(ti, a, w, la) for ti, a, w, la in zip(t, body_acc, gyr, lin)]
    assert out[: stream.delay] == [None] * stream.delay
    emitted = [o for o in out if o is not None] + stream.flush()
    assert len(emitted) == t.size
    np.testing.assert_array_equal([e[0] for e in emitted], t)  # in order, one per sample
    p_stream = np.array([e[1] for e in emitted])
    # the batch form on the same rests (the stream's own decisions)
    from limbtrack.preprocessing.zero_velocity import detect_zero_velocity

    rest = detect_zero_velocity(body_acc, gyr, FS, gyro_bias=np.zeros(3))
    _, p_batch = zupt_integrate(t, lin, rest)
    runs = rest_intervals(rest)
    assert runs.shape[0] == 3
    for a, b in runs[1:]:
        # at rests both hold the drift-corrected endpoint; they differ by the batch form's bias
        # interpolation and the noise in the two rest means: 1 mm
        np.testing.assert_allclose(p_stream[a:b], p_batch[a:b], atol=1e-3)
        np.testing.assert_allclose(p_batch[a], pos[a], atol=3e-3)  # and both near the truth (3 mm)
