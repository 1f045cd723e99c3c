"""Causality of the live pipeline: cut the inputs at t, and every output released before t is unchanged.

The pipeline releases an IMU sample ``delay_s`` after it arrived (the streaming rest detector's
delay), so the outputs released while the inputs before the cut t were pushed are those with
time < t - delay_s; they must be bit-identical (np.array_equal: no tolerance, the same operations
in the same order) whether the inputs go on after t or stop there. The flushed tail (outputs in
[t - delay_s, t)) is end-of-stream handling and may differ.
"""

from dataclasses import replace

import numpy as np
import pytest

from limbtrack.evaluation.fusion_runner import replay
from limbtrack.evaluation.harness_scenarios import build_case
from limbtrack.tracking import ESTIMATORS

CUT = 1.6  # s, the cut on reach-return seed 0


def cut_inputs(inputs, t_cut: float):
    """The fusion inputs with every sample at or after ``t_cut`` removed (both streams)."""
    i = inputs.t_imu < t_cut
    k = inputs.t_kinect < t_cut
    imu = {name: getattr(inputs, name)[i] for name in ("t_imu", "lin_acc", "rest", "imu_pos", "imu_acc", "imu_gyr")
           if getattr(inputs, name) is not None}
    kin = {name: getattr(inputs, name)[k] for name in ("t_kinect", "kinect_pos", "kinect_state")}
    return replace(inputs, **imu, **kin)


@pytest.fixture(scope="module")
def synthetic():
    return build_case("reach-return-bmi160", 0)  # orientation given (oracle alignment), rests causal


@pytest.fixture(scope="module")
def real():
    return build_case("utd-a9_s1_t1", 0)  # raw IMU through the pipeline's own AHRS


def _released_before(run, t_cut: float) -> np.ndarray:
    delay = run.tracker.delay_s
    return run.trajectory.t < t_cut - delay


@pytest.mark.parametrize("name", ESTIMATORS.names)
@pytest.mark.parametrize("which", ["synthetic", "real"])
def test_outputs_before_the_cut_do_not_change(name, which, synthetic, real):
    case = synthetic if which == "synthetic" else real
    t_cut = CUT if which == "synthetic" else float(case.inputs.t_imu[0] + 0.5 * (case.inputs.t_imu[-1] - case.inputs.t_imu[0]))
    full = replay(name, case.inputs)
    part = replay(name, cut_inputs(case.inputs, t_cut))
    before = _released_before(part, t_cut)
    assert before.sum() > 50  # the comparison covers a real stretch of output
    n = int(before.sum())
    np.testing.assert_array_equal(part.trajectory.t[:n], full.trajectory.t[:n])
    np.testing.assert_array_equal(part.trajectory.pos[:n], full.trajectory.pos[:n])
    np.testing.assert_array_equal(part.trajectory.cov[:n], full.trajectory.cov[:n])
    np.testing.assert_array_equal(part.trajectory.source[:n], full.trajectory.source[:n])


def test_the_offline_zupt_track_is_not_causal(synthetic):
    # the same comparison catches the offline ZUPT track (it removes drift with the *next* rest and
    # interpolates the bias toward it): fed as the paper fusion's IMU reading, rebuilt on the cut
    # inputs (rest flags kept), it moves outputs before the cut, where the causal track moves nothing
    # (measured 0.14 mm; 0.01 mm is far above float noise, which the causal runs show is exactly 0)
    full = replay("confidence", synthetic.inputs, imu_track="given")
    # the given track is the offline one computed on the whole recording; rebuild it on the cut
    from limbtrack.preprocessing.zupt import zupt_integrate

    cut = cut_inputs(synthetic.inputs, CUT)
    _, pos = zupt_integrate(cut.t_imu, cut.lin_acc, cut.rest)
    anchored = pos - pos[0] + synthetic.inputs.imu_pos[0]
    part = replay("confidence", replace(cut, imu_pos=anchored), imu_track="given")
    n = int(_released_before(part, CUT).sum())
    moved = np.abs(part.trajectory.pos[:n] - full.trajectory.pos[:n]).max()
    assert moved > 1e-5


def test_robust_with_the_utd_profile_is_causal_through_its_velocity_decay(real):
    # the "utd-mhad" profile decays the velocity while the Kinect is unseen; cut inside the first
    # held-out stretch (the decay acting) and after it: every earlier output stays bit for bit
    params = dict(real.extras["robust_params"])
    assert params["unseen_velocity_tau"] is not None
    full = replay("robust", real.inputs, **params)
    undecayed = replay("robust", real.inputs, **dict(params, unseen_velocity_tau=None))
    assert not np.array_equal(full.trajectory.pos, undecayed.trajectory.pos)  # the decay acts here
    a, b = real.occlusions[0]
    for t_cut in (0.5 * (a + b), b + 0.3):
        part = replay("robust", cut_inputs(real.inputs, t_cut), **params)
        before = _released_before(part, t_cut)
        n = int(before.sum())
        unseen = np.isin(part.trajectory.source[:n], ("imu", "none"))
        assert unseen.sum() > 3  # the compared outputs include decayed steps
        np.testing.assert_array_equal(part.trajectory.pos[:n], full.trajectory.pos[:n])
        np.testing.assert_array_equal(part.trajectory.cov[:n], full.trajectory.cov[:n])
