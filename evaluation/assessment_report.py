"""What ``limbtrack assess`` writes: ``movements.csv``, ``report.md`` and the figures of an ``Assessment``.

- ``movements.csv``: one row per movement (``assessment.session.assess_track``'s table); an
  undefined value (a path ratio of a movement that returns to its start, a spread without a
  sigma, an angle without skeleton samples) is an empty cell, never a number.
- ``report.md``: the input, the counts, the median (and interquartile range) of every metric over
  the session's movements, the median spread beside it when the track carried a sigma, the
  definitions and parameters used, and why anything was left out (the reason for an empty table).
- ``figures/speed_profiles.png``: the speed with each movement shaded and its onset, peak and
  offset marked (a peak flagged ``peak_without_kinect`` circled); ``figures/movement_metrics.png``: the main metrics per movement with their
  1-sigma bars (peak speeds flagged ``peak_without_kinect`` circled), cut at the values the metric cannot pass (``BOUNDS``: no negative speed, no SPARC
  above -1, no path ratio below 1).
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from limbtrack.assessment.joint_angles import ANGLE_COLUMNS
from limbtrack.assessment.movement_metrics import METRICS
from limbtrack.assessment.segmentation import SegmentationParams
from limbtrack.assessment.session import PEAK_FLAG_COLUMN, Assessment

from .cli_io import write_atomic
from .figure_style import save_figure
from .summary import markdown_table

UNITS = {"duration_s": "s", "path_length_m": "m", "path_ratio": "", "peak_speed_mps": "m/s", "time_to_peak_pct": "%",
         "n_velocity_peaks": "", "sparc": "", "ldlj": "", "elbow_flexion_rom_deg": "deg",
         "shoulder_flexion_rom_deg": "deg", "shoulder_abduction_rom_deg": "deg", "shoulder_elevation_rom_deg": "deg",
         "shoulder_flexion_max_deg": "deg", "shoulder_abduction_max_deg": "deg", "trunk_displacement_mm": "mm"}
DEFINITIONS = (
    "movements: positions low-passed (Butterworth, order {filter_order}, {cutoff_hz:g} Hz, zero phase); speed by "
    "central differences; rests found on the speed of the positions low-passed at {rest_cutoff_hz:g} Hz: active while "
    "it is above {enter_speed_mps:g} m/s until it falls below {exit_speed_mps:g} m/s, pauses shorter than "
    "{min_rest_s:g} s merged, movements shorter than {min_duration_s:g} s dropped; each movement low-passed again at "
    "{band_factor:g} x the band edge of its velocity (the last frequency where its magnitude spectrum is at least 0.05 "
    "of its maximum), rounded up to 0.25 Hz, at most {cutoff_hz:g} Hz; onset and offset where that speed crosses "
    "{fraction:g} of the movement's peak",
    "duration_s: offset minus onset; path_length_m: length of the filtered path between them; path_ratio: path "
    "length over the straight onset-to-offset line (empty when that line is under 2 cm)",
    "peak_speed_mps: largest speed; time_to_peak_pct: onset to peak as % of the duration",
    "n_velocity_peaks: local maxima rising > 20 mm/s above the preceding minimum, >= 150 ms apart",
    "sparc: spectral arc length of the speed (Balasubramanian et al. 2015; 10 Hz, threshold 0.05, padding 4); "
    "ldlj: -ln((t2 - t1)^3 / v_peak^2 * integral of (d2v/dt2)^2); both on the speed from the onset and offset "
    "continued down the flanks to {tail_fraction:g} of the peak (SPARC of minimum jerk: -1.40)",
    "<metric>_std: standard deviation over draws of the track with a Gauss-Markov error of its own 1-sigma "
    "(assessment.uncertainty); a change between sessions smaller than about twice it is within the measurement's noise",
    "angles (with a skeleton): elbow flexion 180 deg minus the upper-arm/forearm angle; shoulder flexion and "
    "abduction: the upper arm projected on the trunk's sagittal and frontal planes, from hanging; elevation: its "
    "angle from the trunk's down axis; rom = max - min over the movement; trunk_displacement_mm: largest distance "
    "of SpineShoulder from its onset position; their _std: standard deviation over draws of the skeleton with "
    "white joint noise of the stated 1-sigma (assessment.angle_spread)",
)


def write_movements_csv(table: pd.DataFrame, path: Path) -> Path:
    """``table`` to ``path`` (undefined values as empty cells); returns the path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_atomic(path, lambda tmp: table.to_csv(tmp, index=False, float_format="%.6g", na_rep=""))


def _fmt(x: float) -> str:
    if not np.isfinite(x):
        return "–"
    return f"{x:.3g}" if abs(x) < 1000 else f"{x:.0f}"


def summary_table(table: pd.DataFrame) -> pd.DataFrame:
    """Per metric: movements with a value, median, interquartile range and median spread (1-sigma)."""
    rows = []
    for name in [*METRICS, *[c for c in ANGLE_COLUMNS if c in table]]:
        values = table[name].to_numpy(dtype=float)
        ok = values[np.isfinite(values)]
        std = table[f"{name}_std"].to_numpy(dtype=float) if f"{name}_std" in table else np.zeros(0)
        std = std[np.isfinite(std)]
        rows.append({"metric": name, "unit": UNITS.get(name, ""), "movements": int(ok.size),
                     "median": _fmt(np.median(ok)) if ok.size else "–",
                     "IQR": f"{_fmt(np.percentile(ok, 25))} – {_fmt(np.percentile(ok, 75))}" if ok.size else "–",
                     "median 1-sigma": _fmt(np.median(std)) if std.size else "–"})
    return pd.DataFrame(rows)


def report_markdown(result: Assessment, source: str, params: SegmentationParams, input_notes: Sequence[str] = (),
                    figures: Sequence[str] = ()) -> str:
    """The text of ``report.md``; ``figures`` are paths relative to it."""
    seg, table = result.segmentation, result.movements
    finite = np.isfinite(seg.speed)
    lines = ["# limbtrack assess: session report", "", f"Input: {source}  ",
             f"{seg.t.size} samples at {seg.fs:.4g} Hz over {seg.t[-1] - seg.t[0]:.1f} s "
             f"({int(finite.sum())} assessed, {int((~finite).sum())} in gaps or too-short stretches).", ""]
    moving = float(table.duration_s.sum()) if len(table) else 0.0
    if table.empty:
        lines += ["## No movements", "", "The table is empty: " + "; ".join(result.notes or ("no reason recorded",)) + ".", ""]
    else:
        lines += ["## Movements", "",
                  f"{len(table)} movement(s), {moving:.1f} s moving; medians over the movements "
                  "(IQR: 25th to 75th percentile; 1-sigma: the median of the per-movement spreads, when the track "
                  "carried its uncertainty):", "", markdown_table(summary_table(table)), ""]
    notes = [*input_notes, *result.notes]
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    lines += ["## Definitions", ""] + [f"- {d.format(**asdict(params))}" for d in DEFINITIONS] + [""]
    if figures:
        lines += ["## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in figures] + [""]
    return "\n".join(lines)


def speed_figure(result: Assessment, path: Path, panel_s: float = 60.0) -> Path:
    """Speed profiles with the movements shaded and onsets (▲), peaks (●) and offsets (▼) marked;
    one panel per ``panel_s`` s of the session (at most 6 panels; longer sessions show the first 6)."""
    from matplotlib.figure import Figure  # no pyplot: the caller's backend (a notebook's) is left alone

    seg = result.segmentation
    flag_col = result.movements.get(PEAK_FLAG_COLUMN)
    flagged = np.zeros(len(seg.movements), dtype=bool) if flag_col is None else flag_col.to_numpy(dtype=bool)
    t0, t1 = float(seg.t[0]), float(seg.t[-1])
    n = int(min(6, max(1, np.ceil((t1 - t0) / panel_s))))
    span = (t1 - t0) / n if n > 1 else t1 - t0
    fig = Figure(figsize=(10, 2.2 * n + 0.6), layout="constrained")  # room for the title and legend, no more
    axes = fig.subplots(n, 1, squeeze=False)
    for k, ax in enumerate(axes[:, 0]):
        lo, hi = t0 + k * span, t0 + (k + 1) * span
        sel = (seg.t >= lo) & (seg.t <= hi)
        ax.plot(seg.t[sel], seg.speed[sel], color="0.2", lw=0.8)
        for i, m in enumerate(seg.movements):
            a, b = seg.t[m.start], seg.t[m.end]
            if b < lo or a > hi:
                continue
            ax.axvspan(a, b, color="tab:blue", alpha=0.15, lw=0)
            ax.plot([a], [seg.speed[m.start]], "^", color="tab:green", ms=5)
            ax.plot([b], [seg.speed[m.end]], "v", color="tab:red", ms=5)
            if flagged[i]:  # the peak lies near samples the track estimated without a Kinect measurement
                ax.plot([seg.t[m.peak]], [seg.speed[m.peak]], "o", mfc="none", mec="tab:orange", mew=1.2, ms=7)
            ax.plot([seg.t[m.peak]], [seg.speed[m.peak]], "o", color="tab:blue", ms=4)
            ax.annotate(str(i + 1), (seg.t[m.peak], seg.speed[m.peak]), textcoords="offset points", xytext=(0, 4),
                        ha="center", fontsize=7)
        ax.set_xlim(lo, hi)
        ax.set_ylabel("speed (m/s)")
    axes[-1, 0].set_xlabel("time (s)")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Line2D([], [], color="0.2", lw=0.8, label="speed (each movement at its own low-pass)"),
               Patch(color="tab:blue", alpha=0.15, label="movement"),
               Line2D([], [], marker="^", ls="", color="tab:green", label="onset"),
               Line2D([], [], marker="o", ls="", color="tab:blue", label="peak speed"),
               Line2D([], [], marker="v", ls="", color="tab:red", label="offset")]
    if flagged.any():
        handles.append(Line2D([], [], marker="o", ls="", mfc="none", mec="tab:orange", mew=1.2, ms=7,
                              label="peak near samples without Kinect"))
    rows = 1 if len(handles) <= 5 else 2
    fig.legend(handles=handles, loc="outside upper center", ncol=int(np.ceil(len(handles) / rows)), fontsize=8,
               frameon=False)
    fig.suptitle(f"{len(seg.movements)} movement(s)" + ("" if n * span >= t1 - t0 - 1e-9 else " (first panels)"),
                 fontsize=9, x=0.01, ha="left")
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, path)[0]  # the figures' one rule: 300 dpi PNG, vector PDF beside it


PLOTTED = (("peak_speed_mps", "peak speed (m/s)"), ("duration_s", "duration (s)"), ("sparc", "SPARC"),
           ("ldlj", "LDLJ"), ("n_velocity_peaks", "velocity peaks"), ("path_ratio", "path ratio"))
BOUNDS = {"peak_speed_mps": (0.0, np.inf), "duration_s": (0.0, np.inf), "sparc": (-np.inf, -1.0),
          "n_velocity_peaks": (1.0, np.inf), "path_ratio": (1.0, np.inf), "time_to_peak_pct": (0.0, 100.0)}
"""(lowest, highest) value a metric can take: speeds and durations are not negative; SPARC's arc
length of a normalised spectrum over a normalised band is at least 1, so SPARC <= -1 (0 only for a
degenerate band); a movement has at least one velocity peak (its peak speed, which rises above the
enter level from 10 % of itself); a path is at least its straight line. LDLJ has no bound (a profile
cut where it is nearly flat has almost no jerk)."""


def bounded_error_bars(name: str, y: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """(2, n) lower and upper error-bar lengths of 1-sigma bars ``sigma`` (n,) around values ``y``
    (n,) of metric ``name``, each cut at the metric's bound (``BOUNDS``): a bar past a value the
    metric cannot take would show an impossible range. NaN values or sigmas give no bar."""
    lo, hi = BOUNDS.get(name, (-np.inf, np.inf))
    y = np.asarray(y, dtype=float)
    e = np.where(np.isfinite(sigma) & np.isfinite(y), sigma, 0.0)
    yy = np.where(np.isfinite(y), y, 0.0)
    below = np.minimum(e, np.maximum(yy - lo, 0.0))
    above = np.minimum(e, np.maximum(hi - yy, 0.0))
    return np.vstack([below, above])


def metrics_figure(result: Assessment, path: Path) -> Path:
    """The main metrics per movement, with 1-sigma bars when the track carried its uncertainty."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    table = result.movements
    fig = Figure(figsize=(10, 5.2), layout="constrained")
    axes = fig.subplots(2, 3, sharex=True)
    for ax, (name, label) in zip(axes.ravel(), PLOTTED):
        x = table.movement.to_numpy()
        y = table[name].to_numpy(dtype=float)
        err = table[f"{name}_std"].to_numpy(dtype=float) if f"{name}_std" in table else None
        if err is not None:
            ax.errorbar(x, y, yerr=bounded_error_bars(name, y, err), fmt="o", ms=3, lw=0.8, capsize=2,
                        color="tab:blue")
        else:
            ax.plot(x, y, "o", ms=3, color="tab:blue")
        if name == "peak_speed_mps" and PEAK_FLAG_COLUMN in table:  # the peaks near samples without Kinect
            flagged = table[PEAK_FLAG_COLUMN].to_numpy(dtype=bool)
            ax.plot(x[flagged], y[flagged], "o", mfc="none", mec="tab:orange", mew=1.2, ms=7)
        if np.isfinite(y).any():
            ax.axhline(np.nanmedian(y), color="0.5", lw=0.8, ls="--")
        ax.set_title(label, fontsize=9)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if name == "n_velocity_peaks":  # a count: whole-number limits and ticks, even for a spread under 1
            lo, hi = ax.get_ylim()
            ax.set_ylim(np.floor(lo), np.ceil(hi))
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    for ax in axes[-1]:
        ax.set_xlabel("movement")
    note = "bars: 1-sigma from the track's uncertainty, cut at the bounds of the metric; dashed: session median" if any(
        f"{n}_std" in table for n, _ in PLOTTED) else "dashed: session median (the track carried no uncertainty)"
    two_lines = PEAK_FLAG_COLUMN in table and bool(table[PEAK_FLAG_COLUMN].any())
    if two_lines:
        note += "\ncircled: peak speed near samples without a Kinect measurement (peak_without_kinect)"
    fig.suptitle(f"{len(table)} movement(s); {note}", fontsize=9, x=0.01, ha="left")
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, path)[0]  # the figures' one rule: 300 dpi PNG, vector PDF beside it


__all__ = ["write_movements_csv", "summary_table", "report_markdown", "speed_figure", "metrics_figure", "DEFINITIONS",
           "BOUNDS", "bounded_error_bars"]
