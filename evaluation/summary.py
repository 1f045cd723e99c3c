"""``summary.md`` of a comparison: the estimators ranked per scenario, the paper's method marked,
and the paper's own figures beside the ones measured in the same run.

Everything here is computed from the tidy table of ``evaluation.compare`` (plus, for the depth
line, the paper's depth filter run on freshly rendered frames, ``depth_zero_reduction``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from .estimator_runs import HARNESS_ESTIMATORS, PAPER_METHODS, RECOMMENDED
from .harness_scenarios import scenario_registry
from .metrics import nees_bounds
from .assessment_scoring import summary_lines as assessment_summary_lines

PAPER_FIGURES = {
    "imu_error_mm": 7.8,         # sec. 4.1: IMU-only displacement error on the 300 mm X move after drift correction
    "zero_pixel_reduction": 0.5,  # table 2: 31601 -> 15363 zero pixels after the depth filter (about 50 % fewer)
    "latency_s": 1.2,            # sec. 4.3: the fused system's delay
}
"""The source paper's headline figures."""

RANK_METRIC = "rmse_mm"
COLUMNS = (  # (metric, header, format)
    ("rmse_mm", "RMSE mm", "{:.1f}"),
    ("occluded_rmse_mm", "occl. RMSE mm", "{:.1f}"),
    ("max_error_mm", "max mm", "{:.0f}"),
    ("final_error_mm", "final mm", "{:.1f}"),
    ("nees_mean", "NEES/3", "{:.2f}"),
    ("nis_mean", "NIS/dof", "{:.2f}"),
    ("rejection_precision", "rej. P", "{:.2f}"),
    ("rejection_recall", "rej. R", "{:.2f}"),
    ("latency_mean_ms", "latency ms", "{:.1f}"),
    ("cost_us_per_sample", "µs/sample", "{:.0f}"),
)


def _label(estimator: str) -> str:
    if estimator == RECOMMENDED:
        return f"_{estimator}_ (recommended)"
    return f"**{estimator}** (paper)" if estimator in PAPER_METHODS else estimator


def aggregate(table: pd.DataFrame) -> pd.DataFrame:
    """Mean, std and count over seeds of every (scenario, estimator, metric)."""
    return (table.groupby(["scenario", "estimator", "metric"], sort=False)["value"]
            .agg(["mean", "std", "count"]).reset_index())


def scenario_table(agg: pd.DataFrame, scenario: str) -> pd.DataFrame:
    """Rows: estimators ranked by mean RMSE; columns: ``COLUMNS`` as "mean ± std" strings (NEES/3
    marked ✓ inside, ✗ outside the 95 % chi-square interval of a mean over that many runs, taking
    each run's time-averaged NEES as one chi-square(3)/3 draw), and the RMSE ratio to the paper's
    fusion ("× paper")."""
    part = agg[agg.scenario == scenario]
    means = part.pivot(index="estimator", columns="metric", values="mean")
    stds = part.pivot(index="estimator", columns="metric", values="std")
    counts = part.pivot(index="estimator", columns="metric", values="count")
    if RANK_METRIC not in means:
        return pd.DataFrame()
    means = means.sort_values(RANK_METRIC)
    paper = means[RANK_METRIC].get("confidence", np.nan)
    rows = []
    for rank, (est, row) in enumerate(means.iterrows(), start=1):
        out = {"rank": rank, "estimator": _label(est)}
        for metric, header, fmt in COLUMNS:
            m = row.get(metric, np.nan)
            s = stds.loc[est].get(metric, np.nan) if metric in stds else np.nan
            if not np.isfinite(m):
                out[header] = "–"
            elif np.isfinite(s) and metric.endswith("_mm"):
                out[header] = f"{fmt.format(m)} ± {fmt.format(s)}"
            elif metric == "nees_mean":  # inside (✓) or outside (✗) the chi-square interval of a mean over the seeds
                lo, hi = nees_bounds(int(counts.loc[est, metric]))
                out[header] = f"{fmt.format(m)} {'✓' if lo <= m <= hi else '✗'}"
            else:
                out[header] = fmt.format(m)
        out["× paper"] = ratio_text(row[RANK_METRIC] / paper) if np.isfinite(paper) and paper > 0 else "–"
        rows.append(out)
    return pd.DataFrame(rows)


def markdown_table(frame: pd.DataFrame) -> str:
    """A GitHub-flavoured markdown table of ``frame`` (no index)."""
    head = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "|" + "|".join("---" for _ in frame.columns) + "|"
    body = ["| " + " | ".join(map(str, r)) + " |" for r in frame.itertuples(index=False)]
    return "\n".join([head, rule, *body])


def overall_table(agg: pd.DataFrame) -> pd.DataFrame:
    """Per estimator over all scenarios: mean rank by RMSE, scenarios where it beats the paper's
    fusion (lower mean RMSE), and the median RMSE ratio to it."""
    rmse = agg[agg.metric == RANK_METRIC].pivot(index="scenario", columns="estimator", values="mean")
    ranks = rmse.rank(axis=1)
    rows = []
    for est in [e for e in HARNESS_ESTIMATORS if e in rmse]:
        ratio = rmse[est] / rmse["confidence"] if "confidence" in rmse else pd.Series(dtype=float)
        both = ratio.dropna()
        rows.append({"estimator": _label(est), "mean rank": ranks[est].mean(),
                     "scenarios": int(rmse[est].notna().sum()),
                     "beats paper fusion": f"{int((both < 1).sum())}/{both.size}" if est != "confidence" else "–",
                     "median RMSE × paper": ratio_text(both.median()) if both.size else "–"})
    table = pd.DataFrame(rows).sort_values("mean rank").reset_index(drop=True)  # numeric order: 2.06 before 10.06
    table["mean rank"] = table["mean rank"].map(lambda r: f"{r:.2f}")
    return table


def ratio_matrix(agg: pd.DataFrame) -> pd.DataFrame:
    """Scenario x estimator: mean RMSE (mm) over seeds and, in brackets, its ratio to the paper's
    fusion on that scenario (below 1: better than the paper's method)."""
    rmse = agg[agg.metric == RANK_METRIC].pivot(index="scenario", columns="estimator", values="mean")
    rmse = rmse.reindex(index=list(dict.fromkeys(agg.scenario)), columns=[e for e in HARNESS_ESTIMATORS if e in rmse])
    rows = []
    for scen, row in rmse.iterrows():
        paper = row.get("confidence", np.nan)
        out = {"scenario": scen}
        for est, value in row.items():
            if not np.isfinite(value):
                out[_label(est)] = "–"
            elif est == "confidence" or not np.isfinite(paper):
                out[_label(est)] = _mm(value)
            else:
                out[_label(est)] = f"{_mm(value)} ({ratio_text(value / paper)})"
        rows.append(out)
    return pd.DataFrame(rows)


def ratio_text(ratio: float) -> str:
    """A ratio with two decimals, or two significant digits below 0.1 (so 0.0006 is not "0.00")."""
    return f"{ratio:.2f}" if ratio >= 0.1 else f"{ratio:.2g}"


def _mm(value: float) -> str:
    return f"{value:.0f}" if value >= 100 else f"{value:.1f}"


def depth_zero_reduction(n_frames: int = 2, seed: int = 0) -> float | None:
    """Share of zero pixels the paper's depth filter removes (1 - after/before) on ``n_frames``
    synthetic Kinect v2 frames (``evaluation.depth_protocol.synthetic_frames``); None when the
    depth protocol is not installed."""
    try:
        from .depth_protocol import REPAIRS, synthetic_frames
    except ImportError:
        return None

    before = after = 0
    for f in synthetic_frames(n=n_frames, seed=seed):
        repaired = REPAIRS["paper-fast"](f.observed, f.roi, f.parallax_px_m)
        before += int(np.count_nonzero(f.observed == 0))
        after += int(np.count_nonzero(repaired == 0))
    return 1.0 - after / before


def paper_figures_table(table: pd.DataFrame, zero_reduction: float | None = None) -> pd.DataFrame:
    """The paper's figures and ours from this run (mean ± std over seeds)."""
    def stat(scen_prefix: str, est: str, metric: str) -> str:
        sel = table[table.scenario.str.startswith(scen_prefix) & (table.estimator == est) & (table.metric == metric)]
        if sel.empty:
            return "not run"
        return f"{sel.value.mean():.1f} ± {sel.value.std():.1f}" if len(sel) > 1 else f"{sel.value.mean():.1f}"

    lat = table[(table.estimator == "confidence") & (table.metric == "latency_mean_ms")]
    lat_kalman = table[(table.estimator == "gated-kalman") & (table.metric == "latency_mean_ms")]
    ours, alt = "ours, paper's method", "ours, an improvement"
    rows = [
        {"figure": "IMU-only error after drift correction, 300 mm X move (mm, final)",
         "paper": f"{PAPER_FIGURES['imu_error_mm']}",
         ours: f"imu-paper: {stat('x-move', 'imu-paper', 'final_error_mm')}",
         alt: f"imu-zupt: {stat('x-move', 'imu-zupt', 'final_error_mm')}"},
        {"figure": "zero pixels removed by the depth filter",
         "paper": "~50 % (31601 → 15363)",
         ours: (f"{100 * zero_reduction:.0f} % (paper filter, 2 synthetic Kinect v2 frames)"
                if zero_reduction is not None else "not run"),
         alt: "notebook 02 and the depth benchmark"},
        {"figure": "fusion latency (s)",
         "paper": f"{PAPER_FIGURES['latency_s']}",
         ours: (f"confidence: {lat.value.mean() / 1000:.3f} (Kinect arrival to fused output; the simulated "
                "Kinect v2 adds 0.06 s before arrival)" if not lat.empty else "not run"),
         alt: (f"gated-kalman: {lat_kalman.value.mean() / 1000:.4f}" if not lat_kalman.empty else "not run")},
    ]
    return pd.DataFrame(rows)


def group_problems(problems: Sequence[str]) -> list[str]:
    """Problems ``"<scenario> seed <n> <estimator>: <reason>"`` merged over seeds:
    ``"<scenario> <estimator> (seeds a, b): <reason>"``; other lines are kept as they are."""
    import re

    merged: dict[tuple[str, str, str], list[str]] = {}
    other = []
    for p in problems:
        m = re.match(r"^(\S+) seed (\d+) (\S+): (?:\3: )?(.*)$", p)
        if m:
            merged.setdefault((m[1], m[3], m[4]), []).append(m[2])
        else:
            other.append(p)
    out = [f"{scen} {est} (seed{'s' if len(seeds) > 1 else ''} {', '.join(sorted(seeds, key=int))}): {why}"
           for (scen, est, why), seeds in merged.items()]
    return out + other


def write_summary(table: pd.DataFrame, command: str, wall_s: float, seeds: Sequence[int],
                  zero_reduction: float | None = None, problems: Sequence[str] = (),
                  figures: Sequence[str] = (), utd_root: str | None = None) -> str:
    """The markdown text of ``summary.md``; ``figures`` are image paths relative to it; ``utd_root``
    the UTD-MHAD folder of the real scenarios (``harness_scenarios.scenario_registry``)."""
    agg = aggregate(table)
    scenarios = list(dict.fromkeys(table.scenario))
    lo, hi = nees_bounds(len(seeds))
    lines = [
        "# limbtrack compare: summary",
        "",
        f"Command: `{command}`  ",
        f"{len(scenarios)} scenarios × {table.estimator.nunique()} estimators × {len(seeds)} seed(s) "
        f"({', '.join(map(str, seeds))}); wall time {wall_s:.1f} s.",
        "",
        "The paper's methods are in **bold** and marked (paper): `confidence` (confidence-distance fusion, "
        "sec. 3, on the causal ZUPT IMU track; when neither sensor supports the other it keeps the reading "
        "nearest the previous fused value), `confidence-kinect-fallback` (the same fusion taking the Kinect "
        "alone in that case: the paper names no rule for it, so both readings are reported), "
        "`confidence-paper-imu` (the same fusion on the paper's own "
        "drift-corrected IMU track: the whole pipeline, offline) and `imu-paper` (IMU drift correction, "
        f"eq. 3-15). The recommended estimator is in _italics_ and marked (recommended): `{RECOMMENDED}` "
        "(`estimators.RobustFusion`, the default of `limbtrack fuse`: fault-tolerant, causal); `-rts` names are "
        "offline RTS smoothers, to be compared with `kinect-interp` (offline), the causal filters with "
        "`kinect-hold`. Ratios (× paper) are to `confidence`. Errors are against one truth per scenario, "
        "in the camera frame; values are mean ± std over seeds. NEES/3 and NIS/dof are 1 for a consistent "
        f"filter; NEES/3 is marked ✓ inside the 95 % chi-square interval of a {len(seeds)}-run mean "
        f"([{lo:.2f}, {hi:.2f}]), ✗ outside.",
        "",
        "## The paper's figures beside ours",
        "",
        markdown_table(paper_figures_table(table, zero_reduction)),
        "",
        "## Where each estimator stands against the paper's fusion (all scenarios)",
        "",
        markdown_table(overall_table(agg)),
        "",
        "3-D RMSE (mm, mean over seeds) of every estimator on every scenario; in brackets its ratio to the "
        "paper's fusion (`confidence`) on the same scenario:",
        "",
        markdown_table(ratio_matrix(agg)),
        "",
        "## Per scenario (ranked by 3-D RMSE)",
    ]
    registry = scenario_registry(utd_root)
    for scen in scenarios:
        group = registry[scen][0] if scen in registry else "?"
        lines += ["", f"### {scen} ({group})", "", markdown_table(scenario_table(agg, scen))]
    lines += ["", "## Notes", "",
              "- the IMU earth frame is rotated to the camera frame: synthetic, from the simulator's true "
              "orientation (an oracle alignment); semi-real and real, by the IMU-to-Kinect calibration "
              "(`sensors.calibration`) where available, otherwise from BROAD's optical orientation (semi-real) "
              "or a Kabsch fit of IMU and Kinect accelerations (real; see `evaluation.harness_scenarios`).",
              "- real (UTD-MHAD) has no truth: stretches of the Kinect stream are held out and each estimator's "
              "bridge is scored against the held-out Kinect samples."]
    lines += assessment_summary_lines(agg, scenarios)
    if figures:
        lines += ["", "## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in figures]
    if problems:
        lines += ["", "## Not run", ""] + [f"- {p}" for p in group_problems(problems)]
    return "\n".join(lines) + "\n"


__all__ = ["PAPER_FIGURES", "aggregate", "scenario_table", "overall_table", "ratio_matrix", "group_problems", "paper_figures_table",
           "markdown_table", "write_summary", "depth_zero_reduction"]
