"""Movement metrics against closed forms, published reference values and hand-built tracks."""

import numpy as np
import pytest

from limbtrack.assessment import (DRINKING_TASK, SegmentationParams, assess_track, elbow_flexion_deg, ldlj,
                                  match_by_overlap, n_velocity_peaks, shoulder_angles_deg,
                                  skeleton_angles, sparc, trunk_axes, uniform_track)
from limbtrack.assessment.joint_angles import movement_angles

FS = 100.0


def min_jerk_speed(n: int) -> np.ndarray:
    """Minimum-jerk speed profile on n samples over tau in [0, 1], unit distance over unit time."""
    tau = np.linspace(0.0, 1.0, n)
    return 30 * (tau**2 - 2 * tau**3 + tau**4)


def reaches(n=5, duration=1.2, distance=0.3, rest=1.0, fs=FS):
    """Minimum-jerk reaches back and forth along one direction, each preceded by ``rest`` s of rest;
    returns t (K,), pos (K, 3) and the true peak speed 1.875 D / T."""
    direction = np.array([1.0, 0.3, 0.2]) / np.linalg.norm([1.0, 0.3, 0.2])
    parts, p0 = [], np.zeros(3)
    for i in range(n):
        parts.append(np.tile(p0, (int(rest * fs), 1)))
        tau = np.arange(int(duration * fs) + 1) / (duration * fs)
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        parts.append(p0 + (1 if i % 2 == 0 else -1) * distance * s[:, None] * direction)
        p0 = parts[-1][-1]
    parts.append(np.tile(p0, (int(rest * fs), 1)))
    pos = np.concatenate(parts)
    return np.arange(len(pos)) / fs, pos, 1.875 * distance / duration


# --- reference values --------------------------------------------------------------------------

def test_sparc_of_the_gaussian_reference_profile():
    # Balasubramanian et al.'s reference: exp(-5 t²), t in [-1, 1) at 100 Hz (200 samples) = -1.41403;
    # the value depends on the samples (zero padding to 2^(8+4) points), so it is checked to its 5 decimals
    t = np.arange(-1.0, 1.0, 0.01)
    assert sparc(np.exp(-5 * t**2), 100.0) == pytest.approx(-1.41403, abs=5e-6)


def test_sparc_of_minimum_jerk():
    # min jerk ~ -1.40 (Balasubramanian et al. 2012/2015); sampling: 101 samples over 1 s give -1.406,
    # 121 give -1.400 (the FFT grid moves the band edge), so 0.01
    assert sparc(min_jerk_speed(101), 100.0) == pytest.approx(-1.40, abs=0.01)
    assert sparc(min_jerk_speed(121), 100.0) == pytest.approx(-1.40, abs=0.001)


def test_ldlj_of_minimum_jerk_against_the_closed_form():
    closed = -np.log(720 / 1.875**2)  # -5.3220: ∫(d²v/dt²)² = 720 D²/T⁵, v_peak = 1.875 D/T
    assert closed == pytest.approx(-5.32, abs=0.005)
    # sampling: second differences with second-order ends and the trapezoid rule; 101 samples give
    # -5.3158 (0.006 off), 1001 samples -5.3220
    assert ldlj(min_jerk_speed(101), 100.0) == pytest.approx(closed, abs=0.01)
    assert ldlj(min_jerk_speed(1001), 1000.0) == pytest.approx(closed, abs=1e-3)
    # dimensionless: the same profile scaled in amplitude and time gives the same value
    assert ldlj(0.37 * min_jerk_speed(201), 100.0) == pytest.approx(ldlj(min_jerk_speed(201), 100.0), abs=1e-9)


def test_a_rougher_profile_is_less_smooth():
    v = min_jerk_speed(121)
    wobble = v * (1 + 0.2 * np.sin(2 * np.pi * 4 * np.arange(121) / 100.0))
    assert sparc(wobble, 100.0) < sparc(v, 100.0) - 0.1
    assert ldlj(wobble, 100.0) < ldlj(v, 100.0) - 0.5


# --- velocity peaks ----------------------------------------------------------------------------

def two_bumps(dip: float, gap_s: float) -> np.ndarray:
    """Two Gaussian speed bumps of 0.5 m/s whose centres are ``gap_s`` apart, joined at ``dip`` m/s."""
    t = np.arange(0, 2.0, 0.01)
    a = 0.5 * np.exp(-((t - 0.6) / 0.1) ** 2)
    b = 0.5 * np.exp(-((t - 0.6 - gap_s) / 0.1) ** 2)
    return np.maximum(np.maximum(a, b), np.minimum(np.where((t > 0.6) & (t < 0.6 + gap_s), 0.5 - dip, 0), 0.5))


def test_velocity_peaks_rule():
    t = np.arange(0, 2.0, 0.01)
    one = 0.5 * np.exp(-((t - 1.0) / 0.2) ** 2)
    assert n_velocity_peaks(one, FS) == 1
    # a second bump after a dip of 100 mm/s: 2 peaks; after a dip of 10 mm/s (< 20 mm/s): 1
    base = 0.5 * np.exp(-((t - 0.6) / 0.15) ** 2) + 0.5 * np.exp(-((t - 1.2) / 0.15) ** 2)
    assert n_velocity_peaks(base, FS) == 2
    shallow = np.maximum(base, 0.5 * np.exp(-((t - 0.6) / 0.15) ** 2).max() * (t > 0.6) * (t < 1.2) - 0.01)
    assert n_velocity_peaks(shallow, FS) == 1
    # a shoulder on the rising flank: up to 0.3, down by 10 mm/s, up to 0.5: the rule as written (one side)
    # counts it, the two-sided default does not (it never falls back by 20 mm/s)
    rise = np.concatenate([np.linspace(0.05, 0.3, 20), np.linspace(0.3, 0.29, 5), np.linspace(0.29, 0.5, 20),
                           np.linspace(0.5, 0.05, 40)])
    assert n_velocity_peaks(rise, FS, sides=1) == 2
    assert n_velocity_peaks(rise, FS) == 1
    dip = rise.copy()
    dip[20:25] = np.linspace(0.3, 0.25, 5)  # a 50 mm/s dip: a sub-movement on both counts
    dip[25:45] = np.linspace(0.25, 0.5, 20)
    assert n_velocity_peaks(dip, FS, sides=1) == 2 and n_velocity_peaks(dip, FS) == 2
    # two clear peaks only 100 ms apart (< 150 ms) count once
    close = 0.5 * np.exp(-((t - 0.6) / 0.03) ** 2) + 0.5 * np.exp(-((t - 0.7) / 0.03) ** 2)
    assert n_velocity_peaks(close, FS) == 1


# --- segmentation and the targets ------------------------------------------------------

def test_minimum_jerk_reaches_meet_the_targets():
    # issue 15 target: 1 mm noise, 100 Hz: SPARC within 0.05 of -1.40, one velocity peak per reach,
    # path ratio <= 1.02, peak speed within 3 %
    t, pos, v_peak = reaches()
    noisy = pos + 0.001 * np.random.default_rng(0).standard_normal(pos.shape)
    table = assess_track(t, noisy).movements
    assert len(table) == 5
    assert np.all(np.abs(table.sparc + 1.40) <= 0.05)
    assert np.all(table.n_velocity_peaks == 1)
    assert np.all(table.path_ratio <= 1.02)
    err = np.abs(table.peak_speed_mps / v_peak - 1)
    # the speed noise after the 6 Hz filter is about 8 mm/s (1.8 % of the 0.47 m/s peak), so a single
    # reach can miss 3 %: the mean over reaches meets it, each reach stays inside 3 sigma (5.4 %)
    assert err.mean() <= 0.03 and err.max() <= 0.054
    # onsets and offsets at 10 % of the peak: 30 tau²(1 - tau)² = 0.1875 at tau = 0.0863, so a reach is
    # above 10 % of its peak for 0.827 of its duration; 0.03 s = 3 samples for the noise at the crossing
    assert np.all(np.abs(table.duration_s - 0.827 * 1.2) <= 0.03)
    starts = 1.0 + np.arange(5) * (2.2 + 1 / FS) + 0.0863 * 1.2  # each reach takes 121 samples after 100 of rest
    assert np.allclose(table.start_s, starts, atol=0.03)


def test_noise_free_reaches_are_exact():
    t, pos, v_peak = reaches(n=3)
    table = assess_track(t, pos).movements
    # the movement's own cut-off, 2.5 x its band edge (about 3.5 Hz for a 1.2 s reach; the zero-phase
    # filter's gain there is 1 / (1 + 0.4^4) = 0.975), lowers the peak by 0.1 %: 0.2 % allowed
    assert np.allclose(table.peak_speed_mps, v_peak, rtol=2e-3)
    assert np.allclose(table.path_length_m, 0.3 * 0.983, rtol=0.01)  # the path between the 10 % points
    assert np.allclose(table.time_to_peak_pct, 50.0, atol=1.5)
    assert np.allclose(table.sparc, -1.40, atol=0.005)


def test_drinking_task_protocol_widens_the_movement():
    t, pos, _ = reaches(n=2)
    wide = assess_track(t, pos, params=DRINKING_TASK).movements
    narrow = assess_track(t, pos).movements
    # 2 % of peak at tau = 0.0374 instead of 0.0863: durations (1 - 2 tau) T = 1.110 s and 0.993 s;
    # 0.015 s: each end falls on the 10 ms grid (up to 5 ms off) and the low-pass rounds the foot
    # of the profile, which moves a 2 % crossing by a few ms more
    assert np.allclose(wide.duration_s, (1 - 2 * 0.0374) * 1.2, atol=0.015)
    assert np.allclose(narrow.duration_s, (1 - 2 * 0.0863) * 1.2, atol=0.015)


def test_short_pause_does_not_split_but_a_rest_does():
    # back and forth without a pause: the speed stays below the 0.05 m/s exit level for about 0.3 s at the
    # turn (0.21 s of the profiles, widened by the 6 Hz filter): a 0.5 s min_rest_s keeps one movement
    t, pos, _ = reaches(n=2, rest=0.0)
    assert len(assess_track(t, pos, params=SegmentationParams(min_rest_s=0.5)).movements) == 1
    assert len(assess_track(t, pos, params=SegmentationParams(min_rest_s=0.1)).movements) == 2
    t, pos, _ = reaches(n=2, rest=0.5)
    assert len(assess_track(t, pos).movements) == 2


def test_speed_jitter_does_not_split_a_slow_movement():
    # one movement: a 0.38 m/s burst, then 4 s at 0.08 m/s (between the 0.05 exit and 0.10 enter
    # levels), with 3 mm of white position noise (a Kinect wrist's jitter). Rests are found on the
    # speed low-passed at rest_cutoff_hz = 2 Hz, whose noise is about 4 mm/s here (the 0.03 m/s
    # margin to the exit level is 7 sigma): never split over 20 seeds. On the 6 Hz speed (noise about
    # 20 mm/s) the same track falls below the exit level for longer than min_rest_s now and then
    # (6 of 20 seeds split): the contrast shows what the rest filter is for
    t = np.arange(0, 8, 1 / FS)
    ramp = np.clip(np.minimum((t - 1.0) / 0.3, (6.0 - t) / 0.3), 0, 1)
    v = (0.5 - 0.5 * np.cos(np.pi * ramp)) * (0.08 + 0.3 * np.exp(-((t - 1.8) / 0.2) ** 2))
    pos = np.stack([np.cumsum(v) / FS, np.zeros_like(t), np.zeros_like(t)], axis=1)
    counts = {rc: [len(assess_track(t, pos + 0.003 * np.random.default_rng(s).standard_normal(pos.shape),
                                    params=SegmentationParams(rest_cutoff_hz=rc)).movements) for s in range(20)]
              for rc in (2.0, 6.0)}
    assert counts[2.0] == [1] * 20
    assert sum(n > 1 for n in counts[6.0]) >= 3

def test_long_irregular_movement_keeps_its_cut_off():
    # a 54 s movement going back and forth, its velocity random in 0.5-4 Hz (a BROAD translation phase):
    # the speed's spectrum is ruled by its mean speed, so its 0.05 band edge is erratic and low (0.42 Hz
    # for this seed, a 1 Hz cut-off that would flatten every sub-movement), while the velocity's edge
    # stays at the motion's band (5.3 Hz, so the cut-off stays at the 6 Hz cap): the movement is
    # assessed exactly as with one 6 Hz filter
    from scipy.signal import butter, sosfiltfilt

    from limbtrack.assessment.smoothness import band_edge

    t = np.arange(0, 58, 1 / FS)
    sos = butter(4, [0.5, 4.0], btype="band", fs=FS, output="sos")
    ramp = np.clip(np.minimum((t - 2.0) / 1.0, (56.0 - t) / 1.0), 0, 1)
    v = sosfiltfilt(sos, np.random.default_rng(0).standard_normal((t.size, 3)), axis=0) * (0.5 - 0.5 * np.cos(np.pi * ramp))[:, None]
    v *= 2.0 / np.abs(v).max()
    inside = (t > 3.0) & (t < 55.0)
    assert band_edge(np.linalg.norm(v[inside], axis=1), FS) < 1.0 and band_edge(v[inside], FS) > 4.5
    pos = np.cumsum(v, axis=0) / FS
    own = assess_track(t, pos).movements
    fixed = assess_track(t, pos, params=SegmentationParams(band_factor=0)).movements
    assert len(own) == 1 and own.peak_speed_mps.iloc[0] == fixed.peak_speed_mps.iloc[0]

def test_reach_and_return_has_no_path_ratio():
    t, pos, _ = reaches(n=2, rest=0.0)
    padded = np.pad(pos, ((100, 100), (0, 0)), mode="edge")
    row = assess_track(np.arange(t.size + 200) / FS, padded, params=SegmentationParams(min_rest_s=0.5)).movements.iloc[0]
    assert np.isnan(row.path_ratio)  # ends where it started: the ratio is undefined, not a number
    assert row.n_velocity_peaks == 2


def test_inputs_are_not_modified():
    t, pos, _ = reaches(n=2)
    pos.setflags(write=False)
    t.setflags(write=False)
    sigma = np.full(pos.shape, 0.001)
    sigma.setflags(write=False)
    assess_track(t, pos, sigma=sigma, n_draws=3)  # read-only arrays: any write would raise


# --- bad input ---------------------------------------------------------------------------------

def test_constant_track_gives_an_empty_table_with_the_reason():
    t = np.arange(500) / FS
    result = assess_track(t, np.tile([0.1, 0.2, 2.0], (500, 1)))
    assert result.movements.empty
    assert any("no movement" in n for n in result.notes)


def test_movement_cut_by_the_track_edge_is_left_out_with_a_note():
    t, pos, _ = reaches(n=2)
    cut = slice(150, None)  # starts in the middle of the first reach
    result = assess_track(t[cut], pos[cut])
    assert len(result.movements) == 1
    assert any("cut by the start or end" in n for n in result.notes)


def test_gap_splits_and_cuts_movements():
    t, pos, _ = reaches(n=3)
    holed = pos.copy()
    holed[360:380] = np.nan  # inside the second reach (3.21-4.41 s)
    result = assess_track(t, holed)
    assert len(result.movements) == 2
    assert not ((result.movements.start_s < 3.8) & (result.movements.end_s > 3.6)).any()
    assert any("cut by the start or end of the track or by a gap" in n for n in result.notes)


@pytest.mark.parametrize("case, message", [
    ("nan", "every sample is NaN"),
    ("short", "too short"),
    ("irregular", "irregular sampling"),
    ("slow", "too slowly"),
    ("backwards", "increase strictly"),
])
def test_bad_tracks_raise_clear_errors(case, message):
    t = np.arange(300) / FS
    pos = np.zeros((300, 3))
    if case == "nan":
        pos[:] = np.nan
    elif case == "short":
        t, pos = t[:10], pos[:10]
    elif case == "irregular":
        t = np.cumsum(np.random.default_rng(0).uniform(0.005, 0.015, 300))
    elif case == "slow":
        t = t * 10  # 10 Hz
    elif case == "backwards":
        t = t.copy()
        t[5] = t[3]
    with pytest.raises(ValueError, match=message):
        assess_track(t, pos)


def test_uniform_track_resamples_irregular_times():
    rng = np.random.default_rng(1)
    t, pos, v_peak = reaches(n=2, fs=30.0)
    keep = np.sort(rng.choice(t.size, int(0.8 * t.size), replace=False))  # 20 % of frames dropped
    tu, pu, _, note = uniform_track(t[keep], pos[keep], fs=30.0)
    assert "resampled" in note
    table = assess_track(tu, pu).movements
    assert len(table) == 2
    assert np.allclose(table.peak_speed_mps, v_peak, rtol=0.05)  # linear interpolation of dropped frames


def test_segmentation_params_are_checked():
    with pytest.raises(ValueError, match="fraction"):
        SegmentationParams(fraction=1.5)
    with pytest.raises(ValueError, match="exit_speed_mps"):
        SegmentationParams(enter_speed_mps=0.05, exit_speed_mps=0.1)


# --- matching ----------------------------------------------------------------------------------

def test_match_by_overlap():
    ref = np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]])
    est = np.array([[0.1, 1.1], [2.0, 4.6], [6.0, 7.0]])
    # [2, 4.6] spans two reference movements: its common time with [2, 3] is 1 s of its 2.6 s (0.38),
    # with [4, 5] 0.6 s (0.23); none reaches half, so no match at 0.5
    assert match_by_overlap(ref, est) == [(0, 0)]
    assert match_by_overlap(ref, est, min_overlap=0.3) == [(0, 0), (1, 1)]
    assert match_by_overlap(ref, est, min_overlap=0.2) == [(0, 0), (1, 1)]  # one-to-one: [4, 5] stays unmatched
    assert match_by_overlap(ref, np.zeros((0, 2))) == []


# --- joint angles ------------------------------------------------------------------------------

def skeleton(arm: np.ndarray, forearm: np.ndarray) -> dict[str, np.ndarray]:
    """A subject facing the camera (camera frame, architecture.md: y up, the subject's forward = -z,
    the subject's right = camera +x), right shoulder at the origin; ``arm``, ``forearm`` (M, 3) segment vectors."""
    m = arm.shape[0]
    tile = lambda p: np.tile(np.asarray(p, dtype=float), (m, 1))  # noqa: E731
    return {"ShoulderRight": tile([0, 0, 0]), "ShoulderLeft": tile([-0.35, 0, 0]),
            "SpineShoulder": tile([-0.175, 0.02, 0]), "SpineBase": tile([-0.175, -0.5, 0]),
            "ElbowRight": arm, "WristRight": arm + forearm}


def test_angles_of_hand_built_poses():
    # "out" is 80 deg of abduction: at 90 the sagittal projection vanishes and flexion is undefined
    out = 0.3 * np.array([np.sin(np.radians(80)), -np.cos(np.radians(80)), 0])
    down, forward = np.array([0, -0.3, 0.0]), np.array([0, 0, -0.3])
    arm = np.stack([down, forward, out, (down + forward) / np.sqrt(2)])
    forearm = np.stack([down, np.array([0, 0.25, 0]), out, down])
    angles = skeleton_angles(skeleton(arm, forearm), side="right")
    # hanging: 0/0; forward at shoulder height: flexion 90; sideways: abduction 90; 45 deg forward: 45
    assert np.allclose(angles["shoulder_flexion"], [0, 90, 0, 45], atol=1e-9)
    assert np.allclose(angles["shoulder_abduction"], [0, 0, 80, 0], atol=1e-9)
    assert np.allclose(angles["shoulder_elevation"], [0, 90, 80, 45], atol=1e-6)  # arccos near 1: sqrt(eps) rounding
    # elbow: straight arm 0; forearm bent up 90 deg from the forward arm: 90
    assert np.allclose(angles["elbow_flexion"][:3], [0, 90, 0], atol=1e-5)  # arccos near 1, as above
    assert angles["elbow_flexion"][3] == pytest.approx(45, abs=1e-9)


def test_left_arm_abduction_points_the_other_way():
    up, right, fwd = trunk_axes(np.array([[0, 0.5, 0]]), np.zeros((1, 3)), np.array([[0.2, 0.5, 0]]),
                                np.array([[-0.2, 0.5, 0]]))
    assert np.allclose(fwd, [[0, 0, -1]])  # facing the camera
    _, abd = shoulder_angles_deg(np.array([[-0.2, 0.5, 0]]), np.array([[-0.5, 0.5, 0]]), up, right, fwd, side="left")
    assert abd[0] == pytest.approx(90)
    assert elbow_flexion_deg(np.zeros((1, 3)), np.array([[0, -1.0, 0]]), np.array([[1.0, -1.0, 0]]))[0] == pytest.approx(90)


def test_range_of_motion_and_trunk_displacement():
    m = 11
    theta = np.radians(np.linspace(0, 60, m))  # flexion from 0 to 60 deg
    arm = 0.3 * np.stack([np.zeros(m), -np.cos(theta), -np.sin(theta)], axis=1)
    joints = skeleton(arm, arm)
    joints["SpineShoulder"] = joints["SpineShoulder"] + np.linspace(0, 0.05, m)[:, None] * np.array([0, 0, -1.0])
    t = np.arange(m) * 0.1
    row = movement_angles(t, skeleton_angles(joints), 0.0, 1.0)
    # the trunk leans forward by atan(50 / 520) = 5.49 deg meanwhile, and flexion is relative to the trunk
    assert row["shoulder_flexion_rom_deg"] == pytest.approx(60 + np.degrees(np.arctan(0.05 / 0.52)), abs=1e-6)
    assert row["trunk_displacement_mm"] == pytest.approx(50, abs=1e-6)
    assert row["elbow_flexion_rom_deg"] == pytest.approx(0, abs=1e-4)  # arccos near 1: rounding of sqrt(eps) rad
    assert np.isnan(movement_angles(t, skeleton_angles(joints), 5.0, 6.0)["shoulder_flexion_rom_deg"])


def test_missing_skeleton_joints_are_named():
    joints = skeleton(np.zeros((3, 3)) + [0, -0.3, 0], np.zeros((3, 3)) + [0, -0.3, 0])
    del joints["ElbowRight"]
    with pytest.raises(ValueError, match="ElbowRight"):
        skeleton_angles(joints)


def test_peak_flag_reaches_one_period_of_the_low_pass():
    from limbtrack.assessment.session import peak_without_kinect

    t, pos, _ = reaches(n=2)
    seg = assess_track(t, pos).segmentation
    peak = seg.movements[0].peak
    reach = int(np.ceil(FS / 6.0))  # 1 / 6 Hz = 17 samples at 100 Hz
    for gap_end, flagged in ((peak - reach, True), (peak - reach - 1, False)):
        support = np.ones(t.size, dtype=bool)
        support[gap_end - 50: gap_end + 1] = False  # 0.5 s without the Kinect, ending at gap_end
        assert peak_without_kinect(seg, support).tolist() == [flagged, False]
    with pytest.raises(ValueError, match="kinect_support"):
        peak_without_kinect(seg, np.ones(5, dtype=bool))
