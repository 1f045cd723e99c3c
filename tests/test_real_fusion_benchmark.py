"""benchmarks/real_fusion.py's own arithmetic on hand-built inputs: the latency bridge's split of
the live error, and the ``"broad"`` profile's selection rule."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from limbtrack.evaluation.fusion_runner import FusionInputs
from limbtrack.evaluation.harness_scenarios import Case
from limbtrack.sensors import Trajectory

_spec = importlib.util.spec_from_file_location("real_fusion", Path(__file__).parents[1] / "benchmarks" / "real_fusion.py")
real_fusion = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(real_fusion)

LATENCY = 0.06


def moving_case() -> Case:
    """A wrist on p(t) = (0.3 t, 0.05 t², 2) m for 4 s at 100 Hz (its central-difference velocity
    is exact), one occlusion 1.0-1.5 s, a Kinect latency of 60 ms."""
    t = np.arange(401) * 0.01
    pos = np.stack([0.3 * t, 0.05 * t**2, np.full_like(t, 2.0)], axis=1)
    k = t[::3]
    inputs = FusionInputs(t_imu=t, lin_acc=np.zeros((t.size, 3)), rest=np.zeros(t.size, dtype=bool),
                          imu_pos=pos, t_kinect=k, kinect_pos=pos[::3], kinect_state=np.full(k.size, 2),
                          kinect_latency=LATENCY)
    return Case(scenario="hand-built", seed=0, group="semi-real", inputs=inputs, imu_tracks={}, truth_t=t,
                truth_pos=pos, dense_truth=True, occlusions=((1.0, 1.5),), artefact=np.zeros(k.size, dtype=np.uint8),
                alignment="given")


def test_the_latency_bridge_splits_the_live_error_into_its_three_terms():
    # capture-time estimate: position off by e0, velocity off by ev; the live output that state
    # propagated over the latency, plus a control error ec: e_live = e0 + L ev + ec
    case = moving_case()
    t, pos = case.truth_t, case.truth_pos
    vel = np.stack([np.full_like(t, 0.3), 0.1 * t, np.zeros_like(t)], axis=1)
    e0, ev, ec = np.array([0.003, -0.004, 0.0]), np.array([0.05, 0.0, 0.1]), np.array([0.0, 0.002, 0.0])
    capture = Trajectory(t=t, pos=pos + e0)
    live = Trajectory(t=t, pos=pos + e0 + LATENCY * ev + ec)
    out = real_fusion.latency_bridge(case, live, capture, vel + ev)
    assert out["capture"] == pytest.approx(np.linalg.norm(e0), rel=1e-9)
    assert out["velocity"] == pytest.approx(LATENCY * np.linalg.norm(ev), rel=1e-9)
    assert out["control"] == pytest.approx(np.linalg.norm(ec), rel=1e-6)
    assert out["live"] == pytest.approx(np.linalg.norm(e0 + LATENCY * ev + ec), rel=1e-9)
    assert out["exact_velocity"] == pytest.approx(np.linalg.norm(e0 + ec), rel=1e-6)
    with pytest.raises(ValueError, match="one velocity per capture-time output"):
        real_fusion.latency_bridge(case, live, capture, vel[:-1])


def test_the_broad_profile_rule_takes_the_least_confident_pair_near_the_best():
    # means over trials 1 and 2: (0.5, 0.01) 0.800 best; (0.7, 0.005) 0.805 and (0.7, 0.01) 0.809
    # within 0.01 of it; (1.0, 0.01) 0.850 not: the largest accel_std, then the largest walk
    table = {(0.5, 0.01): {1: 0.7, 2: 0.9}, (0.7, 0.005): {1: 0.71, 2: 0.9}, (0.7, 0.01): {1: 0.718, 2: 0.9},
             (1.0, 0.01): {1: 0.8, 2: 0.9}}
    assert real_fusion.pick_broad_pair(table, [1, 2]) == (0.7, 0.01)
    assert real_fusion.pick_broad_pair(table, [1, 2], tolerance=0.001) == (0.5, 0.01)
