"""Kinect joint simulator: depth-dependent noise, latency, occlusion artefacts and states,
field of view, camera pose, seeding and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from limbtrack.evaluation.scenarios import make_scenario
from limbtrack.sensors import INFERRED, NOT_TRACKED, TRACKED, Motion
from limbtrack.sensors.kinect_sim import (FROZEN, INFERRED_NOISY, JUMP, KINECT_PRESETS, LOST, STATE_OF_ARTEFACT, CameraPose,
                                default_camera_pose, simulate_kinect)
from limbtrack.sensors.motion_sampling import sample_motion

QUIET = dict(spontaneous_rate=0.0)


def still_joints(duration: float, depths: dict[str, float], fs: float = 30.0) -> Motion:
    """Joints standing still at the given camera depths (m) under the default pose, on the
    optical axis's horizontal line at camera height."""
    t = np.arange(int(round(duration * fs)) + 1) / fs
    n = t.size
    joints = {name: np.tile([0.0, z - 2.5, 1.0], (n, 1)) for name, z in depths.items()}
    first = next(iter(joints.values()))
    return Motion(t=t, pos=first, vel=np.zeros((n, 3)), acc=np.zeros((n, 3)), quat=np.tile([1.0, 0, 0, 0], (n, 1)),
                  gyr=np.zeros((n, 3)), joints=joints)


def test_default_camera_pose_is_the_documented_one():
    pose = default_camera_pose()
    assert pose.to_camera([0.0, 0.0, 1.0]) == pytest.approx([0.0, 0.0, 2.5])  # subject 2.5 m ahead
    assert pose.to_camera([1.0, 0.0, 1.0]) == pytest.approx([-1.0, 0.0, 2.5])  # camera x = -earth x
    assert pose.to_camera([0.0, 0.3, 1.5]) == pytest.approx([0.0, 0.5, 2.8])  # y = earth z - 1, z = earth y + 2.5
    p = np.array([[0.3, -0.2, 1.4], [-0.1, 0.4, 0.9]])
    assert pose.to_earth(pose.to_camera(p)) == pytest.approx(p)


@pytest.mark.parametrize("preset", ["v1", "v2"])
def test_noise_std_grows_with_depth_as_the_preset_says(preset):
    spec = KINECT_PRESETS[preset]
    motion = still_joints(600.0, {"WristRight": 1.5, "WristLeft": 3.5})
    stream, truth = simulate_kinect(motion, preset, seed=1, **QUIET)
    assert (truth.artefact == 0).all()
    err = stream.positions - truth.positions
    n = len(stream)
    for j, z in ((stream.index("WristRight"), 1.5), (stream.index("WristLeft"), 3.5)):
        expected = np.array([spec.noise_floor + spec.noise_lateral_coef * z] * 2
                            + [spec.noise_floor + spec.noise_axial_coef * z**2])
        assert spec.noise_std(z) == pytest.approx(expected)
        measured = np.sqrt(np.mean(err[:, j] ** 2, axis=0))
        # sample std of n normal draws: relative std 1/√(2n); allow 4 of those
        assert np.abs(measured / expected - 1).max() < 4 / np.sqrt(2 * n), (z, measured, expected)
        assert stream.variance[:, j] == pytest.approx(np.mean(expected**2))
    # hand-derived preset figures (m): v1 axial 8 mm + 1.6e-3·z², v2 4 mm + 2e-4·z²
    axial_far = {"v1": 0.008 + 1.6e-3 * 3.5**2, "v2": 0.004 + 2e-4 * 3.5**2}[preset]
    assert spec.noise_std(3.5)[2] == pytest.approx(axial_far)


@pytest.mark.parametrize("preset", ["v1", "v2"])
def test_latency_delays_delivery_of_the_true_pose(preset):
    sc = make_scenario("wrist-raise")
    latency = KINECT_PRESETS[preset].latency
    stream, truth = simulate_kinect(sc.motion, preset, seed=0, noise_floor=0.0, noise_axial_coef=0.0,
                                    noise_lateral_coef=0.0, **QUIET)
    assert np.allclose(stream.t - truth.t, latency)
    assert np.allclose(np.diff(stream.t), 1 / 30.0)
    wrist = stream.index("WristRight")
    pose = default_camera_pose()
    # what arrives at t shows the wrist where it was at t - latency ...
    inside = stream.t <= sc.motion.t[-1]
    at_capture = pose.to_camera(sample_motion(sc.motion, stream.t[inside] - latency).joints["WristRight"])
    assert np.abs(stream.positions[inside, wrist] - at_capture).max() < 1e-9
    # ... and the lag that best aligns the stream with the truth is the latency (1 ms grid)
    true_track = pose.to_camera(sc.motion.joints["WristRight"])
    lags = np.arange(0.0, 0.2, 0.001)
    cost = [np.nanmean((np.stack([np.interp(stream.t[inside] - lag, sc.motion.t, true_track[:, i]) for i in range(3)],
                                 axis=1) - stream.positions[inside, wrist]) ** 2) for lag in lags]
    assert lags[int(np.argmin(cost))] == pytest.approx(latency, abs=1e-3)


def test_occlusion_produces_every_artefact_inside_the_interval_and_none_outside():
    sc = make_scenario("z-line-occlusion")
    stream, truth = simulate_kinect(sc.motion, "v2", sc.occlusions, seed=0, **QUIET)
    (a, b), = sc.occlusions
    inside = (truth.t >= a) & (truth.t < b)
    occluded = [stream.index(j) for j in ("WristRight", "HandRight")]
    others = [j for j in range(len(stream.joints)) if j not in occluded]
    assert (truth.artefact[~inside] == 0).all()
    assert (truth.artefact[:, others] == 0).all()
    for j in occluded:
        seen = set(np.unique(truth.artefact[inside, j]))
        assert {LOST, FROZEN, JUMP, INFERRED_NOISY} <= seen, seen
        assert (truth.artefact[inside, j] != 0).all()  # the occlusion covers every frame in it
    # states follow the artefacts: lost 0, frozen 1, jump 2, inferred 1, clean 2
    expected_state = np.vectorize(STATE_OF_ARTEFACT.get)(truth.artefact)
    assert np.array_equal(stream.state, expected_state)
    assert STATE_OF_ARTEFACT == {0: TRACKED, LOST: NOT_TRACKED, FROZEN: INFERRED, JUMP: TRACKED, INFERRED_NOISY: INFERRED}
    # tracked frames outside the occlusion are within 5σ of the truth
    wrist = occluded[0]
    std = KINECT_PRESETS["v2"].noise_std(truth.positions[~inside, wrist, 2])
    assert (np.abs(stream.positions[~inside, wrist] - truth.positions[~inside, wrist]) < 5 * std).all()


def test_each_artefact_looks_like_its_description():
    # a long occlusion of a still wrist gives many episodes of each kind
    spec = KINECT_PRESETS["v1"]
    motion = still_joints(400.0, {"WristRight": 2.0, "Head": 2.1})
    stream, truth = simulate_kinect(motion, "v1", [(1.0, 399.0)], seed=7, **QUIET)
    j = stream.index("WristRight")
    art, pos, true = truth.artefact[:, j], stream.positions[:, j], truth.positions[:, j]
    err = pos - true
    nominal = spec.noise_std(2.0)
    assert np.isnan(pos[art == LOST]).all() and np.isfinite(pos[art != LOST]).all()
    # frozen: each frozen frame repeats the frame before it (or, after a lost frame, the last delivered one)
    delivered = np.flatnonzero(art != LOST)
    frozen = np.flatnonzero(art == FROZEN)
    previous = delivered[np.searchsorted(delivered, frozen) - 1]
    assert frozen.size > 500 and np.all(previous < frozen)
    assert np.array_equal(pos[frozen], pos[previous])
    # jump: a constant offset per run, of 15-40 cm, plus the normal noise
    runs = np.split(np.flatnonzero(art == JUMP), np.flatnonzero(np.diff(np.flatnonzero(art == JUMP)) > 1) + 1)
    assert len(runs) > 20
    for run in runs:
        offset = err[run].mean(axis=0)
        # the mean of ≤ 6 noisy frames is within 4σ (σ ≤ 15 mm here) of the offset
        assert 0.15 - 0.06 < np.linalg.norm(offset) < 0.40 + 0.06
    # inferred-noisy: the noise is inferred_noise_factor times the tracked noise
    inferred_err = err[art == INFERRED_NOISY]
    measured = np.sqrt(np.mean(inferred_err**2, axis=0))
    n = inferred_err.shape[0]
    assert n > 500
    assert np.abs(measured / (spec.inferred_noise_factor * nominal) - 1).max() < 4 / np.sqrt(2 * n)
    assert stream.variance[art == INFERRED_NOISY, j] == pytest.approx(np.mean((spec.inferred_noise_factor * nominal) ** 2))
    # all four kinds take comparable shares of the occluded frames (uniform draw of kinds)
    shares = np.array([(art == k).mean() for k in (LOST, FROZEN, JUMP, INFERRED_NOISY)])
    assert np.all(np.abs(shares / shares.sum() - 0.25) < 0.05)


def test_spontaneous_inferred_episodes_occur_at_the_preset_rate():
    spec = KINECT_PRESETS["v1"]
    motion = still_joints(600.0, {"WristRight": 2.0, "HandRight": 2.0, "Head": 2.1})
    _, truth = simulate_kinect(motion, "v1", seed=3)
    head = truth.joints.index("Head")
    assert (truth.artefact[:, head] == 0).all()  # only the distal joints have them
    starts = 0
    for name in ("WristRight", "HandRight"):
        a = truth.artefact[:, truth.joints.index(name)] == INFERRED_NOISY
        starts += int(np.sum(np.diff(a.astype(int)) == 1) + a[0])
    expected = spec.spontaneous_rate * 600.0 * 2
    # Poisson count (overlapping episodes merge, which lowers it by a few per cent): allow 4√λ + 10 %
    assert abs(starts - expected) < 4 * np.sqrt(expected) + 0.1 * expected


def test_joints_outside_the_working_range_or_view_are_lost():
    motion = still_joints(2.0, {"WristRight": 4.3, "WristLeft": 2.0})
    stream, truth = simulate_kinect(motion, "v1", seed=0, **QUIET)  # v1 tracks 0.8-4.0 m
    far, near = stream.index("WristRight"), stream.index("WristLeft")
    assert (truth.artefact[:, far] == LOST).all() and (stream.state[:, far] == NOT_TRACKED).all()
    assert np.isnan(stream.positions[:, far]).all()
    assert (stream.state[:, near] == TRACKED).all()
    stream2, _ = simulate_kinect(motion, "v2", seed=0, **QUIET)  # v2 tracks to 4.5 m
    assert (stream2.state[:, far] == TRACKED).all()
    # a joint 1.5 m to the side at 2 m depth is outside v1's 57° horizontal field of view
    side = still_joints(1.0, {"WristRight": 2.0})
    pose = CameraPose(rotation=default_camera_pose().rotation, origin=[1.5, -2.5, 1.0])
    stream3, _ = simulate_kinect(side, "v1", seed=0, pose=pose, **QUIET)
    assert (stream3.state == NOT_TRACKED).all()


def test_seeding_is_reproducible_and_the_motion_untouched():
    sc = make_scenario("z-line-occlusion")
    before = sc.motion.joints["WristRight"].copy()
    a, ta = simulate_kinect(sc.motion, "v1", sc.occlusions, seed=4)
    b, tb = simulate_kinect(sc.motion, "v1", sc.occlusions, seed=4)
    c, tc = simulate_kinect(sc.motion, "v1", sc.occlusions, seed=5)
    assert np.array_equal(a.positions, b.positions, equal_nan=True) and np.array_equal(ta.artefact, tb.artefact)
    assert not np.array_equal(a.positions, c.positions, equal_nan=True)
    assert np.array_equal(sc.motion.joints["WristRight"], before)


def test_motion_without_joints_streams_its_point_as_the_wrist():
    sc = make_scenario("x-move")
    m = sc.motion
    bare = Motion(t=m.t, pos=m.pos, vel=m.vel, acc=m.acc, quat=m.quat, gyr=m.gyr)
    stream, truth = simulate_kinect(bare, "v2", seed=0, **QUIET)
    assert stream.joints == ("WristRight",)
    assert truth.positions[0, 0] == pytest.approx(default_camera_pose().to_camera(m.pos[0]))


def test_bad_input_fails_clearly():
    motion = still_joints(1.0, {"WristRight": 2.0})
    with pytest.raises(ValueError, match="unknown Kinect preset 'v3'; choose one of: v1, v2"):
        simulate_kinect(motion, "v3")
    with pytest.raises(ValueError, match=r"unknown override\(s\) \['latancy'\]"):
        simulate_kinect(motion, latancy=0.1)
    with pytest.raises(ValueError, match="ends before it starts"):
        simulate_kinect(motion, occlusions=[(0.8, 0.2)])
    with pytest.raises(ValueError, match="proper rotation"):
        CameraPose(rotation=np.diag([1.0, 1.0, -1.0]), origin=[0, 0, 0])
    with pytest.raises(ValueError, match="latency"):
        simulate_kinect(motion, latency=-0.01)
    with pytest.raises(ValueError, match="occluded_joints: none of"):
        simulate_kinect(motion, occlusions=[(0.2, 0.5)], occluded_joints=("Wrist",))
    with pytest.raises(ValueError, match="exceeds the truth's 10 Hz"):
        simulate_kinect(still_joints(3.0, {"WristRight": 2.0}, fs=10.0))
