"""Spread of the joint angles and trunk displacement from the Kinect joint noise, against hand-derived cases."""

import numpy as np
import pytest

from limbtrack.assessment import assess_track
from limbtrack.assessment.angle_spread import angle_spread, joint_noise_sigma
from limbtrack.assessment.joint_angles import ANGLE_COLUMNS

from test_assessment import reaches

FS_KINECT = 30.0
COL = {name: k for k, name in enumerate(ANGLE_COLUMNS)}
DRAWS = 400
# the standard deviation of a Gaussian quantity estimated from 400 draws has a relative standard
# error of 1 / sqrt(2 * 399) = 3.5 %; the tolerances below are 12 % (3.4 standard errors)
TOL = 0.12


def skeleton(m: int, elbow_deg: tuple[float, float] = (20.0, 120.0), trunk_mm: float = 0.0):
    """m frames of a right arm: shoulder at the origin, upper arm (0.30 m) hanging down, forearm
    (0.25 m) bending forward in the sagittal plane from ``elbow_deg[0]`` to ``elbow_deg[1]`` of
    elbow flexion; SpineShoulder moving ``trunk_mm`` along x; the rest still."""
    flex = np.radians(np.linspace(*elbow_deg, m))
    elbow = np.tile([0.0, -0.30, 0.0], (m, 1))
    wrist = elbow + 0.25 * np.stack([np.zeros(m), -np.cos(flex), np.sin(flex)], axis=1)
    top = np.tile([-0.18, 0.02, 0.0], (m, 1)) + np.linspace(0, trunk_mm / 1000, m)[:, None] * [1.0, 0, 0]
    tile = lambda p: np.tile(p, (m, 1))  # noqa: E731
    return {"ShoulderRight": tile([0.0, 0, 0]), "ShoulderLeft": tile([-0.36, 0, 0]), "SpineShoulder": top,
            "SpineBase": tile([-0.18, -0.5, 0]), "ElbowRight": elbow, "WristRight": wrist}


def only(joints, name, sigma):
    """A 1-sigma of ``sigma`` m on joint ``name``, none on the others."""
    return {n: (sigma if n == name else 0.0) for n in joints}


def test_elbow_flexion_range_spread_from_wrist_noise():
    # hand-derived: wrist noise of sigma perpendicular to the forearm, in the arm's plane, turns the
    # forearm by sigma / L2 rad (out of the plane it changes the angle only to second order); with
    # 20 frames from 20 to 120 deg (5.3 deg apart, 16 sigma), the range is last minus first frame:
    # std sqrt(2) sigma / L2 = sqrt(2) * 0.002 / 0.25 rad = 0.648 deg
    joints = skeleton(20)
    t = np.arange(20) / FS_KINECT
    std = angle_spread(t, joints, [[t[0], t[-1]]], joint_sigma=only(joints, "WristRight", 0.002), n_draws=DRAWS)[0]
    assert std[COL["elbow_flexion_rom_deg"]] == pytest.approx(np.degrees(np.sqrt(2) * 0.002 / 0.25), rel=TOL)
    # the wrist is in neither the shoulder angles nor the trunk: no spread there (1e-9: the rounding
    # of a mean of 400 equal floats)
    for name in ("shoulder_flexion_rom_deg", "shoulder_abduction_rom_deg", "shoulder_elevation_rom_deg",
                 "trunk_displacement_mm"):
        assert std[COL[name]] <= 1e-9, name


def test_trunk_displacement_spread_from_spine_noise():
    # hand-derived: SpineShoulder moves 100 mm along x over 10 frames (11 mm apart, 3.9 sigma of the
    # difference); the displacement is the last frame's distance from the first, whose noise along
    # the motion is the difference of two frames: std sqrt(2) * 2 mm = 2.83 mm
    joints = skeleton(10, trunk_mm=100.0)
    t = np.arange(10) / FS_KINECT
    std = angle_spread(t, joints, [[t[0], t[-1]]], joint_sigma=only(joints, "SpineShoulder", 0.002), n_draws=DRAWS)[0]
    assert std[COL["trunk_displacement_mm"]] == pytest.approx(np.sqrt(2) * 2.0, rel=TOL)
    assert std[COL["elbow_flexion_rom_deg"]] <= 1e-9  # the elbow angle does not use the trunk (1e-9: rounding)


def test_no_noise_gives_no_spread_and_bad_sigma_is_named():
    joints = skeleton(20)
    t = np.arange(20) / FS_KINECT
    assert np.all(angle_spread(t, joints, [[t[0], t[-1]]], joint_sigma=0.0, n_draws=3) <= 1e-9)  # rounding only
    with pytest.raises(ValueError, match="joint_sigma"):
        angle_spread(t, joints, [[t[0], t[-1]]], joint_sigma=-0.001, n_draws=3)
    with pytest.raises(ValueError, match="n_draws"):
        angle_spread(t, joints, [[t[0], t[-1]]], joint_sigma=0.001, n_draws=1)


def test_joint_noise_is_estimated_from_the_second_differences():
    rng = np.random.default_rng(3)
    m = 20000
    still = np.tile([0.1, 0.2, 2.0], (m, 1)) + 0.003 * rng.standard_normal((m, 3))
    # constant velocity adds nothing to second differences: the same estimate
    drifting = still + np.arange(m)[:, None] / FS_KINECT * [0.05, 0.0, -0.02]
    # the MAD-based estimate of a normal sigma from 20000 frames is good to 0.7 % (one standard
    # error, measured over 300 seeds); 5 %
    sigma = joint_noise_sigma({"still": still, "drifting": drifting, "short": still[:4]})
    assert sigma["still"] == pytest.approx(0.003, rel=0.05)
    assert sigma["drifting"] == pytest.approx(sigma["still"], rel=1e-6)
    assert np.isnan(sigma["short"])  # fewer than 5 frames: no estimate


def test_assess_track_adds_the_angle_spreads_and_says_what_sigma_it_used():
    t, pos, _ = reaches(n=2)
    m = int(t[-1] * FS_KINECT)
    joints = skeleton(m)
    noisy = {n: p + 0.002 * np.random.default_rng(k).standard_normal(p.shape) for k, (n, p) in enumerate(joints.items())}
    result = assess_track(t, pos, skeleton=noisy, skeleton_t=np.arange(m) / FS_KINECT, n_draws=20)
    assert {f"{c}_std" for c in ANGLE_COLUMNS} <= set(result.movements.columns)
    assert np.all(result.movements[[f"{c}_std" for c in ANGLE_COLUMNS]] > 0)
    note = next(n for n in result.notes if n.startswith("angle spread"))
    wrist = 1000 * joint_noise_sigma(noisy)["WristRight"]
    assert "estimated" in note and f"WristRight {wrist:.1f} mm" in note
    assert wrist == pytest.approx(2.0, rel=0.25)  # 165 frames: the estimate is good to 7.3 % (1 s.e., 300 seeds); 3.4 s.e.
