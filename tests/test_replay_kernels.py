"""The streaming rest detectors' plain-Python hysteresis is the batch form's numba kernel, bit for bit,
and the live pipeline starts without numba, pandas' plotting or matplotlib."""

import subprocess
import sys

import numpy as np
import pytest

from limbtrack.preprocessing.zero_velocity import (
    HysteresisState,
    ZeroVelocityParams,
    estimate_rest_reference,
    hysteresis_settings,
    window_sums,
)
from limbtrack.preprocessing.zero_velocity_kernels import hysteresis, hysteresis_step
from limbtrack.sensors.loaders import broad_trial_path, load_broad_trial, load_utd_mhad_trial


def _streams():
    """Real IMU streams with rests, long motions and fast turns: a UTD-MHAD trial (50 Hz, no rest)
    and 60 s of BROAD trial 21 (285.7 Hz, fast combined rotation and translation)."""
    imu, _ = load_utd_mhad_trial("a9_s1_t1")
    yield np.asarray(imu.acc), np.asarray(imu.gyr), float(imu.fs)
    trial = load_broad_trial(broad_trial_path(21))
    n = int(60 * trial.fs)
    yield np.asarray(trial.imu.acc)[:n], np.asarray(trial.imu.gyr)[:n], float(trial.fs)


@pytest.mark.parametrize("stream", list(_streams()), ids=["utd-a9_s1_t1", "broad-21"])
def test_the_python_step_is_the_numba_kernel_bit_for_bit(stream):
    acc, gyr, fs = stream
    params = ZeroVelocityParams()
    bias = estimate_rest_reference(acc, gyr, fs)[1]
    rate = np.ascontiguousarray(gyr - bias)
    s1, s2, g2, count = window_sums(acc, rate, params.half_window(fs))
    dt = np.full(acc.shape[0], 1.0 / fs)
    settings = hysteresis_settings(fs, params)
    kernel_state, python_state = np.zeros(11), HysteresisState()
    decisions = []
    for i in range(count.size):
        k = hysteresis_step(kernel_state, s1[i], s2[i], g2[i], count[i], rate[i], dt[i], *settings)
        p = python_state.step(s1[i], float(s2[i]), float(g2[i]), float(count[i]), rate[i], float(dt[i]), *settings)
        assert k == p
        np.testing.assert_array_equal(python_state.as_array(), kernel_state)  # every bit of the state
        decisions.append(p)
    decisions = np.array(decisions)
    np.testing.assert_array_equal(decisions, hysteresis(s1, s2, g2, count, rate, dt, *settings))
    assert 0 < decisions.sum() < decisions.size or fs < 100  # BROAD has rests and motion: both branches run


def test_the_live_pipeline_imports_neither_numba_nor_matplotlib():
    code = ("import sys, limbtrack.tracking, limbtrack.evaluation.fusion_runner, limbtrack.evaluation.commands.live; "
            "print(sorted(m for m in ('numba', 'matplotlib', 'cv2') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
