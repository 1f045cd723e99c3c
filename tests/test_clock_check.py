"""IMU stamp gaps: a loss of samples or a jump of the IMU's clock (limbtrack.tracking.clock_check).

The hand-built case: a wrist moving on two sines (0.8 and 1.1 Hz, 0.15 m and 0.10 m), its exact
linear acceleration as the IMU at 100 Hz, and a Kinect at 30 Hz seeing the position with 3 mm
white noise (seeded). At 3 s the IMU's stamps step 0.25 s: either the samples of [3, 3.25) are
lost, or none is and every later stamp is 0.25 s ahead (the harness's ``imu-clock-jump``).
"""

import numpy as np
import pytest

from limbtrack.sensors.calibration_file import Calibration
from limbtrack.tracking import LiveTracker
from limbtrack.tracking.clock_check import ClockJumpTest

FS, KINECT_FS, JUMP, T_FAULT = 100.0, 30.0, 0.25, 3.0
P0 = np.array([0.1, 0.2, 2.0])
AMP = np.array([0.15, 0.10, 0.0])
W = 2 * np.pi * np.array([0.8, 1.1, 1.0])


def position(t):
    return P0 + AMP * np.sin(np.outer(np.atleast_1d(t), W))


def acceleration(t):
    return -AMP * W ** 2 * np.sin(np.outer(np.atleast_1d(t), W))


def _events(fault, t_end=8.0, still=False, seed=0):
    """(stamp, kind, payload) in stamp order; kind 0 IMU (lin_acc), 1 Kinect (position)."""
    t_true = np.arange(int(t_end * FS)) / FS
    stamps = t_true.copy()
    keep = np.ones(t_true.size, dtype=bool)
    if fault == "jump":
        stamps[t_true >= T_FAULT] += JUMP
    elif fault == "loss":
        keep = ~((t_true >= T_FAULT) & (t_true < T_FAULT + JUMP))
    acc = np.zeros((t_true.size, 3)) if still else acceleration(t_true)
    ev = [(float(s), 0, a) for s, a, k in zip(stamps, acc, keep) if k]
    tk = np.arange(int(t_end * KINECT_FS)) / KINECT_FS + 1e-4
    pk = np.tile(P0, (tk.size, 1)) if still else position(tk)
    pk = pk + np.random.default_rng(seed).normal(0.0, 0.003, pk.shape)
    ev += [(float(t), 1, p) for t, p in zip(tk, pk)]
    return sorted(ev, key=lambda e: (e[0], e[1]))


def _push(tracker, events):
    out = []
    for t, kind, p in events:
        out += tracker.push_imu_linear(t, p, rest=False) if kind == 0 else tracker.push_kinect(t, p, 2)
    return out


def _tracker(**kw):
    return LiveTracker(Calibration.given(fs=FS), estimator="robust", **kw)


def _decide(fault, still=False):
    """Feed the test as the tracker does (frames before the gap given at its start, then IMU
    steps and Kinect frames in stamp order); (shift, the IMU stamp at the decision)."""
    ev = _events(fault, still=still)
    gap_end = T_FAULT + JUMP
    frames = [(t, p) for t, k, p in ev if k == 1 and t < gap_end]
    test = ClockJumpTest(gap_end, JUMP, frames)
    newest = gap_end
    for t, kind, p in ev:
        if t < gap_end or (kind == 1 and t < gap_end):
            continue
        if kind == 0:
            test.add_imu(t, p)
            newest = t
        elif test.add_kinect(t, p) is not None:
            return test.shift, newest
    return test.shift, newest


def test_a_clock_jump_is_found_within_a_second_of_motion():
    shift, at = _decide("jump")
    assert shift == pytest.approx(JUMP)
    assert at - (T_FAULT + JUMP) < 1.0


def test_a_loss_keeps_the_stamps():
    shift, at = _decide("loss")
    assert shift == 0.0
    assert at - (T_FAULT + JUMP) < 1.0


def test_a_still_arm_decides_nothing_until_the_window_is_spent():
    # both fits see the Kinect's noise only; the residual ratio stays near 1 (an F statistic with
    # 18 or more degrees of freedom per fit: a ratio of 4 by chance is about 0.25 % per look)
    shift, at = _decide("jump", still=True)
    assert shift == 0.0
    assert at - (T_FAULT + JUMP) >= 3.0 - 0.02  # the max_window, to one IMU period


def _error_after(out, t0):
    keep = [s for s in out if s.t > t0]
    t = np.array([s.t for s in keep])
    p = np.array([s.position for s in keep])
    return float(np.sqrt(np.mean(np.sum((p - position(t)) ** 2, axis=1))))


def test_the_tracker_takes_the_jump_off_the_imu():
    checked = _tracker()
    out = _push(checked, _events("jump")) + checked.flush()
    assert (checked.stats.clock_tests, checked.stats.clock_shifts) == (1, 1)
    assert checked.stats.clock_shift_s == pytest.approx(JUMP, abs=1e-9)
    assert np.all(np.diff([s.t for s in out]) >= 0)  # the outputs pause, they never go back
    unchecked = _tracker(check_clock=False)
    out_unchecked = _push(unchecked, _events("jump")) + unchecked.flush()
    # from 1.5 s after the jump on: within the Kinect's noise with the test (3 mm white at 30 Hz;
    # 6 mm leaves room for the filter's own lag), several times worse with the IMU 0.25 s behind
    assert _error_after(out, T_FAULT + 1.5) < 0.006
    assert _error_after(out_unchecked, T_FAULT + 1.5) > 3 * _error_after(out, T_FAULT + 1.5)


def test_the_tracker_keeps_the_stamps_after_a_loss():
    tracker = _tracker()
    out = _push(tracker, _events("loss")) + tracker.flush()
    assert (tracker.stats.clock_tests, tracker.stats.clock_shifts) == (1, 0)
    assert _error_after(out, T_FAULT + 1.5) < 0.006


@pytest.mark.parametrize("t_cut", [3.6, 4.5])
def test_the_clock_test_is_causal(t_cut):
    """Inputs cut at t_cut (during the test, after its decision): every output the pushes released
    is the full run's, bit for bit."""
    events = _events("jump")
    full = _push(_tracker(), events)
    cut = _push(_tracker(), [e for e in events if e[0] < t_cut])
    assert len(cut) > 0 and len(cut) < len(full)
    for a, b in zip(cut, full):
        assert a.t == b.t and a.source == b.source
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_array_equal(a.cov, b.cov)
