"""Compiled (numba) kernels of the batch zero-velocity detector (``zero_velocity.detect_zero_velocity``).

Kept apart so that the streaming detectors, which step ``zero_velocity.HysteresisState`` in plain
Python with the same arithmetic in the same order (``tests/test_replay_kernels.py`` checks the
two bit for bit), do not import numba: the live pipeline starts without it.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def hysteresis_step(state, s1, s2, g2, count, rate, dt, sig_a2, sig_g2, enter, leave, recover_len, recover_after,
          recover_rotation):  # pragma: no cover - compiled
    """One sample of the reference-carrying hysteresis (module docstring, step 1).

    ``state`` (11,) float, updated in place:
    [rest, quiet_run, ref_count, u (3), ref_sum (3), motion_run, rotation since the last rest].
    ``s1`` (3,), ``s2``, ``g2``, ``count``: the sample's window sums; ``rate`` (3,) its
    bias-corrected angular rate (rad/s); ``dt`` (s) since the previous sample. Returns rest.
    """
    u = state[3:6]
    if state[2] == 0.0:  # no reference yet: the window's own mean (the test is then SHOE's)
        for k in range(3):
            u[k] = s1[k] / count
    elif state[0] == 0.0:  # in motion: carry the reference with the gyroscope, du/dt = -ω × u
        size = np.sqrt(u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
        c0 = rate[1] * u[2] - rate[2] * u[1]
        c1 = rate[2] * u[0] - rate[0] * u[2]
        c2 = rate[0] * u[1] - rate[1] * u[0]
        u[0] -= dt * c0
        u[1] -= dt * c1
        u[2] -= dt * c2
        state[10] += dt * np.sqrt(rate[0] ** 2 + rate[1] ** 2 + rate[2] ** 2)
        norm = np.sqrt(u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
        for k in range(3):
            u[k] *= size / norm
    gyro_term = g2 / sig_g2
    norm_s1_sq = s1[0] ** 2 + s1[1] ** 2 + s1[2] ** 2
    shoe = ((s2 - norm_s1_sq / count) / sig_a2 + gyro_term) / count
    uu = u[0] ** 2 + u[1] ** 2 + u[2] ** 2
    ref = ((s2 - 2.0 * (u[0] * s1[0] + u[1] * s1[1] + u[2] * s1[2]) + count * uu) / sig_a2 + gyro_term) / count
    state[1] = state[1] + 1.0 if shoe < enter else 0.0
    state[9] = 0.0 if state[0] == 1.0 else state[9] + 1.0
    if state[0] == 1.0:
        if ref >= leave:
            state[0] = 0.0
    elif ref < enter or (state[1] >= recover_len and (state[9] >= recover_after or state[10] >= recover_rotation)):
        state[0] = 1.0
        state[2] = 0.0
        state[10] = 0.0
        for k in range(3):
            state[6 + k] = 0.0
    if state[0] == 1.0:  # the reference is the mean specific force over this rest
        state[2] += 1.0
        for k in range(3):
            state[6 + k] += s1[k] / count
            u[k] = state[6 + k] / state[2]
    return state[0] == 1.0


@njit(cache=True)
def hysteresis(s1, s2, g2, count, rate, dt, sig_a2, sig_g2, enter, leave, recover_len, recover_after,
                recover_rotation):  # pragma: no cover - compiled
    state = np.zeros(11)
    out = np.zeros(count.size, dtype=np.bool_)
    for i in range(count.size):
        out[i] = hysteresis_step(state, s1[i], s2[i], g2[i], count[i], rate[i], dt[i], sig_a2, sig_g2,
                       enter, leave, recover_len, recover_after, recover_rotation)
    return out


__all__ = ["hysteresis", "hysteresis_step"]
