"""Zero-velocity detection: SHOE with a carried reference, hysteresis, run filters; batch = streaming."""

import numpy as np
import pytest

from limbtrack.preprocessing.zero_velocity import ZeroVelocityDetector, detect_zero_velocity, estimate_rest_reference
from limbtrack.preprocessing.zupt import rest_intervals

FS = 100.0
G = 9.81


def _recording(seed=0, n=1200, moves=((300, 500), (800, 1000)), lin=0.5, start_moving=False):
    """Flat still sensor (gravity on +z, noise σ 0.01 m/s², 0.002 rad/s, gyro bias 0.03 rad/s)
    with pure translations: horizontal acceleration bumps of peak ``lin`` m/s², no rotation."""
    rng = np.random.default_rng(seed)
    acc = np.tile([0.0, 0.0, G], (n, 1)) + rng.normal(0, 0.01, (n, 3))
    gyr = 0.03 + rng.normal(0, 0.002, (n, 3))
    if start_moving:
        moves = ((0, 150),) + tuple(moves)
    for a, b in moves:
        phase = np.linspace(0, 2 * np.pi, b - a)
        acc[a:b, 0] += lin * np.sin(phase)  # accelerate then decelerate: rest-to-rest
    return acc, gyr, moves


def test_pure_translation_is_motion_and_rests_are_found():
    acc, gyr, moves = _recording()
    rest = detect_zero_velocity(acc, gyr, FS)
    runs = rest_intervals(rest)
    assert runs.shape[0] == 3
    for a, b in moves:
        # no sample of a move is called rest, the sine's zero crossing at mid-move included, except
        # at most 5 samples at each end, where |a| < 0.08 m/s² is within the still sensor's noise
        assert not rest[a + 5 : b - 5].any()
    # rest boundaries within 5 samples of the true ones (the noise-level ends above) and at most
    # 25 samples (window + margin + hysteresis, 0.25 s) early or late
    assert runs[0, 0] == 0 and runs[-1, 1] == len(rest)
    assert 300 - 25 <= runs[0, 1] <= 305 and 495 <= runs[1, 0] <= 500 + 25


def test_batch_and_streaming_make_the_same_decisions():
    acc, gyr, _ = _recording(seed=3, start_moving=True)
    _, bias = estimate_rest_reference(acc, gyr, FS)
    batch = detect_zero_velocity(acc, gyr, FS, gyro_bias=bias)
    det = ZeroVelocityDetector(FS, gyro_bias=bias)
    out = [det.update(a, w) for a, w in zip(acc, gyr)]
    assert out[: det.delay] == [None] * det.delay  # bounded, fixed delay
    assert all(o is not None for o in out[det.delay :])
    stream = np.array([o for o in out if o is not None] + det.flush())
    np.testing.assert_array_equal(stream, batch)
    # delay: half window (5) + min_motion-1 (4) + min_rest-1 (39) + margin (5) samples at 100 Hz
    assert det.delay == 53


def test_recording_that_starts_in_motion_gets_no_invented_rest():
    acc, gyr, _ = _recording(start_moving=True)
    rest = detect_zero_velocity(acc, gyr, FS)
    assert not rest[:150].any()


def test_no_rest_at_all():
    rng = np.random.default_rng(1)
    n = 600
    acc = np.tile([0.0, 0.0, G], (n, 1)) + rng.normal(0, 1.0, (n, 3))  # shaking throughout
    gyr = rng.normal(0, 1.0, (n, 3))
    assert not detect_zero_velocity(acc, gyr, FS).any()
    assert estimate_rest_reference(acc, gyr, FS)[0] == pytest.approx(9.80665)  # falls back to the default


def test_estimate_rest_reference_finds_gravity_and_gyro_bias():
    acc, gyr, _ = _recording()
    g, bias = estimate_rest_reference(acc, gyr, FS)
    assert g == pytest.approx(G, abs=2e-3)  # noise 0.01/√11 per window, median of many windows
    np.testing.assert_allclose(bias, 0.03, atol=1e-3)


@pytest.mark.parametrize("kwargs", [{"threshold": -1.0}, {"exit_ratio": 0.5}, {"min_rest": -1.0}])
def test_bad_parameters_raise(kwargs):
    acc, gyr, _ = _recording(n=200, moves=())
    with pytest.raises(ValueError):
        detect_zero_velocity(acc, gyr, FS, **kwargs)


def test_bad_shapes_raise():
    with pytest.raises(ValueError, match="acc"):
        detect_zero_velocity(np.zeros((10, 2)), np.zeros((10, 2)), FS)
    with pytest.raises(ValueError, match="gyr"):
        detect_zero_velocity(np.zeros((10, 3)), np.zeros((9, 3)), FS)


def test_zero_lag_detector_decides_each_sample_from_the_past_only():
    """The live pipeline's detector: a decision per sample at once, never changed by later samples,
    rest only after ``min_rest`` of quiet, and no rest inside a move but at its gentle start."""
    from limbtrack.preprocessing.zero_velocity import ZeroLagRestDetector

    acc, gyr, moves = _recording(seed=5)
    _, bias = estimate_rest_reference(acc, gyr, FS)
    det = ZeroLagRestDetector(FS, gyro_bias=bias)
    assert det.delay == 0
    live = np.array([det.update(a, w) for a, w in zip(acc, gyr)])
    assert det.flush() == []
    cut = ZeroLagRestDetector(FS, gyro_bias=bias)
    np.testing.assert_array_equal([cut.update(a, w) for a, w in zip(acc[:640], gyr[:640])], live[:640])
    runs = rest_intervals(live)
    assert runs.shape[0] == 3
    # each rest begins min_rest (40 samples) after the batch rest's quiet begins, within 10 samples
    batch = rest_intervals(detect_zero_velocity(acc, gyr, FS, gyro_bias=bias))
    for (a_live, _), (a_batch, _) in zip(runs, batch):
        start = 0 if a_batch == 0 else a_batch - 5  # the batch form trims 5 margin samples off a rest's start
        assert start + 40 - 10 <= a_live <= start + 40 + 10
    for a, b in moves:
        # the rest ends within 15 samples of the move's start: the trailing window fills with motion
        # while the bump rises from 0 (|a| = 0.5 sin(2 pi 15/200) = 0.23 m/s² there; the velocity
        # zeroed is at most A w t²/2 = 0.018 m/s), which the batch form trims with its look-ahead
        assert not live[a + 15: b].any()
        assert live[a - 20: a].all()  # still samples just before a move are rest
