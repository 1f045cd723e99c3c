"""The ``faults`` scenario family: one sensor fault injected into a simulated reach-and-return.

Each case (``"faults-<fault>"``) is the synthetic ``reach-return`` with a BMI160 at 100 Hz and a
Kinect v2 (``harness_scenarios.synthetic_case``, its truth and oracle orientation), with one fault
injected into the streams the estimators see over ``FAULT_WINDOW`` (s, inside the movement). The
truth is untouched: a fault is the sensors' error, not motion.

IMU faults (raw readings and the camera-frame ``lin_acc`` the oracle path integrates):

- ``imu-tap``: three knocks, 120 m/s² for one sample each, 0.3 s apart;
- ``imu-clip``: every accelerometer axis clipped at ``CLIP_RANGE`` (a sensor left at a small range);
  the camera-frame acceleration loses what the clip removed (the raw-frame difference, applied
  unrotated: an approximation, it is a fault);
- ``imu-vibration``: a 45 Hz, 6 m/s² vibration on every axis;
- ``imu-drop``: the IMU's samples inside the window are lost (a gap);
- ``imu-clock-jump``: the IMU's timestamps jump forward by 0.25 s at the window's start.

Kinect faults (the wrist's positions and states):

- ``kinect-swap``: left/right wrist swap, the wrist's positions mirrored about the trial's mean x
  (the other wrist of a symmetric body), tracked;
- ``kinect-other-person``: another person's wrist takes over, 0.8 m to the side, on the same
  motion 0.4 s late, tracked;
- ``kinect-frozen``: the last position before the window repeated bit for bit;
- ``kinect-jumps``: every third frame 0.3 m off along y, tracked;
- ``kinect-loss``: not tracked for ``LOSS_S`` s (a 2-5 s loss).

``Case.occlusions`` holds the fault window (so the occlusion metrics score it) and
``Case.extras["faults"]`` the same, for the fault metrics (``evaluation.metrics``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np

from limbtrack.sensors.kinect_sim import FROZEN, JUMP, LOST

from .harness_scenarios import Case, synthetic_case

FAULT_WINDOW = (5.0, 6.5)
"""s, where the fault is (reach-return moves from about 2 s to 14 s)."""
LOSS_S = 3.0
"""s, length of the Kinect loss."""
CLIP_RANGE = 10.2
"""m/s², the accelerometer range of ``imu-clip``: gravity plus 0.4 m/s² (the window's reading
peaks at 10.7 m/s² on the vertical axis: the clip removes up to 0.5 m/s² of the motion)."""
BASE = ("reach-return", "bmi160")


def _window(t: np.ndarray, start: float, end: float) -> np.ndarray:
    return (t >= start) & (t < end)


def _imu(case: Case, acc: np.ndarray, lin_acc: np.ndarray, keep: np.ndarray | None = None,
         t: np.ndarray | None = None) -> Case:
    inp = case.inputs
    t_imu = inp.t_imu if t is None else t
    fields = dict(t_imu=t_imu, imu_acc=acc, lin_acc=lin_acc)
    if keep is not None:
        fields = {k: v[keep] for k, v in fields.items()}
        fields.update(rest=inp.rest[keep], imu_pos=inp.imu_pos[keep], imu_gyr=inp.imu_gyr[keep])
    return replace(case, inputs=replace(inp, **fields))


def imu_tap(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    acc, lin = np.array(inp.imu_acc), np.array(inp.lin_acc)
    for t_tap in (a, a + 0.3, a + 0.6):
        k = int(np.searchsorted(inp.t_imu, t_tap))
        knock = np.array([70.0, -60.0, 75.0])  # |knock| = 119 m/s²
        acc[k] += knock
        lin[k] += knock
    return _imu(case, acc, lin), a + 0.6 + 0.05


def imu_clip(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    acc, lin = np.array(inp.imu_acc), np.array(inp.lin_acc)
    w = _window(inp.t_imu, a, b)
    clipped = np.clip(acc[w], -CLIP_RANGE, CLIP_RANGE)
    lin[w] += clipped - acc[w]
    acc[w] = clipped
    return _imu(case, acc, lin), b


def imu_vibration(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    acc, lin = np.array(inp.imu_acc), np.array(inp.lin_acc)
    w = _window(inp.t_imu, a, b)
    vib = 6.0 * np.sin(2 * np.pi * 45.0 * inp.t_imu[w])[:, None] * np.ones(3)
    acc[w] += vib
    lin[w] += vib
    return _imu(case, acc, lin), b


def imu_drop(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    keep = ~_window(inp.t_imu, a, b)
    return _imu(case, np.array(inp.imu_acc), np.array(inp.lin_acc), keep=keep), b


def imu_clock_jump(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    t = np.array(inp.t_imu)
    t[t >= a] += 0.25
    return _imu(case, np.array(inp.imu_acc), np.array(inp.lin_acc), t=t), b + 0.25


def _kinect(case: Case, pos: np.ndarray, state: np.ndarray, artefact_code: int, w: np.ndarray) -> Case:
    artefact = np.array(case.artefact)
    artefact[w] = artefact_code
    return replace(case, inputs=replace(case.inputs, kinect_pos=pos, kinect_state=state), artefact=artefact)


def kinect_swap(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    pos, w = np.array(inp.kinect_pos), _window(inp.t_kinect, a, b)
    x_mid = float(np.nanmean(pos[:, 0]))
    pos[w, 0] = 2 * x_mid - pos[w, 0] - 0.35  # the other wrist: mirrored, a shoulder width over
    return _kinect(case, pos, np.array(inp.kinect_state), JUMP, w), b


def kinect_other_person(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    pos, w = np.array(inp.kinect_pos), _window(inp.t_kinect, a, b)
    ok = np.all(np.isfinite(inp.kinect_pos), axis=1)
    late = np.stack([np.interp(inp.t_kinect[w] - 0.4, inp.t_kinect[ok], inp.kinect_pos[ok, k]) for k in range(3)], axis=1)
    pos[w] = late + [0.8, 0.0, 0.0]
    state = np.array(inp.kinect_state)
    state[w] = 2
    return _kinect(case, pos, state, JUMP, w), b


def kinect_frozen(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    pos, w = np.array(inp.kinect_pos), _window(inp.t_kinect, a, b)
    before = np.flatnonzero((inp.t_kinect < a) & np.all(np.isfinite(pos), axis=1))[-1]
    pos[w] = pos[before]
    state = np.array(inp.kinect_state)
    state[w] = inp.kinect_state[before]
    return _kinect(case, pos, state, FROZEN, w), b


def kinect_jumps(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    pos = np.array(inp.kinect_pos)
    idx = np.flatnonzero(_window(inp.t_kinect, a, b))[::3]
    pos[idx, 1] += 0.3
    w = np.zeros(pos.shape[0], dtype=bool)
    w[idx] = True
    return _kinect(case, pos, np.array(inp.kinect_state), JUMP, w), b


def kinect_loss(case: Case, a: float, b: float) -> tuple[Case, float]:
    inp = case.inputs
    pos, w = np.array(inp.kinect_pos), _window(inp.t_kinect, a, a + LOSS_S)
    pos[w] = np.nan
    state = np.array(inp.kinect_state)
    state[w] = 0
    return _kinect(case, pos, state, LOST, w), a + LOSS_S


FAULTS: dict[str, Callable[[Case, float, float], tuple[Case, float]]] = {
    "imu-tap": imu_tap, "imu-clip": imu_clip, "imu-vibration": imu_vibration, "imu-drop": imu_drop,
    "imu-clock-jump": imu_clock_jump, "kinect-swap": kinect_swap, "kinect-other-person": kinect_other_person,
    "kinect-frozen": kinect_frozen, "kinect-jumps": kinect_jumps, "kinect-loss": kinect_loss,
}
"""Fault name -> injector ``(case, start s, end s) -> (faulty case, end of the fault s)``."""


def fault_case(fault: str, seed: int) -> Case:
    """The ``faults-<fault>`` case at ``seed`` (module docstring)."""
    if fault not in FAULTS:
        raise ValueError(f"fault: expected one of {', '.join(FAULTS)}, got {fault!r}")
    base = synthetic_case(*BASE, seed)
    a, b = FAULT_WINDOW
    case, end = FAULTS[fault](base, a, b)
    return replace(case, scenario=f"faults-{fault}", group="faults", occlusions=((a, end),),
                   description=f"{base.description}; fault {fault} over {a:g}-{end:g} s",
                   extras={**base.extras, "faults": ((a, end),)})


__all__ = ["FAULTS", "FAULT_WINDOW", "LOSS_S", "CLIP_RANGE", "fault_case"]
