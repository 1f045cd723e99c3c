"""The offline smoothers apply each Kinect frame at its capture time, between the IMU steps, as
the live pipeline does: no lag of up to one IMU period."""

import numpy as np
import pytest

from limbtrack.evaluation.fusion_runner import FusionInputs, capture_grid, run_offline


def test_capture_grid_inserts_the_capture_times_between_the_imu_steps():
    t = np.array([0.0, 0.01, 0.02, 0.03])
    grid, imu, frame_step = capture_grid(t, np.array([0.005, 0.02, 0.025, 0.05, -0.01]))
    np.testing.assert_allclose(grid, [0.0, 0.005, 0.01, 0.02, 0.025, 0.03])
    np.testing.assert_array_equal(imu, [True, False, True, True, False, True])
    # 0.02 is an IMU step of its own (no insertion); 0.05 and -0.01 lie outside the IMU's span
    np.testing.assert_array_equal(frame_step, [1, 3, 4, -1, -1])


def wrist_at_2_mps(latency: float = 0.05) -> tuple[FusionInputs, np.ndarray, np.ndarray]:
    """A wrist at a constant 2 m/s along x: IMU 100 Hz (zero acceleration), Kinect 30 Hz captured
    4 ms after an IMU step and then 3.3 periods apart (every phase of the IMU period), 0.1 mm noise."""
    t_imu = np.arange(0.0, 3.0, 0.01)
    t_cap = 0.004 + np.arange(0.0, 2.95, 1.0 / 30.0)
    start = np.array([0.1, 0.2, 2.0])
    rng = np.random.default_rng(0)
    kin = start + np.outer(t_cap, [2.0, 0.0, 0.0]) + 1e-4 * rng.standard_normal((t_cap.size, 3))
    inputs = FusionInputs(t_imu=t_imu, lin_acc=np.zeros((t_imu.size, 3)), rest=np.zeros(t_imu.size, dtype=bool),
                          imu_pos=np.zeros((t_imu.size, 3)), t_kinect=t_cap + latency, kinect_pos=kin,
                          kinect_state=np.full(t_cap.size, 2), kinect_latency=latency)
    return inputs, t_imu, start


@pytest.mark.parametrize("name", ["kalman", "robust"])
def test_smoothed_track_has_no_lag(name):
    inputs, _, start = wrist_at_2_mps()
    traj, _ = run_offline(name, inputs)
    truth = start + np.outer(traj.t, [2.0, 0.0, 0.0])
    after = traj.t > 0.5  # past the first fix's convergence
    err = np.linalg.norm(traj.pos[after] - truth[after], axis=1)
    # a frame applied at the next IMU step would stamp it 0-10 ms late, 5 ms on average: 10 mm of
    # lag at 2 m/s. At its capture time only the 0.1 mm noise, smoothed, is left: 1 mm allows it
    assert np.sqrt(np.mean(err**2)) < 1e-3
    mean_lag = float(np.mean((traj.pos[after, 0] - truth[after, 0]) / 2.0))
    assert abs(mean_lag) < 2e-4  # s: under 0.2 ms of systematic lag
