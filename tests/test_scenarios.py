"""Ground-truth scenarios: kinematic consistency, geometry, rests, seeding and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from limbtrack.evaluation.scenarios import SCENARIO_NAMES, make_scenario, scenario_defaults
from limbtrack.preprocessing.rotations import rotate, to_rotation

SEEDS = (0, 3)


@pytest.fixture(scope="module")
def built():
    return {(name, seed): make_scenario(name, seed) for name in SCENARIO_NAMES for seed in SEEDS}


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_position_differentiates_to_velocity_and_acceleration(built, name, seed):
    m = built[name, seed].motion
    h = float(np.median(np.diff(m.t)))
    assert h == pytest.approx(1e-3)  # 1 kHz truth
    jerk = np.abs(np.diff(m.acc, axis=0)).max() / h  # numerical bound on |d³x/dt³|
    v_num = (m.pos[2:] - m.pos[:-2]) / (2 * h)
    a_num = (m.vel[2:] - m.vel[:-2]) / (2 * h)
    # Central-difference error: <= J h²/6 for a smooth third derivative bounded by J; a factor
    # 2 covers the step of the time grid at the last sample.
    assert np.abs(v_num - m.vel[1:-1]).max() <= 2 * jerk * h**2 / 6 + 1e-12
    # Where the jerk jumps (ends of a minimum-jerk move) the error is <= ΔJ h / 4 <= J h / 2.
    assert np.abs(a_num - m.acc[1:-1]).max() <= jerk * h / 2 + 1e-12
    # Globally: integrating the acceleration twice returns the trajectory. Trapezoid error is
    # <= T h² max|d³x/dt³| / 12 for velocity and T times that for position.
    duration = m.t[-1] - m.t[0]
    vel = m.vel[0] + cumulative_trapezoid(m.acc, m.t, axis=0, initial=0)
    assert np.abs(vel - m.vel).max() <= duration * h**2 * jerk / 12 + 1e-12
    pos = m.pos[0] + cumulative_trapezoid(m.vel, m.t, axis=0, initial=0)
    assert np.abs(pos - m.pos).max() <= duration * h**2 * np.abs(m.acc).max() / 12 * 2 + 1e-12


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_orientation_differentiates_to_body_rate(built, name, seed):
    m = built[name, seed].motion
    rot = to_rotation(m.quat)
    h = np.diff(m.t)
    increment = (rot[:-1].inv() * rot[1:]).as_rotvec() / h[:, None]  # body-frame rate over each step
    mean_rate = 0.5 * (m.gyr[1:] + m.gyr[:-1])
    # The step increment is the rate at the step's midpoint up to O(h²); the mean of the end
    # rates differs from it by at most half the rate change over the step.
    tol = 0.5 * np.abs(np.diff(m.gyr, axis=0)).max() + 1e-9
    assert np.abs(increment - mean_rate).max() <= tol
    # A rate in the wrong frame (earth instead of body) would differ by about |ω| itself.
    if np.abs(m.gyr).max() > 0:
        assert tol < 0.05 * np.abs(m.gyr).max()
    assert np.allclose(np.linalg.norm(m.quat, axis=1), 1.0, atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", m.quat[1:], m.quat[:-1]) > 0)  # sign-continuous series


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_joints_have_constant_bone_lengths(built, name, seed):
    sc = built[name, seed]
    j, p = sc.motion.joints, sc.params
    expected = [("ShoulderRight", "ElbowRight", p["upper_arm"]), ("ElbowRight", "WristRight", p["forearm"]),
                ("WristRight", "HandRight", p["hand"]), ("ShoulderLeft", "ElbowLeft", p["upper_arm"]),
                ("ElbowLeft", "WristLeft", p["forearm"]), ("WristLeft", "HandLeft", p["hand"])]
    for a, b, length in expected:
        # rounding only: the joints are built from exact rotations or exact circle geometry
        assert np.abs(np.linalg.norm(j[a] - j[b], axis=1) - length).max() < 1e-9, (a, b)
    assert np.array_equal(j["WristRight"], sc.motion.pos)  # the IMU sits on the wrist joint
    assert list(j) == ["Head", "SpineShoulder", "SpineBase", "ShoulderRight", "ElbowRight", "WristRight",
                       "HandRight", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft"]
    for still in ("Head", "SpineShoulder", "SpineBase", "ShoulderRight", "ShoulderLeft", "HandLeft"):
        assert np.ptp(j[still], axis=0).max() == 0.0


@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_rests_are_exactly_still_and_the_rest_moves(built, name):
    sc = built[name, 0]
    m = sc.motion
    still = np.zeros(m.t.size, dtype=bool)
    for a, b in sc.rests:
        still |= (m.t >= a) & (m.t <= b)
    assert sc.rests[0][0] == 0.0 and sc.rests[-1][1] == pytest.approx(m.t[-1])
    assert np.abs(m.vel[still]).max() == 0.0
    assert np.abs(m.acc[still]).max() == 0.0
    assert np.abs(m.gyr[still]).max() == 0.0
    # between rests the wrist moves (speed above 1 mm/s somewhere strictly inside each gap)
    for (_, b), (c, _) in zip(sc.rests[:-1], sc.rests[1:]):
        inside = (m.t > b) & (m.t < c)
        assert np.linalg.norm(m.vel[inside], axis=1).max() > 1e-3


def test_x_move_is_the_papers_300_mm_move_on_a_plane(built):
    sc = built["x-move", 0]
    m = sc.motion
    move = m.pos - m.pos[0]
    assert move[-1, 0] == pytest.approx(0.300, abs=1e-12)
    assert np.abs(move[:, 1:]).max() == 0.0  # on the plane, along x only
    assert np.allclose(m.quat, [1, 0, 0, 0])  # IMU flat: body axes = earth axes, z up
    (_, t_start), (t_end, _) = sc.rests
    mid = 0.5 * (t_start + t_end)
    first, second = (m.t > t_start) & (m.t < mid), (m.t > mid) & (m.t < t_end)
    assert np.all(m.acc[first, 0] > 0) and np.all(m.acc[second, 0] < 0)  # accelerate, then decelerate
    assert (t_start, t_end) == (1.0, 3.0)
    # acceleration is continuous: per-step change bounded by the minimum-jerk peak jerk 60 A / D³
    assert np.abs(np.diff(m.acc[:, 0])).max() <= 60 * 0.3 / 2.0**3 * 1e-3 + 1e-12
    assert np.max(m.vel[:, 0]) == pytest.approx(1.875 * 0.3 / 2.0, rel=1e-6)  # min-jerk peak speed


@pytest.mark.parametrize("name", ["z-line", "z-line-occlusion"])
def test_z_line_moves_along_the_camera_axis_with_a_still_hand(built, name):
    sc = built[name, 0]
    m = sc.motion
    move = m.pos - m.pos[0]
    assert move[-1, 1] == pytest.approx(-0.300, abs=1e-12)  # earth -y = toward the camera
    assert np.abs(move[:, [0, 2]]).max() == 0.0
    start_rot = to_rotation(m.quat[0])
    tilt = (start_rot.inv() * to_rotation(m.quat)).magnitude()
    assert np.rad2deg(tilt.max()) < 2.0 * 1.2  # wobble amplitude 2 deg (two axes, the second half size)
    assert np.rad2deg(tilt.max()) > 1.0  # ... but not still
    assert tilt[0] == 0.0 and tilt[-1] < 1e-12


def test_z_line_occlusion_sits_in_the_middle_of_the_move(built):
    sc = built["z-line-occlusion", 0]
    (_, t_start), (t_end, _) = sc.rests
    assert len(sc.occlusions) == 1
    assert sc.occlusions[0] == pytest.approx((t_start + 0.3 * 2.0, t_start + 0.7 * 2.0), abs=1e-9)
    assert t_start < sc.occlusions[0][0] < sc.occlusions[0][1] < t_end
    assert built["z-line", 0].occlusions == ()


def test_wrist_raise_lifts_the_straight_arm_forward_to_horizontal(built):
    sc = built["wrist-raise", 0]
    m, j = sc.motion, sc.motion.joints
    shoulder = j["ShoulderRight"][0]
    length = 0.30 + 0.27
    assert m.pos[0] == pytest.approx(shoulder + [0, 0, -length], abs=1e-12)  # hanging
    assert m.pos[-1] == pytest.approx(shoulder + [0, -length, 0], abs=1e-12)  # forward, horizontal
    # straight arm: the elbow stays on the shoulder-wrist line
    along = (j["ElbowRight"] - shoulder) / 0.30 - (m.pos - shoulder) / length
    assert np.abs(along).max() < 1e-12
    # the IMU x axis points along the forearm, the IMU turns with the arm
    forearm_axis = (j["HandRight"] - m.pos) / 0.08
    assert np.abs(rotate(m.quat, [1.0, 0.0, 0.0]) - forearm_axis).max() < 1e-9
    # pronation: the back of the wrist (IMU z) turns 25 deg about the forearm by the end
    start_z = np.array([-1.0, 0.0, 0.0])  # lateral for the right arm, hanging
    unpronated_z = start_z  # a pure raise about the lateral axis leaves the lateral axis alone
    end_z = rotate(m.quat[-1], [0.0, 0.0, 1.0])
    assert np.rad2deg(np.arccos(np.clip(unpronated_z @ end_z, -1, 1))) == pytest.approx(25.0, abs=1e-6)
    (_, t_start), (t_end, _) = sc.rests
    assert t_end - t_start == pytest.approx(2.5)
    # raise (lateral axis) and pronation (forearm axis) are perpendicular and share one profile,
    # so |ω| integrates to sqrt(90² + 25²) deg; trapezoid error at 1 kHz is far below 1e-3 deg
    path = np.rad2deg(np.trapezoid(np.linalg.norm(m.gyr, axis=1), m.t))
    assert path == pytest.approx(np.hypot(90.0, 25.0), abs=1e-3)


def test_reach_return_repeats_and_comes_back(built):
    sc = built["reach-return", 0]
    m = sc.motion
    assert len(sc.rests) == 1 + 2 * 4  # start rest + (hold, rest) per repetition
    assert m.pos[-1] == pytest.approx(m.pos[0], abs=1e-12)
    distance = np.linalg.norm(m.pos - m.pos[0], axis=1)
    holds = sc.rests[1::2]
    for a, b in holds:  # each hold is at the reach target, about 28 cm away
        at = (m.t >= a) & (m.t <= b)
        assert distance[at].min() > 0.25
    for a, b in sc.rests[2::2]:  # each rest between repetitions is back at the start
        at = (m.t >= a) & (m.t <= b)
        assert distance[at].max() < 1e-12


def test_seeds_are_reproducible_and_vary_plausibly():
    a, b = make_scenario("wrist-raise", seed=7), make_scenario("wrist-raise", seed=7)
    assert np.array_equal(a.motion.pos, b.motion.pos) and np.array_equal(a.motion.quat, b.motion.quat)
    nominal = scenario_defaults("wrist-raise")
    assert dict(make_scenario("wrist-raise", seed=0).params) == nominal
    arms = []
    for seed in range(1, 9):
        p = make_scenario("wrist-raise", seed=seed).params
        arms.append(p["upper_arm"] + p["forearm"])
        assert 0.92 <= p["upper_arm"] / 0.30 <= 1.08  # one body-size factor, at most ±8 %
        assert p["forearm"] / 0.27 == pytest.approx(p["upper_arm"] / 0.30)
        assert 0.85 <= p["raise_duration"] / 2.5 <= 1.15
    assert np.ptp(arms) > 0.01  # seeds do change the subject
    fixed = make_scenario("x-move", seed=5, distance=0.3)
    assert fixed.params["distance"] == 0.3  # explicit parameters are used exactly
    assert (fixed.motion.pos[-1] - fixed.motion.pos[0])[0] == pytest.approx(0.3, abs=1e-12)


def test_bad_input_fails_clearly():
    with pytest.raises(ValueError, match="choose one of: x-move, z-line"):
        make_scenario("x_move")
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['distanse'\]"):
        make_scenario("x-move", distanse=0.3)
    with pytest.raises(ValueError, match="leaves the arm's reach"):
        make_scenario("z-line", distance=0.8)
    with pytest.raises(ValueError, match="seed"):
        make_scenario("x-move", seed=-1)
    with pytest.raises(ValueError, match="move_duration"):
        make_scenario("x-move", move_duration=0.0)
    with pytest.raises(ValueError, match="occlusion"):
        make_scenario("z-line-occlusion", occlusion=(0.7, 0.3))


def test_rigid_chain_rates_match_numerical_derivatives_for_crossed_axes():
    """Two rotating, non-parallel axes exercise the ω_C × (C_kᵀ e_k θ_k') term of α_b."""
    from limbtrack.evaluation.motion_profiles import minimum_jerk
    from limbtrack.evaluation.rigid_chain import chain

    h = 1e-4
    t = np.arange(0.0, 1.0 + h / 2, h)
    seg = chain(t.size, [((0, 0, 1), minimum_jerk(t, 0.0, 1.0, 2.0)), np.eye(3)[[1, 2, 0]].T,
                         ((1, 1, 0), minimum_jerk(t, 0.2, 0.6, -1.5))])
    off, vel, acc = seg.point([0.1, 0.2, 0.3])
    alpha_num = (seg.omega[2:] - seg.omega[:-2]) / (2 * h)
    vel_num = (off[2:] - off[:-2]) / (2 * h)
    acc_num = (vel[2:] - vel[:-2]) / (2 * h)
    # h = 0.1 ms: a central difference errs by <= h·ΔJ/4 where a profile's jerk jumps (ΔJ of
    # order 100 rad/s³ here, so ~5e-3) and by O(h²) elsewhere; dropping the cross term of α_b
    # would err by ~|ω|² ≈ 10 rad/s².
    assert np.abs(alpha_num - seg.alpha[1:-1]).max() < 0.05
    assert np.abs(vel_num - vel[1:-1]).max() < 1e-6
    assert np.abs(acc_num - acc[1:-1]).max() < 0.02
    from scipy.spatial.transform import Rotation

    rot = Rotation.from_matrix(seg.rot)
    rate = (rot[:-1].inv() * rot[1:]).as_rotvec() / h
    assert np.abs(rate - 0.5 * (seg.omega[1:] + seg.omega[:-1])).max() < 1e-6  # O(h²|ω̈|)


def test_minimum_jerk_profile_has_the_textbook_values():
    from limbtrack.evaluation.motion_profiles import minimum_jerk, minimum_jerk_bump, piecewise_minimum_jerk

    t = np.array([0.5, 1.0, 1.5, 2.0, 3.0])
    p = minimum_jerk(t, start=1.0, duration=1.0, amplitude=0.3)
    assert p.value == pytest.approx([0.0, 0.0, 0.15, 0.3, 0.3])  # s(1/2) = 1/2
    assert p.rate == pytest.approx([0.0, 0.0, 1.875 * 0.3, 0.0, 0.0])  # peak 15/8 A/D at τ = 1/2
    # peak acceleration 10/√3 A/D² at τ = (3 - √3)/6
    tau = (3 - np.sqrt(3)) / 6
    assert minimum_jerk(np.array([1 + tau]), 1.0, 1.0, 0.3).accel[0] == pytest.approx(10 / np.sqrt(3) * 0.3)
    bump = minimum_jerk_bump(np.array([1.25, 1.5]), 1.0, 1.0, 2.0)
    assert bump.value == pytest.approx([2.0 * 16 * 0.25**2 * 0.75**2, 2.0])
    with pytest.raises(ValueError, match="step 1 starts at 0.5 s before step 0 ends"):
        piecewise_minimum_jerk(t, [0.0, 0.5], [1.0, 1.0], [1.0, -1.0])
    with pytest.raises(ValueError, match="positive duration"):
        minimum_jerk(t, 0.0, 0.0)
