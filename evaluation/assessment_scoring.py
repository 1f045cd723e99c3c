"""Harness metric plugin ``"assessment"``: the clinical movement metrics of each estimator's track
against the same metrics of the truth.

For a case with a dense truth (synthetic scenarios, semi-real BROAD with optical truth), the truth
is sampled on a uniform ``TRUTH_FS`` grid (its gaps left as gaps) and assessed once per case
(``assessment.assess_track``, default segmentation); each estimator's track is assessed the same way
on its own samples. Only truth movements inside the estimate's time span count. Movements are
matched one-to-one by overlap (``assessment.matching``). Reported per (case, estimator):

- ``assess_found_pct``: truth movements matched by a movement of the track, %;
- ``assess_spurious_pct``: track movements matching no truth movement, % of the truth's count;
- over the matched movements, medians of ``assess_sparc_abs_err`` (|SPARC - SPARC_truth|),
  ``assess_ldlj_abs_err`` (|ΔLDLJ|), ``assess_peak_speed_err_pct`` (|Δv_peak| / v_peak, %),
  ``assess_duration_err_s`` (|Δ duration|, s), ``assess_path_length_err_pct`` (|Δ path| / path, %),
  and ``assess_n_peaks_correct_pct``, the share with the truth's number of velocity peaks (%);
- the same medians as ``assess_window_*``, computed in the truth's own movement windows
  (``assessment.assess_windows``) over every truth movement: the metric's own error without the
  segmentation's. A track whose noise hides the rests finds no movement but is still scored there.

A metric is called *usable* on a scenario (``usable``, used by ``summary.md``) when at least
``USABLE["found_pct"]`` % of the movements are found, the median peak-speed error is at most
``USABLE["peak_speed_err_pct"]`` % (the issue-15 target) and the median SPARC error at most
``USABLE["sparc_abs_err"]``: 0.1, a fifth of the SPARC difference between a minimum-jerk reach
(-1.40) and the same reach made of two equal minimum-jerk sub-movements 0.7 T apart (-1.90, two
velocity peaks; ``benchmarks/assessment.py`` prints both).
Cases with a sparse truth (held-out Kinect samples) have no truth movements and get no values.
"""

from __future__ import annotations

import weakref

import numpy as np
import pandas as pd

from limbtrack.assessment import assess_track, assess_windows, match_by_overlap, uniform_track

from .estimator_runs import RECOMMENDED, EstimatorResult
from .harness_scenarios import Case
from .metrics import register_metric
from .smoothers import SMOOTHER_NAMES

TRUTH_FS = 100.0
"""Hz, grid of the truth's assessment."""
USABLE = {"found_pct": 80.0, "peak_speed_err_pct": 10.0, "sparc_abs_err": 0.10}
"""Thresholds of a usable metric (module docstring)."""
RANK_METRICS = (("assess_sparc_abs_err", "SPARC err", "{:.3f}"), ("assess_peak_speed_err_pct", "peak speed err %", "{:.1f}"),
                ("assess_found_pct", "found %", "{:.0f}"), ("assess_spurious_pct", "spurious %", "{:.0f}"),
                ("assess_n_peaks_correct_pct", "peaks right %", "{:.0f}"), ("assess_duration_err_s", "duration err s", "{:.3f}"),
                ("assess_ldlj_abs_err", "LDLJ err", "{:.2f}"),
                ("assess_window_sparc_abs_err", "SPARC err in truth windows", "{:.3f}"),
                ("assess_window_peak_speed_err_pct", "peak speed err % in truth windows", "{:.1f}"))
"""(metric, header, format) of the assessment tables in ``summary.md``, the ranking metric first."""

ASSESSMENT_TRACK = f"{RECOMMENDED}-rts"
"""The track the toolkit recommends for assessing a recorded session: the recommended estimator's
offline RTS-smoothed track (an assessment is made after the session, so the smoother may see all of
it). The causal ``RECOMMENDED`` track is for live use; its largest speeds include the correction at
each Kinect reacquisition (``benchmarks/assessment.py`` section 5, ``docs/assessment.md``)."""
OFFLINE_TRACKS = SMOOTHER_NAMES + ("kinect-interp", "confidence-paper-imu", "imu-paper")
"""Harness estimators that see the whole recording (offline)."""


def track_label(name: str) -> str:
    """``name`` as the assessment tables show it: the offline ones and the recommended tracks labelled."""
    if name == ASSESSMENT_TRACK:
        return f"{name} (offline, recommended for assessment)"
    if name == RECOMMENDED:
        return f"{name} (causal, recommended live)"
    return f"{name} (offline)" if name in OFFLINE_TRACKS else name


_TRUTH: "weakref.WeakKeyDictionary[Case, pd.DataFrame | None]" = weakref.WeakKeyDictionary()


def truth_movements(case: Case) -> pd.DataFrame | None:
    """The truth's movements table of ``case`` (cached per case), or None when it has no dense
    truth or the truth cannot be assessed (too short)."""
    if case in _TRUTH:
        return _TRUTH[case]
    table = None
    if case.dense_truth and case.truth_t.size >= 2:
        grid = np.arange(case.truth_t[0], case.truth_t[-1], 1.0 / TRUTH_FS)
        try:
            table = assess_track(grid, case.truth_at(grid)).movements
        except ValueError:  # too short or too sparse a truth to segment: nothing to compare with
            table = None
    _TRUTH[case] = table
    return table


def compare_movements(truth: pd.DataFrame, track: pd.DataFrame) -> dict[str, float]:
    """Found and spurious shares, and the medians over the matched movements, of a track's
    movements table against the truth's (module docstring)."""
    out: dict[str, float] = {}
    if truth.empty:
        return out
    pairs = match_by_overlap(truth[["start_s", "end_s"]].to_numpy(), track[["start_s", "end_s"]].to_numpy())
    out["assess_found_pct"] = 100.0 * len(pairs) / len(truth)
    out["assess_spurious_pct"] = 100.0 * (len(track) - len(pairs)) / len(truth)
    if pairs:
        i, j = (list(v) for v in zip(*pairs))
        out.update(metric_errors(truth.iloc[i], track.iloc[j], "assess_"))
    return out


def metric_errors(truth: pd.DataFrame, track: pd.DataFrame, prefix: str) -> dict[str, float]:
    """Medians of the metric errors over paired rows of two movements tables (rows with NaN left out)."""
    a, b = truth.reset_index(drop=True), track.reset_index(drop=True)
    ok = np.isfinite(b.peak_speed_mps.to_numpy(dtype=float))
    if not ok.any():
        return {}
    a, b = a[ok], b[ok]
    return {f"{prefix}sparc_abs_err": float(np.median(np.abs(b.sparc - a.sparc))),
            f"{prefix}ldlj_abs_err": float(np.median(np.abs(b.ldlj - a.ldlj))),
            f"{prefix}peak_speed_err_pct": float(100 * np.median(np.abs(b.peak_speed_mps / a.peak_speed_mps - 1))),
            f"{prefix}duration_err_s": float(np.median(np.abs(b.duration_s - a.duration_s))),
            f"{prefix}path_length_err_pct": float(100 * np.median(np.abs(b.path_length_m / a.path_length_m - 1))),
            f"{prefix}n_peaks_correct_pct": float(100 * np.mean(b.n_velocity_peaks.to_numpy() == a.n_velocity_peaks.to_numpy()))}


@register_metric("assessment")
def assessment_error(case: Case, result: EstimatorResult) -> dict[str, float]:
    """Movement-metric errors of ``result``'s track against the truth's (module docstring)."""
    truth = truth_movements(case)
    if truth is None:
        return {}
    traj = result.trajectory
    inside = truth[(truth.start_s >= traj.t[0]) & (truth.end_s <= traj.t[-1])].reset_index(drop=True)
    if inside.empty:
        return {}
    try:
        t, pos, _, _ = uniform_track(traj.t, traj.pos)
        track = assess_track(t, pos).movements
        windowed = assess_windows(t, pos, inside[["start_s", "end_s"]].to_numpy())
    except ValueError:  # a track too short, or sampled too slowly, to be assessed
        return {"assess_found_pct": 0.0}
    return {**compare_movements(inside, track), **metric_errors(inside, windowed, "assess_window_")}


def usable(row: pd.Series) -> bool:
    """Whether mean values ``row`` (metric -> value) meet every ``USABLE`` threshold."""
    found = row.get("assess_found_pct", np.nan)
    speed = row.get("assess_peak_speed_err_pct", np.nan)
    sparc = row.get("assess_sparc_abs_err", np.nan)
    return bool(found >= USABLE["found_pct"] and speed <= USABLE["peak_speed_err_pct"] and sparc <= USABLE["sparc_abs_err"])


def assessment_table(agg: pd.DataFrame, scenario: str) -> pd.DataFrame:
    """Estimators on ``scenario`` ranked by the median SPARC error (mean over seeds), with ``RANK_METRICS``
    and ``usable`` (✓ / ✗); empty when the scenario has no assessment values. Estimators are named by
    ``track_label`` (offline ones and the recommended tracks marked)."""
    part = agg[(agg.scenario == scenario) & agg.metric.str.startswith("assess_")]
    if part.empty:
        return pd.DataFrame()
    means = part.pivot(index="estimator", columns="metric", values="mean")
    key = RANK_METRICS[0][0]
    means = means.sort_values(key, na_position="last") if key in means else means
    rows = []
    for est, row in means.iterrows():
        out = {"estimator": track_label(est)}
        for metric, header, fmt in RANK_METRICS:
            value = row.get(metric, np.nan)
            out[header] = fmt.format(value) if np.isfinite(value) else "–"
        out["usable"] = "✓" if usable(row) else "✗"
        rows.append(out)
    return pd.DataFrame(rows)


def assessment_ranking(agg: pd.DataFrame) -> pd.DataFrame:
    """Per estimator over the scenarios with assessment values: mean rank by the median SPARC error
    and by the peak-speed error (an estimator without a value on a scenario ranks last there), and
    the scenarios where its metrics are usable."""
    part = agg[agg.metric.str.startswith("assess_")]
    if part.empty:
        return pd.DataFrame()
    wide = part.pivot_table(index=["scenario", "estimator"], columns="metric", values="mean")
    rows = []
    # an estimator that found no movement on a scenario has no error there: it ranks last
    ranks = {m: wide[m].unstack("estimator").rank(axis=1, na_option="bottom")
             for m in ("assess_sparc_abs_err", "assess_peak_speed_err_pct") if m in wide}
    for est in dict.fromkeys(wide.index.get_level_values("estimator")):
        sub = wide.xs(est, level="estimator")
        out = {"estimator": track_label(est)}
        for m, header in (("assess_sparc_abs_err", "mean rank SPARC err"), ("assess_peak_speed_err_pct", "mean rank peak speed err")):
            out[header] = f"{ranks[m][est].mean():.2f}" if m in ranks and est in ranks[m] else "–"
        out["usable on"] = f"{sum(usable(r) for _, r in sub.iterrows())}/{len(sub)}"
        rows.append(out)
    return pd.DataFrame(rows).sort_values("mean rank SPARC err").reset_index(drop=True)


def summary_lines(agg: pd.DataFrame, scenarios: list[str]) -> list[str]:
    """The ``summary.md`` section on movement metrics (empty when no case had a dense truth)."""
    from .summary import markdown_table

    ranking = assessment_ranking(agg)
    if ranking.empty:
        return []
    lines = ["", "## Movement metrics against the truth's (assessment)", "",
             "Each track is segmented into movements and its clinical metrics (SPARC, peak speed, velocity peaks, "
             "duration, LDLJ; `limbtrack assess`) are compared with the truth's, movements matched by overlap; "
             "errors are medians of |track - truth| over the matched movements, means over seeds; \"in truth windows\": "
             "the track's metrics inside the truth's own movements (the metric's error without the segmentation's). "
             f"A metric set is usable (✓) where ≥ {USABLE['found_pct']:g} % of the truth's movements are found, "
             f"the peak-speed error is ≤ {USABLE['peak_speed_err_pct']:g} % and the SPARC error ≤ "
             f"{USABLE['sparc_abs_err']:g}. Offline tracks are marked: to assess a recorded session the toolkit "
             f"recommends `{ASSESSMENT_TRACK}` (offline), the causal `{RECOMMENDED}` being the live track.", "",
             markdown_table(ranking)]
    for scen in scenarios:
        table = assessment_table(agg, scen)
        if not table.empty:
            lines += ["", f"### {scen}: movement metrics", "", markdown_table(table)]
    return lines


__all__ = ["TRUTH_FS", "USABLE", "RANK_METRICS", "ASSESSMENT_TRACK", "OFFLINE_TRACKS", "track_label", "truth_movements", "compare_movements", "metric_errors",
           "assessment_error", "usable", "assessment_table", "assessment_ranking", "summary_lines"]
