"""Rate alignment, paper eq. 17: batch and event-triggered forms against hand-derived values."""

import numpy as np
import pytest

from limbtrack.preprocessing.rate_alignment import StreamingAligner, align_rates, interpolate_between


def test_eq17_hand_case():
    # t1=0, t3=0.01, t2=0.004: weight of x3 is 0.4, so 10*0.6 + 20*0.4 = 14; 1e-12 allows rounding
    assert interpolate_between(0.0, np.array([10.0]), 0.01, np.array([20.0]), 0.004)[0] == pytest.approx(14.0, abs=1e-12)


def test_batch_reproduces_a_linear_signal_exactly():
    # eq. 17 is exact for a straight line; 1e-12 m allows float rounding only
    t_fast = np.arange(0, 1.0, 0.01)
    x = np.stack([2.0 * t_fast + 1.0, -t_fast], axis=1)
    t_slow = np.arange(0.005, 0.98, 1 / 30)
    out = align_rates(t_fast, x, t_slow)
    np.testing.assert_allclose(out, np.stack([2.0 * t_slow + 1.0, -t_slow], axis=1), atol=1e-12)


def test_batch_outside_span_is_nan_and_exact_hits_take_the_sample():
    t_fast = np.array([0.0, 1.0, 2.0])
    x = np.array([0.0, 5.0, 7.0])
    out = align_rates(t_fast, x, np.array([-0.5, 1.0, 1.5, 2.5]))
    assert np.isnan(out[0]) and np.isnan(out[3])
    assert out[1] == 5.0 and out[2] == pytest.approx(6.0, abs=1e-12)


def test_streaming_equals_batch_and_records_the_wait():
    rng = np.random.default_rng(0)
    t_fast = np.cumsum(rng.uniform(0.008, 0.012, 200))
    x = np.stack([np.sin(t_fast), np.cos(3 * t_fast)], axis=1)
    t_slow = np.arange(t_fast[0] + 0.001, t_fast[-1], 1 / 30)
    batch = align_rates(t_fast, x, t_slow)
    aligner = StreamingAligner()
    released = []
    events = sorted([(t, 0, i) for i, t in enumerate(t_fast)] + [(t, 1, j) for j, t in enumerate(t_slow)])
    for t, kind, i in events:
        released += aligner.push_fast(t, x[i]) if kind == 0 else aligner.push_slow(t, i)
    assert [s.payload for s in released] == list(range(t_slow.size))
    # the same arithmetic in both forms; 1e-12 allows rounding differences only
    np.testing.assert_allclose(np.array([s.fast for s in released]), batch, atol=1e-12)
    waits = np.array([s.wait for s in released])
    # each slow sample waits for the next fast sample only: never more than the longest fast interval
    assert waits.min() >= 0 and waits.max() <= np.diff(t_fast).max() + 1e-12


def test_streaming_late_slow_sample_released_at_once_and_early_one_dropped():
    a = StreamingAligner()
    assert a.push_slow(-1.0, "early") == []
    assert a.dropped_ == 1
    a.push_fast(0.0, [0.0])
    a.push_fast(1.0, [10.0])
    (s,) = a.push_slow(0.25, "late")
    assert s.fast[0] == pytest.approx(2.5, abs=1e-12) and s.wait == 0.0


@pytest.mark.parametrize("bad", [np.array([0.0, 0.0, 1.0]), np.array([0.0, 2.0, 1.0])])
def test_batch_rejects_times_not_increasing(bad):
    with pytest.raises(ValueError, match="increase strictly"):
        align_rates(bad, np.zeros(3), np.array([0.5]))


def test_batch_rejects_nan_and_wrong_shape():
    with pytest.raises(ValueError, match="NaN"):
        align_rates(np.array([0.0, 1.0]), np.array([0.0, np.nan]), np.array([0.5]))
    with pytest.raises(ValueError, match="shape"):
        align_rates(np.array([0.0, 1.0]), np.zeros((3, 2)), np.array([0.5]))


def test_streaming_rejects_time_going_backwards_and_nan():
    a = StreamingAligner()
    a.push_fast(1.0, [0.0])
    with pytest.raises(ValueError, match="backwards"):
        a.push_fast(0.5, [0.0])
    a.push_slow(1.2)
    with pytest.raises(ValueError, match="backwards"):
        a.push_slow(1.1)
    with pytest.raises(ValueError, match="NaN"):
        a.push_fast(2.0, [np.nan])


def test_caller_arrays_not_modified():
    t_fast, x, t_slow = np.array([0.0, 1.0]), np.array([[0.0], [1.0]]), np.array([0.5])
    copies = [a.copy() for a in (t_fast, x, t_slow)]
    align_rates(t_fast, x, t_slow)
    for a, c in zip((t_fast, x, t_slow), copies):
        np.testing.assert_array_equal(a, c)
