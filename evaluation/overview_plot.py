"""One overview figure of a simulated scenario: truth, IMU readings and Kinect wrist.

Drawn on a bare ``matplotlib.figure.Figure`` (no pyplot, so no GUI backend is ever chosen) in
the one style of ``evaluation.figure_style``; saved as a 300 dpi PNG with a PDF beside it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from limbtrack.sensors import ImuRecording, JointStream, KinectTruth

from .figure_style import figure_title, publication_style, save_figure
from .scenarios import Scenario

_AXES = "xyz"
OCCLUSION_COLOUR = "tab:red"
REST_COLOUR = "0.85"


def _shade(ax: Axes, scenario: Scenario) -> None:
    for k, (a, b) in enumerate(scenario.occlusions):
        ax.axvspan(a, b, color=OCCLUSION_COLOUR, alpha=0.15, lw=0, label="occlusion" if k == 0 else None)
    for k, (a, b) in enumerate(scenario.rests):
        ax.axvspan(a, b, color=REST_COLOUR, alpha=0.5, lw=0, label="rest" if k == 0 else None)


def overview_figure(scenario: Scenario, imu: ImuRecording, kinect: JointStream, kinect_truth: KinectTruth,
                    joint: str = "WristRight") -> Figure:
    """Four panels: true wrist position (earth frame), IMU specific force and rate (sensor
    frame), Kinect ``joint`` at delivery against its truth at capture (camera frame, so the
    latency shows as a lag); rests grey, occlusions red; each panel's legend at its right."""
    motion = scenario.motion
    with publication_style():
        fig = Figure(figsize=(7.0, 8.0))
        axes = fig.subplots(4, 1, sharex=True)
        ax = axes[0]
        step = max(1, int(len(motion) // 2000))  # the 1 kHz truth, thinned for drawing
        for i, c in enumerate(_AXES):
            ax.plot(motion.t[::step], motion.pos[::step, i] - motion.pos[0, i],
                    label=f"{c} (from {motion.pos[0, i]:+.2f} m)")
        ax.set_ylabel("true wrist\ndisplacement (m)")
        figure_title(fig, scenario.description)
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
            line, = ax.plot(kinect_truth.t, kinect_truth.positions[:, j, i], lw=1, label=f"true {c}")
            ax.plot(kinect.t, kinect.positions[:, j, i], ".", ms=2.5, color=line.get_color(), label=f"Kinect {c}")
        bad = kinect.state[:, j] != 2
        if bad.any():
            ax.plot(kinect.t[bad], np.zeros(bad.sum()) + np.nanmin(kinect_truth.positions[:, j]) - 0.1, "|",
                    color="k", label="not tracked/inferred")
        ax.set_ylabel(f"Kinect {joint}\n(m, camera)")
        ax.set_xlabel("t (s)")
        for ax in axes:
            _shade(ax, scenario)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)  # beside, off the data
            ax.grid(alpha=0.3)
    return fig


def plot_overview(scenario: Scenario, imu: ImuRecording, kinect: JointStream, kinect_truth: KinectTruth,
                  path: str | Path, joint: str = "WristRight") -> Path:
    """Save ``overview_figure`` as the PNG ``path`` (300 dpi) and a PDF beside it. Returns the PNG's path."""
    png, _pdf = save_figure(overview_figure(scenario, imu, kinect, kinect_truth, joint), path)
    return png
