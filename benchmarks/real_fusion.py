"""Diagnosis of fusion on real and semi-real recordings (issue 13): where the error comes from.

Run:  python benchmarks/real_fusion.py [--seeds 5] [--broad-seeds 5] [--trials a9_s1_t1 ...]
      [--utd-root DIR [--not-shipped]] [--skip-broad] [--profile-grid] [--broad-grid] [--timing-grid]

``--utd-root`` reads the UTD-MHAD trials from another folder (``Inertial/``, ``Skeleton/``), e.g. the
whole data set, and ``--not-shipped`` keeps the right-wrist trials the project does not ship: the
same figures on recordings nothing here was tuned on.

1. **Real (UTD-MHAD)**, every shipped right-wrist trial, the harness's own cases
   (``evaluation.harness_scenarios.utd_case``: two held-out 0.4 s Kinect stretches per seed, the
   held-out Kinect samples are the truth). Per estimator, the trial's held-out RMSE (mean over
   seeds) as a multiple of ``kinect-hold`` (causal) or ``kinect-interp`` (offline): median over
   trials and the share of trials below 1. Rotation decomposition for ``robust``:

   - ``robust``: as the harness runs it (the calibration of the kept samples: without rests the
     windowed displacement fit's offset and rotation, ``sensors.calibration.calibrate_by_windows``,
     the offset refined by robust's innovations on the kept frames, ``evaluation.offset_refinement``;
     the live pipeline's causal AHRS; the ``"utd-mhad"`` noise profile);
   - ``robust [offset unrefined]``: the calibration's own offset (``refinement_line``: the shifts
     and the per-trial change);
   - ``robust [offline AHRS]``: the same rotation on the offline AHRS's earth frame
     (``sensors.orientation.earth_frame_imu``);
   - ``robust [whole-trial rotation]``: the Kabsch rotation fitted over the whole trial, held-out
     samples included (it sees the truth: an upper bound on what a better rotation can give);
   - ``bridge``: the issue's crude bridge, the whole-trial rotation and plain double integration
     from the last Kinect position with a three-frame Kinect velocity;
   - ``robust [session gravity]``: the calibration's tilt refined by the camera-frame up of the
     subject's other trials in the same folder (``utd_case(session_gravity=True)``,
     ``sensors.session_calibration``), with the prior's consistency (its innovation's z²) and the
     per-trial change (``session_table``).

   Per held-out stretch: the error at its first truth sample (position), the velocity error at its
   start (the estimate's mean velocity over the first 0.1 s against the slope of the first three
   held-out samples), and the growth (error at the last truth sample minus the first); and the
   gate's decisions around each failure (share of Kinect frames rejected in the 1 s after the
   stretch, for the stretches the estimator bridged worse than ``kinect-hold`` and the others).
   By the calibration's stated rotation σ (per case): ``robust`` and ``kalman`` against
   ``kinect-hold``, the measure behind ``RobustFusion.max_rotation_prior_deg``. For each trial above
   kinect-hold (``failing_trials``): the calibration's offset, whether its search ended at the edge,
   and robust's worst stretch.
2. **Semi-real (BROAD)**, trials 14, 16, 21, 24, 27 (``broad_case``: real IMU, optical truth, a
   simulated Kinect v2): with the calibration's rotation and offset (refined by robust's
   innovations; beside it the offset unrefined) and with BROAD's optical orientation
   (``alignment="oracle-orientation"``). Clear view: IMU samples outside every occlusion and the
   0.5 s after it, RMSE as a multiple of the Kinect's own error there (its clean frames at their
   capture time). Occlusion: RMSE as a multiple of ``kinect-interp``'s. Beside the live output,
   ``robust at capture``: the estimate at each instant from the samples captured up to it (the
   live output one Kinect latency later, the information the Kinect frame it is compared with
   has). Where the live output's error comes from (``latency_bridge``): the position and velocity
   errors at capture time and the control's error over the latency. Then the IMU's timing: per
   trial, the lag of its acceleration behind the optical one.

3. ``--profile-grid``: the grids behind the ``"utd-mhad"`` profile's ``accel_std``,
   ``unseen_velocity_tau`` and ``unseen_control_gain`` (``estimators.robust_profiles``): ``robust``'s median x kinect-hold over
   the real trials for each value, overall and per subject; and the start of each trial's IMU stream, the |acc| of
   its first 0.1 s (what the causal stage once took for g, ``tracking.imu_stage``).
4. ``--broad-grid``: the grid behind the ``"broad"`` profile's ``accel_std`` and ``rotation_walk``: per pair, robust's clear-view
   and occlusion ratios on every BROAD trial and their means, what the kink test of a re-anchoring run
   (``RobustFusion(run_kink_test=)``) changes, and what the wide-gate test of the jump test's reference
   (``wide_gate_test``) changes at the profile and at ``accel_std`` 3, against a plain count of 3 or 8.
5. ``--timing-grid``: robust's clear view on every BROAD trial with the IMU's times shifted by
   ±3.5 and ±7 ms after the case's offset (the calibration's, refined by robust's innovations:
   ``evaluation.offset_refinement``): how precisely the two clocks must agree, and what the
   refinement recovers from a clock 7 ms off.

Targets (issue 13): real, robust median ≤ 0.6x kinect-hold and below it on ≥ 85 % of trials, best
``-rts`` ≤ 0.9x kinect-interp; semi-real, clear view ≤ 0.9x the Kinect's, occlusion ≤ 0.3x
kinect-interp. The figures printed are this run's, nothing is stored.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np
from filterpy.common import Saver

from limbtrack.estimators.robust_profiles import robust_profile
from limbtrack.evaluation.estimator_runs import EstimatorResult, run_estimator
from limbtrack.evaluation.fault_metrics import clear_view, kinect_clear_error
from limbtrack.evaluation.fusion_runner import FusionInputs, make_estimator, replay
from limbtrack.evaluation.offset_refinement import MAX_STEPS, refine_offset, shifted
from limbtrack.evaluation.harness_scenarios import (BROAD_TRIALS, JOINT, Case, broad_case,
                                                    kinect_acceleration_rotation, utd_case)
from limbtrack.evaluation.metrics import paired
from limbtrack.sensors import Trajectory
from limbtrack.sensors.loaders import load_utd_mhad_trial, shipped_utd_mhad_trials
from limbtrack.sensors.loaders.utd_mhad import WRIST_ACTIONS, parse_stem
from limbtrack.sensors.orientation import earth_frame_imu
from limbtrack.sensors.validation import STANDARD_GRAVITY as STANDARD_G

REAL_ESTIMATORS = ("kinect-hold", "kinect-interp", "kalman", "gated-kalman", "robust",
                   "kalman-rts", "gated-kalman-rts", "robust-rts")
OFFLINE = ("kinect-interp", "kalman-rts", "gated-kalman-rts", "robust-rts")
STRETCH_ESTIMATORS = ("kalman", "gated-kalman", "robust", "robust [whole-trial rotation]", "bridge")


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(np.atleast_2d(values) ** 2, axis=1))))


def at(traj: Trajectory, t: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(t, traj.t, traj.pos[:, a]) for a in range(3)], axis=1)


# -- real ------------------------------------------------------------------------------------------
def variant_runs(case: Case, stem: str, root: str | None = None) -> dict[str, Trajectory]:
    """robust with the offline AHRS, with the whole-trial rotation; the crude bridge."""
    imu, joints = load_utd_mhad_trial(stem, root)
    earth = earth_frame_imu(imu)
    params = case.extras.get("robust_params", {})
    offline = replace(case.inputs, earth_to_camera=None)  # lin_acc: the offline AHRS, the case's rotation
    whole_R = kinect_acceleration_rotation(earth, joints, JOINT)  # sees the held-out samples
    whole = replace(offline, lin_acc=np.asarray(earth.lin_acc) @ whole_R.T)
    out = {"robust [offline AHRS]": replay("robust", offline, **params).trajectory,
           "robust [whole-trial rotation]": replay("robust", whole, **params).trajectory}
    out["bridge"] = crude_bridge(case, whole.lin_acc)
    return out


def crude_bridge(case: Case, lin_acc_cam: np.ndarray) -> Trajectory:
    """Kinect where tracked; over each stretch, double integration of ``lin_acc_cam`` from the
    last Kinect position with the slope of the last three Kinect frames (the issue's bridge)."""
    inp = case.inputs
    ok = np.all(np.isfinite(inp.kinect_pos), axis=1)
    t_imu = inp.t_imu
    pos = at(Trajectory(t=inp.t_kinect[ok], pos=inp.kinect_pos[ok]), t_imu)
    for a, b in case.occlusions:
        before = np.flatnonzero(ok & (inp.t_kinect < a))
        if before.size < 3:
            continue
        j, tj = before[-3:], inp.t_kinect[before[-3:]]
        ta, p0 = tj[-1], inp.kinect_pos[j[-1]]
        v0 = np.polyfit(tj - ta, inp.kinect_pos[j], 1)[0]
        m = (t_imu >= ta) & (t_imu <= b + 0.1)
        t, acc = t_imu[m], lin_acc_cam[m]
        dt = np.diff(t)[:, None]
        vel = v0 + np.concatenate([[np.zeros(3)], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * dt, axis=0)])
        p = p0 + np.concatenate([[np.zeros(3)], np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt, axis=0)])
        pos[m] = p
    return Trajectory(t=t_imu, pos=pos, name="bridge")


def sigma_at(traj: Trajectory, t: np.ndarray) -> np.ndarray:
    """(K, 3) m: the estimate's reported 1σ per axis (``Trajectory.sigma``, else the covariance's
    diagonal) interpolated to the times ``t`` (K,) s."""
    sigma = traj.sigma if traj.sigma is not None else np.sqrt(np.einsum("kii->ki", traj.cov))
    return np.stack([np.interp(t, traj.t, sigma[:, a]) for a in range(3)], axis=1)



def stretch_rows(case: Case, trajs: dict[str, Trajectory], results: dict[str, EstimatorResult]) -> list[dict]:
    """Per held-out stretch and estimator: error at start, velocity error at start, growth,
    RMSE, the hold's RMSE, the share of Kinect frames rejected in the 1 s after it, how many of
    the last three tracked frames before it were rejected, and the stretch (start, end) s."""
    rows = []
    inp = case.inputs
    ok = np.all(np.isfinite(inp.kinect_pos), axis=1)
    for a, b in case.occlusions:
        sel = (case.truth_t >= a) & (case.truth_t < b)
        tt, truth = case.truth_t[sel], case.truth_pos[sel]
        if tt.size < 3:
            continue
        before = np.flatnonzero(ok & (inp.t_kinect < a))
        hold = rms(truth - inp.kinect_pos[before[-1]])
        v_true = np.polyfit(tt[:3] - tt[0], truth[:3], 1)[0]
        for name, traj in trajs.items():
            if name not in STRETCH_ESTIMATORS:
                continue
            est = at(traj, tt)
            err = np.linalg.norm(est - truth, axis=1)
            early = (traj.t >= tt[0] - 0.05) & (traj.t <= tt[0] + 0.1)
            v_est = np.polyfit(traj.t[early] - tt[0], traj.pos[early], 1)[0] if early.sum() >= 2 else np.full(3, np.nan)
            res = results.get(name)
            rejected = np.nan
            if res is not None and res.rejected is not None:
                after = (inp.t_kinect >= b) & (inp.t_kinect < b + 1.0) & ok
                rejected = float(np.mean(res.rejected[after])) if after.any() else np.nan
            rejected_before = np.nan  # of the last three tracked frames before the stretch
            if res is not None and res.rejected is not None:
                rejected_before = float(np.sum(res.rejected[before[-3:]]))
            rows.append(dict(estimator=name, start_mm=1e3 * err[0], vel_err=float(np.linalg.norm(v_est - v_true)),
                             growth_mm=1e3 * (err[-1] - err[0]), rmse_mm=1e3 * rms(est - truth), hold_mm=1e3 * hold,
                             rejected_after=rejected, rejected_before=rejected_before, stretch=(a, b)))
    return rows


def real_part(trials: list[str], seeds: int, root: str | None = None) -> None:
    per_trial: dict[str, dict[str, list[float]]] = {}
    stretches: list[dict] = []
    alignments: dict[str, int] = {}
    by_std: list[tuple[float, float, float]] = []  # per case: calibration σ deg, robust and kalman x kinect-hold
    z_scores: list[np.ndarray] = []  # per case: robust's |held-out error| over its reported σ, (K, 3)
    offsets: dict[str, list[tuple[float, bool]]] = {}  # per trial and seed: the calibration's offset s, at the search edge
    session_updates: list = []  # per case: sensors.session_calibration.SessionUpdate
    refinements: list = []  # per case: evaluation.offset_refinement.OffsetRefinement
    t0 = time.time()
    for stem in trials:
        per_trial[stem] = {}
        for seed in range(seeds):
            case = utd_case(stem, seed, root=root)
            key = case.alignment.split(" (")[0]
            alignments[key] = alignments.get(key, 0) + 1
            results = {n: run_estimator(n, case) for n in REAL_ESTIMATORS}
            trajs = {n: r.trajectory for n, r in results.items()}
            trajs.update(variant_runs(case, stem, root))
            trajs["robust [offset unrefined]"] = run_estimator("robust", unrefined(case)).trajectory
            refinements.append(case.extras["offset_refinement"])
            session_case = utd_case(stem, seed, root=root, session_gravity=True)
            trajs["robust [session gravity]"] = run_estimator("robust", session_case).trajectory
            session_updates.append(session_case.extras["session"])
            for name, traj in trajs.items():
                err = paired(case, EstimatorResult(name, traj)).error
                per_trial[stem].setdefault(name, []).append(1e3 * rms(err))
            by_std.append((np.degrees(case.extras["robust_params"]["rotation_std0"]),
                           *(per_trial[stem][n][-1] / per_trial[stem]["kinect-hold"][-1] for n in ("robust", "kalman"))))
            rows = stretch_rows(case, trajs, results)
            for row in rows:
                row.update(stem=stem, seed=seed)
            stretches += rows
            cal = case.extras["calibration"]
            offsets.setdefault(stem, []).append((cal.offset, bool(cal.time is not None and cal.time.at_edge)))
            robust = paired(case, results["robust"])
            z_scores.append(np.abs(robust.error) / sigma_at(results["robust"].trajectory, robust.t))
    where = "shipped" if root is None else f"from {root}"
    print(f"## Real: UTD-MHAD, {len(trials)} right-wrist trials ({where}) x {seeds} seeds ({time.time() - t0:.0f} s); "
          f"rotations used: {alignments}\n")
    names = list(next(iter(per_trial.values())))
    mean = {n: np.array([np.mean(per_trial[s][n]) for s in trials]) for n in names}
    print("| estimator | median RMSE mm | median x kinect-hold | below kinect-hold | median x kinect-interp | below kinect-interp |")
    print("|---|---|---|---|---|---|")
    for n in names:
        rh, ri = mean[n] / mean["kinect-hold"], mean[n] / mean["kinect-interp"]
        print(f"| {n}{' (offline)' if n in OFFLINE else ''} | {np.median(mean[n]):.0f} | {np.median(rh):.2f} | "
              f"{np.mean(rh < 1):.0%} | {np.median(ri):.2f} | {np.mean(ri < 1):.0%} |")
    worse = [(s, mean["robust"][k] / mean["kinect-hold"][k], mean["kalman"][k] / mean["kinect-hold"][k])
             for k, s in enumerate(trials) if mean["robust"][k] > mean["kinect-hold"][k]]
    print("\nTrials robust bridges worse than kinect-hold (robust / kalman x kinect-hold): "
          + (", ".join(f"{s} {r:.2f} / {q:.2f}" for s, r, q in sorted(worse, key=lambda w: -w[1])) or "none"))
    failing_trials(worse, stretches, offsets)
    refinement_line(refinements, mean, "robust [offset unrefined]")
    session_table(session_updates, mean, trials)
    rotation_std_table(np.array(by_std))
    z = np.concatenate(z_scores)
    print(f"\nrobust's reported uncertainty (sx, sy, sz) on the {len(z)} held-out samples, per axis: |error| within "
          f"1σ {np.mean(z < 1):.0%}, within 2σ {np.mean(z < 2):.0%}, median |error| / σ {np.median(z):.2f} "
          "(a Gaussian: 68 %, 95 %, 0.67)")
    print("\nPer held-out stretch (medians; velocity error in m/s; 'rejected after' = share of Kinect "
          "frames rejected in the 1 s after the stretch, for stretches bridged worse / better than kinect-hold):\n")
    print("| estimator | error at start mm | velocity error at start | growth mm | RMSE mm | hold mm | worse than hold | rejected after (worse / better) |")
    print("|---|---|---|---|---|---|---|---|")
    for n in STRETCH_ESTIMATORS:
        rows = [r for r in stretches if r["estimator"] == n]
        if not rows:
            continue
        worse = np.array([r["rmse_mm"] > r["hold_mm"] for r in rows])
        rej = np.array([r["rejected_after"] for r in rows])
        med = lambda k: np.nanmedian([r[k] for r in rows])  # noqa: E731
        rej_text = "–" if np.all(np.isnan(rej)) else f"{np.nanmean(rej[worse]) if worse.any() else np.nan:.0%} / {np.nanmean(rej[~worse]) if (~worse).any() else np.nan:.0%}"
        print(f"| {n} | {med('start_mm'):.0f} | {med('vel_err'):.2f} | {med('growth_mm'):.0f} | {med('rmse_mm'):.0f} | "
              f"{med('hold_mm'):.0f} | {np.mean(worse):.0%} of {len(rows)} | {rej_text} |")


def failing_trials(worse: list[tuple[str, float, float]], stretches: list[dict],
                   offsets: dict[str, list[tuple[float, bool]]]) -> None:
    """For each trial robust bridges worse than kinect-hold (``worse``: stem, robust and kalman x
    kinect-hold): the calibration's IMU offset (median over seeds; in how many seeds its search
    ended at the edge of ``UTD_MAX_OFFSET``, where the offset is not found) and robust's worst
    held-out stretch: its RMSE and the hold's, robust's error and velocity error at its start,
    and how many of the last three tracked Kinect frames before it robust rejected."""
    if not worse:
        return
    print("\nThe trials above kinect-hold: the calibration's offset, and robust's worst held-out stretch "
          "(velocity error in m/s; 'rejected before': of the last three tracked frames before the stretch)\n")
    print("| trial | robust / kalman x kinect-hold | IMU offset ms (median) | offset at the search edge | "
          "worst stretch s | robust mm | hold mm | kalman mm | robust error at start mm | velocity error at start | rejected before |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for stem, r, q in sorted(worse, key=lambda w: -w[1]):
        rows = [x for x in stretches if x["stem"] == stem and x["estimator"] == "robust"]
        w = max(rows, key=lambda x: x["rmse_mm"] - x["hold_mm"])
        k = next(x for x in stretches if x["stem"] == stem and x["seed"] == w["seed"]
                 and x["estimator"] == "kalman" and x["stretch"] == w["stretch"])
        off = offsets[stem]
        print(f"| {stem} | {r:.2f} / {q:.2f} | {1e3 * np.median([o for o, _ in off]):+.0f} | "
              f"{sum(e for _, e in off)} of {len(off)} seeds | {w['stretch'][0]:.2f}-{w['stretch'][1]:.2f} | "
              f"{w['rmse_mm']:.0f} | {w['hold_mm']:.0f} | {k['rmse_mm']:.0f} | {w['start_mm']:.0f} | "
              f"{w['vel_err']:.2f} | {w['rejected_before']:.0f} |")


def unrefined(case: Case) -> Case:
    """``case`` on the calibration's own offset: its refinement (``Case.extras["offset_refinement"]``) undone."""
    return replace(case, inputs=shifted(case.inputs, -case.extras["offset_refinement"].shift))


def refinement_line(refinements: list, mean: dict[str, np.ndarray], row: str) -> None:
    """What ``refine_offset`` did on the UTD-MHAD cases: the shifts it found, how often it stopped at
    the walk's edge, and ``robust``'s per-trial change against ``row`` (the calibration's own offset)."""
    shift = 1e3 * np.array([r.shift for r in refinements])
    ratio = mean["robust"] / mean[row]
    print(f"\nOffset refinement (``robust`` against ``{row}``; ``evaluation.offset_refinement``, steps of one IMU period, "
          f"{1e3 * np.median([r.step for r in refinements]):.0f} ms, at most {MAX_STEPS} each way): shift median "
          f"{np.median(shift):+.1f} ms, |shift| median {np.median(np.abs(shift)):.1f} ms, at the walk's edge in "
          f"{np.mean([r.at_edge for r in refinements]):.0%} of {len(refinements)} cases; per-trial geometric mean "
          f"with / without {np.exp(np.mean(np.log(ratio))):.3f}, {int(np.sum(ratio < 0.98))} trials better by more "
          f"than 2 %, {int(np.sum(ratio > 1.02))} worse")


def session_table(updates: list, mean: dict[str, np.ndarray], trials: list[str]) -> None:
    """The session-gravity prior (sensors.session_calibration): its consistency and what it changes."""
    z2 = np.array([u.z2 for u in updates])
    applied = np.array([u.applied for u in updates])
    corr = np.array([u.correction_deg for u in updates if u.applied])
    ratio = mean["robust [session gravity]"] / mean["robust"]
    print(f"\nSession gravity (the subject's other trials' camera-frame up as a tilt prior): z² mean {z2.mean():.2f} "
          f"(chi-square(2): 2), median {np.median(z2):.2f}, applied on {applied.mean():.0%} of {len(z2)} cases, "
          f"correction median {np.median(corr) if corr.size else np.nan:.1f} deg (max {corr.max() if corr.size else np.nan:.1f}); "
          f"robust with it / without, per trial: geometric mean {np.exp(np.mean(np.log(ratio))):.3f}, "
          f"better by > 2 % on {np.sum(ratio < 0.98)}, worse by > 2 % on {np.sum(ratio > 1.02)} of {len(trials)} trials")


STD_BINS = (0.0, 6.0, 10.0, 15.0, 20.0, 25.0, 30.0, np.inf)
"""deg, the bins of the calibration's rotation σ in ``rotation_std_table``."""


def rotation_std_table(rows: np.ndarray) -> None:
    """Per bin of the calibration's stated rotation σ (deg, about its weakest axis; ``rows`` (N, 3):
    σ, robust and kalman x kinect-hold per case): the cases' median multiple and the share below 1.
    ``RobustFusion.max_rotation_prior_deg`` (how uncertain a flagged calibration ``limbtrack fuse``
    takes for robust) comes from this table on the shipped trials."""
    print("\nBy the calibration's rotation σ (per case = trial x seed; robust's rotation prior):\n")
    print("| rotation σ deg | cases | robust median x kinect-hold | robust below | kalman median | kalman below |")
    print("|---|---|---|---|---|---|")
    for lo, hi in zip(STD_BINS[:-1], STD_BINS[1:]):
        sel = (rows[:, 0] >= lo) & (rows[:, 0] < hi)
        if sel.any():
            r, k = rows[sel, 1], rows[sel, 2]
            print(f"| {lo:g}-{hi:g} | {sel.sum()} | {np.median(r):.2f} | {np.mean(r < 1):.0%} | {np.median(k):.2f} | "
                  f"{np.mean(k < 1):.0%} |")


PROFILE_GRIDS = {"accel_std": (2.0, 4.0, 10.0, 20.0, 40.0), "unseen_velocity_tau": (None, 0.2, 0.3, 0.4, 0.8),
                 "unseen_control_gain": (1.0, 0.8, 0.7, 0.6, 0.5, 0.3, 0.0)}
"""``"utd-mhad"`` profile parameter -> the values ``--profile-grid`` tries (None: the decay off)."""


def profile_grid(trials: list[str], seeds: int, root: str | None = None) -> None:
    """robust's median x kinect-hold per value of each ``PROFILE_GRIDS`` parameter (the others at
    the profile's values), overall and per subject."""
    cases = [(stem, utd_case(stem, seed, root=root)) for stem in trials for seed in range(seeds)]
    hold: dict[str, list[float]] = {}
    for stem, case in cases:
        hold.setdefault(stem, []).append(rms(paired(case, run_estimator("kinect-hold", case)).error))
    subjects = sorted({parse_stem(s)[1] for s in trials})
    for name, values in PROFILE_GRIDS.items():
        print(f"\n## UTD-MHAD profile grid: robust's {name} ({len(trials)} trials x {seeds} seeds)\n")
        print(f"| {name} | median x kinect-hold | below kinect-hold | "
              + " | ".join(f"subject {s}" for s in subjects) + " |")
        print("|---|---|---|" + "---|" * len(subjects))
        for value in values:
            err: dict[str, list[float]] = {}
            for stem, case in cases:
                params = dict(case.extras["robust_params"], **{name: value})
                traj = replay("robust", case.inputs, **params).trajectory
                err.setdefault(stem, []).append(rms(paired(case, EstimatorResult("robust", traj)).error))
            ratio = {stem: np.mean(err[stem]) / np.mean(hold[stem]) for stem in trials}
            per = [np.median([r for st, r in ratio.items() if parse_stem(st)[1] == s]) for s in subjects]
            values_all = np.array(list(ratio.values()))
            print(f"| {'off' if value is None else f'{value:g}'} | {np.median(values_all):.3f} | "
                  f"{np.mean(values_all < 1):.0%} | " + " | ".join(f"{v:.3f}" for v in per) + " |")
    starts = []
    for stem in trials:
        imu, _ = load_utd_mhad_trial(stem, root)
        n = max(2, int(round(0.1 * imu.fs)))
        starts.append(float(np.linalg.norm(np.asarray(imu.acc[:n]).mean(axis=0))))
    print(f"\n|mean specific force| over each trial's first 0.1 s: {min(starts):.2f}-{max(starts):.2f} m/s² "
          f"(median {np.median(starts):.2f}; g = 9.81)")


# -- semi-real -------------------------------------------------------------------------------------
def at_capture_time(case: Case) -> tuple[Trajectory, np.ndarray]:
    """``robust`` replayed with the Kinect frames on their capture clock and no latency: at each
    instant the estimate from every sample captured up to it, i.e. the live output ``kinect_latency``
    s later, with the same information as the Kinect frame it is compared with. Returns that
    trajectory and the filter's velocity (K, 3) m/s at each of its outputs (a ``filterpy`` ``Saver``)."""
    inputs = replace(case.inputs, t_kinect=case.inputs.t_kinect - case.inputs.kinect_latency, kinect_latency=0.0)
    est = make_estimator("robust", inputs, **case.extras.get("robust_params", {}))
    saver = Saver(est)
    traj = replay(est, inputs, saver=saver).trajectory
    return traj, np.asarray(saver.x)[:, est.vel_index, 0]


def latency_bridge(case: Case, live: Trajectory, capture: Trajectory, capture_vel: np.ndarray) -> dict[str, float]:
    """Where the live output's clear-view error comes from (m, RMS over the clear-view IMU samples
    at least 0.5 s after the first output). The live output at ``t`` is the state at the capture
    time ``t - L`` (``L`` the Kinect's latency; the last frame it holds was captured then)
    propagated over ``L`` on the IMU alone, so its error splits into three terms::

        e_live(t) = e_capture(t - L) + L e_v(t - L) + e_control(t)

    ``e_capture`` the position error at capture time (``at_capture_time``), ``e_v`` that state's
    velocity error (against the optical truth's central difference), ``e_control`` the rest: the
    double integral over ``L`` of the control's error (after the filter's bias and rotation
    corrections). Returned: the three RMS values, the live RMS, and the live RMS with the velocity
    term taken out (what a velocity exact at capture time would give)."""
    lag = case.inputs.kinect_latency
    if capture_vel.shape != capture.pos.shape:
        raise ValueError(f"latency_bridge: one velocity per capture-time output, got {capture_vel.shape} "
                         f"for {capture.pos.shape}")
    tc, pc, vc = capture.t, capture.pos, capture_vel
    v_true = np.gradient(case.truth_pos, case.truth_t, axis=0)
    t = live.t[live.t >= tc[0] + lag + 0.5]
    t = t[clear_view(case.occlusions, t)]
    true_at = Trajectory(t=case.truth_t, pos=case.truth_pos)
    e_live = at(live, t) - at(true_at, t)
    e_capture = at(Trajectory(t=tc, pos=pc), t - lag) - at(true_at, t - lag)
    e_velocity = lag * (at(Trajectory(t=tc, pos=vc), t - lag) - at(Trajectory(t=case.truth_t, pos=v_true), t - lag))
    return dict(live=rms(e_live), capture=rms(e_capture), velocity=rms(e_velocity),
                control=rms(e_live - e_capture - e_velocity), exact_velocity=rms(e_live - e_velocity))


def broad_part(seeds: int) -> dict[tuple[str, int, int], Case]:
    """The BROAD tables (module docstring, 2.); returns the cases it ran, keyed (alignment, trial,
    seed), for ``broad_profile_grid``."""
    t0 = time.time()
    cases: dict[tuple[str, int, int], Case] = {}
    bridges: dict[int, list[dict[str, float]]] = {}
    names = ("gated-kalman", "robust", "robust-rts", "kinect-interp")
    print(f"\n## Semi-real: BROAD trials {', '.join(map(str, BROAD_TRIALS))} x {seeds} seeds\n")
    print("'robust at capture' is robust's estimate at each instant from the samples captured up to it "
          "(the live output one Kinect latency, 60 ms, later): the information the Kinect frame it is "
          "compared with has. The live output must bridge the latency on the IMU alone. 'robust, optical "
          "orientation' replaces the live pipeline's AHRS by the optical orientation (it sees the truth: "
          "``broad_case(optical_orientation=True)``), everything else alike. 'robust, offset unrefined': "
          "the calibration's own offset, without its refinement by robust's innovations "
          "(``evaluation.offset_refinement``; the oracle-orientation rows share the clock and are not refined).\n")
    print("| trial | rotation | Kinect clear-view mm | " + " | ".join(f"{n} clear x Kinect" for n in names[:3])
          + " | robust at capture clear x Kinect | robust, optical orientation clear x Kinect | robust, offset unrefined clear x Kinect | "
          + " | ".join(f"{n} occl. x interp" for n in names[:3]) + " |")
    print("|---|---|---|" + "---|" * 9)
    refined: dict[int, list] = {}  # per trial: the calibration cases' OffsetRefinement
    z_clear: dict[int, list[np.ndarray]] = {}
    z_occl: dict[int, list[np.ndarray]] = {}
    for number in BROAD_TRIALS:
        for alignment in ("calibration", "oracle-orientation"):
            clear = {n: [] for n in names + ("capture", "optical", "unrefined")}
            occl = {n: [] for n in names}
            kin, how = [], set()
            for seed in range(seeds):
                case = broad_case(number, seed, alignment=alignment)
                how.add(case.alignment.split(" (")[0])
                kin.append(kinect_clear_error(case))
                for n in names:
                    result = run_estimator(n, case)
                    if n == "robust":
                        live = result.trajectory
                    p = paired(case, result)
                    cv, oc = clear_view(case.occlusions, p.t), case.occluded(p.t)
                    clear[n].append(rms(p.error[cv]))
                    occl[n].append(rms(p.error[oc]) if oc.any() else np.nan)
                    if n == "robust" and alignment == "calibration":
                        z = np.abs(p.error) / sigma_at(result.trajectory, p.t)
                        z_clear.setdefault(number, []).append(z[cv])
                        z_occl.setdefault(number, []).append(z[oc])
                if "offset_refinement" in case.extras:
                    refined.setdefault(number, []).append(case.extras["offset_refinement"])
                    p = paired(case, run_estimator("robust", unrefined(case)))
                    clear["unrefined"].append(rms(p.error[clear_view(case.occlusions, p.t)]))
                capture, capture_vel = at_capture_time(case)
                p = paired(case, EstimatorResult("robust", capture))
                clear["capture"].append(rms(p.error[clear_view(case.occlusions, p.t)]))
                if alignment == "calibration":
                    bridge = latency_bridge(case, live, capture, capture_vel)
                    bridges.setdefault(number, []).append(
                        {**{k: v / kin[-1] for k, v in bridge.items()},
                         "velocity_m_s": bridge["velocity"] / case.inputs.kinect_latency})
                cases[(alignment, number, seed)] = case
                optical = broad_case(number, seed, alignment=alignment, optical_orientation=True)
                p = paired(optical, run_estimator("robust", optical))
                clear["optical"].append(rms(p.error[clear_view(optical.occlusions, p.t)]))
            k = np.mean(kin)
            interp = np.nanmean(occl["kinect-interp"])
            cells = ([f"{np.mean(clear[n]) / k:.2f}" if clear[n] else "–" for n in names[:3] + ("capture", "optical", "unrefined")]
                     + [f"{np.nanmean(occl[n]) / interp:.2f}" for n in names[:3]])
            print(f"| {number} | {alignment} ({'/'.join(sorted(how))}) | {1e3 * k:.1f} | " + " | ".join(cells) + " |")
    print(f"\n({time.time() - t0:.0f} s)")
    print("\nThe calibration's offset refined by robust's innovations (``evaluation.offset_refinement``), per trial "
          "over the seeds: the shifts (ms) and the innovation score (mean of min(m², gate); 3 for a right model) "
          "at the calibration's offset and at the refined one: " + "; ".join(
              f"{n}: {', '.join(f'{1e3 * r.shift:+.1f}' for r in refined[n])} ms, "
              f"{np.mean([r.score_before for r in refined[n]]):.2f} -> {np.mean([r.score_at_shift for r in refined[n]]):.2f}"
              for n in BROAD_TRIALS if n in refined))
    print("\nrobust's reported uncertainty (sx, sy, sz; calibration rotation): share of the per-axis errors within "
          "1σ and 2σ (a Gaussian: 68 %, 95 %)\n")
    print("| trial | clear view within 1σ | within 2σ | occlusion within 1σ | within 2σ |")
    print("|---|---|---|---|---|")
    for number in BROAD_TRIALS:
        zc, zo = np.concatenate(z_clear[number]), np.concatenate(z_occl[number])
        print(f"| {number} | {np.mean(zc < 1):.0%} | {np.mean(zc < 2):.0%} | "
              + (f"{np.mean(zo < 1):.0%} | {np.mean(zo < 2):.0%} |" if zo.size else "– | – |"))
    print("\nThe live output's latency bridge (calibration rotation; ``latency_bridge``): its clear-view error "
          "split into the position error at capture time, the velocity error at capture time times the "
          "latency, and the control's error over the latency; each RMS x the Kinect's clear-view error "
          "(the three add in quadrature only where they are uncorrelated). Last column: the live output "
          "with the velocity at capture time exact.\n")
    print("| trial | live | position at capture | latency x velocity error | control over the latency "
          "| velocity error at capture m/s | live, velocity exact |")
    print("|---|---|---|---|---|---|---|")
    for number in BROAD_TRIALS:
        mean = {k: np.mean([b[k] for b in bridges[number]]) for k in bridges[number][0]}
        print(f"| {number} | {mean['live']:.2f} | {mean['capture']:.2f} | {mean['velocity']:.2f} | {mean['control']:.2f} "
              f"| {mean['velocity_m_s']:.3f} | {mean['exact_velocity']:.2f} |")
    broad_imu_timing()
    return cases


BROAD_ACCEL_GRID = (0.5, 0.7, 1.0)
"""m/s², the ``"broad"`` profile's ``accel_std`` values of ``--broad-grid``."""
BROAD_ROTATION_WALK_GRID = (0.002, 0.005, 0.01)
"""rad/√s, its ``rotation_walk`` values (crossed with ``BROAD_ACCEL_GRID``)."""
BROAD_ALIGNMENTS = ("calibration", "oracle-orientation")


def broad_profile_grid(seeds: int, cases: dict[tuple[str, int, int], Case] | None = None) -> None:
    """The grid behind the ``"broad"`` profile's ``accel_std`` and ``rotation_walk``: per pair
    (``BROAD_ACCEL_GRID`` x ``BROAD_ROTATION_WALK_GRID``), robust's clear-view RMSE as a multiple of
    the Kinect's on every BROAD trial with the calibration's rotation and offset and with the
    optical rotation on the shared clock (``BROAD_ALIGNMENTS``: the same recording under another
    alignment), their means, and the mean occlusion RMSE as a multiple of kinect-interp's; then the
    profile with ``run_kink_test=False``, and ``accel_std`` 0.3 with and without it (what the kink
    test of a re-anchoring run buys); the profile and ``accel_std`` 3 (a less confident model, a
    wider gate) without the wide-gate test of the jump test's reference (``wide_gate_test=False``),
    its reference confirmed by ``confirm_frames`` 3 (the default) or by 8 (``reanchor_after``)
    instead: what the test buys, and what the plain count would have cost. ``cases``: those ``broad_part`` built, keyed (alignment, trial,
    seed); the missing ones are built here."""
    built = cases or {}
    cases = {(a, n, s): built.get((a, n, s)) or broad_case(n, s, alignment=a)
             for a in BROAD_ALIGNMENTS for n in BROAD_TRIALS for s in range(seeds)}
    kinect = {key: kinect_clear_error(case) for key, case in cases.items()}
    interp = {}
    for key, case in cases.items():
        p = paired(case, run_estimator("kinect-interp", case))
        interp[key] = rms(p.error[case.occluded(p.t)])
    profile = robust_profile("broad")
    rows = [({"accel_std": a, "rotation_walk": w}, f"{a:g}, {w:g}") for a in BROAD_ACCEL_GRID for w in BROAD_ROTATION_WALK_GRID]
    rows += [({"run_kink_test": False}, "profile, kink test off"), ({"accel_std": 0.3}, "0.3, profile's"),
             ({"accel_std": 0.3, "run_kink_test": False}, "0.3, profile's, kink test off"),
             ({"wide_gate_test": False}, "profile, wide-gate test off"),
             ({"wide_gate_test": False, "confirm_frames": 8}, "profile, wide-gate test off, confirm 8 frames"),
             ({"accel_std": 3.0}, "3, profile's"), ({"accel_std": 3.0, "wide_gate_test": False}, "3, profile's, wide-gate test off"),
             ({"accel_std": 3.0, "wide_gate_test": False, "confirm_frames": 8}, "3, profile's, wide-gate test off, confirm 8 frames")]
    print(f"\n## BROAD profile grid: robust's accel_std and rotation_walk ({len(BROAD_TRIALS)} trials x {seeds} "
          f"seeds; profile {profile['accel_std']:g}, {profile.get('rotation_walk', 'the class default')})\n")
    print("Clear view x the Kinect's, calibration / optical rotation on the shared clock; occlusion x "
          "kinect-interp averaged over both.\n")
    print("| accel_std m/s², rotation_walk rad/√s | " + " | ".join(f"{n} clear" for n in BROAD_TRIALS)
          + " | mean clear, calibration | mean clear, optical rotation | mean clear, both | mean occl. |")
    print("|---|" + "---|" * (len(BROAD_TRIALS) + 4))
    table: dict[tuple[float, float], dict[int, float]] = {}
    for change, label in rows:
        clear: dict[tuple[str, int], list[float]] = {}
        occl: list[float] = []
        for (alignment, number, seed), case in cases.items():
            params = dict(case.extras.get("robust_params", {}), **change)
            p = paired(case, EstimatorResult("robust", replay("robust", case.inputs, **params).trajectory))
            key = (alignment, number, seed)
            clear.setdefault((alignment, number), []).append(rms(p.error[clear_view(case.occlusions, p.t)]) / kinect[key])
            occl.append(rms(p.error[case.occluded(p.t)]) / interp[key])
        mean = {a: np.mean([np.mean(clear[(a, n)]) for n in BROAD_TRIALS]) for a in BROAD_ALIGNMENTS}
        cells = [" / ".join(f"{np.mean(clear[(a, n)]):.2f}" for a in BROAD_ALIGNMENTS) for n in BROAD_TRIALS]
        print(f"| {label} | " + " | ".join(cells) + f" | {mean['calibration']:.3f} | {mean['oracle-orientation']:.3f} "
              f"| {np.mean(list(mean.values())):.3f} | {np.mean(occl):.3f} |")
        if set(change) == {"accel_std", "rotation_walk"}:
            table[(change["accel_std"], change["rotation_walk"])] = {
                n: float(np.mean([np.mean(clear[(a, n)]) for a in BROAD_ALIGNMENTS])) for n in BROAD_TRIALS}
    leave_one_trial_out(table, (profile["accel_std"], profile["rotation_walk"]))


def pick_broad_pair(table: dict[tuple[float, float], dict[int, float]], trials: list[int],
                    tolerance: float = 0.01) -> tuple[float, float]:
    """The profile's rule on the grid ``table`` ((accel_std, rotation_walk) -> trial -> clear view
    x the Kinect's, averaged over both alignments): among the pairs whose mean over ``trials`` is
    within ``tolerance`` of the best, the least confident model: the largest ``accel_std`` (the
    widest gate), then the largest walk (the most room for the AHRS's drift)."""
    means = {pair: float(np.mean([row[n] for n in trials])) for pair, row in table.items()}
    best = min(means.values())
    near = [pair for pair, m in means.items() if m <= best + tolerance]
    return max(near)


def leave_one_trial_out(table: dict[tuple[float, float], dict[int, float]], profile: tuple[float, float]) -> None:
    """The rule of ``pick_broad_pair`` applied to four trials and scored on the fifth: whether the
    profile's choice carries to a trial it was not chosen on."""
    print("\nLeave one trial out: the pair the profile's rule picks on the other four trials, and the held-out "
          "trial's clear view x the Kinect's (mean over both alignments) with it and with the profile's pair.\n")
    print("| held-out trial | pair picked on the others | held-out clear, that pair | held-out clear, profile's pair |")
    print("|---|---|---|---|")
    for held in BROAD_TRIALS:
        pair = pick_broad_pair(table, [n for n in BROAD_TRIALS if n != held])
        print(f"| {held} | {pair[0]:g}, {pair[1]:g} | {table[pair][held]:.2f} | {table[profile][held]:.2f} |")
    print(f"\nThe rule on all five trials picks {'{:g}, {:g}'.format(*pick_broad_pair(table, list(BROAD_TRIALS)))} "
          f"(the profile: {profile[0]:g}, {profile[1]:g}).")


IMU_CLOCK_SHIFTS = (-0.007, -0.0035, 0.0035, 0.007)
"""s, the shifts of the IMU's times of ``--timing-grid`` (one and two samples of BROAD's 285.7 Hz)."""


def imu_clock_grid(seeds: int, cases: dict[tuple[str, int, int], Case] | None = None) -> None:
    """How precisely the IMU's clock must match the Kinect's: robust's clear-view RMSE as a multiple
    of the Kinect's on every BROAD trial (calibration alignment) with the IMU's times shifted by
    each of ``IMU_CLOCK_SHIFTS`` after the calibration's offset (a later IMU clock > 0), and
    without a shift. ``cases``: those ``broad_part`` built, keyed (alignment, trial, seed)."""
    cases = cases or {}
    print(f"\n## BROAD: robust's clear view x the Kinect's with the IMU's clock shifted ({len(BROAD_TRIALS)} trials x "
          f"{seeds} seeds; calibration rotation and offset, then the shift)\n")
    shifts = tuple(sorted((0.0,) + IMU_CLOCK_SHIFTS))
    refined_from = (min(IMU_CLOCK_SHIFTS), max(IMU_CLOCK_SHIFTS))
    print("The case's offset is the calibration's refined by robust's innovations (``refine_offset``); the "
          "last columns refine again from the shifted clock: the clear view after it, and how far the "
          "refined clock ends from the case's (ms, mean |error| over the seeds).\n")
    print("| trial | " + " | ".join(f"{1e3 * d:+.1f} ms" for d in shifts) + " | "
          + " | ".join(f"refined from {1e3 * d:+.0f} ms | its clock error ms" for d in refined_from) + " |")
    print("|---|" + "---|" * (len(shifts) + 2 * len(refined_from)))
    for number in BROAD_TRIALS:
        ratios = {d: [] for d in shifts + tuple(("refined", d) for d in refined_from)}
        misses = {d: [] for d in refined_from}
        for seed in range(seeds):
            case = cases.get(("calibration", number, seed)) or broad_case(number, seed, alignment="calibration")
            kinect = kinect_clear_error(case)
            params = case.extras.get("robust_params", {})

            def clear(inputs: FusionInputs) -> float:
                p = paired(case, EstimatorResult("robust", replay("robust", inputs, **params).trajectory))
                return rms(p.error[clear_view(case.occlusions, p.t)]) / kinect

            for d in shifts:
                ratios[d].append(clear(shifted(case.inputs, d)))
            for d in refined_from:
                found = refine_offset("robust", shifted(case.inputs, d), **params)
                ratios[("refined", d)].append(clear(shifted(case.inputs, d + found.shift)))
                misses[d].append(abs(d + found.shift))
        cells = [f"{np.mean(ratios[d]):.2f}" for d in shifts]
        cells += [f"{np.mean(ratios[('refined', d)]):.2f} | {1e3 * np.mean(misses[d]):.1f}" for d in refined_from]
        print(f"| {number} | " + " | ".join(cells) + " |")


def broad_imu_timing(max_lag: int = 10) -> None:
    """Per BROAD trial, the lag of the IMU's acceleration behind the optical one, at the trial's
    own 285.7 Hz: the accelerometer rotated by the optical orientation, gravity removed, against
    the second derivative of the optical positions (both low-passed at 15 Hz, zero phase), over
    the movement phases; the lag (whole samples) with the smallest residual."""
    from scipy.signal import butter, sosfiltfilt

    from limbtrack.preprocessing.rotations import rotate
    from limbtrack.sensors.loaders import broad_trial_path, load_broad_trial

    print("\n## BROAD: the IMU's acceleration against the optical one (lag scan at 285.7 Hz)\n")
    print("The residuals use the optical orientation; the last column uses the AHRS's instead "
          "(``earth_frame_imu`` on the whole trial, Kabsch-rotated onto the optical frame, at the best lag).\n")
    print("| trial | best lag ms (IMU behind optical > 0) | residual at best m/s² | at 0 | optical |a| RMS m/s² | AHRS residual m/s² |")
    print("|---|---|---|---|---|---|")
    for number in BROAD_TRIALS:
        trial = load_broad_trial(broad_trial_path(number))
        fs, t = trial.fs, np.asarray(trial.t)
        ok = np.asarray(trial.position_valid) & np.asarray(trial.quat_valid)
        pos = np.stack([np.interp(t, t[ok], np.asarray(trial.position)[ok, a]) for a in range(3)], axis=1)
        quat = np.stack([np.interp(t, t[ok], np.asarray(trial.quat)[ok, a]) for a in range(4)], axis=1)
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        sos = butter(4, 15.0, fs=fs, output="sos")
        a_opt = np.gradient(np.gradient(sosfiltfilt(sos, pos, axis=0), t, axis=0), t, axis=0)
        a_imu = rotate(quat, sosfiltfilt(sos, np.asarray(trial.imu.acc), axis=0)) - [0.0, 0.0, STANDARD_G]
        use = np.flatnonzero(np.asarray(trial.movement, dtype=bool) & ok)
        use = use[(use >= max_lag) & (use < t.size - max_lag)]
        lags = np.arange(-max_lag, max_lag + 1)
        res = np.array([rms(a_imu[use] - a_opt[use - lag]) for lag in lags])
        best = int(np.argmin(res))
        ahrs = sosfiltfilt(sos, np.asarray(earth_frame_imu(trial.imu).lin_acc), axis=0)[use]
        target = a_opt[use - lags[best]]
        u, _, vt = np.linalg.svd(target.T @ ahrs)
        rot = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
        print(f"| {number} | {1e3 * lags[best] / fs:+.1f} | {res[best]:.3f} | {res[max_lag]:.3f} | {rms(a_opt[use]):.2f} "
              f"| {rms(ahrs @ rot.T - target):.3f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds per real trial (default 5)")
    parser.add_argument("--broad-seeds", type=int, default=5, help="seeds per BROAD trial (default 5)")
    parser.add_argument("--trials", nargs="+", default=None, help="UTD-MHAD stems (default every shipped right-wrist trial)")
    parser.add_argument("--utd-root", default=None, help="a UTD-MHAD folder to read the trials from (default the shipped ones)")
    parser.add_argument("--not-shipped", action="store_true", help="with --utd-root: only the trials the project does not ship")
    parser.add_argument("--skip-broad", action="store_true")
    parser.add_argument("--broad-grid", action="store_true", help="also the accel_std x rotation_walk grid of the broad profile")
    parser.add_argument("--profile-grid", action="store_true", help="also the accel_std, unseen_velocity_tau and unseen_control_gain grids of the utd-mhad profile")
    parser.add_argument("--timing-grid", action="store_true", help="also BROAD's clear view with the IMU's clock shifted by +-3.5 and +-7 ms")
    args = parser.parse_args()
    if args.not_shipped and args.utd_root is None:
        parser.error("--not-shipped: give --utd-root, the folder whose trials are compared with the shipped ones")
    shipped = set(shipped_utd_mhad_trials())
    trials = args.trials or [s for s in shipped_utd_mhad_trials(args.utd_root) if parse_stem(s)[0] in WRIST_ACTIONS
                             and not (args.not_shipped and s in shipped)]
    real_part(trials, args.seeds, args.utd_root)
    if args.profile_grid:
        profile_grid(trials, args.seeds, root=args.utd_root)
    if not args.skip_broad:
        cases = broad_part(args.broad_seeds)
        if args.broad_grid:
            broad_profile_grid(args.broad_seeds, cases)
        if args.timing_grid:
            imu_clock_grid(args.broad_seeds, cases)


if __name__ == "__main__":
    main()
