"""``limbtrack assess``: fused tracks, Kinect joint CSVs and skeletons in; movements.csv, report.md, figures out; bad input."""

import numpy as np
import pandas as pd
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.sensors import JointStream, Trajectory, write_csv

from test_assessment import reaches

COLUMNS = ["movement", "start_s", "end_s", "duration_s", "path_length_m", "path_ratio", "peak_speed_mps",
           "time_to_peak_pct", "n_velocity_peaks", "sparc", "ldlj"]  # issue 15, in this order


def fused_csv(path, n=4, sigma=0.001, seed=0):
    t, pos, v_peak = reaches(n=n)
    noisy = pos + sigma * np.random.default_rng(seed).standard_normal(pos.shape)
    write_csv(Trajectory(t=t, pos=noisy, sigma=np.full(pos.shape, sigma), source=np.full(t.size, "both")), path)
    return v_peak


def run(capsys, *argv):
    rc = main(["assess", *map(str, argv)])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return rc, captured


def test_fused_track_gives_the_table_report_and_figures(tmp_path, capsys):
    v_peak = fused_csv(tmp_path / "fused.csv")
    before = (tmp_path / "fused.csv").read_bytes()
    rc, cap = run(capsys, tmp_path / "fused.csv", "--out", tmp_path / "out", "--draws", 10)
    assert rc == 0 and "4 movement(s)" in cap.out
    assert (tmp_path / "fused.csv").read_bytes() == before  # the input is never written
    table = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert list(table.columns[: len(COLUMNS)]) == COLUMNS
    assert {f"{c}_std" for c in COLUMNS[3:]} <= set(table.columns)  # sx, sy, sz give every metric a spread
    assert len(table) == 4 and (table.n_velocity_peaks == 1).all()
    assert np.allclose(table.peak_speed_mps, v_peak, rtol=0.054)  # 3 sigma of the speed noise (test_assessment)
    # 1 mm noise: the peak-speed spread is the speed noise after the 6 Hz filter, 5-10 mm/s
    assert ((table.peak_speed_mps_std > 0.003) & (table.peak_speed_mps_std < 0.015)).all()
    report = (tmp_path / "out" / "report.md").read_text()
    assert "4 movement(s)" in report and "sparc" in report and "## Definitions" in report
    assert "both 100 %" in report  # the fuse output's source column summarised
    for name in ("speed_profiles.png", "movement_metrics.png"):
        png = tmp_path / "out" / "figures" / name
        assert png.stat().st_size > 10_000
        assert png.with_suffix(".pdf").read_bytes().startswith(b"%PDF")  # the vector copy beside it
        from PIL import Image

        with Image.open(png) as image:
            assert round(image.info["dpi"][0]) == 300


def test_kinect_joint_csv_uses_tracked_samples_and_resamples(tmp_path, capsys):
    t, pos, v_peak = reaches(n=3, fs=30.0)
    rng = np.random.default_rng(2)
    state = np.where(rng.random(t.size) < 0.1, 0, 2)  # 10 % of the frames not tracked
    positions = np.where(state[:, None] == 2, pos + 0.002 * rng.standard_normal(pos.shape), np.nan)
    elbow = pos + np.array([0.0, 0.25, 0.0])
    stream = JointStream(t=t, positions=np.stack([positions, elbow], axis=1), joints=("WristRight", "ElbowRight"),
                         state=np.stack([state, np.full(t.size, 2)], axis=1))
    write_csv(stream, tmp_path / "kinect.csv")
    rc, cap = run(capsys, tmp_path / "kinect.csv", "--out", tmp_path / "out", "--no-figures")
    assert rc == 0
    table = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert len(table) == 3
    assert not any(c.endswith("_std") for c in table.columns)  # a Kinect stream has no sigma: no spread claimed
    assert np.allclose(table.peak_speed_mps, v_peak, rtol=0.1)
    report = (tmp_path / "out" / "report.md").read_text()
    assert "tracked of" in report and "resampled onto a uniform 30 Hz grid" in report
    assert not (tmp_path / "out" / "figures").exists()


def test_skeleton_adds_angles_and_trunk(tmp_path, capsys):
    fused_csv(tmp_path / "fused.csv", n=2)
    t = np.arange(0, 5.5, 1 / 30)
    m = t.size
    theta = np.radians(30 + 30 * np.sin(2 * np.pi * t / 2.2))  # flexion between 0 and 60 deg
    arm = 0.3 * np.stack([np.zeros(m), -np.cos(theta), -np.sin(theta)], axis=1)
    tile = lambda p: np.tile(p, (m, 1))  # noqa: E731
    joints = {"ShoulderRight": tile([0.0, 0, 0]), "ShoulderLeft": tile([-0.35, 0, 0]),
              "SpineShoulder": tile([-0.175, 0.02, 0]), "SpineBase": tile([-0.175, -0.5, 0]),
              "ElbowRight": arm, "WristRight": arm + arm}
    stream = JointStream(t=t, positions=np.stack(list(joints.values()), axis=1), joints=tuple(joints))
    write_csv(stream, tmp_path / "skeleton.csv")
    rc, _ = run(capsys, tmp_path / "fused.csv", "--out", tmp_path / "out", "--skeleton", tmp_path / "skeleton.csv",
                "--draws", 3, "--no-figures")
    assert rc == 0
    table = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert {"elbow_flexion_rom_deg", "shoulder_flexion_rom_deg", "trunk_displacement_mm"} <= set(table.columns)
    assert (table.shoulder_flexion_rom_deg > 20).all() and (table.shoulder_flexion_rom_deg <= 60 + 1e-6).all()
    assert np.allclose(table.trunk_displacement_mm, 0, atol=1e-6)  # the trunk does not move
    assert np.allclose(table.elbow_flexion_rom_deg, 0, atol=1e-3)  # a straight arm
    # a noise-free skeleton: the still trunk's jitter is estimated as zero, so no trunk spread (1e-9:
    # float rounding); the moving arm's estimate holds only its own acceleration (0.6 m * (2 pi / 2.2 s)^2
    # * 0.5 rad / 30² Hz² = 3 mm in the second differences at most, mostly far less; the MAD keeps
    # a fraction of it): under 1 mm, so the elbow spread stays under 0.1 deg
    assert np.all(table.trunk_displacement_mm_std <= 1e-9)
    assert np.all(table.elbow_flexion_rom_deg_std < 0.1)
    report = (tmp_path / "out" / "report.md").read_text()
    assert "estimated from the skeleton" in report and "WristRight 0." in report
    rc, _ = run(capsys, tmp_path / "fused.csv", "--out", tmp_path / "out2", "--skeleton", tmp_path / "skeleton.csv",
                "--draws", 10, "--no-figures", "--joint-sigma", 5)
    assert rc == 0
    table = pd.read_csv(tmp_path / "out2" / "movements.csv")
    assert np.all(table.shoulder_flexion_rom_deg_std > 0) and np.all(table.trunk_displacement_mm_std > 0)
    assert "WristRight 5.0 mm" in (tmp_path / "out2" / "report.md").read_text()


def test_untracked_skeleton_gives_empty_angle_cells_and_no_nan_in_the_report(tmp_path, capsys):
    fused_csv(tmp_path / "fused.csv", n=2)
    t = np.arange(100) / 30.0
    names = ("ShoulderRight", "ShoulderLeft", "SpineShoulder", "SpineBase", "ElbowRight", "WristRight")
    positions = np.random.default_rng(0).normal(size=(100, len(names), 3))
    write_csv(JointStream(t=t, positions=positions, joints=names, state=np.zeros((100, len(names)), np.int8)),
              tmp_path / "skeleton.csv")  # no joint ever tracked
    rc, _ = run(capsys, tmp_path / "fused.csv", "--out", tmp_path / "out", "--skeleton", tmp_path / "skeleton.csv",
                "--draws", 3, "--no-figures")
    assert rc == 0
    table = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert table.elbow_flexion_rom_deg.isna().all() and table.elbow_flexion_rom_deg_std.isna().all()  # empty cells
    report = (tmp_path / "out" / "report.md").read_text()
    assert "nan" not in report.lower() and "not estimated (fewer than 5 tracked frames)" in report


@pytest.mark.parametrize("case, message", [("fraction", "fraction: the onset level is a fraction of the peak speed"),
                                           ("draws", "--draws: need at least 2 draws"),
                                           ("skeleton-not-joints", "is not a joint file"),
                                           ("duplicate-times", "duplicated timestamp")])
def test_bad_options_and_files_are_one_clear_line(tmp_path, capsys, case, message):
    fused_csv(tmp_path / "fused.csv", n=2)
    track, extra = tmp_path / "fused.csv", []
    if case == "fraction":
        extra = ["--fraction", "2"]
    elif case == "draws":
        extra = ["--draws", "1"]
    elif case == "skeleton-not-joints":
        extra = ["--skeleton", tmp_path / "fused.csv"]
    else:
        frame = pd.read_csv(track)
        pd.concat([frame.iloc[:10], frame.iloc[9:]]).to_csv(tmp_path / "dup.csv", index=False)
        track = tmp_path / "dup.csv"
    before = track.read_bytes()
    rc, cap = run(capsys, track, "--out", tmp_path / "out", *extra)
    assert rc == 2 and message in cap.err and len(cap.err.strip().splitlines()) == 1
    assert track.read_bytes() == before


@pytest.mark.parametrize("extra, message", [(["--joint-sigma", "-1"], "--joint-sigma: a 1-sigma in mm >= 0"),
                                            (["--joint-sigma", "3"], "only with --skeleton")])
def test_bad_joint_sigma_is_one_clear_line(tmp_path, capsys, extra, message):
    fused_csv(tmp_path / "fused.csv", n=2)
    skeleton = ["--skeleton", tmp_path / "fused.csv"] if "-1" in extra else []
    rc, cap = run(capsys, tmp_path / "fused.csv", "--out", tmp_path / "out", *skeleton, *extra)
    assert rc == 2 and message in cap.err and len(cap.err.strip().splitlines()) == 1


def test_track_without_movement_gives_an_empty_table_and_the_reason(tmp_path, capsys):
    t = np.arange(600) / 100.0
    write_csv(Trajectory(t=t, pos=np.tile([0.1, 0.2, 2.0], (600, 1))), tmp_path / "still.csv")
    rc, cap = run(capsys, tmp_path / "still.csv", "--out", tmp_path / "out")
    assert rc == 0 and "0 movement(s)" in cap.out and "no movement" in cap.out
    table = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert table.empty and list(table.columns) == COLUMNS
    report = (tmp_path / "out" / "report.md").read_text()
    assert "## No movements" in report and "never stays above 0.1 m/s" in report
    assert "nan" not in report.lower()


def test_undefined_values_are_empty_cells_not_numbers(tmp_path, capsys):
    # one circle of 0.1 m radius in 2 s (minimum-jerk timing), between two rests: it ends where it started
    tau = np.linspace(0, 1, 201)
    angle = 2 * np.pi * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    circle = np.stack([0.1 * np.cos(angle), 0.1 * np.sin(angle), np.full(tau.size, 2.0)], axis=1)
    pos = np.pad(circle, ((100, 100), (0, 0)), mode="edge")
    write_csv(Trajectory(t=np.arange(pos.shape[0]) / 100.0, pos=pos), tmp_path / "circle.csv")
    rc, _ = run(capsys, tmp_path / "circle.csv", "--out", tmp_path / "out", "--no-figures")
    assert rc == 0
    text = (tmp_path / "out" / "movements.csv").read_text()
    assert "nan" not in text.lower()
    rows = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert rows.path_ratio.isna().any()  # a movement ending where it started has no path ratio: an empty cell


@pytest.mark.parametrize("case, message", [
    ("short", "too short"),
    ("imu", "an IMU recording, not a track"),
    ("missing", "no such file"),
    ("out-is-file", "is a file, not a folder"),
    ("slow", "too slowly"),
    ("nan", "no value for x, y, z"),
])
def test_bad_input_is_one_clear_line(tmp_path, capsys, case, message):
    path = tmp_path / "track.csv"
    out = tmp_path / "out"
    t = np.arange(400) / 100.0
    pos = np.zeros((400, 3)) + [0.0, 0.0, 2.0]
    if case == "short":
        write_csv(Trajectory(t=t[:12], pos=pos[:12]), path)
    elif case == "imu":
        pd.DataFrame({"t": t, "ax": 0.0, "ay": 0.0, "az": 9.81, "gx": 0.0, "gy": 0.0, "gz": 0.0}).to_csv(path, index=False)
    elif case == "missing":
        path = tmp_path / "nothing.csv"
    elif case == "out-is-file":
        write_csv(Trajectory(t=t, pos=pos), path)
        out.write_text("a file")
    elif case == "slow":
        write_csv(Trajectory(t=t * 10, pos=pos), path)
    elif case == "nan":
        frame = pd.DataFrame({"t": t, "x": np.nan, "y": np.nan, "z": np.nan})
        frame.to_csv(path, index=False)
    rc, cap = run(capsys, path, "--out", out)
    assert rc == 2
    assert cap.err.startswith("limbtrack assess: error:") and message in cap.err
    assert len(cap.err.strip().splitlines()) == 1


def test_a_real_fuse_output_is_assessed_against_the_truth(tmp_path, capsys):
    # end to end: simulated IMU and Kinect of eight reaches -> limbtrack fuse -> limbtrack assess
    from limbtrack.assessment import assess_track
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.preprocessing.rotations import to_rotation
    from limbtrack.sensors import read_csv
    from limbtrack.sensors.imu_sim import simulate_imu
    from limbtrack.sensors.kinect_sim import default_camera_pose, simulate_kinect
    from limbtrack.sensors.orientation import earth_frame_imu

    scenario = make_scenario("reach-return", 0)
    imu, imu_truth = simulate_imu(scenario.motion, preset="bmi160", seed=0)
    joints, _ = simulate_kinect(scenario.motion, seed=0)
    write_csv(imu, tmp_path / "imu.csv")
    write_csv(joints, tmp_path / "kinect.csv")
    pose = default_camera_pose()
    q0 = np.array(earth_frame_imu(read_csv(tmp_path / "imu.csv")).quat[0])  # as in tests/test_fuse_cli.py
    align = (to_rotation(np.array(imu_truth.quat[0])) * to_rotation(q0).inv()).as_matrix()
    rotation = ",".join(f"{v:.12g}" for v in (np.array(pose.rotation) @ align).ravel())
    assert main(["fuse", "--imu", str(tmp_path / "imu.csv"), "--kinect", str(tmp_path / "kinect.csv"),
                 "--estimator", "gated-kalman", "--calibrate", "none", f"--rotation={rotation}",
                 "--kinect-latency", "0.06", "--out", str(tmp_path / "fused.csv")]) == 0
    rc, _ = run(capsys, tmp_path / "fused.csv", "--out", tmp_path / "out", "--draws", 10, "--no-figures")
    assert rc == 0
    table = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert {"peak_speed_mps_std", "sparc_std"} <= set(table.columns)  # the fuse output's sx, sy, sz were read
    grid = np.arange(0.0, scenario.motion.t[-1], 0.01)
    truth_pos = pose.to_camera(np.stack([np.interp(grid, scenario.motion.t, scenario.motion.pos[:, a]) for a in range(3)], 1))
    truth = assess_track(grid, truth_pos).movements
    assert len(truth) == 8 and len(table) == len(truth)
    # onsets: the fused track's wobble at rest moves the 10 % crossing (46 mm/s) by up to 0.09 s here
    assert np.allclose(table.start_s, truth.start_s, atol=0.15)
    # measured here: peak speed 6.9 % off in the median (the Kinect's noise lifts the fused peak), SPARC 0.012;
    # the harness gives 4.8 % and 0.075 over two seeds (benchmarks/assessment.py): bounds 10 % and 0.15
    assert np.median(np.abs(table.peak_speed_mps / truth.peak_speed_mps - 1)) < 0.10
    assert np.median(np.abs(table.sparc - truth.sparc)) < 0.15


def test_metric_figure_bars_stop_at_the_bounds_of_each_metric():
    from limbtrack.evaluation.assessment_report import bounded_error_bars

    # a slow peak speed of 0.1 m/s with a 0.3 m/s sigma: the bar goes down to 0, not to -0.2
    np.testing.assert_allclose(bounded_error_bars("peak_speed_mps", np.array([0.1, 1.0]), np.array([0.3, 0.3])),
                               [[0.1, 0.3], [0.3, 0.3]])
    # SPARC <= -1 (an arc over a normalised band is at least 1 long); a SPARC of 0 (degenerate band) gets
    # no upper bar
    np.testing.assert_allclose(bounded_error_bars("sparc", np.array([-1.2, -3.0, 0.0]), np.array([0.5, 0.5, 0.5])),
                               [[0.5, 0.5, 0.5], [0.2, 0.5, 0.0]])
    # a path ratio is >= 1, a movement has >= 1 velocity peak; LDLJ is unbounded; NaN gives no bar
    np.testing.assert_allclose(bounded_error_bars("path_ratio", np.array([1.05, np.nan]), np.array([0.2, 0.2])),
                               [[0.05, 0.0], [0.2, 0.0]])
    np.testing.assert_allclose(bounded_error_bars("n_velocity_peaks", np.array([1.0]), np.array([0.7])), [[0.0], [0.7]])
    np.testing.assert_allclose(bounded_error_bars("ldlj", np.array([-5.0]), np.array([9.0])), [[9.0], [9.0]])


def test_peaks_near_samples_without_a_kinect_are_flagged(tmp_path, capsys):
    # four reaches, the Kinect lost for 0.5 s ending just before the second reach's peak (a bridge and its
    # reacquisition): that movement alone is flagged, in the table and in a note of the report
    from limbtrack.assessment import assess_track

    t, pos, _ = reaches(n=4)
    plain = assess_track(t, pos)
    peak_t = float(plain.segmentation.t[plain.segmentation.movements[1].peak])
    source = np.where((t > peak_t - 0.6) & (t < peak_t - 0.1), "imu", "both")
    write_csv(Trajectory(t=t, pos=pos, sigma=np.full(pos.shape, 0.001), source=source), tmp_path / "fused.csv")
    rc, _ = run(capsys, tmp_path / "fused.csv", "--out", tmp_path / "out", "--draws", 5)
    assert rc == 0
    table = pd.read_csv(tmp_path / "out" / "movements.csv")
    assert table.peak_without_kinect.tolist() == [False, True, False, False]
    assert all((tmp_path / "out" / "figures" / f).stat().st_size > 0 for f in ("speed_profiles.png", "movement_metrics.png"))
    assert "1 of 4 movement(s) have their peak speed within" in (tmp_path / "out" / "report.md").read_text()


def test_fuse_smooth_writes_the_offline_track_assess_is_best_fed_with(tmp_path, capsys):
    # the simulated reach-return recording (8 reaches) -> calibrate -> fuse (causal) and fuse --smooth (offline
    # RTS, robust) -> assess: measured peak-speed error (median over the reaches) 4.1 % causal, 0.2 % smoothed
    from limbtrack.assessment import assess_track
    from limbtrack.sensors import read_csv
    from limbtrack.sensors.kinect_sim import default_camera_pose

    from sim_recordings import calibrate, write_recording

    sc, _ = write_recording(tmp_path, "reach-return", 0)
    cal = calibrate(tmp_path)
    errors = {}
    for extra, name in (([], "causal"), (["--smooth"], "smoothed")):
        assert main(["fuse", "--imu", str(tmp_path / "imu.csv"), "--kinect", str(tmp_path / "kinect.csv"),
                     "--calibration", str(cal), *extra, "--out", str(tmp_path / f"{name}.csv")]) == 0
        rc, _ = run(capsys, tmp_path / f"{name}.csv", "--out", tmp_path / name, "--draws", 5, "--no-figures")
        assert rc == 0
        errors[name] = pd.read_csv(tmp_path / name / "movements.csv")
    smoothed = read_csv(tmp_path / "smoothed.csv")
    assert np.all(np.diff(smoothed.t) > 0) and set(smoothed.source) <= {"both", "imu"} and smoothed.sigma is not None
    pose = default_camera_pose()
    grid = np.arange(0.0, sc.motion.t[-1], 0.01)
    truth = assess_track(grid, pose.to_camera(np.stack([np.interp(grid, sc.motion.t, sc.motion.pos[:, a])
                                                        for a in range(3)], 1))).movements
    err = {k: np.median(np.abs(v.peak_speed_mps.to_numpy() / truth.peak_speed_mps.to_numpy() - 1)) for k, v in errors.items()}
    assert len(errors["smoothed"]) == len(errors["causal"]) == len(truth) == 8
    assert err["smoothed"] < 0.01 and err["smoothed"] < err["causal"] / 3
    # a filter without a smoother is refused on one line
    assert main(["fuse", "--imu", str(tmp_path / "imu.csv"), "--kinect", str(tmp_path / "kinect.csv"), "--calibration",
                 str(cal), "--smooth", "--estimator", "confidence", "--out", str(tmp_path / "x.csv")]) == 2
    assert "--smooth: RTS smoothing needs a Kalman-family estimator" in capsys.readouterr().err
