"""One overview figure of a simulated scenario: truth, IMU readings and Kinect wrist."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from limbtrack.sensors import ImuRecording, JointStream, KinectTruth  # noqa: E402

from .scenarios import Scenario  # noqa: E402

_AXES = "xyz"


def _shade(ax: plt.Axes, scenario: Scenario) -> None:
    for a, b in scenario.occlusions:
        ax.axvspan(a, b, color="tab:red", alpha=0.15, lw=0)
    for a, b in scenario.rests:
        ax.axvspan(a, b, color="0.85", alpha=0.5, lw=0)


def plot_overview(scenario: Scenario, imu: ImuRecording, kinect: JointStream, kinect_truth: KinectTruth,
                  path: str | Path, joint: str = "WristRight") -> Path:
    """Save a 4-panel PNG: true wrist position (earth frame), IMU specific force and rate
    (sensor frame), Kinect ``joint`` at delivery against its truth at capture (camera frame, so
    the latency shows as a lag); rests grey, occlusions
    red. Returns the path."""
    path = Path(path)
    motion = scenario.motion
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.96, bottom=0.05, hspace=0.12)
    ax = axes[0]
    step = max(1, int(len(motion) // 2000))  # the 1 kHz truth, thinned for drawing
    for i, c in enumerate(_AXES):
        ax.plot(motion.t[::step], motion.pos[::step, i] - motion.pos[0, i], label=f"{c} (from {motion.pos[0, i]:+.2f} m)")
    ax.set_ylabel("true wrist displacement (m)")
    ax.set_title(scenario.description, fontsize=9)
    ax = axes[1]
    for i, c in enumerate(_AXES):
        ax.plot(imu.t, imu.acc[:, i], lw=0.8, label=f"a{c}")
    ax.set_ylabel("IMU acc (m/s²)")
    ax = axes[2]
    for i, c in enumerate(_AXES):
        ax.plot(imu.t, imu.gyr[:, i], lw=0.8, label=f"g{c}")
    ax.set_ylabel("IMU gyr (rad/s)")
    ax = axes[3]
    j = kinect.index(joint)
    for i, c in enumerate(_AXES):
        line, = ax.plot(kinect_truth.t, kinect_truth.positions[:, j, i], lw=1,
                        label=f"true {c}")
        ax.plot(kinect.t, kinect.positions[:, j, i], ".", ms=3, color=line.get_color(), label=f"Kinect {c}")
    bad = kinect.state[:, j] != 2
    if bad.any():
        ax.plot(kinect.t[bad], np.zeros(bad.sum()) + np.nanmin(kinect_truth.positions[:, j]) - 0.1, "|",
                color="k", label="not tracked/inferred")
    ax.set_ylabel(f"Kinect {joint} (m, camera)")
    ax.set_xlabel("t (s)")
    for ax in axes:
        _shade(ax, scenario)
        ax.legend(fontsize=7, ncol=3, loc="center right" if ax is axes[-1] else "upper right", framealpha=0.6)
        ax.grid(alpha=0.3)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
