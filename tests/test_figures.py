"""Paper-style figures: each returns a Figure whose drawn data are the case's and the results' own."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from limbtrack.evaluation import figures  # noqa: E402
from limbtrack.evaluation.estimator_runs import run_all  # noqa: E402
from limbtrack.evaluation.harness_scenarios import build_case  # noqa: E402


@pytest.fixture(scope="module")
def occlusion():
    case = build_case("z-line-occlusion-bmi160", 0)
    return case, run_all(case, ["confidence", "gated-kalman", "kinect-hold", "imu-paper"])


def _line(ax, label):
    return next(line for line in ax.get_lines() if line.get_label() == label)


def test_fig8_draws_the_fused_z_of_each_estimator(occlusion):
    case, results = occlusion
    fig = figures.fig8_fused_z(case, results)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    fused = _line(ax, "confidence (paper)")
    np.testing.assert_array_equal(fused.get_xdata(), results["confidence"].trajectory.t)
    np.testing.assert_array_equal(fused.get_ydata(), results["confidence"].trajectory.pos[:, 2])
    truth = _line(ax, "truth")
    assert np.ptp(truth.get_ydata()) == pytest.approx(np.ptp(case.truth_at(case.inputs.t_imu)[:, 2]), abs=2e-3)
    plt.close(fig)


def test_fig9_shades_the_occlusion_and_each_run_of_left_out_kinect(occlusion):
    case, results = occlusion
    fig = figures.fig9_occlusion(case, results)
    top, bottom = fig.axes
    assert len(top.patches) == len(case.occlusions) == 1  # the one shaded occlusion
    (a, b), = case.occlusions
    x = top.patches[0].get_x()
    assert x == pytest.approx(a) and top.patches[0].get_width() == pytest.approx(b - a)
    res = results["confidence"]
    left_out = ~res.sensor_used[:, -1]
    runs = int(np.sum(np.diff(np.concatenate([[0], left_out.astype(int)])) == 1))
    red = [p for p in bottom.patches if np.allclose(p.get_facecolor()[:3], matplotlib.colors.to_rgb("#d62728"))]
    assert len(red) == runs
    plt.close(fig)


def test_fig9_unknown_estimator_names_the_available_ones(occlusion):
    case, results = occlusion
    with pytest.raises(ValueError, match="gated-kalman"):
        figures.fig9_occlusion(case, results, estimator="bogus")


def test_fig11_projection_is_the_yz_of_the_trajectory(occlusion):
    case, results = occlusion
    fig = figures.fig11_wrist_3d(case, results)
    ax2 = fig.axes[1]
    line = _line(ax2, "gated-kalman")
    pos = results["gated-kalman"].trajectory.pos
    np.testing.assert_array_equal(line.get_xdata(), pos[:, 2])
    np.testing.assert_array_equal(line.get_ydata(), pos[:, 1])
    plt.close(fig)


def test_comparison_bars_are_the_seed_means_with_std_error_bars():
    table = pd.DataFrame({
        "scenario": ["a", "a", "a", "b"], "seed": [0, 1, 0, 0],
        "estimator": ["kalman", "kalman", "confidence", "kalman"],
        "metric": ["rmse_mm"] * 4, "value": [2.0, 4.0, 5.0, 7.0],
    })
    fig = figures.comparison_figure(table, log=False)
    ax = fig.axes[0]
    heights = sorted(round(p.get_height(), 9) for p in ax.patches if np.isfinite(p.get_height()))
    assert heights == [3.0, 5.0, 7.0]  # kalman on a: mean of 2 and 4
    caps = [c for c in ax.containers if hasattr(c, "lines")]
    segments = [np.asarray(seg) for c in caps if c.lines[2] for seg in c.lines[2][0].get_segments()]
    spans = sorted(float(seg[1, 1] - seg[0, 1]) for seg in segments if seg.shape == (2, 2) and np.all(np.isfinite(seg)))
    # one seed gives no spread (zero-length bar); kalman on a spans ±1 std of (2, 4)
    assert spans[-1] == pytest.approx(2 * np.std([2.0, 4.0], ddof=1))
    assert spans[0] == pytest.approx(0.0)
    plt.close(fig)


def test_comparison_unknown_metric_lists_the_table_metrics():
    table = pd.DataFrame({"scenario": ["a"], "seed": [0], "estimator": ["kalman"], "metric": ["rmse_mm"], "value": [1.0]})
    with pytest.raises(ValueError, match="rmse_mm"):
        figures.comparison_figure(table, "nees_mean")
