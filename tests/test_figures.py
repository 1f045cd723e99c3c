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


# --- one style: every figure whole, saved at 300 dpi with a PDF, one colour per estimator ---------

import subprocess  # noqa: E402
import sys  # noqa: E402

from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.image import imread  # noqa: E402
from matplotlib.text import Text  # noqa: E402
from PIL import Image  # noqa: E402

from limbtrack.evaluation import figure_style  # noqa: E402
from limbtrack.evaluation.estimator_runs import HARNESS_ESTIMATORS, PAPER_METHODS  # noqa: E402

TOLERANCE_PX = 1.0


def _tick_labels(fig):
    """Every tick label object of ``fig``'s axes, drawn or not (those outside the view are not)."""
    out = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis, getattr(ax, "zaxis", None)):
            if axis is not None:
                for tick in (*axis.get_major_ticks(), *axis.get_minor_ticks()):
                    out.update((id(tick.label1), id(tick.label2)))
    return out


def _texts(fig):
    """Every visible, non-empty text of ``fig`` but the tick labels (titles, labels, legend entries, notes)."""
    ticks = _tick_labels(fig)
    return [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip() and id(t) not in ticks]


def _legends(fig):
    return [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend() is not None)]


def assert_figure_whole(fig):
    """Rendered, every text and every legend (box and entries) lies inside the canvas, no legend
    covers an axes' data area, and no two titles, axis labels or legend entries overlap."""
    if not hasattr(fig.canvas, "get_renderer"):  # a bare Figure (no pyplot): render it with Agg
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    def inside(box):
        return (box.x0 >= canvas.x0 - TOLERANCE_PX and box.y0 >= canvas.y0 - TOLERANCE_PX
                and box.x1 <= canvas.x1 + TOLERANCE_PX and box.y1 <= canvas.y1 + TOLERANCE_PX)
    for text in _texts(fig):
        assert inside(text.get_window_extent(renderer)), f"text {text.get_text()!r} is cut off the canvas"
    for ax in fig.axes:  # the drawn tick labels, axis labels and titles of each axes
        assert inside(ax.get_tightbbox(renderer)), f"axes {ax.get_title()!r} reaches past the canvas"
    legends = _legends(fig)
    for legend in legends:
        assert inside(legend.get_window_extent(renderer)), "a legend reaches past the canvas"
        for entry in legend.get_texts():
            assert inside(entry.get_window_extent(renderer)), f"legend entry {entry.get_text()!r} is cut off"
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            if ax.name != "3d":
                overlap = box.intersection(box, ax.bbox)
                assert overlap is None or overlap.width < 2 or overlap.height < 2, "a legend lies on the data"
    labels = [t for ax in fig.axes for t in (ax.title, ax._left_title, ax.xaxis.label, ax.yaxis.label)
              if t.get_text().strip() and t.get_visible()]
    labels += [t for legend in legends for t in legend.get_texts()]
    if fig._suptitle is not None:
        labels.append(fig._suptitle)
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in labels]
    for i, (a, box_a) in enumerate(boxes):
        for b, box_b in boxes[i + 1:]:
            overlap = box_a.intersection(box_a, box_b)
            assert overlap is None or overlap.width < 1 or overlap.height < 1, f"{a!r} overlaps {b!r}"


def assert_saved(fig, tmp_path, name):
    """``save_figure`` writes a PNG of the figure's size at 300 dpi and a vector PDF beside it."""
    png, pdf = figure_style.save_figure(fig, tmp_path / name)
    width, height = fig.get_size_inches()
    with Image.open(png) as image:
        assert image.size[0] == pytest.approx(width * 300, abs=1) and image.size[1] == pytest.approx(height * 300, abs=1)
        assert image.info["dpi"] == pytest.approx((300, 300), abs=0.01)
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 1000
    pixels = imread(png)[..., :3]
    assert pixels.std() > 0.05  # drawn, not blank
    return png, pdf


def _wide_table():
    """Every harness estimator plus names being added (robust, *-rts) on three scenarios, one of
    them without imu-paper (not run there)."""
    names = list(dict.fromkeys([*HARNESS_ESTIMATORS, "robust", "kalman-rts", "gated-kalman-rts"]))
    rows = []
    for k, scenario in enumerate(["z-line-occlusion-bmi160", "broad-16", "utd-a9_s1_t1"]):
        for j, name in enumerate(names):
            if scenario == "broad-16" and name in ("imu-paper", "confidence-paper-imu"):
                continue
            for seed in (0, 1):
                rows.append((scenario, seed, name, "rmse_mm", 3.0 * 10 ** (k + j / 6) + seed))
    return pd.DataFrame(rows, columns=["scenario", "seed", "estimator", "metric", "value"]), names


def test_comparison_figure_is_whole_and_saved_at_300_dpi(tmp_path):
    table, names = _wide_table()
    fig = figures.comparison_figure(table)
    legend, = fig.legends
    entries = [t.get_text() for t in legend.get_texts()]
    assert len(entries) == len(names) + 1 and entries[-1].startswith("not run")  # every estimator listed
    for name in PAPER_METHODS:
        assert f"{name} (paper)" in entries
    assert_figure_whole(fig)
    assert_saved(fig, tmp_path, "comparison")
    plt.close(fig)


def test_comparison_marks_each_not_run_cell():
    table, _ = _wide_table()
    fig = figures.comparison_figure(table)
    marks = [line for line in fig.axes[0].get_lines() if line.get_gid() == "not-run"]
    assert sum(len(m.get_xdata()) for m in marks) == 2  # imu-paper and confidence-paper-imu on broad-16
    plt.close(fig)


def test_comparison_log_ticks_are_plain_numbers():
    table, _ = _wide_table()
    fig = figures.comparison_figure(table)
    fig.canvas.draw()
    ax = fig.axes[0]
    low, high = ax.get_ylim()
    shown = [t for t in ax.yaxis.get_majorticklabels() if low <= t.get_position()[1] <= high and t.get_text()]
    assert len(shown) >= 4  # more than the two decades 10¹ and 10⁴ of the old figure
    for t in shown:
        assert float(t.get_text()) == pytest.approx(t.get_position()[1], rel=1e-6)  # "30", "1000": no 10^x
    plt.close(fig)


def test_case_figures_are_whole_and_saved(occlusion, tmp_path):
    case, results = occlusion
    for name, draw in [("fig8", figures.fig8_fused_z), ("fig9", figures.fig9_occlusion),
                       ("fig11", figures.fig11_wrist_3d)]:
        fig = draw(case, results)
        assert_figure_whole(fig)
        assert_saved(fig, tmp_path, name)
        plt.close(fig)


def test_fig8_truth_is_drawn_above_every_estimate(occlusion):
    case, results = occlusion
    fig = figures.fig8_fused_z(case, results)
    lines = fig.axes[0].get_lines()
    truth = _line(fig.axes[0], "truth")
    assert truth.get_zorder() > max(line.get_zorder() for line in lines if line is not truth)
    assert truth.get_linestyle() != "-"  # dashed: an estimate under it still shows
    plt.close(fig)


def test_fig6_depth_panels_share_a_colour_bar_in_mm(tmp_path):
    rng = np.random.default_rng(0)
    depth = rng.integers(1500, 4000, size=(60, 80)).astype(np.uint16)
    holes = depth.copy()
    holes[10:20, 10:30] = 0
    fig = figures.fig6_depth_repair({"observed": holes, "repaired": depth}, (1500.0, 4000.0), roi=(5, 5, 40, 30))
    bar_axes = [ax for ax in fig.axes if "mm" in ax.get_ylabel()]
    assert len(bar_axes) == 1
    images = [im for ax in fig.axes for im in ax.get_images()]
    assert len(images) == 2 and all(im.get_clim() == (1500.0, 4000.0) for im in images)
    assert np.isnan(images[0].get_array().filled(np.nan)[15, 15])  # a hole is drawn as missing, not as 0 mm
    assert_figure_whole(fig)
    assert_saved(fig, tmp_path, "fig6")
    plt.close(fig)


def test_known_estimator_colours_are_distinct():
    colours = {**figure_style.ESTIMATOR_COLOURS, "truth": figure_style.TRUTH_COLOUR,
               "kinect": figure_style.KINECT_COLOUR}
    names = list(colours)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert figure_style.colour_distance(colours[a], colours[b]) >= figure_style.MIN_COLOUR_DISTANCE, (a, b)
    bases = {n for n in HARNESS_ESTIMATORS if not n.endswith(figure_style.SMOOTHER_SUFFIX)}
    assert bases <= set(figure_style.ESTIMATOR_COLOURS)  # every harness estimator has its fixed colour
    for smoother in set(HARNESS_ESTIMATORS) - bases:  # and each smoother a shade of its base's
        base = smoother[: -len(figure_style.SMOOTHER_SUFFIX)]
        assert figure_style.estimator_colour(smoother) == figure_style.shade(
            figure_style.estimator_colour(base), figure_style.SMOOTHER_SHADE)


def test_smoother_colour_is_a_darker_shade_of_its_base():
    base = matplotlib.colors.to_rgb(figure_style.estimator_colour("kalman"))
    rts = matplotlib.colors.to_rgb(figure_style.estimator_colour("kalman-rts"))
    ratio = np.asarray(rts) / np.asarray(base)
    assert np.allclose(ratio, 1 - figure_style.SMOOTHER_SHADE, atol=0.01)  # same hue, darker
    style = figure_style.estimator_style("kalman-rts")
    assert style.linestyle != "-" and style.hatch and not style.paper
    assert figure_style.estimator_style("confidence").label == "confidence (paper)"


def test_unknown_estimator_colour_is_deterministic_and_apart_from_the_fixed_ones():
    names = ["ukf", "particle-filter", "complementary", "madgwick-zupt"]
    colours = [figure_style.estimator_colour(n) for n in names]
    assert len(set(colours)) == len(names)
    fixed = [*figure_style.ESTIMATOR_COLOURS.values(), figure_style.TRUTH_COLOUR, figure_style.KINECT_COLOUR]
    for c in colours:
        assert min(figure_style.colour_distance(c, f) for f in fixed) >= figure_style.MIN_COLOUR_DISTANCE
    code = ("from limbtrack.evaluation.figure_style import estimator_colour; "
            f"print(','.join(estimator_colour(n) for n in {names!r}))")
    other_process = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                   env={**__import__("os").environ, "PYTHONHASHSEED": "123"})
    assert other_process.stdout.strip().split(",") == colours  # not tied to Python's per-process hash seed


def test_long_titles_wrap_instead_of_being_cut(tmp_path):
    with figure_style.publication_style():
        fig, ax = plt.subplots(figsize=(3.5, 2.5))
        ax.plot([0, 1], [0, 1], label="a line")
        figure_style.figure_title(fig, "a title far longer than the width of a single column figure can hold " * 2)
        figure_style.figure_legend(fig)
    assert fig._suptitle.get_text().count("\n") >= 1
    assert_figure_whole(fig)
    plt.close(fig)


def test_simulate_overview_is_whole_and_saved(tmp_path):
    from limbtrack.evaluation.overview_plot import overview_figure, plot_overview
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors.imu_sim import simulate_imu
    from limbtrack.sensors.kinect_sim import simulate_kinect

    scenario = make_scenario("z-line-occlusion", seed=0)
    imu, _ = simulate_imu(scenario.motion, preset="bmi160", fs=100.0, seed=0)
    kinect, kinect_truth = simulate_kinect(scenario.motion, preset="v2", occlusions=scenario.occlusions, seed=0)
    fig = overview_figure(scenario, imu, kinect, kinect_truth)
    assert_figure_whole(fig)
    assert_saved(fig, tmp_path, "overview")
    png = plot_overview(scenario, imu, kinect, kinect_truth, tmp_path / "again.png")
    assert png == tmp_path / "again.png" and png.with_suffix(".pdf").exists()


def test_publication_style_restores_only_its_own_settings():
    """A setting changed inside the block by someone else (Jupyter's inline backend turns on
    ``interactive`` when the first figure loads it) survives the block; the style's do not."""
    before = matplotlib.rcParams["font.size"], matplotlib.is_interactive()
    try:
        with figure_style.publication_style():
            assert matplotlib.rcParams["font.size"] == figure_style.PUBLICATION["font.size"]
            matplotlib.interactive(not before[1])
        assert matplotlib.is_interactive() == (not before[1])
        assert matplotlib.rcParams["font.size"] == before[0]
    finally:
        matplotlib.interactive(before[1])


def test_drift_correction_figures_are_whole_and_saved(tmp_path):
    t = np.linspace(0.0, 4.5, 451)
    truth = np.clip((t - 1.0) / 2.0, 0.0, 1.0) * 0.3
    vel = np.gradient(truth, t)
    stages = {"raw (eq. 3-6)": vel - 0.05, "polynomial (eq. 9-12)": vel,
              "polynomial + zero-value (eq. 13-15)": vel * 0.98, "zupt": vel, "naive": vel + t * 0.01}
    for name, fig in [("fig4", figures.fig4_velocity(t, stages, t, vel)),
                      ("fig5", figures.fig5_displacement(t, {k: np.cumsum(v) * 0.01 for k, v in stages.items()},
                                                         t, truth, zoom_from=2.8))]:
        labels = [text.get_text() for legend in fig.legends for text in legend.get_texts()]
        assert labels == [*stages, "truth"]
        truth = _line(fig.axes[0], "truth")
        assert truth.get_zorder() > max(line.get_zorder() for line in fig.axes[0].get_lines() if line is not truth)
        assert_figure_whole(fig)
        assert_saved(fig, tmp_path, name)
        plt.close(fig)


def test_many_scenarios_go_to_more_rows_not_a_wider_figure(tmp_path):
    table, names = _wide_table()
    many = pd.concat([table.assign(scenario=table.scenario + f"-{k}") for k in range(6)], ignore_index=True)
    fig = figures.comparison_figure(many)
    assert fig.get_figwidth() == pytest.approx(figures.COMPARISON_WIDTH_IN)
    assert len(fig.axes) > 1
    fig.canvas.draw()
    ticks = [t.get_text() for ax in fig.axes for t in ax.get_xticklabels() if t.get_text()]
    assert sorted(ticks) == sorted(many.scenario.unique())  # each scenario once, in one row
    marks = [line for ax in fig.axes for line in ax.get_lines() if line.get_gid() == "not-run"]
    assert sum(len(m.get_xdata()) for m in marks) == 2 * 6
    assert_figure_whole(fig)
    assert_saved(fig, tmp_path, "comparison_rows")
    plt.close(fig)


@pytest.mark.parametrize("low, high", [(3.0, 40.0), (0.3, 300.0), (2.0, 3e4), (1.0, 1e9)])
def test_log_ticks_are_plain_steps_within_the_data_and_few(low, high):
    ticks = figure_style.log_ticks(low, high)
    assert 2 <= len(ticks) <= figure_style.MAX_LOG_TICKS
    mantissas = ticks / 10.0 ** np.floor(np.log10(ticks) + 1e-9)
    assert set(np.round(mantissas, 6)) <= {1.0, 2.0, 3.0, 5.0}
    assert ticks.min() >= low / figure_style.LOG_TICK_REACH and ticks.max() <= high * figure_style.LOG_TICK_REACH
