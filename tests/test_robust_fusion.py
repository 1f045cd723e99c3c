"""RobustFusion: rotation-error learning, bounded re-anchoring, outlier rejection, IMU faults,
source labels, causality and the filterpy contract, on hand-built streams with known truth."""

import numpy as np
import pytest
from filterpy.common import Saver

from limbtrack.estimators import ESTIMATORS, RobustFusion
from limbtrack.estimators.robust_fusion import ACTIONS, skew

DT = 0.01          # 100 Hz IMU
KINECT_EVERY = 3   # a Kinect frame every 3 IMU steps (33 Hz)


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def circle(duration, radius=0.3, omega=2 * np.pi * 0.5):
    """Wrist on a horizontal circle: positions (K, 3) m and accelerations (K, 3) m/s² at 100 Hz."""
    t = np.arange(int(round(duration / DT)) + 1) * DT
    p = radius * np.stack([np.cos(omega * t), np.sin(omega * t), 0 * t], axis=1) + [0.0, 0.0, 2.0]
    a = -omega**2 * (p - [0.0, 0.0, 2.0])
    v = radius * omega * np.stack([-np.sin(omega * t), np.cos(omega * t), 0 * t], axis=1)
    return t, p, v, a


def run(f, p, a, u_rotation=np.eye(3), noise=0.0, seed=0, kinect_mask=None, imu_ok=None):
    """Drive ``f`` like the live pipeline: predict every step, update every KINECT_EVERY-th."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(1, p.shape[0]):
        u = u_rotation @ (0.5 * (a[k - 1] + a[k]))
        f.predict(u=u, dt=DT, imu_ok=True if imu_ok is None else bool(imu_ok[k]))
        if k % KINECT_EVERY == 0 and (kinect_mask is None or kinect_mask[k]):
            f.update(p[k] + noise * rng.standard_normal(3), state=2)
        out.append(f.position)
    return np.array(out)


def test_registered_and_skew():
    assert ESTIMATORS["robust"] is RobustFusion
    a, w = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.1, -0.7])
    np.testing.assert_allclose(skew(a) @ w, np.cross(a, w))


def test_learns_the_rotation_error_on_a_circle():
    # the IMU's camera-frame acceleration is turned -0.1 rad about z: the truth is exp([θ]x) u
    # with θ = (0, 0, +0.1). A circle accelerates in every horizontal direction, so θz is observable.
    t, p, _, a = circle(12.0)
    f = RobustFusion(dt=DT, x0=p[0], rotation_std0=0.2, accel_std=0.05, meas_std=0.003)
    f.x[3:6, 0] = [0.0, 0.3 * 2 * np.pi * 0.5, 0.0]  # start with the true velocity
    run(f, p, a, u_rotation=rot_z(-0.1), noise=0.003)
    # first-order model: the truth's second-order term is 0.1²/2 = 0.005 of |u|; with the bias
    # state sharing part of the signal, 0.015 rad (0.9 deg) is the stated tolerance
    assert abs(f.rotation_error[2] - 0.1) < 0.015
    assert np.sqrt(f.P[11, 11]) < 0.05  # and it knows it has learnt it (prior σ 0.2)


def still_target(steps=300):
    p = np.tile([0.1, 0.2, 2.0], (steps, 1))
    return p, np.zeros_like(p)


def test_single_jump_is_rejected():
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0])
    run(f, p[:150], a[:150], noise=0.002, seed=1)
    before = f.position
    f.predict(u=np.zeros(3), dt=DT)
    f.update(p[0] + [0.0, 0.3, 0.0], state=2)  # another person's wrist for one frame
    assert f.decisions_.last().action == "reject"
    assert np.linalg.norm(f.position - before) < 1e-3  # prediction of a still target only


def test_reanchors_at_the_documented_frame_and_not_before():
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0])
    run(f, p[:150], a[:150], noise=0.002, seed=2)
    f.x[0:3, 0] -= [0.25, 0.0, 0.0]  # the filter is knocked 0.25 m off (a shock integrated); the Kinect is continuous
    old = f.position
    moved = p[0]  # the wrist really is where the Kinect keeps seeing it
    positions, actions = [], []
    for frame in range(1, f.reanchor_after + 1):
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        f.update(moved + 0.001 * frame * np.array([0.0, 1.0, 0.0]), state=2)  # consistent, slowly moving
        positions.append(f.position)
        actions.append(f.decisions_.last().action)
    assert actions == ["reject"] * (f.reanchor_after - 1) + ["reanchor"]
    assert all(np.linalg.norm(q - old) < 0.01 for q in positions[:-1])
    assert np.linalg.norm(positions[-1] - (moved + [0.0, 0.001 * f.reanchor_after, 0.0])) < 1e-9
    # velocity: the prediction's (about 0 on a still target) plus the innovations' slope, 1 mm per
    # 30 ms frame = 0.033 m/s along y; 1 mm/s: the prediction's own velocity moves over the run by
    # its bias estimate (b dt per step)
    np.testing.assert_allclose(f.x[3:6, 0], [0.0, 0.001 / (KINECT_EVERY * DT), 0.0], atol=1e-3)


@pytest.mark.parametrize("on_innovations", [True, False])
def test_reanchor_velocity_follows_an_accelerating_wrist(on_innovations):
    # x(t) = a t²/2 with a = 3 m/s², the IMU exact; the filter is knocked 0.25 m off at 0.5 s and the
    # Kinect (noise-free) carries on. Re-anchored on the innovations' slope the velocity is the
    # prediction's corrected for its drift: the true a t. The slope of the Kinect positions alone
    # (reanchor_on_innovations=False) is the run's mean velocity, a T/2 behind at the run's end:
    # T = (reanchor_after - 1) frames of 30 ms = 0.21 s, 0.315 m/s.
    acc = np.array([3.0, 0.0, 0.0])
    truth = lambda t: np.array([0.1, 0.2, 2.0]) + 0.5 * acc * t**2
    f = RobustFusion(dt=DT, x0=truth(0.0), reanchor_on_innovations=on_innovations)
    k = 0
    while k < 50:
        k += 1
        f.predict(u=acc, dt=DT)
        if k % KINECT_EVERY == 0:
            f.update(truth(k * DT), state=2)
    f.x[0, 0] -= 0.25
    actions = []
    while len(actions) < f.reanchor_after:
        k += 1
        f.predict(u=acc, dt=DT)
        if k % KINECT_EVERY == 0:
            f.update(truth(k * DT), state=2)
            actions.append(f.decisions_.last().action)
    assert actions[-1] == "reanchor"
    v_true = acc[0] * k * DT
    span = (f.reanchor_after - 1) * KINECT_EVERY * DT
    expected = v_true if on_innovations else v_true - 0.5 * acc[0] * span
    # 0.02 m/s: the filter's converged velocity before the knock (30 noise-free frames of an exact model)
    assert abs(f.x[3, 0] - expected) < 0.02


def test_a_run_that_starts_with_a_kinect_jump_reanchors_later():
    # the Kinect itself jumps 0.3 m between two frames 30 ms apart (10 m/s, beyond max_speed): a
    # wrist swap or another person; the filter waits reanchor_after_jump frames, bridging on the IMU
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0], reanchor_after_jump=20)
    run(f, p[:150], a[:150], noise=0.002, seed=4)
    old = f.position
    other = p[0] + [0.3, 0.0, 0.0]
    actions = []
    for frame in range(1, 21):
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        f.update(other + 0.001 * frame * np.array([0.0, 1.0, 0.0]), state=2)
        actions.append(f.decisions_.last().action)
        if frame < 20:
            assert np.linalg.norm(f.position - old) < 0.01  # still on the IMU: the other wrist is not taken
    assert actions == ["reject"] * 19 + ["reanchor"]
    # and when the true wrist comes back (near the IMU-bridged estimate) it is accepted at once
    g = RobustFusion(dt=DT, x0=p[0], reanchor_after_jump=20)
    run(g, p[:150], a[:150], noise=0.002, seed=4)
    for frame in range(10):
        for _ in range(KINECT_EVERY):
            g.predict(u=np.zeros(3), dt=DT)
        g.update(other, state=2)
    for _ in range(KINECT_EVERY):
        g.predict(u=np.zeros(3), dt=DT)
    g.update(p[0], state=2)
    assert g.decisions_.last().action == "accept"


def artefacts_after_a_loss(artefact_frames, **params):
    """A still wrist tracked for 1.5 s, a 0.5 s loss bridged without the IMU, the Kinect's frames
    not tracked (the gate widens past a jump: 5 m/s over a 30 ms frame is 0.15 m),
    ``artefact_frames`` frames of an artefact 0.2 m off (each taken: asserted), then
    reanchor_after frames of the true wrist, 0.2 m from the artefact 30 ms before (6.7 m/s).
    Returns the filter, the still position and the true frames' actions."""
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0], reanchor_after_jump=60, **params)
    run(f, p[:150], a[:150], noise=0.002, seed=10)
    for k in range(1, 51):
        f.predict(u=np.zeros(3), dt=DT, imu_ok=False)
        if k % KINECT_EVERY == 0:
            f.update(p[0], state=0)
    artefact = p[0] + [0.2, 0.0, 0.0]
    for frame in range(artefact_frames):
        if frame:
            for _ in range(KINECT_EVERY):
                f.predict(u=np.zeros(3), dt=DT)
        f.update(artefact + [0.0, 0.002 * frame, 0.0], state=2)
        assert f.decisions_.last().action == "accept"  # inside the widened gate, then beside the last
    actions = []
    for frame in range(1, f.reanchor_after + 1):
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        f.update(p[0] + [0.0, 0.001 * frame, 0.0], state=2)
        actions.append(f.decisions_.last().action)
    return f, p[0], actions


@pytest.mark.parametrize("artefact_frames", [2, 6])
def test_artefacts_taken_after_a_loss_are_no_reference_for_the_jump_test(artefact_frames):
    # BROAD 16, seed 2 (harness): after an occlusion two artefact frames fell inside the gate and
    # were accepted; the true wrist's next frames then looked like a jump away from them and
    # waited reanchor_after_jump frames (2 s, 0.7 m off). BROAD 24, seed 0, at accel_std 3 m/s²:
    # six. The first was taken through a gate wider than a jump, so the streak it starts is a
    # reference only at reanchor_after frames.
    f, still, actions = artefacts_after_a_loss(artefact_frames)
    # back on the true wrist within reanchor_after frames (or accepted sooner), never 60
    assert "reanchor" in actions or actions[-1] == "accept"
    assert np.linalg.norm(f.position - still) < 0.02


def test_without_the_wide_gate_test_a_longer_artefact_becomes_the_reference():
    # confirmed by 3 frames whatever the gate: the six artefact frames confirm the artefact, the
    # true wrist's return is a "jump" from it, and the filter stays on the artefact for the 60
    # frames a wrist swap waits
    f, still, actions = artefacts_after_a_loss(6, wide_gate_test=False)
    assert actions == ["reject"] * f.reanchor_after
    assert np.linalg.norm(f.position - still) > 0.15


def test_a_streak_taken_through_a_narrow_gate_is_a_reference_at_confirm_frames():
    # a 0.1 s loss bridged on a trusted IMU keeps the gate narrower than a jump: three frames of
    # the true wrist confirm it, and another source 0.3 m away right after is a jump (it waits)
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0], reanchor_after_jump=60)
    run(f, p[:150], a[:150], noise=0.002, seed=10)
    for _ in range(10):
        f.predict(u=np.zeros(3), dt=DT)
    for frame in range(f.confirm_frames):
        f.update(p[0] + [0.0, 0.001 * frame, 0.0], state=2)
        assert f.decisions_.last().action == "accept"
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
    for frame in range(f.reanchor_after + 1):
        f.update(p[0] + [0.3, 0.001 * frame, 0.0], state=2)  # 0.3 m in 30 ms: 10 m/s
        assert f.decisions_.last().action == "reject"
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
    assert np.linalg.norm(f.position - p[0]) < 0.01
    # a frame taken right after a long tracked stretch is a reference: a swap from there is a jump
    g = RobustFusion(dt=DT, x0=p[0], reanchor_after_jump=60)
    run(g, p[:150], a[:150], noise=0.002, seed=10)
    for frame in range(g.reanchor_after + 1):
        for _ in range(KINECT_EVERY):
            g.predict(u=np.zeros(3), dt=DT)
        g.update(p[0] + [0.3, 0.001 * frame, 0.0], state=2)  # 0.3 m in 50 ms: 6 m/s
    assert g.decisions_.last().action == "reject"
    assert np.linalg.norm(g.position - p[0]) < 0.01


def test_a_jumping_run_never_reanchors():
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0])
    run(f, p[:150], a[:150], noise=0.002, seed=3)
    rng = np.random.default_rng(4)
    for _ in range(3 * f.reanchor_after):
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        # each frame 0.3-0.6 m from the last: faster than max_speed (5 m/s over 30 ms = 0.15 m)
        f.update(p[0] + rng.uniform(0.3, 0.6) * rng.choice([-1, 1], 3), state=2)
        assert f.decisions_.last().action == "reject"


def test_inferred_frames_never_reanchor():
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0])
    run(f, p[:150], a[:150], noise=0.002, seed=5)
    for frame in range(2 * f.reanchor_after):
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        f.update(p[0] + [0.3, 0.0, 1e-4 * frame], state=1)
        assert f.decisions_.last().action == "reject"


def test_distrusted_imu_sample_ignores_its_input():
    f1, f2 = RobustFusion(dt=DT, x0=[0, 0, 2.0]), RobustFusion(dt=DT, x0=[0, 0, 2.0])
    f1.x[3:6, 0] = f2.x[3:6, 0] = [0.2, 0.0, -0.1]
    f1.predict(u=[150.0, -80.0, 40.0], dt=DT, imu_ok=False)  # a tap the detector flagged
    f2.predict(u=None, dt=DT, imu_ok=False)
    np.testing.assert_array_equal(f1.x, f2.x)
    # constant velocity: 0.01 s at (0.2, 0, -0.1) m/s
    np.testing.assert_allclose(f1.position, [0.002, 0.0, 2.0 - 0.001], atol=1e-12)
    # the covariance grows with the fault model's acceleration (3 m/s² per sample), not the IMU's
    assert f1.P[3, 3] > RobustFusion(dt=DT).P[3, 3] + (3.0 * DT) ** 2 * 0.99


def test_an_unseen_wrist_slows_down_with_the_stated_time_constant():
    tau, v0 = 0.3, np.array([2.0, -1.0, 0.5])
    f = RobustFusion(dt=DT, x0=[0, 0, 2.0], unseen_velocity_tau=tau, kinect_timeout=0.05)
    f.update([0.0, 0.0, 2.0], state=2)  # a frame at t = 0: the next 0.05 s are still Kinect-backed
    f.x[3:6, 0] = v0
    for _ in range(4):
        f.predict(u=np.zeros(3), dt=DT)
    # within kinect_timeout: plain constant velocity, 0.04 s at v0
    np.testing.assert_allclose(f.x[3:6, 0], v0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.position, [0.08, -0.04, 2.02], rtol=0, atol=1e-12)
    f.predict(u=np.zeros(3), dt=DT)  # 0.05 s: on kinect_timeout's edge, decayed or not
    p_start, v_start = f.position.copy(), f.x[3:6, 0].copy()
    n = 40  # then 0.4 s unseen: v = v_start e^(-t/τ), p = p_start + v_start τ (1 - e^(-t/τ)), exact per step
    for _ in range(n):
        f.predict(u=np.zeros(3), dt=DT)
    decay = np.exp(-n * DT / tau)
    np.testing.assert_allclose(f.x[3:6, 0], v_start * decay, rtol=1e-12, atol=0)
    np.testing.assert_allclose(f.position, p_start + v_start * tau * (1 - decay), rtol=0, atol=1e-12)
    # the decay is in F: the velocity variance shrinks by e^(-2dt/τ) per step before Q
    P_before = f.P.copy()
    f.predict(u=np.zeros(3), dt=DT)
    np.testing.assert_allclose(f.F[3:6, 3:6], np.eye(3) * np.exp(-DT / tau), rtol=1e-12)
    assert f.P[3, 3] < P_before[3, 3] + f.Q[3, 3]
    # off by default: the same unseen 0.4 s keeps the velocity
    g = RobustFusion(dt=DT, x0=[0, 0, 2.0], kinect_timeout=0.05)
    g.x[3:6, 0] = v0
    for _ in range(n):
        g.predict(u=np.zeros(3), dt=DT)
    np.testing.assert_allclose(g.x[3:6, 0], v0, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="unseen_velocity_tau"):
        RobustFusion(unseen_velocity_tau=0.0)


def test_an_unseen_wrist_takes_the_stated_share_of_the_control():
    c, u = 0.7, np.array([4.0, -2.0, 1.0])
    f = RobustFusion(dt=DT, x0=[0, 0, 2.0], unseen_control_gain=c, kinect_timeout=0.05)
    g = RobustFusion(dt=DT, x0=[0, 0, 2.0], kinect_timeout=0.05)  # the whole control throughout
    for est in (f, g):
        est.update([0.0, 0.0, 2.0], state=2)  # a frame at t = 0: the next 0.05 s are Kinect-backed
    for _ in range(4):  # within kinect_timeout both apply u: same state to the bit
        f.predict(u=u, dt=DT)
        g.predict(u=u, dt=DT)
    np.testing.assert_array_equal(f.x, g.x)
    np.testing.assert_array_equal(f.control_input_[:, 0], u)
    f.predict(u=u, dt=DT)  # 0.05 s: on kinect_timeout's edge
    x_start = f.x.copy()
    n = 30  # then 0.3 s unseen, at rest bias and rotation error 0: v += c u dt, p += v dt + c u dt²/2 per step
    for _ in range(n):
        f.predict(u=u, dt=DT)
    T = n * DT
    np.testing.assert_allclose(f.control_input_[:, 0], c * u, rtol=0, atol=1e-15)
    np.testing.assert_allclose(f.x[3:6, 0], x_start[3:6, 0] + c * u * T, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.position, x_start[0:3, 0] + x_start[3:6, 0] * T + 0.5 * c * u * T**2, rtol=0, atol=1e-12)
    # the rotation coupling sees the scaled input too: F's p-row block is -dt²/2 [c u]x
    np.testing.assert_allclose(f.F[0:3, 9:12], -0.5 * DT**2 * skew(c * u), rtol=0, atol=1e-15)
    # batch_filter records the control term it applied (what the RTS smoother replays)
    h = RobustFusion(dt=DT, x0=[0, 0, 2.0], unseen_control_gain=c, kinect_timeout=0.05)
    zs = [np.array([0.0, 0.0, 2.0])] + [None] * 20
    h.batch_filter(zs, us=np.tile(u, (21, 1)), dts=np.full(21, DT))
    B = h.B
    np.testing.assert_allclose(h.controls_[1, :, 0], (B @ u), rtol=0, atol=1e-15)  # t = 0.02 s: seen
    np.testing.assert_allclose(h.controls_[-1, :, 0], (B @ (c * u)), rtol=0, atol=1e-15)  # 0.2 s: unseen
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="unseen_control_gain"):
            RobustFusion(unseen_control_gain=bad)


def test_source_labels():
    f = RobustFusion(dt=DT, x0=[0, 0, 2.0], kinect_timeout=0.05)
    f.predict(u=np.zeros(3), dt=DT)
    assert f.source_ == "imu"
    f.update([0.0, 0.0, 2.0], state=2)
    assert f.source_ == "both"
    f.predict(u=np.zeros(3), dt=DT, imu_ok=False)
    assert f.source_ == "kinect"
    for _ in range(6):
        f.predict(u=np.zeros(3), dt=DT, imu_ok=False)
    assert f.source_ == "none"


def test_occlusion_bridge_beats_hold_and_starts_with_the_right_velocity():
    t, p, v, a = circle(6.0)
    mask = np.ones(t.size, dtype=bool)
    mask[(t >= 4.0) & (t < 4.4)] = False  # a 0.4 s occlusion, as the harness's UTD hold-outs
    f = RobustFusion(dt=DT, x0=p[0], meas_std=0.01, accel_std=0.3)
    f.x[3:6, 0] = v[0]
    rng = np.random.default_rng(6)
    out, vel_at_start = [], None
    for k in range(1, t.size):
        f.predict(u=0.5 * (a[k - 1] + a[k]) + 0.05 * rng.standard_normal(3), dt=DT)
        if k % KINECT_EVERY == 0 and mask[k]:
            f.update(p[k] + 0.01 * rng.standard_normal(3), state=2)
        if vel_at_start is None and not mask[k]:
            vel_at_start = f.x[3:6, 0].copy()
            k_start = k
        out.append(f.position)
    out = np.array(out)
    gap = ~mask[1:]
    err = np.linalg.norm(out[gap] - p[1:][gap], axis=1)
    hold = np.linalg.norm(p[1:][gap] - p[k_start - 1], axis=1)
    # speed 0.94 m/s: holding still loses up to 0.35 m; the bridge keeps a few cm (10 mm Kinect
    # noise, 0.05 m/s² IMU noise); stated bound 3 cm RMS and 0.1 m/s velocity error at the start
    assert np.sqrt(np.mean(err**2)) < 0.03 < np.sqrt(np.mean(hold**2))
    assert np.linalg.norm(vel_at_start - v[k_start]) < 0.1


def test_filterpy_contract_saver_and_rts():
    t, p, _, a = circle(3.0)
    f = RobustFusion(dt=DT, x0=p[0], meas_std=0.01)
    s = Saver(f)
    rng = np.random.default_rng(7)
    zs = [p[k] + 0.01 * rng.standard_normal(3) if k % KINECT_EVERY == 0 else None for k in range(t.size)]
    us = a + 0.05 * rng.standard_normal(a.shape)
    means, covs, _, _ = f.batch_filter(zs, us=us, dts=np.full(t.size, DT), saver=s)
    s.to_array()
    assert s.x.shape == (t.size, 12, 1) and f.x.shape == (12, 1) and np.isfinite(f.log_likelihood)
    xs, ps, _, _ = f.rts_smoother(means, covs)
    late = slice(50, None)
    e_f = np.sqrt(np.mean(np.sum((means[late, 0:3, 0] - p[late]) ** 2, axis=1)))
    e_s = np.sqrt(np.mean(np.sum((xs[late, 0:3, 0] - p[late]) ** 2, axis=1)))
    assert e_s < e_f  # the smoother sees the future frames: strictly better on the same run


def test_causal_through_the_runner():
    from limbtrack.evaluation.fusion_runner import FusionInputs, run_fusion

    t, p, _, a = circle(4.0)
    rng = np.random.default_rng(8)
    tk = t[::KINECT_EVERY]
    kp = p[::KINECT_EVERY] + 0.005 * rng.standard_normal((tk.size, 3))
    kp[(tk > 2.0) & (tk < 2.4)] = np.nan

    def inputs(cut):
        i, j = t <= cut, tk <= cut
        return FusionInputs(t_imu=t[i], lin_acc=a[i], rest=np.zeros(i.sum(), bool), imu_pos=p[i], t_kinect=tk[j],
                            kinect_pos=kp[j], kinect_state=np.where(np.isfinite(kp[j, 0]), 2, 0).astype(np.int8))

    full = run_fusion("robust", inputs(t[-1])).trajectory
    for cut in (1.5, 2.2, 3.0):
        part = run_fusion("robust", inputs(cut)).trajectory
        n = part.t.size
        np.testing.assert_array_equal(part.t, full.t[:n])
        np.testing.assert_allclose(part.pos, full.pos[:n], rtol=0, atol=1e-12)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="reanchor_after"):
        RobustFusion(reanchor_after=1)
    with pytest.raises(ValueError, match="rotation_std0"):
        RobustFusion(rotation_std0=0.0)
    with pytest.raises(ValueError, match="confirm_frames"):
        RobustFusion(confirm_frames=0)
    with pytest.raises(ValueError, match="state"):
        RobustFusion().update([0, 0, 1.0], state=5)
    with pytest.raises(ValueError, match="z"):
        RobustFusion().update([0, np.nan, 1.0], state=2)


def reanchored_on_a_still_wrist(soft_after_reanchor):
    """A filter knocked 0.25 m off a still wrist, re-anchored on the continuous Kinect; with the
    position of the wrist's next frame (3,) m."""
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0], soft_after_reanchor=soft_after_reanchor)
    run(f, p[:150], a[:150], noise=0.002, seed=9)
    f.x[0:3, 0] -= [0.25, 0.0, 0.0]  # the filter knocked off; the Kinect continuous
    moved = p[0].copy()
    for _ in range(f.reanchor_after):
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        f.update(moved, state=2)
        moved = moved + [0.0, 1e-4, 0.0]
    assert f.decisions_.last().action == "reanchor"
    return f, moved


def test_after_a_reanchor_frames_outside_the_gate_are_soft_and_leave_bias_and_rotation():
    f, moved = reanchored_on_a_still_wrist(soft_after_reanchor=3)
    bias_rot = f.x[6:12].copy()
    actions = []
    for k in range(5):  # a frame 0.2 m off each time: outside the gate, a jump each time
        f.predict(u=np.zeros(3), dt=DT)
        f.update(moved + [0.0, 0.0, 0.2 * (-1) ** k], state=2)
        actions.append(f.decisions_.last().action)
    assert actions == ["soft"] * 3 + ["reject"] * 2  # soft_after_reanchor frames, then the gate again
    np.testing.assert_array_equal(f.x[6:12], bias_rot)  # a soft frame moves position and velocity only


def test_the_soft_window_is_the_frames_right_after_a_reanchor():
    # frames taken inside the gate count too: once soft_after_reanchor frames have been taken
    # after the re-anchoring, a frame outside the gate is rejected, not taken softly (BROAD 24:
    # an artefact 4 s after a re-anchoring was taken softly and dragged the filter 0.45 m off)
    f, moved = reanchored_on_a_still_wrist(soft_after_reanchor=3)
    actions = []
    for k in range(3):  # the wrist itself: inside the gate
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        f.update(moved + [0.0, 1e-4 * k, 0.0], state=2)
        actions.append(f.decisions_.last().action)
    for _ in range(KINECT_EVERY):
        f.predict(u=np.zeros(3), dt=DT)
    f.update(moved + [0.0, 0.0, 0.2], state=2)  # then a frame 0.2 m off
    actions.append(f.decisions_.last().action)
    assert actions == ["accept"] * 3 + ["reject"]


@pytest.mark.parametrize("kink_test", [True, False])
def test_a_run_that_switches_source_restarts_at_the_step(kink_test):
    # the filter is 0.2 m off the still wrist (x). After a 0.2 s loss the Kinect sends 4 frames of
    # an artefact 0.32 m from the filter, then the true wrist 0.2 m from it: both outside the gate,
    # 0.12 m apart in 30 ms (4 m/s, within max_speed). Re-anchored across the step on the
    # innovations' slope (kink test off) the velocity is the step's: innovations 0.32 m for frames
    # 0-3 and 0.2 m for 4-7, slope Σ(tᵢ - t̄)(yᵢ - ȳ) / Σ(tᵢ - t̄)² = -0.0288 / 0.0378 = -0.76 m/s.
    # With the test the run restarts at the true wrist's first frame (a miss of 0.12 m against the
    # line through the two before, m² = 0.12² / (6 x 0.006²) = 67 > 16.3), and re-anchors on its
    # 8th frame with the wrist's velocity, 0.
    p, a = still_target()
    f = RobustFusion(dt=DT, x0=p[0], run_kink_test=kink_test)
    run(f, p[:150], a[:150], noise=0.002, seed=12)
    for _ in range(20):
        f.predict(u=np.zeros(3), dt=DT)
    f.x[0:3, 0] = p[0] - [0.2, 0.0, 0.0]
    f.x[3:6, 0] = 0.0
    frames = [p[0] + [0.12, 1e-4 * k, 0.0] for k in range(4)] + [p[0] + [0.0, 1e-4 * k, 0.0] for k in range(12)]
    actions = []
    for z in frames:
        for _ in range(KINECT_EVERY):
            f.predict(u=np.zeros(3), dt=DT)
        f.update(z, state=2)
        actions.append(f.decisions_.last().action)
        if actions[-1] == "reanchor":
            break
    if kink_test:
        assert actions == ["reject"] * 11 + ["reanchor"]
        np.testing.assert_allclose(f.position, frames[11], atol=1e-12)
        # 0.01 m/s: the prediction's own velocity over the run (its bias estimate times the run's span)
        assert np.linalg.norm(f.x[3:6, 0]) < 0.01
    else:
        assert actions == ["reject"] * 7 + ["reanchor"]
        assert abs(f.x[3, 0] + 0.0288 / 0.0378) < 0.01


def test_fading_loosens_a_filter_whose_imu_is_worse_than_it_thinks():
    # the control acceleration carries 3 m/s² of white error per sample, the filter is told 0.1:
    # its innovations run far above their stated covariance, and the fading factor takes it back
    # towards the Kinect (6 mm noise); with adaptation off it stays overconfident
    t, p, v, a = circle(8.0)
    rng = np.random.default_rng(11)
    a_noisy = a + 3.0 * rng.standard_normal(a.shape)
    errs, rejected = {}, {}
    for frames in (0, 10):
        f = RobustFusion(dt=DT, x0=p[0], accel_std=0.1, meas_std=0.006, adapt_frames=frames)
        est = run(f, p, a_noisy, noise=0.006, seed=12)
        errs[frames] = np.sqrt(np.mean(np.sum((est[200:] - p[201:]) ** 2, axis=1)))
        actions = f.decision_arrays()["action"]
        rejected[frames] = int(np.sum(actions != ACTIONS.index("accept")))
    assert errs[10] < 0.95 * errs[0]  # measured 27 against 31 mm (0.89x); the margin is for the seed
    assert rejected[10] < rejected[0]  # the overconfident filter rejects (and re-anchors on) good frames


def test_fading_stays_off_when_the_model_is_right():
    # white control error exactly as stated (0.1 m/s²), Kinect noise as stated (6 mm): the
    # averaged normalised innovation hovers around 1, below the margin of 2, on (nearly) every frame
    t, p, v, a = circle(8.0)
    rng = np.random.default_rng(13)
    f = RobustFusion(dt=DT, x0=p[0], accel_std=0.1, meas_std=0.006)
    faded = []
    for k in range(1, p.shape[0]):
        f.predict(u=a[k] + 0.1 * rng.standard_normal(3), dt=DT)
        if k % KINECT_EVERY == 0:
            f.update(p[k] + 0.006 * rng.standard_normal(3), state=2)
            faded.append(f.fading_ > 1.0)
    assert np.mean(faded[20:]) < 0.02  # the average of ~20 frames passing 2 is a 5-sigma event
