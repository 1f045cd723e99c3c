"""``limbtrack live --plot``: the live plot sink (matplotlib, Agg backend here) follows the samples,
is imported only when asked for, and Ctrl-C still flushes the file and saves the plot."""

import os
import signal
import subprocess
import sys
import time

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")

from limbtrack.evaluation.track_sinks import PlotSink  # noqa: E402
from limbtrack.tracking import FusedSample  # noqa: E402


def _sample(t):
    return FusedSample(t, np.array([t, 2 * t, -t]), np.diag([1e-4, 4e-4, 9e-4]), "both")


def test_the_plot_follows_the_samples_over_its_window():
    sink = PlotSink(window_s=2.0, refresh_s=0.0, max_draw_share=1.0)  # a redraw at every write
    sink.write([_sample(k / 100) for k in range(500)])  # 5 s of samples in one write: one redraw
    assert sink.updates == 1
    x = sink.lines[0].get_xdata()
    # the last 2 s of stream (t from 2.99 to 4.99 s, 201 samples), x = t, z = -t
    assert x[0] == pytest.approx(2.99) and x[-1] == pytest.approx(4.99) and len(x) == 201
    np.testing.assert_allclose(sink.lines[2].get_ydata(), -np.asarray(x))
    lo, hi = sink.axes[1].get_ylim()
    assert lo <= 2 * 2.99 - 0.02 and hi >= 2 * 4.99 + 0.02  # the line and its 1-sigma band (20 mm) in view
    sink.write([_sample(5.0 + k / 100) for k in range(1, 101)])
    assert sink.updates == 2 and sink.lines[0].get_xdata()[-1] == pytest.approx(6.0)
    sink.close()
    assert sink.fig is None


def test_drawing_takes_at_most_its_share_of_the_time():
    """With the default share (0.2) the next redraw waits four times the last one's duration: writes
    that follow a redraw at once do not redraw."""
    sink = PlotSink(window_s=2.0, refresh_s=0.0)
    sink.write([_sample(0.0)])
    for k in range(1, 4):
        sink.write([_sample(k / 100)])  # microseconds after a redraw that took milliseconds (Agg, 3 axes)
    assert sink.updates == 1 and sink.rows == 4
    sink.close()


def test_live_plot_is_off_by_default_and_ctrl_c_flushes_and_saves_it(tmp_path):
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors import write_csv
    from limbtrack.sensors.calibration_file import Calibration
    from limbtrack.sensors.imu_sim import simulate_imu
    from limbtrack.sensors.kinect_sim import default_camera_pose, simulate_kinect

    sc = make_scenario("wrist-raise", 0)
    imu, _ = simulate_imu(sc.motion, seed=0)
    joints, _ = simulate_kinect(sc.motion, occlusions=sc.occlusions, seed=0)
    write_csv(imu, tmp_path / "imu.csv")
    write_csv(joints, tmp_path / "kinect.csv")
    Calibration.given(rotation=np.array(default_camera_pose().rotation), fs=imu.fs).save(tmp_path / "cal.json")
    files = ["--imu", str(tmp_path / "imu.csv"), "--kinect", str(tmp_path / "kinect.csv"),
             "--calibration", str(tmp_path / "cal.json"), "--estimator", "gated-kalman", "--status-every", "0"]
    code = ("import sys; from limbtrack.evaluation.commands import live; "
            "print('matplotlib' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "False"
    out, png = tmp_path / "live.csv", tmp_path / "plot.png"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.Popen([sys.executable, "-m", "limbtrack.evaluation.cli", "live", *files, "--speed", "1", "--plot",
                             "--plot-save", str(png), "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.time() + 60
    while time.time() < deadline and not any(p.startswith(".live") for p in os.listdir(tmp_path)):
        time.sleep(0.05)  # the CSV sink's temporary file appears when the replay begins
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    frame = pd.read_csv(out)  # complete: header and whole rows, fewer than the whole 5 s recording
    assert 0 < len(frame) < 500 and frame.notna().all().all()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.with_suffix(".pdf").read_bytes()[:5] == b"%PDF-"
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".")]  # no temporary file left


def test_plot_options_need_plot(tmp_path, capsys):
    from limbtrack.evaluation.cli import main

    rc = main(["live", "--stdin", "--plot-save", str(tmp_path / "p.png")])
    assert rc == 2 and "add --plot" in capsys.readouterr().err
