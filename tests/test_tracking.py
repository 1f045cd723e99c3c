"""The live pipeline (limbtrack.tracking): robust streams, a sensor stopping, sources, bounded memory, depth frames.

The hand-built stream: a still IMU (specific force [0, 0, g], zero rate) at 100 Hz and a Kinect
fix that stays at P0 at 30 Hz. With nothing moving every estimator must output P0, so the
figures below are exact or bounded by the estimator's own noise model.
"""

from dataclasses import replace

import numpy as np
import pytest

from limbtrack.sensors.calibration_file import Calibration
from limbtrack.tracking import LiveTracker, StreamGuard

G = 9.80665
P0 = np.array([0.1, 0.2, 2.0])
STILL = (np.array([0.0, 0.0, G]), np.zeros(3))


def _stream(t_end=3.0, imu_fs=100.0, kinect_fs=30.0, imu_stop=None, kinect_stop=None):
    """(t, kind, payload) events in time order: a still IMU and a constant tracked fix."""
    ev = [(k / imu_fs, 0, STILL) for k in range(int(t_end * imu_fs)) if imu_stop is None or k / imu_fs < imu_stop]
    ev += [(k / kinect_fs + 1e-4, 1, (P0, 2)) for k in range(int(t_end * kinect_fs))
           if kinect_stop is None or k / kinect_fs < kinect_stop]
    return sorted(ev, key=lambda e: (e[0], e[1]))


def _run(tracker, events):
    out = []
    for t, kind, p in events:
        out += tracker.push_imu(t, *p) if kind == 0 else tracker.push_kinect(t, *p)
    return out + tracker.flush()


def _tracker(**kw):
    return LiveTracker(Calibration.given(fs=100.0), **kw)


# --- stream guard -------------------------------------------------------------------------------

def test_guard_rejects_and_counts_without_raising():
    g = StreamGuard()
    assert [t for t, _ in g.push(0.0, "a")] == [0.0]
    assert g.push(float("nan"), "x") == [] and g.push(0.01, "x", finite=False) == []
    assert g.push(0.0, "dup") == []      # duplicate timestamp
    assert g.push(-0.5, "back") == []    # backwards
    assert g.push("bad", "x") == []      # not a number
    assert [t for t, _ in g.push(0.02, "b")] == [0.02]
    c = g.counts
    assert (c.accepted, c.nonfinite, c.duplicate, c.late) == (2, 3, 1, 1)


def test_guard_reorders_within_its_window_and_drops_later_ones():
    g = StreamGuard(reorder_window=0.05)
    released = []
    for t in (0.00, 0.02, 0.01, 0.04, 0.03, 0.10, 0.005, 0.2):  # 0.005 arrives after 0.03 was released
        released += [t for t, _ in g.push(t, None)]
    released += [t for t, _ in g.flush()]
    assert released == [0.0, 0.01, 0.02, 0.03, 0.04, 0.1, 0.2]
    assert g.counts.reordered == 2 and g.counts.late == 1


def test_guard_reports_clock_jumps_both_ways():
    g = StreamGuard(clock_jump=1.0)
    for t in (0.0, 0.01, 5.0, 5.01, 2.0):  # +5 s forward (kept), then 3 s back (rejected)
        g.push(t, None)
    assert g.counts.clock_jumps == 2 and list(g.counts.jumps) == [(0.01, 5.0), (5.01, 2.0)]
    assert g.counts.accepted == 4 and g.counts.late == 1


# --- the tracker -------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["gated-kalman", "kalman", "confidence", "bayesian"])
def test_still_wrist_stays_at_its_fix(name):
    out = _run(_tracker(estimator=name), _stream())
    pos = np.array([s.position for s in out])
    assert len(out) > 250
    # a still IMU and a constant fix: the estimate is the fix (1e-9 m: rounding only)
    np.testing.assert_allclose(pos, np.tile(P0, (len(out), 1)), atol=1e-9)
    assert {s.source for s in out} == {"both"}


def test_bad_samples_never_raise_and_are_counted():
    tr = _tracker()
    events = _stream(t_end=1.5)
    out = []
    for i, (t, kind, p) in enumerate(events):
        if kind == 0:
            out += tr.push_imu(t, *p)
            if i % 50 == 0:
                out += tr.push_imu(t, *p)                                # duplicate
                out += tr.push_imu(t + 0.001, [np.nan, 0, G], [0, 0, 0])  # NaN
                out += tr.push_imu(t - 0.5, *p)                           # backwards
                out += tr.push_imu(t + 0.002, [1, 2], [0, 0, 0])          # wrong shape
        else:
            out += tr.push_kinect(t, *p)
            out += tr.push_kinect(t, [np.inf, 0, 0], 2)                  # inf on a tracked joint: not tracked
            out += tr.push_kinect(t + 0.001, P0, 7)                      # impossible state
    out += tr.flush()
    s = tr.stats
    assert s.imu.duplicate > 0 and s.imu.nonfinite >= 2 * s.imu.duplicate and s.imu.late > 0
    assert s.kinect.nonfinite > 0 and s.dropped == s.imu.rejected + s.kinect.rejected
    np.testing.assert_allclose([o.position for o in out], np.tile(P0, (len(out), 1)), atol=1e-9)


def test_kinect_stopping_leaves_the_imu_with_growing_uncertainty():
    out = _run(_tracker(), _stream(t_end=3.0, kinect_stop=1.0))
    t = np.array([s.t for s in out])
    sigma = np.array([s.sigma for s in out])
    src = np.array([s.source for s in out])
    late = t > 1.0 + 0.2 + 0.05  # beyond the source rule's 0.2 s freshness
    assert set(src[late]) == {"imu"} and set(src[t < 0.9]) == {"both"}
    # without fixes the position variance grows at every prediction (strictly, after the last fix;
    # slowly here: the still IMU's zero-velocity updates keep the velocity known)
    assert np.all(np.diff(sigma[late], axis=0) > 0) and np.all(sigma[-1] > sigma[t < 1.0][-1])
    assert t[-1] > 2.9  # the IMU carries on to the end


def test_imu_stopping_leaves_the_kinect_to_carry_on():
    out = _run(_tracker(), _stream(t_end=3.0, imu_stop=1.0))
    t = np.array([s.t for s in out])
    src = np.array([s.source for s in out])
    kinect = src == "kinect"
    eager = np.array([s.on_kinect for s in out])
    # the IMU's last sample is at 0.99 s; the frames up to imu_timeout (0.25 s) after it are fused at
    # arrival with the IMU's last step ("both", on_kinect); then the IMU is declared silent and every
    # later Kinect frame gives an output of its own made without it ("kinect")
    assert set(src[(t > 0.99) & ~eager]) == {"kinect"} and set(src[t > 0.99 + 0.25]) == {"kinect"}
    assert set(src[t <= 0.99]) == {"both"} and eager[(t > 0.99) & (t <= 0.99 + 0.25)].all() and t[-1] > 2.9
    assert np.all(np.diff(t) > 0)
    np.testing.assert_allclose([s.position for s in np.array(out)[kinect]], np.tile(P0, (kinect.sum(), 1)), atol=1e-6)


def test_the_imu_coming_back_is_used_again():
    events = [e for e in _stream(t_end=4.0) if not (e[1] == 0 and 1.0 <= e[0] < 2.0)]  # a 1 s IMU outage
    out = _run(_tracker(), events)
    src = [s.source for s in out]
    assert "kinect" in src and src[-1] == "both"
    assert out[-1].t > 3.9


def test_output_times_are_on_the_kinect_clock():
    cal = Calibration.given(fs=100.0, offset=0.25)
    out = _run(LiveTracker(cal), [(t - 0.25 if k == 0 else t, k, p) for t, k, p in _stream()])
    out = [s for s in out if not s.on_kinect]  # the Kinect frames' own outputs are at their (Kinect clock) times
    # the IMU's stamps are 0.25 s early; with the offset the outputs are on the original grid
    np.testing.assert_allclose(np.diff([s.t for s in out]), 0.01, atol=1e-9)
    assert abs(out[0].t - round(out[0].t * 100) / 100) < 1e-9


def test_memory_is_bounded_when_the_imu_never_reports():
    tr = _tracker(max_pending_kinect=16)
    for k in range(200):
        tr.push_kinect(k / 30, P0, 2)
    assert len(tr._pending) == 16 and tr.stats.kinect_overflow == 184


@pytest.mark.parametrize("lookahead, delay", [(False, 0.0), (True, 0.53)])
def test_the_reported_latency_counts_the_rest_detector(lookahead, delay):
    tr = _tracker(record_kinect=True, rest_lookahead=lookahead)
    _run(tr, _stream())
    waits = np.array([r.wait for r in tr.kinect_records])
    # a Kinect frame waits for the IMU stage to release the sample after it: the detector's delay
    # (0 for the zero-lag detector, 0.53 s at 100 Hz with look-ahead) plus at most one IMU period;
    # the first frames (within the stream's first 0.1 s) also wait once for the initial tilt
    assert tr.delay_s == pytest.approx(delay)
    steady = waits[5:-20]
    assert np.all(steady >= tr.delay_s - 1e-9) and np.all(steady <= tr.delay_s + 0.011)
    assert waits[:5].max() <= tr.delay_s + 0.1 + 1e-9


def test_push_depth_repairs_lifts_and_fuses_a_rendered_frame():
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors.camera import KINECT_V2_DEPTH, project
    from limbtrack.sensors.depth_sim import render_depth_frame

    sc = make_scenario("wrist-raise", 0)
    names = tuple(sc.motion.joints)
    tr = LiveTracker(Calibration.given(fs=100.0), joint="WristRight", joints=names)
    out = []
    k_imu = 0
    for n, t in enumerate(np.arange(0.0, 0.5, 1 / 30)):
        i = int(round(t * 1000))
        frame = render_depth_frame({j: np.asarray(sc.motion.joints[j])[i] for j in names}, seed=n, frame_index=n)
        uv = np.array([project(frame.joints_cam[j], KINECT_V2_DEPTH) for j in names])
        while k_imu / 100 <= t:
            out += tr.push_imu(k_imu / 100, *STILL)
            k_imu += 1
        out += tr.push_depth(t, frame.observed, uv)
    out += tr.flush()
    assert tr.estimator is not None and tr.stats.depth_rejected == 0
    truth = frame.joints_cam["WristRight"]
    # the lifted wrist against its true camera-frame position: within 5 cm (the lift's depth
    # error on a rendered frame is a few cm; a still IMU holds the fix)
    assert np.linalg.norm(out[-1].position - truth) < 0.05
    assert tr.push_depth(1.0, np.zeros((3, 3), np.uint16), uv) == [] and tr.stats.depth_rejected == 1


def test_the_written_out_rotation_is_the_scipy_one():
    from limbtrack.preprocessing.rotations import rotate
    from limbtrack.tracking.imu_stage import rotate_one

    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.normal(size=4)
        v = rng.normal(size=3)
        # an unnormalised quaternion (imufusion's drift) is normalised first; 1e-15: rounding of the two formulas
        np.testing.assert_allclose(rotate_one(q, v), rotate(q / np.linalg.norm(q), v), atol=1e-15 * 10)


def test_given_imu_flags_reach_an_estimator_that_accepts_faults():
    # a stand-in estimator class with accepts_imu_faults records the imu_ok of every predict
    from limbtrack.estimators import GatedKalman
    from limbtrack.tracking import ESTIMATORS
    from limbtrack.tracking.live_tracker import GivenImuFlags

    class Recording(GatedKalman):
        accepts_imu_faults = True

        def predict(self, u=None, B=None, F=None, Q=None, dt=None, imu_ok=True):
            self.seen.append(imu_ok)
            return super().predict(u=u, dt=dt)

    ESTIMATORS.register("test-recording", Recording, ESTIMATORS.kind("gated-kalman"))
    try:
        events = _stream(t_end=1.5)
        n_imu = sum(1 for e in events if e[1] == 0)
        counts = []
        for flag in (False, True):
            est = Recording(dt=0.01, x0=P0)
            est.seen = []
            tr = LiveTracker(Calibration.given(fs=100.0), estimator=est, fault_detector=GivenImuFlags([flag] * n_imu))
            out = _run(tr, events)
            counts.append((est.seen.count(False), sum(not o.on_kinect for o in out)))
    finally:
        ESTIMATORS._kinds.pop("test-recording")
    # every IMU step's predict carries its flag (one IMU-rate output per step); a Kinect frame's predict is trusted
    (false_untrusted, n_untrusted), (false_trusted, _) = counts
    assert false_untrusted == n_untrusted > 50 and false_trusted == 0


def test_trajectory_sigma_and_source_are_validated_and_round_trip(tmp_path):
    from limbtrack.sensors import Trajectory, read_csv, write_csv

    t = np.arange(4) * 0.01
    pos = np.zeros((4, 3))
    traj = Trajectory(t=t, pos=pos, sigma=np.full((4, 3), 0.004), source=["both", "imu", "kinect", "none"])
    write_csv(traj, tmp_path / "tr.csv")
    back = read_csv(tmp_path / "tr.csv")
    np.testing.assert_array_equal(back.sigma, traj.sigma)
    assert list(back.source) == ["both", "imu", "kinect", "none"]
    with pytest.raises(ValueError, match="sigma"):
        Trajectory(t=t, pos=pos, sigma=np.full((4, 3), -1.0))
    with pytest.raises(ValueError, match="source: unknown label"):
        Trajectory(t=t, pos=pos, source=["both", "imu", "kinect", "camera"])
    with pytest.raises(ValueError, match="source: expected 4 labels"):
        Trajectory(t=t, pos=pos, source=["both"])


def test_the_estimators_decision_log_is_bounded_live_and_complete_in_a_replay():
    live = _tracker(max_decisions=10)
    _run(live, _stream(t_end=3.0))
    replayed = _tracker(max_decisions=10, record_kinect=True)
    _run(replayed, _stream(t_end=3.0))
    # GatedKalman logs every Kinect update and zero-velocity update (about 300 in 3 s here)
    assert replayed.estimator.decisions_.count > 200
    assert 10 <= live.estimator.decisions_.count <= 20


@pytest.mark.parametrize("name", ["gated-kalman", "robust"])
def test_kinect_outputs_fuse_each_frame_at_arrival_and_leave_the_imu_rate_outputs_alone(name):
    """kinect_outputs=True (the default): every Kinect frame after the start-up releases an output
    at its own time, having waited for nothing (wait 0); the outputs at the IMU times are
    bit-identical to a run without it (the same operations in the same order: a frame is fused
    between the IMU step before it and the one after it either way), and they are the rows
    ``FusionRun.imu_rate_trajectory`` keeps and the harness scores."""
    from limbtrack.evaluation.estimator_runs import run_estimator
    from limbtrack.evaluation.fusion_runner import replay
    from limbtrack.evaluation.harness_scenarios import build_case

    case = build_case("reach-return-bmi160", 0)
    case = replace(case, inputs=replace(case.inputs, kinect_latency=0.0))  # frames captured at their arrival
    inputs = case.inputs
    plain = replay(name, inputs, tracker_params={"kinect_outputs": False})
    eager = replay(name, inputs)
    assert not plain.on_kinect.any() and eager.on_kinect.sum() > 0
    np.testing.assert_array_equal(eager.imu_rate_trajectory.t, plain.trajectory.t)
    np.testing.assert_array_equal(eager.imu_rate_trajectory.pos, plain.trajectory.pos)
    if name == "gated-kalman":  # the harness's scored rows: the IMU-rate ones (robust runs with the case's noise levels)
        np.testing.assert_array_equal(run_estimator(name, case).trajectory.pos, plain.trajectory.pos)
    on_grid = np.isin(eager.trajectory.t, plain.trajectory.t)
    np.testing.assert_array_equal(on_grid, ~eager.on_kinect)
    np.testing.assert_array_equal(eager.trajectory.cov[on_grid], plain.trajectory.cov)
    extra = np.sort(eager.trajectory.t[~on_grid])
    frames = inputs.t_kinect[inputs.t_kinect > plain.trajectory.t[0] + 0.2]
    off_grid = frames[~np.isin(frames, plain.trajectory.t)]  # a frame at an IMU sample's time goes with its output
    assert off_grid.size > 0.5 * frames.size and np.isin(off_grid, extra).all()
    late = eager.kinect_t > plain.trajectory.t[0] + 0.2
    own = late & np.isin(eager.kinect_t, extra)  # a frame at an IMU sample's time waits for the next step
    assert own.sum() == off_grid.size and np.all(eager.wait[own] == 0.0) and np.median(plain.wait[late]) > 0.0
    np.testing.assert_allclose(eager.wait[late & ~own], 0.01, atol=1e-9)  # one IMU period at 100 Hz


def test_with_a_kinect_latency_a_frame_corrects_the_past_and_the_next_imu_step_carries_it():
    """A frame captured kinect_latency (60 ms) before its arrival, i.e. before the last IMU step,
    gets no output of its own (it would be stamped in the past, or out of order): the outputs are
    those of kinect_outputs=False, bit for bit, and the frame's wait is the one to the next step."""
    from limbtrack.evaluation.fusion_runner import replay
    from limbtrack.evaluation.harness_scenarios import build_case

    inputs = build_case("reach-return-bmi160", 0).inputs
    assert inputs.kinect_latency == 0.06
    plain = replay("gated-kalman", inputs, tracker_params={"kinect_outputs": False})
    eager = replay("gated-kalman", inputs)
    assert not eager.on_kinect.any()
    np.testing.assert_array_equal(eager.trajectory.pos, plain.trajectory.pos)
    np.testing.assert_array_equal(eager.wait, plain.wait)


def test_a_silent_imu_leaves_robust_on_its_imu_less_model():
    # the IMU stops at 1 s and the Kinect sees the wrist swing (0.1 m, 1 Hz, 5 mm noise): robust
    # must follow the Kinect on its constant-velocity model with the arm's unknown acceleration,
    # not predict with a zero input it believes to 0.1 m/s² (which lags the swing by centimetres)
    rng = np.random.default_rng(5)
    events = [(k / 100.0, 0, STILL) for k in range(100)]
    swing = lambda t: P0 + [0.1 * np.sin(2 * np.pi * (t - 1.0)) if t > 1.0 else 0.0, 0.0, 0.0]  # noqa: E731
    events += [(k / 30.0 + 1e-4, 1, (swing(k / 30.0) + 0.005 * rng.standard_normal(3), 2)) for k in range(120)]
    out = _run(_tracker(estimator="robust"), sorted(events, key=lambda e: (e[0], e[1])))
    late = [s for s in out if s.source == "kinect" and s.t > 2.0]
    err = np.array([s.position - swing(s.t) for s in late])
    assert len(late) > 50
    # the swing's 4 m/s² peaks against fault_accel_std 3 m/s² per step: the filter stays near the
    # Kinect's own noise level (measured 7.6 mm; the zero-input prediction trusted to 0.1 m/s²
    # that the silent path used before left 125 mm)
    assert np.sqrt(np.mean(np.sum(err**2, axis=1))) < 0.012


def test_with_a_silent_imu_a_delayed_frame_is_output_at_its_arrival():
    # the IMU stops at 1 s; the Kinect (60 ms latency, 1 mm noise) sees the wrist move at 0.5 m/s
    # along x. The filter stands at each frame's capture time; the output, stamped at the frame's
    # arrival, is extrapolated the 60 ms at the filter's velocity: the position at its own stamp,
    # not the one 30 mm behind it
    rng = np.random.default_rng(7)
    latency, speed = 0.06, 0.5
    wrist = lambda t: P0 + [speed * max(t - 1.0, 0.0), 0.0, 0.0]  # noqa: E731
    events = [(k / 100.0, 0, STILL) for k in range(100)]
    events += [(k / 30.0 + latency, 1, (wrist(k / 30.0) + 0.001 * rng.standard_normal(3), 2)) for k in range(120)]
    out = _run(_tracker(estimator="robust", kinect_latency=latency), sorted(events, key=lambda e: (e[0], e[1])))
    late = [s for s in out if s.source == "kinect" and s.t > 2.5]
    assert len(late) > 30
    err = np.array([s.position - wrist(s.t) for s in late])
    lag = float(np.mean(err[:, 0])) / speed  # s, + ahead, - behind
    # without the extrapolation the outputs lag by the 60 ms latency (-0.06 s); the filter's
    # velocity from 1 mm frames is good to a few mm/s, so the lag left is under 10 ms
    assert abs(lag) < 0.01
    assert all(np.all(np.linalg.eigvalsh(s.cov) > 0) for s in late)
    # causal: the stream cut at 3 s leaves every output stamped before it as it was
    cut = [e for e in sorted(events, key=lambda e: (e[0], e[1])) if e[0] < 3.0]
    short = _run(_tracker(estimator="robust", kinect_latency=latency), cut)
    before = [s for s in out if s.t < 3.0]
    kept = [s for s in short if s.t < 3.0]
    assert len(kept) == len(before) > 50
    for a, b in zip(before, kept):
        assert a.t == b.t and a.source == b.source
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_array_equal(a.cov, b.cov)


def test_a_stream_that_starts_in_motion_removes_standard_gravity():
    # level sensor, vertical oscillation from the first sample on (3 m/s², 1 Hz: never still), no
    # rotation: the linear acceleration is [0, 0, a(t)]; the initial window's |acc| is ~12.8 m/s²,
    # which the stage used to remove as g (a constant -3 m/s² error up to the first rest)
    from limbtrack.tracking.imu_stage import CausalImuStage

    fs = 100.0
    t = np.arange(400) / fs
    a = 3.0 * np.cos(2 * np.pi * t)
    stage = CausalImuStage(fs)
    steps = []
    for k in range(t.size):
        steps += stage.push(float(t[k]), np.array([0.0, 0.0, G + a[k]]), np.zeros(3))
    steps += stage.flush()
    lin = np.array([s.lin_acc for s in steps])
    assert not any(s.rest for s in steps)
    # the AHRS's weak pull sees only vertical specific force, so the tilt stays level: what is left
    # is rounding and the difference between 9.80665 and the simulated G (the same constant here)
    np.testing.assert_allclose(lin[:, 2], a, atol=1e-6)
    np.testing.assert_allclose(lin[:, :2], 0.0, atol=1e-6)
    with pytest.raises(ValueError, match="gravity"):
        CausalImuStage(fs, gravity=98.0665)
