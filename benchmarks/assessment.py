"""Assessment benchmark: reference values, the issue-15 targets, speed, the metric spreads, and
every harness estimator's movement metrics against the truth's.

Run:  python benchmarks/assessment.py [--seeds 2] [--scenarios reach-return-bmi160 ...] [--broad-window 150]
      [--sections 1 2 3 4 5]

1. Reference values: SPARC of the Gaussian exp(-5 t²) (t in [-1, 1), 100 Hz; the SPARC authors'
   -1.41403), of a minimum-jerk profile (≈ -1.40), of two equal minimum-jerk sub-movements 0.7 T
   apart (the scale behind the harness's "usable" SPARC error of 0.1), LDLJ of minimum jerk against
   -ln(720 / 1.875²).
2. Targets on minimum-jerk reaches (1 mm white noise, 100 Hz), over ``--reach-seeds`` noise seeds
   of 5 reaches, for every duration of ``REACH_DURATIONS`` (0.5-2 s) and distance of
   ``REACH_DISTANCES`` (0.3 and 0.5 m; 0.2 m is run and reported too): SPARC within 0.05 of -1.40,
   one velocity peak per reach, path ratio <= 1.02, peak speed within 3 %, each reach.
3. Speed: a 10-minute 100 Hz session (repeated reaches with 1 mm noise) assessed by
   ``assess_track``, beside the anchor measured in the same run: the zero-phase 6 Hz low-pass and
   the speed alone (the work no segmentation can skip); fastest of ``--repeats`` runs; target < 1 s.
   The spread (``--draws`` draws) on the same session is timed too.
4. Spread against the truth: for the fused track of the recommended estimator (``robust``) of each case with optical or
   simulated truth, the share of matched movements whose error |metric - truth's| is within 2
   stated sigma (95 % if the spread is calibrated and the error unbiased), and the 1/e time of the
   estimator's normalised position error (the correlation time behind
   ``assessment.uncertainty.DEFAULT_ERROR_CORRELATION_S``).
5. Validation: every harness estimator (``evaluation.compare``) on the chosen scenarios and seeds,
   each track's movements matched to the truth's, the harness's "assessment" plugin figures;
   and every shipped BROAD trial (``BROAD_TRIALS``) in a ``--broad-window`` s window, or the longest
   the trial leaves (real IMU, optical truth, simulated Kinect v2), on ``BROAD_ESTIMATORS``. The
   issue-15 targets are checked on each BROAD case, for the causal (live) ``robust`` track and for
   the offline ``robust-rts``, the track the toolkit recommends for assessing a recorded session
   (``evaluation.assessment_scoring.ASSESSMENT_TRACK``): >= 80 % of the truth's movements found, the
   median SPARC error and peak-speed error (in the truth's windows) below the best Kinect-alone
   track's, and the peak-speed error of the matched movements <= 10 %; a table of every case ends it.
6. The rest filter (``SegmentationParams.rest_cutoff_hz``): for each cut-off of ``REST_CUTOFFS_HZ``, the
   share of the truth's movements found and of spurious ones on the tracks of ``REST_ESTIMATORS``, mean
   over every BROAD trial (harness window, and ``--broad-window`` s for 14 and 16) and four synthetic
   scenarios, ``--seeds`` seeds each: what the default 2 Hz was chosen on.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from limbtrack.assessment import (assess_track, ldlj, match_by_overlap, n_velocity_peaks,  # noqa: E402
                                  sparc, uniform_track)
from limbtrack.assessment.segmentation import SegmentationParams, smoothed_track  # noqa: E402
from limbtrack.assessment.session import PEAK_FLAG_COLUMN  # noqa: E402
from limbtrack.assessment.uncertainty import DEFAULT_ERROR_CORRELATION_S  # noqa: E402
from limbtrack.evaluation.assessment_scoring import (ASSESSMENT_TRACK, TRUTH_FS, assessment_error,  # noqa: E402
                                                     assessment_table, track_label, truth_movements)
from limbtrack.evaluation.compare import compare  # noqa: E402
from limbtrack.evaluation.estimator_runs import RECOMMENDED, run_estimator  # noqa: E402
from limbtrack.evaluation.harness_scenarios import BROAD_TRIALS, broad_case, build_case  # noqa: E402
from limbtrack.evaluation.motion_profiles import piecewise_minimum_jerk  # noqa: E402
from limbtrack.evaluation.summary import aggregate, markdown_table  # noqa: E402

FUSED = RECOMMENDED
FUSED_CHECKED = (RECOMMENDED, ASSESSMENT_TRACK)
"""Fused tracks whose issue-15 targets are checked: the causal (live) filter and its offline
RTS-smoothed form, the track the toolkit recommends for assessment (an assessment is made after the
session, so offline is allowed; ``evaluation.assessment_scoring.ASSESSMENT_TRACK``)."""
KINECT_ALONE = ("kinect-hold", "kinect-interp")
SUMMARY_TRACKS = KINECT_ALONE + FUSED_CHECKED
"""Tracks of the per-case summary table of section 5."""


def min_jerk_reaches(n: int, fs: float = 100.0, duration: float = 1.2, distance: float = 0.3, rest: float = 1.0):
    """(t, pos (K, 3) m, true peak speed 1.875 D / T) of ``n`` minimum-jerk reaches back and forth along
    one direction, each after ``rest`` s of rest (``evaluation.motion_profiles.piecewise_minimum_jerk``)."""
    period = rest + duration
    t = np.arange(0.0, n * period + rest, 1.0 / fs)
    starts = rest + period * np.arange(n)
    steps = distance * np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    path = piecewise_minimum_jerk(t, list(starts), [duration] * n, list(steps)).value
    direction = np.array([1.0, 0.3, 0.2]) / np.linalg.norm([1.0, 0.3, 0.2])
    return t, path[:, None] * direction, 1.875 * distance / duration


def reference_values() -> None:
    print("1. reference values")
    t = np.arange(-1.0, 1.0, 0.01)
    print(f"   SPARC Gaussian exp(-5t^2), 100 Hz: {sparc(np.exp(-5 * t**2), 100.0):.5f}   (reference -1.41403)")
    tau = np.linspace(0, 1, 121)
    mj = 30 * tau**2 * (1 - tau) ** 2
    print(f"   SPARC minimum jerk (121 samples):   {sparc(mj, 100.0):.4f}    (reference about -1.40)")
    fine = np.linspace(0, 1, 1001)  # 1 s at 1 kHz: the spectrum of 30 t^2 (1 - t)^2 in units of 1/T
    spectrum = np.abs(np.fft.rfft(30 * fine**2 * (1 - fine) ** 2, 2**18))
    freq, spectrum = np.fft.rfftfreq(2**18, 1e-3), spectrum / spectrum[0]
    lobe = 1 + int(np.flatnonzero((spectrum[1:-1] > spectrum[:-2]) & (spectrum[1:-1] > spectrum[2:]))[0])
    edge = freq[int(np.flatnonzero(spectrum < 0.05)[0])]
    print(f"   minimum-jerk speed spectrum: first below 0.05 at {edge:.2f}/T Hz, first sidelobe {spectrum[lobe]:.3f} "
          f"at {freq[lobe]:.2f}/T Hz (SPARC's amplitude threshold 0.05)")
    grid = np.arange(0, 2.5, 0.01)

    def sub(t0):
        x = np.clip(grid - t0, 0, 1)
        return 30 * x**2 * (1 - x) ** 2

    two = sub(0.0) + sub(0.7)
    two = two[two > 0.02 * two.max()]
    print(f"   SPARC two sub-movements 0.7 T apart: {sparc(two, 100.0):.3f} ({n_velocity_peaks(two, 100.0)} velocity peaks)")
    closed = -np.log(720 / 1.875**2)
    def min_jerk(n):
        x = np.linspace(0, 1, n)
        return 30 * x**2 * (1 - x) ** 2

    print(f"   LDLJ minimum jerk: 101 samples {ldlj(min_jerk(101), 100.0):.4f}, 1001 samples "
          f"{ldlj(min_jerk(1001), 1000.0):.4f}   (closed form {closed:.4f})")
    t_r, pos_r, _ = min_jerk_reaches(5)
    clean = assess_track(t_r, pos_r).movements.ldlj
    noisy = pd.concat([assess_track(t_r, pos_r + 0.001 * np.random.default_rng(s).standard_normal(pos_r.shape)).movements
                       for s in range(10)]).ldlj
    print(f"   LDLJ of 0.3 m reaches in 1.2 s as segmented (on their smoothness support): {clean.median():.2f} noise-free, "
          f"{noisy.median():.2f} median with 1 mm white noise (10 seeds x 5 reaches)")


REACH_DURATIONS = (0.5, 0.8, 1.2, 1.6, 2.0)
"""s, reach durations of the minimum-jerk targets (rehabilitation reaches take about 0.5-2 s)."""
REACH_DISTANCES = (0.3, 0.5)
"""m, reach distances on which the targets are claimed (a reach to a target at table or shoulder height)."""
SHORT_DISTANCE = 0.2
"""m, a shorter reach also run and reported (below the claimed set: its speed is lower against the same noise)."""


def reach_rows(duration: float, distance: float, seeds: int, params: SegmentationParams = SegmentationParams()
               ) -> tuple[pd.DataFrame, float, list[int]]:
    """(movements table over ``seeds`` noise seeds of 5 reaches, true peak speed m/s, one-sided peak counts)."""
    t, pos, v_peak = min_jerk_reaches(5, duration=duration, distance=distance)
    rows, one_sided = [], []
    for seed in range(seeds):
        noisy = pos + 0.001 * np.random.default_rng(seed).standard_normal(pos.shape)
        result = assess_track(t, noisy, params=params)
        rows.append(result.movements)
        seg = result.segmentation
        one_sided += [n_velocity_peaks(seg.speed[m.start: m.end + 1], seg.fs, sides=1) for m in seg.movements]
    return pd.concat(rows), v_peak, one_sided


def targets(seeds: int, band_factor: float = SegmentationParams().band_factor) -> None:
    print(f"2. minimum-jerk reaches, 1 mm noise, 100 Hz, {seeds} seeds x 5 reaches per duration and distance"
          f" (band_factor {band_factor:g}{': one 6 Hz filter for every movement' if band_factor == 0 else ''})")
    params = SegmentationParams(band_factor=band_factor)
    still = 0.001 * np.random.default_rng(0).standard_normal((60000, 3))
    noise = {fc: 1e3 * np.sqrt(np.mean(smoothed_track(np.arange(60000) / 100.0, still, SegmentationParams(cutoff_hz=fc))[2]
                                       ** 2) / 3) for fc in (6.0, 4.0, 2.0)}
    print("   speed noise of 1 mm white position noise at 100 Hz, rms per axis: "
          + ", ".join(f"{v:.1f} mm/s after a {fc:g} Hz low-pass" for fc, v in noise.items()))
    print("   T s   D m   found     |SPARC+1.40|>0.05  max|dSPARC|  peaks!=1  max path ratio  peak err med/p95/max %  >3 %")
    claimed, one_sided_all = [], []
    for distance in (*REACH_DISTANCES, SHORT_DISTANCE):
        for duration in REACH_DURATIONS:
            table, v_peak, one_sided = reach_rows(duration, distance, seeds, params)
            err = 100 * np.abs(table.peak_speed_mps / v_peak - 1)
            off = np.abs(table.sparc + 1.40)
            ok = (len(table) == 5 * seeds and np.all(off <= 0.05) and np.all(table.n_velocity_peaks == 1)
                  and table.path_ratio.max() <= 1.02 and np.all(err <= 3.0))
            if distance in REACH_DISTANCES:
                claimed.append(ok)
                one_sided_all += one_sided
            print(f"   {duration:<5g} {distance:<5g} {len(table):>3}/{5 * seeds:<5} {int(np.sum(off > 0.05)):>8}"
                  f"          {off.max():.3f}      {int(np.sum(table.n_velocity_peaks != 1)):>4}      "
                  f"{table.path_ratio.max():.4f}       {np.median(err):.2f} / {np.percentile(err, 95):.2f} / "
                  f"{err.max():.2f}       {int(np.sum(err > 3))}   {'PASS' if ok else 'FAIL'}"
                  + ("" if distance in REACH_DISTANCES else "  (below the claimed set)"))
    print(f"   every reach of D in {REACH_DISTANCES} m x T in {REACH_DURATIONS} s meets SPARC within 0.05 of -1.40, one "
          f"velocity peak, path ratio <= 1.02, peak speed within 3 %: {'PASS' if all(claimed) else 'FAIL'}")
    print(f"   (Murphy et al.'s one-sided peak rule, sides=1, on the claimed set: {sum(n != 1 for n in one_sided_all)} of "
          f"{len(one_sided_all)} reaches with more than one peak)")


def speed(repeats: int, draws: int) -> None:
    print(f"3. speed: a 10-minute 100 Hz session (load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores)")
    t, pos, _ = min_jerk_reaches(int(600 / 2.2))
    pos = pos + 0.001 * np.random.default_rng(0).standard_normal(pos.shape)
    anchor, full = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        smoothed_track(t, pos)
        anchor.append(time.perf_counter() - start)
        start = time.perf_counter()
        result = assess_track(t, pos)
        full.append(time.perf_counter() - start)
    a, f = min(anchor), min(full)
    print(f"   {t.size} samples ({t[-1] / 60:.1f} min), {len(result.movements)} movements")
    print(f"   anchor (6 Hz zero-phase low-pass + speed): {1e3 * a:.1f} ms")
    print(f"   assess_track:                               {1e3 * f:.1f} ms  ({f / a:.1f} x anchor)   "
          f"{'PASS' if f < 1.0 else 'FAIL'} (target < 1 s)")
    start = time.perf_counter()
    assess_track(t, pos, sigma=np.full(pos.shape, 0.001), n_draws=draws)
    s = time.perf_counter() - start
    print(f"   with the spread ({draws} draws):             {s:.2f} s  ({s / f:.0f} x assess_track)")


def correlation_time(case, result) -> float:
    traj = result.trajectory
    err = traj.pos - case.truth_at(traj.t)
    sig = np.sqrt(np.einsum("kii->ki", traj.cov))
    ok = np.all(np.isfinite(err), axis=1)
    u = err[ok] / sig[ok]
    u = u - u.mean(axis=0)
    dt = float(np.median(np.diff(traj.t)))
    taus = []
    for a in range(3):
        x = u[:, a]
        acf = np.correlate(x, x, "full")[x.size - 1:] / (x.var() * x.size)
        taus.append(dt * int(np.argmax(acf < np.exp(-1))))
    return float(np.median(taus))


def spread_check(cases, draws: int) -> None:
    print(f"4. spread of the fused track ({FUSED}) against its error from the truth; correlation time "
          f"{DEFAULT_ERROR_CORRELATION_S} s, {draws} draws")
    within = {m: [] for m in ("peak_speed_mps", "duration_s", "sparc", "path_length_m")}
    for case in cases:
        truth = truth_movements(case)
        result = run_estimator(FUSED, case)
        tau = correlation_time(case, result)
        traj = result.trajectory
        t, pos, sig, _ = uniform_track(traj.t, traj.pos, np.sqrt(np.einsum("kii->ki", traj.cov)))
        est = assess_track(t, pos, sigma=sig, n_draws=draws).movements
        inside = truth[(truth.start_s >= t[0]) & (truth.end_s <= t[-1])].reset_index(drop=True)
        pairs = match_by_overlap(inside[["start_s", "end_s"]].to_numpy(), est[["start_s", "end_s"]].to_numpy())
        for i, j in pairs:
            for m in within:
                s = est.loc[j, f"{m}_std"]
                if np.isfinite(s) and s > 0:
                    within[m].append(abs(est.loc[j, m] - inside.loc[i, m]) <= 2 * s)
        print(f"   {case.scenario} seed {case.seed}: {len(pairs)}/{len(inside)} movements matched; error 1/e time {tau:.2f} s")
    for m, hits in within.items():
        print(f"   {m:<16} |error| <= 2 sigma in {100 * np.mean(hits):.0f} % of {len(hits)} movements (95 % if calibrated)"
              if hits else f"   {m}: no matched movement")


BROAD_ESTIMATORS = ("kinect-hold", "kinect-interp", "gated-kalman", RECOMMENDED, "gated-kalman-rts", ASSESSMENT_TRACK)
"""Tracks of the long semi-real BROAD cases: the Kinect alone (causal and offline), the causal filters
(``gated-kalman`` for reference) and the offline track recommended for assessment."""
WINDOW_STEP_S = 30.0
"""s, a trial that leaves no ``--broad-window`` window is run in the longest shorter one, in these steps."""


def long_broad_case(number: int, seed: int, window_s: float):
    """(case, window s): BROAD trial ``number`` in a ``window_s`` s window, or in the longest window
    ``WINDOW_STEP_S`` s shorter at a time that the trial leaves (trial 27 ends 146 s after its first onset)."""
    w = window_s
    while True:
        try:
            return broad_case(number, seed, window_s=w), w
        except ValueError:
            w -= WINDOW_STEP_S
            if w <= 0:
                raise


def validation(scenarios, seeds: int, broad_window: float) -> None:
    print(f"5. validation: every estimator's movement metrics against the truth's ({seeds} seed(s)); "
          f"{ASSESSMENT_TRACK} is the offline track the toolkit recommends for assessment, {RECOMMENDED} the causal "
          "(live) one")
    table = compare(scenarios, seeds=seeds, workers=1)
    agg = aggregate(table)
    summary: list[dict] = []
    for scen in dict.fromkeys(table.scenario):
        part = assessment_table(agg, scen)
        if scen.startswith("broad-"):  # the truth's movements of the harness's 30 s windows, for the summary
            counts = [truth_movements(build_case(scen, seed)) for seed in range(seeds)]
            n_truth = float(np.mean([0 if c is None else len(c) for c in counts]))
            agg = pd.concat([agg, pd.DataFrame([{"scenario": scen, "estimator": e, "metric": "truth_movements",
                                                 "mean": n_truth, "std": 0.0, "count": seeds}
                                                for e in dict.fromkeys(table.estimator)])], ignore_index=True)
        if not part.empty:
            print(f"\n   {scen}\n" + markdown_table(part))
            if scen.startswith("broad-"):
                summary += broad_checks(agg, scen, "30 s (harness)")
        elif scen.startswith("broad-"):
            print(f"\n   {scen}: no complete truth movement in its 30 s windows (a movement phase outlasts them)")
            summary.append({"case": scen, "window": "30 s (harness)", "truth movements": f"{n_truth:.1f}",
                            "targets": "no complete truth movement"})
    print(f"\n   semi-real BROAD, every shipped trial in a {broad_window:g} s window (or the longest the trial leaves; "
          "real IMU, optical truth, simulated Kinect v2)")
    for number in BROAD_TRIALS:
        rows, used = [], None
        for seed in range(seeds):
            case, used = long_broad_case(number, seed, broad_window)
            scen = f"broad-{number}-{used:g}s"
            truth = truth_movements(case)
            n_truth = 0 if truth is None else len(truth)
            for name in BROAD_ESTIMATORS:
                result = run_estimator(name, case)
                out = assessment_error(case, result)
                if name == RECOMMENDED and n_truth:
                    out.update(peak_flags(case, result, f"{scen} seed {seed}"))
                rows += [(scen, seed, name, k, v) for k, v in out.items()]
                rows.append((scen, seed, name, "truth_movements", n_truth))
        agg = aggregate(pd.DataFrame(rows, columns=["scenario", "seed", "estimator", "metric", "value"]))
        n_mean = agg[agg.metric == "truth_movements"]["mean"].iloc[0]
        part = assessment_table(agg, scen)
        if part.empty:
            print(f"\n   {scen}: no complete truth movement to compare with ({n_mean:.0f} in the window): "
                  + ("its movement phase is one movement, cut by a gap of the optical truth"
                     if number == 21 else "the truth's movements are cut by the window"))
            summary.append({"case": scen, "window": f"{used:g} s", "truth movements": f"{n_mean:.1f}",
                            "targets": "no complete truth movement"})
            continue
        print(f"\n   {scen}: {n_mean:.1f} truth movements per window (mean)\n" + markdown_table(part))
        summary += broad_checks(agg, scen, f"{used:g} s")
    print("\n   issue-15 semi-real targets per case (means over seeds): found >= 80 %; SPARC and peak-speed errors "
          "in the truth's windows below the best Kinect-alone track's; peak-speed error of the matched movements "
          "<= 10 %\n" + markdown_table(pd.DataFrame(summary).fillna("")))


def kinect_support(traj, t: np.ndarray) -> np.ndarray | None:
    """(K,) bool on the grid ``t``: where the track ``traj`` rests on a Kinect measurement (its
    ``source`` both or kinect; a grid point between two samples only when both do); None without a source."""
    if traj.source is None:
        return None
    own = np.isin(traj.source, ("both", "kinect")).astype(float)
    return np.interp(t, traj.t, own) > 1.0 - 1e-9


def peak_flags(case, result, label: str, within_s: float = 0.5) -> dict[str, float]:
    """The matched movements of a causal track whose peak speed is flagged ``peak_without_kinect`` (a
    sample without a Kinect measurement within the low-pass's reach of it): printed with the time
    from the end of the nearest earlier simulated occlusion when within ``within_s`` s, and the
    truth's peak speed; returns the medians of the peak-speed error % of the flagged and the other
    matched movements and their counts (NaN where there is none)."""
    traj = result.trajectory
    t, pos, _, _ = uniform_track(traj.t, traj.pos)
    support = kinect_support(traj, t)
    found = assess_track(t, pos, kinect_support=support)
    truth = truth_movements(case)
    inside = truth[(truth.start_s >= t[0]) & (truth.end_s <= t[-1])].reset_index(drop=True)
    pairs = match_by_overlap(inside[["start_s", "end_s"]].to_numpy(), found.movements[["start_s", "end_s"]].to_numpy())
    ends = np.array([b for _, b in case.occlusions])
    rows, err = [], {True: [], False: []}
    for i, j in pairs:
        flagged = bool(found.movements[PEAK_FLAG_COLUMN][j]) if support is not None else False
        err[flagged].append(100 * abs(found.movements.peak_speed_mps[j] / inside.peak_speed_mps[i] - 1))
        peak_t = float(found.segmentation.t[found.segmentation.movements[j].peak])
        after = peak_t - ends[ends <= peak_t].max() if np.any(ends <= peak_t) else np.inf
        rows.append(f"{found.movements.peak_speed_mps[j]:.2f} m/s at {peak_t:.2f} s "
                    f"({'%.2f s after an occlusion' % after if after <= within_s else 'not after an occlusion'}"
                    f"{', flagged' if flagged else ''}; truth {inside.peak_speed_mps[i]:.2f})")
    print(f"   {label}, {result.name}: peak speeds of the matched movements: " + "; ".join(rows))
    return {"peak_flagged_n": float(len(err[True])), "peak_unflagged_n": float(len(err[False])),
            "peak_err_flagged_pct": float(np.median(err[True])) if err[True] else np.nan,
            "peak_err_unflagged_pct": float(np.median(err[False])) if err[False] else np.nan}


def broad_checks(agg: pd.DataFrame, scen: str, window: str) -> list[dict]:
    """Print the issue-15 semi-real targets for each fused track of ``FUSED_CHECKED`` on ``scen``
    (means over seeds) and return one summary row per track of ``SUMMARY_TRACKS`` (the Kinect alone's
    errors, the targets' verdicts for the fused tracks)."""
    means = agg[agg.scenario == scen].pivot(index="estimator", columns="metric", values="mean")
    k = means.loc[[e for e in KINECT_ALONE if e in means.index]]

    def best(metric: str) -> float:
        return float(np.nanmin(k[metric])) if metric in k and np.isfinite(k[metric]).any() else float("nan")

    n_truth = means["truth_movements"].dropna().iloc[0] if "truth_movements" in means else np.nan
    summary = []
    for name in [e for e in SUMMARY_TRACKS if e in means.index]:
        f = means.loc[name]
        row = {"case": scen, "window": window, "truth movements": f"{n_truth:.1f}" if np.isfinite(n_truth) else "",
               "track": track_label(name), "found %": f"{f.get('assess_found_pct', np.nan):.0f}",
               "SPARC err": f"{f.get('assess_sparc_abs_err', np.nan):.3f}",
               "SPARC err in truth windows": f"{f.get('assess_window_sparc_abs_err', np.nan):.3f}",
               "peak speed err %": f"{f.get('assess_peak_speed_err_pct', np.nan):.1f}",
               "peak speed err % in truth windows": f"{f.get('assess_window_peak_speed_err_pct', np.nan):.1f}"}
        if "peak_err_unflagged_pct" in f and np.isfinite(f.get("peak_flagged_n", np.nan)):
            row["peak speed err %, peaks flagged / not (movements)"] = (
                f"{f['peak_err_flagged_pct']:.1f} / {f['peak_err_unflagged_pct']:.1f} "
                f"({f['peak_flagged_n']:.1f} / {f['peak_unflagged_n']:.1f})")
        if name in FUSED_CHECKED:
            checks = [("truth movements found", f"{f.get('assess_found_pct', np.nan):.0f} % (target 80 %)",
                       f.get("assess_found_pct", 0) >= 80),
                      ("SPARC error < Kinect alone's (in truth windows)",
                       f"{f.get('assess_window_sparc_abs_err', np.nan):.3f} vs {best('assess_window_sparc_abs_err'):.3f}",
                       f.get("assess_window_sparc_abs_err", np.inf) < best("assess_window_sparc_abs_err")),
                      ("peak-speed error < Kinect alone's (in truth windows)",
                       f"{f.get('assess_window_peak_speed_err_pct', np.nan):.1f} % vs "
                       f"{best('assess_window_peak_speed_err_pct'):.1f} %",
                       f.get("assess_window_peak_speed_err_pct", np.inf) < best("assess_window_peak_speed_err_pct")),
                      ("peak-speed error (matched movements)", f"{f.get('assess_peak_speed_err_pct', np.nan):.1f} % "
                       "(target 10 %)", f.get("assess_peak_speed_err_pct", np.inf) <= 10)]
            print(f"   targets on {scen}, {track_label(name)} against the best of {', '.join(KINECT_ALONE)}:")
            for label, value, ok in checks:
                print(f"     {label:<52} {value:<26} {'PASS' if ok else 'FAIL'}")
            failed = [short for (_, _, ok), short in zip(checks, ("found", "SPARC", "peak vs Kinect", "peak <= 10 %"))
                      if not ok]
            row["targets"] = "PASS" if not failed else "FAIL: " + ", ".join(failed)
        summary.append(row)
    return summary


REST_CUTOFFS_HZ = (1.0, 1.5, 2.0, 4.0, 6.0)
"""Hz, rest-filter cut-offs compared in section 6 (6 Hz: rests on the metrics' own speed)."""
REST_ESTIMATORS = (RECOMMENDED, f"{RECOMMENDED}-rts", "gated-kalman", "kinect-interp")
REST_SYNTHETIC = ("reach-return-bmi160", "wrist-raise-bmi160", "x-move-bmi160", "z-line-occlusion-bmi160")


def rest_cutoff_comparison(seeds: int, broad_window: float) -> None:
    """Section 6: the truth's movements found (one-to-one by overlap) and spurious ones, mean over the
    cases, on every BROAD trial (harness window and ``broad_window`` s for 14 and 16) and four synthetic
    scenarios, for each rest-filter cut-off of ``REST_CUTOFFS_HZ`` (``SegmentationParams.rest_cutoff_hz``)."""
    print(f"6. rest filter: movements found / spurious, % of the truth's, mean over cases ({seeds} seed(s))")
    makers = [(f"broad-{n}", s, lambda n=n, s=s: build_case(f"broad-{n}", s)) for n in BROAD_TRIALS for s in range(seeds)]
    makers += [(f"broad-{n}-{broad_window:g}s", s, lambda n=n, s=s: broad_case(n, s, window_s=broad_window))
               for n in (14, 16) for s in range(seeds)]
    makers += [(name, s, lambda name=name, s=s: build_case(name, s)) for name in REST_SYNTHETIC for s in range(seeds)]
    tracks = []
    for _, _, make in makers:
        case = make()
        grid = np.arange(case.truth_t[0], case.truth_t[-1], 1.0 / TRUTH_FS)
        runs = {}
        for name in REST_ESTIMATORS:
            traj = run_estimator(name, case).trajectory
            runs[name] = uniform_track(traj.t, traj.pos)[:2]
        tracks.append((grid, case.truth_at(grid), runs))
    print("   cut-off Hz  " + "  ".join(f"{name:>22}" for name in REST_ESTIMATORS))
    for cutoff in REST_CUTOFFS_HZ:
        params = SegmentationParams(rest_cutoff_hz=cutoff)
        found = {name: [] for name in REST_ESTIMATORS}
        spurious = {name: [] for name in REST_ESTIMATORS}
        for grid, truth_pos, runs in tracks:
            truth = assess_track(grid, truth_pos, params=params).movements
            for name, (t, pos) in runs.items():
                inside = truth[(truth.start_s >= t[0]) & (truth.end_s <= t[-1])]
                if inside.empty:
                    continue
                est = assess_track(t, pos, params=params).movements
                pairs = match_by_overlap(inside[["start_s", "end_s"]].to_numpy(), est[["start_s", "end_s"]].to_numpy())
                found[name].append(100 * len(pairs) / len(inside))
                spurious[name].append(100 * (len(est) - len(pairs)) / len(inside))
        cases = len(found[REST_ESTIMATORS[0]])
        print(f"   {cutoff:<11g} " + "  ".join(f"{np.mean(found[n]):>10.1f} / {np.mean(spurious[n]):>9.1f}"
                                          for n in REST_ESTIMATORS) + f"   ({cases} cases with truth movements)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=2, help="harness seeds per scenario (default 2)")
    parser.add_argument("--reach-seeds", type=int, default=40, help="noise seeds of the minimum-jerk targets (5 reaches each)")
    parser.add_argument("--scenarios", nargs="*",
                        default=["reach-return-bmi160", "wrist-raise-bmi160", "broad-14", "broad-16", "broad-24"],
                        help="harness scenarios of the validation (default: two synthetic, BROAD 14, 16 and 24)")
    parser.add_argument("--broad-window", type=float, default=150.0, help="s, window of the long semi-real cases")
    parser.add_argument("--band-factor", type=float, default=SegmentationParams().band_factor,
                        help="section 2's SegmentationParams.band_factor (0: one 6 Hz filter for every movement)")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats (fastest kept)")
    parser.add_argument("--draws", type=int, default=40, help="draws of the spreads")
    parser.add_argument("--sections", nargs="*", type=int, default=[1, 2, 3, 4, 5, 6], choices=[1, 2, 3, 4, 5, 6],
                        help="sections to run (default all)")
    args = parser.parse_args()
    if 1 in args.sections:
        reference_values()
    if 2 in args.sections:
        targets(args.reach_seeds, args.band_factor)
    if 3 in args.sections:
        speed(args.repeats, args.draws)
    if 4 in args.sections:
        spread_cases = [build_case("reach-return-bmi160", s) for s in range(args.seeds)] + \
                       [broad_case(14, s, window_s=args.broad_window) for s in range(args.seeds)]
        spread_check(spread_cases, args.draws)
    if 5 in args.sections:
        validation(args.scenarios, args.seeds, args.broad_window)
    if 6 in args.sections:
        rest_cutoff_comparison(args.seeds, args.broad_window)

if __name__ == "__main__":
    main()
