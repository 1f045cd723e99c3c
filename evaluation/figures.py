"""Paper-style figures, one function per figure, each returning a ``matplotlib.figure.Figure``.

- ``fig4_velocity`` / ``fig5_displacement``: the IMU's velocity and displacement along one axis
  at each stage of the drift correction against the truth (paper figs. 4 and 5);
- ``fig6_depth_repair``: depth frames side by side (before, after each repair, truth) on one
  colour scale in millimetres with its colour bar, missing pixels black (paper fig. 6);
- ``fig8_fused_z``: the wrist's Z (the camera's optical axis) over time: truth, Kinect, the
  IMU-only track and the fused estimates (paper fig. 8);
- ``fig9_occlusion``: fusion under occlusion, with the occlusion and each support decision of
  the paper's fusion (Kinect left out, IMU left out) shaded (paper fig. 9);
- ``fig11_wrist_3d``: the 3-D wrist trajectory and its YZ projection (paper fig. 11);
- ``comparison_figure``: every estimator on every scenario, mean over seeds with ±1 std error
  bars, cells an estimator did not run marked with a cross.

Inputs are a ``Case`` (``evaluation.harness_scenarios``) and ``{name: EstimatorResult}``
(``evaluation.estimator_runs.run_all``), or the tidy table of ``evaluation.compare``. Positions
are plotted in the camera frame (x horizontal, y up, z away from the camera), in millimetres
where errors are shown and metres for positions. Every figure uses the one style of
``evaluation.figure_style`` (constrained layout, legends outside the axes, one colour per
estimator, the paper's methods labelled ``(paper)`` and drawn heavier); save them with
``figure_style.save_figure`` (300 dpi PNG and a PDF).
"""

from __future__ import annotations

from typing import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.transforms import blended_transform_factory

from .estimator_runs import HARNESS_ESTIMATORS, EstimatorResult
from .figure_style import (
    KINECT_COLOUR, PUBLICATION, TRUTH_COLOUR, estimator_style, figure_legend, figure_title, publication_style, readable_log_axis,
)
from .harness_scenarios import Case
from .metrics import paired

AXIS = {"x": 0, "y": 1, "z": 2}
OCCLUSION_COLOUR = "#444444"
KINECT_LEFT_OUT_COLOUR = "#d62728"
IMU_LEFT_OUT_COLOUR = "#1f77b4"
NOT_RUN_MARK = "x"
HOLE_COLOUR = "black"
TRUTH_ON_TOP = {"lw": 0.9, "ls": (0, (4, 2)), "zorder": 5}
"""The truth: thin, dashed and drawn above every estimate, so an estimate lying on it hides neither."""


def _shade_intervals(ax, intervals, colour: str, label: str | None, alpha: float = 0.18) -> None:
    for k, (a, b) in enumerate(intervals):
        ax.axvspan(a, b, color=colour, alpha=alpha, lw=0, label=label if k == 0 else None)


def _runs(t: np.ndarray, mask: np.ndarray, step: float) -> list[tuple[float, float]]:
    """(start, end) s of the runs of True in ``mask`` at times ``t``, each sample covering ``step`` s."""
    out = []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2]):
        out.append((float(t[a]) - step / 2, float(t[b - 1]) + step / 2))
    return out


def _plot_estimate(ax, name: str, x: np.ndarray, y: np.ndarray, *z: np.ndarray) -> None:
    style = estimator_style(name)
    ax.plot(x, y, *z, color=style.colour, ls=style.linestyle, lw=style.linewidth, label=style.label)


def _dense_truth(case: Case) -> np.ndarray:
    """Mask of the truth samples inside the IMU's time span."""
    return (case.truth_t >= case.inputs.t_imu[0]) & (case.truth_t <= case.inputs.t_imu[-1])


def _plot_axis(ax, case: Case, results: Mapping[str, EstimatorResult], axis: str, names: Sequence[str]) -> None:
    """Kinect samples, the estimates of ``names`` and, on top of them all, the truth on ``axis``."""
    a = AXIS[axis]
    inp = case.inputs
    ax.plot(inp.t_kinect, inp.kinect_pos[:, a], ".", ms=2.5, color=KINECT_COLOUR, label="Kinect", zorder=1)
    for name in names:
        if name in results:
            r = results[name].trajectory
            _plot_estimate(ax, name, r.t, r.pos[:, a])
    if case.dense_truth:  # dashed and drawn last, so an estimate lying on it does not hide it
        keep = _dense_truth(case)
        ax.plot(case.truth_t[keep], case.truth_pos[keep, a], color=TRUTH_COLOUR, label="truth", **TRUTH_ON_TOP)
    else:
        ax.plot(case.truth_t, case.truth_pos[:, a], "o", ms=3, mfc="none", color=TRUTH_COLOUR,
                label="held-out Kinect", zorder=5)


def fig4_velocity(t: np.ndarray, curves: Mapping[str, np.ndarray], truth_t: np.ndarray, truth_vel: np.ndarray,
                  axis_name: str = "x") -> Figure:
    """Paper fig. 4: velocity (m/s) along one axis at each correction stage against the truth.

    ``curves`` maps a stage's label to its (N,) velocity at times ``t``; ``truth_vel`` is at ``truth_t``."""
    with publication_style():
        fig, ax = plt.subplots(figsize=(5.0, 3.2))
        for label, vel in curves.items():
            ax.plot(t, vel, label=label)
        ax.plot(truth_t, truth_vel, color=TRUTH_COLOUR, label="truth", **TRUTH_ON_TOP)
        ax.set(xlabel="time (s)", ylabel=f"velocity along {axis_name} (m/s)",
               title="Velocity before and after drift correction (paper fig. 4)")
        figure_legend(fig)
    return fig


def fig5_displacement(t: np.ndarray, curves: Mapping[str, np.ndarray], truth_t: np.ndarray,
                      truth_disp: np.ndarray, zoom_from: float, ylim_mm: tuple[float, float] = (-100.0, 450.0),
                      zoom_ylim_mm: tuple[float, float] = (270.0, 320.0), axis_name: str = "x") -> Figure:
    """Paper fig. 5: displacement (mm) along one axis at each correction stage against the truth,
    the whole record and the final rest from ``zoom_from`` s zoomed. Inputs in m, as in ``fig4_velocity``."""
    with publication_style():
        fig, (ax, zoom) = plt.subplots(1, 2, figsize=(7.0, 2.8), width_ratios=(2, 1))
        for a in (ax, zoom):
            for label, disp in curves.items():
                a.plot(t, 1000 * disp, label=label)
            a.plot(truth_t, 1000 * truth_disp, color=TRUTH_COLOUR, label="truth", **TRUTH_ON_TOP)
        ax.set(xlabel="time (s)", ylabel=f"displacement along {axis_name} (mm)", ylim=ylim_mm,
               title="Displacement before and after drift correction (paper fig. 5)")
        zoom.set(xlabel="time (s)", title="final rest, zoomed", xlim=(zoom_from, float(t[-1])), ylim=zoom_ylim_mm)
        figure_legend(fig, loc="outside lower center", axes=[ax])
    return fig


def fig6_depth_repair(frames: Mapping[str, np.ndarray], range_mm: tuple[float, float],
                      roi: tuple[int, int, int, int] | None = None, crop: tuple[slice, slice] | None = None,
                      title: str = "Depth before and after repair (paper fig. 6)") -> Figure:
    """Paper fig. 6: uint16 depth frames (mm) side by side, titled by their keys, on one colour
    scale ``range_mm`` with a colour bar in mm; missing (zero) pixels black. ``roi``
    (x0, y0, x1, y1) is outlined on every panel; ``crop`` (rows, columns) shows a close-up."""
    cmap = plt.get_cmap("viridis").with_extremes(bad=HOLE_COLOUR)
    rows, cols = crop or (slice(None), slice(None))
    with publication_style():
        shape = next(iter(frames.values()))[rows, cols].shape
        width = 7.0
        panel_h = (width - 0.8) / len(frames) * shape[0] / shape[1]
        fig, axes = plt.subplots(1, len(frames), figsize=(width, panel_h + 0.9), squeeze=False)
        image = None
        for ax, (name, depth) in zip(axes[0], frames.items()):
            shown = depth[rows, cols].astype(float)
            shown[shown == 0] = np.nan
            image = ax.imshow(shown, cmap=cmap, vmin=range_mm[0], vmax=range_mm[1], interpolation="nearest")
            ax.set_title(name)
            ax.set_xticks([])
            ax.set_yticks([])
            if roi is not None:
                x0, y0, x1, y1 = roi
                dx, dy = cols.start or 0, rows.start or 0
                ax.add_patch(plt.Rectangle((x0 - dx - 0.5, y0 - dy - 0.5), x1 - x0, y1 - y0, fill=False,
                                           edgecolor="white", lw=0.8))
        bar = fig.colorbar(image, ax=list(axes[0]), shrink=0.9, pad=0.01)
        bar.set_label("depth (mm); black: missing")
        figure_title(fig, title)
    return fig


def fig8_fused_z(case: Case, results: Mapping[str, EstimatorResult],
                 names: Sequence[str] = ("imu-paper", "confidence", "gated-kalman")) -> Figure:
    """Paper fig. 8: Z (m) against time (s) of the truth, the Kinect, the IMU-only track and the fusion."""
    with publication_style():
        fig, ax = plt.subplots(figsize=(3.5, 3.0))
        _plot_axis(ax, case, results, "z", names)
        _shade_intervals(ax, case.occlusions, OCCLUSION_COLOUR, "occlusion")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("Z, camera axis (m)")
        ax.set_title(f"Fused Z (paper fig. 8)\n{case.scenario}, seed {case.seed}")
        figure_legend(fig, ncol=2)
    return fig


def fig9_occlusion(case: Case, results: Mapping[str, EstimatorResult], estimator: str = "confidence",
                   others: Sequence[str] = ("gated-kalman", "kinect-hold"), axis: str = "z") -> Figure:
    """Paper fig. 9: fusion under occlusion; top the position on ``axis`` with the occlusion
    shaded, bottom the 3-D error (mm) with the support decisions of ``estimator`` shaded
    (red: Kinect left out, blue: IMU left out)."""
    if estimator not in results:
        raise ValueError(f"estimator: {estimator!r} is not among the results ({', '.join(results)})")
    res = results[estimator]
    step = float(np.median(np.diff(case.inputs.t_kinect)))
    with publication_style():
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(3.5, 4.4), sharex=True, height_ratios=(3, 2))
        _plot_axis(top, case, results, axis, (estimator, *others))
        _shade_intervals(top, case.occlusions, OCCLUSION_COLOUR, "occlusion")
        top.set_ylabel(f"{axis.upper()}, camera frame (m)")
        errors = []
        for name in (estimator, *others):
            if name in results:
                p = paired(case, results[name])
                err = 1000 * np.linalg.norm(p.error, axis=1)
                errors.append(err[err > 0])
                _plot_estimate(bottom, name, p.t, err)
        if res.decision_t.size:
            used = res.sensor_used
            _shade_intervals(bottom, _runs(res.decision_t, ~used[:, -1], step), KINECT_LEFT_OUT_COLOUR,
                             "Kinect left out", 0.25)
            if used.shape[1] > 1:
                _shade_intervals(bottom, _runs(res.decision_t, ~used[:, 0], step), IMU_LEFT_OUT_COLOUR,
                                 "IMU left out", 0.25)
        bottom.set_yscale("log")
        every = np.concatenate(errors) if errors else np.array([1.0, 10.0])
        readable_log_axis(bottom.yaxis, float(np.min(every)), float(np.max(every)))
        bottom.set_xlabel("time (s)")
        bottom.set_ylabel("3-D error (mm)")
        bottom.set_title(f"decisions of {estimator}", loc="left")
        figure_title(fig, f"Fusion under occlusion (paper fig. 9)\n{case.scenario}, seed {case.seed}")
        figure_legend(fig, ncol=2)
    return fig


def fig11_wrist_3d(case: Case, results: Mapping[str, EstimatorResult],
                   names: Sequence[str] = ("confidence", "gated-kalman")) -> Figure:
    """Paper fig. 11: the wrist's 3-D trajectory (camera frame, m) and its YZ projection."""
    with publication_style():
        fig = plt.figure(figsize=(7.0, 3.6))
        grid = fig.add_gridspec(1, 2, width_ratios=(1.25, 1.0))
        ax3 = fig.add_subplot(grid[0], projection="3d")
        ax2 = fig.add_subplot(grid[1])
        pk = case.inputs.kinect_pos
        ax3.plot(pk[:, 0], pk[:, 2], pk[:, 1], ".", ms=2, color=KINECT_COLOUR, label="Kinect")
        ax2.plot(pk[:, 2], pk[:, 1], ".", ms=2, color=KINECT_COLOUR, label="Kinect")
        for name in names:
            if name in results:
                p = results[name].trajectory.pos
                _plot_estimate(ax3, name, p[:, 0], p[:, 2], p[:, 1])
                _plot_estimate(ax2, name, p[:, 2], p[:, 1])
        if case.dense_truth:
            tp = case.truth_pos[_dense_truth(case)]
            ax3.plot(tp[:, 0], tp[:, 2], tp[:, 1], color=TRUTH_COLOUR, label="truth", **TRUTH_ON_TOP)
            ax2.plot(tp[:, 2], tp[:, 1], color=TRUTH_COLOUR, label="truth", **TRUTH_ON_TOP)
        ax3.set_xlabel("X (m)")
        ax3.set_ylabel("Z (m)")
        ax3.set_zlabel("Y, up (m)")
        ax3.set_aspect("equal", adjustable="datalim")
        ax3.set_box_aspect(None, zoom=0.8)  # constrained layout does not see a 3-D axes' labels: leave them room
        ax3.set_title("3-D wrist trajectory")
        ax2.set_xlabel("Z, camera axis (m)")
        ax2.set_ylabel("Y, up (m)")
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.set_title("YZ projection")
        figure_title(fig, f"Wrist trajectory (paper fig. 11): {case.scenario}, seed {case.seed}")
        figure_legend(fig, axes=[ax2])
    return fig


def _estimator_order(present: set[str]) -> list[str]:
    """The harness's estimators first, in its order, then any others (e.g. ``robust``, ``*-rts``)
    after their base estimator or, without one, in name order."""
    known = [e for e in HARNESS_ESTIMATORS if e in present]
    for extra in sorted(present - set(known)):
        base = extra.rsplit("-", 1)[0]
        at = max((i for i, e in enumerate(known) if e == base or e.startswith(base + "-")), default=len(known) - 1)
        known.insert(at + 1, extra)
    return known


COMPARISON_WIDTH_IN = 7.0
"""Width of the comparison figure: a double column; more scenarios go to more rows, not wider."""
BAR_SLOT_IN = 0.045
"""Width given to one bar (inches) when the scenarios are split into rows."""


def _comparison_row(ax, stats: pd.DataFrame, scenarios: Sequence[str], names: Sequence[str]) -> int:
    """Grouped bars of ``scenarios`` on ``ax``; returns the number of not-run cells marked."""
    width = 0.8 / max(len(names), 1)
    x = np.arange(len(scenarios))
    at_foot = blended_transform_factory(ax.transData, ax.transAxes)
    missing = 0
    for k, name in enumerate(names):
        style = estimator_style(name)
        part = stats[stats.estimator == name].set_index("scenario").reindex(scenarios)
        offsets = x + (k - (len(names) - 1) / 2) * width
        ax.bar(offsets, part["mean"], width, yerr=part["std"].fillna(0.0), color=style.colour, label=style.label,
               hatch=style.hatch, error_kw={"elinewidth": 0.6, "capsize": 1.2},
               edgecolor="black" if style.paper else "none", linewidth=0.6)
        absent = ~np.isfinite(part["mean"].to_numpy(dtype=float))
        if absent.any():
            missing += int(absent.sum())
            ax.plot(offsets[absent], np.full(absent.sum(), 0.03), NOT_RUN_MARK, ms=3.5, mew=0.8,
                    color=style.colour, transform=at_foot, clip_on=False, gid="not-run")
    ax.set_xticks(x, scenarios, rotation=30, ha="right", rotation_mode="anchor")
    ax.set_xlim(-0.6, len(scenarios) - 0.4)
    return missing


def comparison_figure(table: pd.DataFrame, metric: str = "rmse_mm", log: bool = True) -> Figure:
    """All estimators per scenario: mean of ``metric`` over seeds, error bars ±1 std (grouped
    bars); a cross at the foot of a bar's place marks an estimator without a value there (not run).

    The figure is ``COMPARISON_WIDTH_IN`` wide; when the bars would be thinner than
    ``BAR_SLOT_IN`` the scenarios are split over several rows sharing one value axis."""
    sel = table[table.metric == metric]
    if sel.empty:
        raise ValueError(f"metric: {metric!r} is not in the table; it has {', '.join(sorted(table.metric.unique()))}")
    stats = sel.groupby(["scenario", "estimator"], sort=False)["value"].agg(["mean", "std"]).reset_index()
    scenarios = list(dict.fromkeys(sel.scenario))
    names = _estimator_order(set(sel.estimator))
    per_row = max(1, int((COMPARISON_WIDTH_IN - 1.0) / (BAR_SLOT_IN * (len(names) + 1))))
    rows = -(-len(scenarios) // per_row)
    per_row = -(-len(scenarios) // rows)  # the same number of scenarios in every row
    with publication_style():
        fig, axes = plt.subplots(rows, 1, figsize=(COMPARISON_WIDTH_IN, 1.9 * rows + 1.3), sharey=True, squeeze=False)
        axes = list(axes[:, 0])
        missing = 0
        for r, ax in enumerate(axes):
            chunk = scenarios[r * per_row:(r + 1) * per_row]
            missing += _comparison_row(ax, stats, chunk, names)
            ax.set_xlim(-0.6, per_row - 0.4)  # every row on the same scale of bar widths
        if log:
            axes[0].set_yscale("log")
            values = stats["mean"].to_numpy(dtype=float)
            values = values[np.isfinite(values) & (values > 0)]
            if values.size:
                for ax in axes:
                    readable_log_axis(ax.yaxis, float(values.min()), float(values.max()))
        seeds = sel.seed.nunique()
        fig.supylabel(metric.replace("_mm", " (mm)").replace("_", " ") + f", mean ± std over {seeds} seed(s)",
                      fontsize=PUBLICATION["axes.labelsize"])
        axes[0].set_title(f"{metric} per scenario", loc="left")
        cross = Line2D([], [], ls="none", marker=NOT_RUN_MARK, color="black", ms=3.5, mew=0.8)
        figure_legend(fig, axes=axes[:1], extra=[(cross, "not run (no value)")] if missing else ())
    return fig


__all__ = [
    "PUBLICATION", "fig4_velocity", "fig5_displacement", "fig6_depth_repair", "fig8_fused_z", "fig9_occlusion",
    "fig11_wrist_3d", "comparison_figure",
]
