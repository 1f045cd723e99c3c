"""``limbtrack fuse --calibrate auto`` on a short real trial whose calibration is flagged.

A 3-5 s UTD-MHAD trial cannot guarantee its rotation to 5 deg (the windowed fit states 4-16 deg
of σ on the shipped trials). ``robust`` carries the rotation's error in its state, started from
that σ, so ``fuse`` takes such a calibration for it (with a warning) up to
``RobustFusion.max_rotation_prior_deg``; the estimators without that state still refuse it. The
track it then writes is checked here against held-out Kinect samples, as the harness scores it.
"""

from __future__ import annotations

import numpy as np
import pytest

from limbtrack.estimators import GatedKalman, KalmanBaseline, RobustFusion
from limbtrack.estimators.robust_profiles import estimator_profile
from limbtrack.evaluation.cli import main
from limbtrack.evaluation.commands.fuse import accept_flagged_calibration, usable_flagged_calibration
from limbtrack.evaluation.commands.recordings import RECORDING_FORMATS
from limbtrack.evaluation.fusion_runner import recording_inputs, replay
from limbtrack.evaluation.harness_scenarios import holdout_stretches
from limbtrack.sensors.calibration_file import Calibration, estimate_calibration
from limbtrack.sensors.loaders import load_utd_mhad_trial
from limbtrack.sensors.loaders.utd_mhad import utd_mhad_paths
from limbtrack.sensors.model import NOT_TRACKED, JointStream


def flagged(std_deg: float | None, offset_at_edge: bool = False) -> Calibration:
    return Calibration(rotation_std_deg=None if std_deg is None else [1.0, 2.0, std_deg], method="estimated",
                       offset_at_edge=offset_at_edge, problems=("rotation error bound above 5 deg",))


@pytest.mark.parametrize("std, robust_ok", [(4.8, True), (19.9, True), (20.0, True), (20.1, False), (74.0, False),
                                            (None, False)])
def test_a_flagged_calibration_feeds_only_a_rotation_state_and_only_up_to_its_limit(std, robust_ok):
    cal = flagged(std)
    assert usable_flagged_calibration(cal, RobustFusion) is robust_ok
    for cls in (KalmanBaseline, GatedKalman):  # no rotation state: a flagged calibration never feeds them
        assert not usable_flagged_calibration(cal, cls)


def test_an_undetermined_offset_is_refused_whatever_the_rotation():
    # no state absorbs a wrong time offset: a best lag at the search's edge refuses even a 5 deg rotation
    cal = flagged(5.0, offset_at_edge=True)
    assert not usable_flagged_calibration(cal, RobustFusion)
    with pytest.raises(ValueError, match="time offset is not determined"):
        accept_flagged_calibration(cal, "robust", "fuse")
    assert Calibration.from_dict(cal.to_dict()).offset_at_edge  # kept in the file
    with pytest.raises(ValueError, match="'offset_at_edge' must be true or false"):
        Calibration.from_dict({**cal.to_dict(), "offset_at_edge": "yes"})
    assert not Calibration.from_dict({k: v for k, v in cal.to_dict().items() if k != "offset_at_edge"}).offset_at_edge


def test_the_refusal_names_the_limit_and_the_estimator_that_would_take_it(capsys):
    with pytest.raises(ValueError, match="exceeds the 20 deg that robust's rotation-error state takes"):
        accept_flagged_calibration(flagged(23.7), "robust", "fuse")
    with pytest.raises(ValueError, match="--estimator robust carries the rotation's error"):
        accept_flagged_calibration(flagged(10.0), "kalman", "fuse")
    accept_flagged_calibration(flagged(10.0), "robust", "fuse")
    err = capsys.readouterr().err
    assert "warning: the calibration is flagged" in err and "10.0 deg uncertainty" in err


def test_fuse_takes_a_short_trial_with_robust_and_refuses_it_without(tmp_path, capsys):
    paths = utd_mhad_paths("a9_s1_t1")
    out = tmp_path / "robust.csv"
    assert main(["fuse", "--format", "utd-mhad", "--imu", str(paths.inertial), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "warning: the calibration is flagged" in captured.err and "written" in captured.out
    assert "disagrees" not in captured.err and "from its own Kinect input" not in captured.err
    assert out.exists()
    refused = tmp_path / "kalman.csv"
    rc = main(["fuse", "--format", "utd-mhad", "--imu", str(paths.inertial), "--estimator", "kalman",
               "--out", str(refused)])
    err = capsys.readouterr().err
    assert rc == 2 and "unreliable" in err and "--estimator robust" in err and not refused.exists()


def held_out_bridge(stem: str, seed: int = 0) -> tuple[float, float]:
    """(RMSE m of fuse's path, RMSE m of holding the last Kinect sample) over trial ``stem``'s two
    held-out 0.4 s wrist stretches (``holdout_stretches``, ``seed``): the calibration estimated on
    the kept samples as ``fuse --calibrate auto`` does, taken through ``accept_flagged_calibration``,
    the recording replayed through the live pipeline with the format's profile."""
    imu, joints = load_utd_mhad_trial(stem)
    t = np.asarray(joints.t)
    j = joints.index("WristRight")
    pos, state = np.array(joints.positions), np.array(joints.state)
    fused_err, hold_err = [], []
    stretches = holdout_stretches(t, seed, n=2)
    held = np.zeros(t.size, dtype=bool)
    for a, b in stretches:
        held |= (t >= a) & (t < b)
    truth = pos[:, j, :].copy()
    pos[held, j, :], state[held, j] = np.nan, NOT_TRACKED
    kept = JointStream(t=t, positions=pos, joints=joints.joints, state=state, name=f"{stem} with hold-outs")
    cal = estimate_calibration(imu, kept, joint="WristRight", **RECORDING_FORMATS["utd-mhad"].calibration_kwargs())
    if not cal.reliable:
        accept_flagged_calibration(cal, "robust", "fuse")
    params = estimator_profile(RobustFusion, "utd-mhad", float(max(cal.rotation_std_deg)))
    track = replay("robust", recording_inputs(imu, kept, cal, joint="WristRight"), **params).trajectory
    for a, b in stretches:
        sel = (t >= a) & (t < b)
        est = np.stack([np.interp(t[sel], track.t, track.pos[:, k]) for k in range(3)], axis=1)
        last = truth[np.flatnonzero(~held & (t < a))[-1]]
        fused_err.append(est - truth[sel])
        hold_err.append(truth[sel] - last)
    rms = lambda e: float(np.sqrt(np.mean(np.sum(np.concatenate(e) ** 2, axis=1))))  # noqa: E731
    return rms(fused_err), rms(hold_err)


@pytest.mark.parametrize("stem", ["a9_s1_t1", "a10_s1_t1", "a16_s1_t1", "a18_s1_t1"])
def test_the_flagged_calibration_bridges_held_out_stretches_better_than_holding(stem):
    # the four trials of the default run; strict inequality, no tolerance: measured 204 / 415, 254 / 386,
    # 101 / 117 and 163 / 322 mm (a16_s1_t1 the closest: one of its stretches is nearly still)
    fused, hold = held_out_bridge(stem)
    assert fused < hold, (stem, fused, hold)


def test_utd_mhad_calibrates_within_its_offset_range_and_judges_with_a_kinect_v1(tmp_path, capsys):
    from limbtrack.evaluation.commands.fuse import kinect_disagreement
    from limbtrack.sensors import read_csv

    paths = utd_mhad_paths("a9_s1_t1")
    cal_file = tmp_path / "cal.json"
    assert main(["calibrate", "--format", "utd-mhad", "--imu", str(paths.inertial), "--out", str(cal_file)]) == 0
    cal = Calibration.load(cal_file)
    assert abs(cal.offset) <= 0.2 and not cal.offset_at_edge  # the format's ±0.2 s search (UTD_MAX_OFFSET)
    out = tmp_path / "fused.csv"
    assert main(["fuse", "--format", "utd-mhad", "--imu", str(paths.inertial), "--out", str(out), "--imu-rate-only"]) == 0
    capsys.readouterr()
    _, joints = load_utd_mhad_trial("a9_s1_t1")
    fused = read_csv(out)
    _, v1 = kinect_disagreement(fused, joints, "WristRight", "v1")
    _, v2 = kinect_disagreement(fused, joints, "WristRight", "v2")
    # the disagreement check's noise: a Kinect v1's at the wrist's depth is larger than a v2's
    # (sensors.kinect_sim.KINECT_PRESETS: axial 1.6e-3 z² against 2e-4 z², floor 8 against 4 mm)
    assert v1 > 1.5 * v2
