"""Fusion benchmark: per-sample cost, streaming latency and accuracy of every estimator.

Run:  python benchmarks/fusion.py [--seeds 20] [--orientation oracle adapter] [--repeats 40]

1. Cost: microseconds per predict + update of each estimator, beside a bare
   ``filterpy.kalman.KalmanFilter`` of the same size (dim_x, dim_z, dim_u) timed in the same run,
   interleaved, process CPU time, fastest of ``--repeats`` blocks. The ratio to the bare filter
   is the figure.
2. Latency: for every Kinect sample of every run, the stream time it waited for its fused output
   (the rest detector's delay, and eq. 17's next IMU sample) plus the wall-clock time to process
   it. Target: within one Kinect frame (33 ms); the paper reports about 1.2 s.
3. Accuracy over ``--seeds`` seeds of "z-line-occlusion" (its own occlusion) and "wrist-raise"
   (no occlusion of its own: one is injected over 40-70 % of the raise): 3-D RMSE, RMSE during
   and outside the occlusions, maximum error, on the IMU time grid from the first Kinect fix on,
   against the simulated truth (camera frame). Beside the estimators: Kinect alone (joint held;
   joint interpolated offline) and the IMU alone (ZUPT integration, anchored at the first fix).

IMU track: every streaming row runs through the live pipeline (``tracking.LiveTracker`` via
``fusion_runner.run_fusion``): the paper's schemes (bayesian, confidence*) fuse its causal ZUPT
track (``preprocessing.zupt.ZuptIntegrator``: no look-ahead to the next rest), the rests come from
the streaming detector (0.53 s delay, counted in the latency). The ``-rts`` rows and the
``imu-only`` baseline (``preprocessing.zupt.zupt_integrate``) are offline.

Orientation: ``oracle`` rotates the accelerometer with the simulator's true orientation (it
isolates the fusion from orientation errors); ``adapter`` uses the AHRS adapter
(``sensors.orientation.earth_frame_imu``) with its heading aligned to the truth at the first
sample (what an IMU-camera calibration provides). The rests come from the zero-velocity detector
in both.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from filterpy.kalman import KalmanFilter

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from limbtrack.estimators import BayesianFusion, ConfidenceFusion, GatedKalman, KalmanBaseline, RobustFusion  # noqa: E402
from limbtrack.evaluation.fusion_runner import (  # noqa: E402
    imu_only,
    kinect_only,
    run_fusion,
    run_offline,
    simulated_case,
)
from limbtrack.evaluation.scenarios import make_scenario  # noqa: E402

KINECT_FRAME = 1 / 30
PAPER_LATENCY = 1.2

STREAMING = {
    "bayesian": ("bayesian", {}),
    "confidence": ("confidence", {}),
    "confidence-chi2": ("confidence", {"method": "chi2"}),
    "confidence-anchored": ("confidence", {"anchor_sensor": 0}),
    "kalman": ("kalman", {}),
    "gated-kalman": ("gated-kalman", {}),
}
OFFLINE = ("kalman-rts", "gated-kalman-rts")
BASELINES = ("kinect-held", "kinect-interpolated", "imu-only")


# -- cost ----------------------------------------------------------------------------------------
def _bare_like(dim_x: int, dim_z: int, dim_u: int, F: np.ndarray, B: np.ndarray | None, Q: np.ndarray,
               H: np.ndarray, R: np.ndarray) -> KalmanFilter:
    kf = KalmanFilter(dim_x=dim_x, dim_z=dim_z, dim_u=dim_u)
    kf.F, kf.Q, kf.H, kf.R = F.copy(), Q.copy(), H.copy(), R.copy()
    if B is not None:
        kf.B = B.copy()
    return kf


def _time_loop(step, n: int) -> float:
    """µs of CPU time per call of ``step`` (process CPU time: the time this process ran, so the
    figure does not count the time other processes on a shared machine hold the cores)."""
    start = time.process_time()
    for k in range(n):
        step(k)
    return (time.process_time() - start) / n * 1e6


def cost_table(repeats: int, n: int = 250) -> list[tuple[str, str, float, float]]:
    """(estimator, size, µs ours, µs bare filterpy) for each estimator: the fastest of ``repeats``
    interleaved blocks of ``n`` steps each (the least disturbed by other load on the machine)."""
    rng = np.random.default_rng(0)
    z3 = rng.normal(0, 0.005, (n, 3)) + [0.1, 0.2, 2.0]
    z6 = np.concatenate([z3, z3 + rng.normal(0, 0.005, (n, 3))], axis=1)
    u3 = rng.normal(0, 0.1, (n, 3))
    rows = []
    cases = []

    bf = BayesianFusion(n_sensors=2, R=1e-4, x0=[0.1, 0.2, 2.0])
    bare_bf = _bare_like(3, 6, 0, np.eye(3), None, bf.Q, bf.H, bf.R)
    z6c = z6[:, :, None]
    cases.append(("BayesianFusion", "x3 z6", lambda k: (bf.predict(), bf.update(z6[k])),
                  lambda k: (bare_bf.predict(), bare_bf.update(z6c[k]))))
    cf = ConfidenceFusion(x0=[0.1, 0.2, 2.0])
    bare_cf = _bare_like(3, 6, 0, np.eye(3), None, cf.Q, cf.H, cf.R)
    cases.append(("ConfidenceFusion", "x3 z6", lambda k: (cf.predict(), cf.update(z6[k])),
                  lambda k: (bare_cf.predict(), bare_cf.update(z6c[k]))))
    for cls in (KalmanBaseline, GatedKalman, RobustFusion):  # RobustFusion: its F is rebuilt from u every step
        est = cls(x0=[0.1, 0.2, 2.0])
        bare = _bare_like(est.dim_x, 3, 3, est.F, est.B, est.Q, est.H, est.R)
        bare.x = est.x.copy()
        z3c, u3c = z3[:, :, None], u3[:, :, None]
        cases.append((cls.__name__, f"x{est.dim_x} z3 u3", (lambda e: lambda k: (e.predict(u=u3[k]), e.update(z3[k])))(est),
                      (lambda b: lambda k: (b.predict(u=u3c[k]), b.update(z3c[k])))(bare)))
        est_dt = cls(x0=[0.1, 0.2, 2.0])
        dts = 0.01 + rng.normal(0, 1e-4, n)
        cases.append((cls.__name__ + " (dt per call)", f"x{est.dim_x} z3 u3",
                      (lambda e: lambda k: (e.predict(u=u3[k], dt=dts[k]), e.update(z3[k])))(est_dt),
                      (lambda b: lambda k: (b.predict(u=u3c[k]), b.update(z3c[k])))(bare)))
    for name, size, ours, bare in cases:
        t_ours, t_bare = [], []
        for _ in range(repeats):  # interleaved, so both see the same machine load
            t_bare.append(_time_loop(bare, n))
            t_ours.append(_time_loop(ours, n))
        rows.append((name, size, float(np.min(t_ours)), float(np.min(t_bare))))
    return rows


# -- accuracy and latency -------------------------------------------------------------------------
def injected_occlusion(name: str, seed: int) -> tuple[tuple[float, float], ...] | None:
    """The scenario's own occlusions, or for wrist-raise 40-70 % of the raise."""
    if name != "wrist-raise":
        return None
    p = make_scenario(name, seed).params
    r0, dur = float(p["rest_before"]), float(p["raise_duration"])
    return ((r0 + 0.4 * dur, r0 + 0.7 * dur),)


def _metrics(traj, case) -> dict[str, float]:
    err = np.linalg.norm(traj.pos - case.truth_at(traj.t), axis=1)
    occ = np.zeros(err.size, dtype=bool)
    for a, b in case.occlusions:
        occ |= (traj.t >= a) & (traj.t <= b)
    rms = lambda e: float(np.sqrt(np.mean(e**2))) if e.size else float("nan")
    return {"rmse": rms(err), "rmse_occ": rms(err[occ]), "rmse_out": rms(err[~occ]), "max": float(err.max())}


def run_accuracy(scenarios: list[str], seeds: int, orientation: str):
    """{scenario: {method: [metrics per seed]}} and the latencies {method: [s, ...]}."""
    results: dict[str, dict[str, list[dict[str, float]]]] = {}
    latency: dict[str, list[np.ndarray]] = {}
    for scen in scenarios:
        res = results.setdefault(scen, {})
        for seed in range(seeds):
            case = simulated_case(scen, seed, orientation=orientation, occlusions=injected_occlusion(scen, seed))
            grid = None
            for label, (name, params) in STREAMING.items():
                run = run_fusion(name, case.inputs, **params)
                grid = run.trajectory.t if grid is None else grid
                res.setdefault(label, []).append(_metrics(run.trajectory, case))
                latency.setdefault(label, []).append(run.latency)
            for label in OFFLINE:
                traj, _ = run_offline(label.removesuffix("-rts"), case.inputs)
                res.setdefault(label, []).append(_metrics(traj, case))
            for label, traj in (("kinect-held", kinect_only(case.inputs, "hold", t=grid)),
                                ("kinect-interpolated", kinect_only(case.inputs, "interpolate", t=grid)),
                                ("imu-only", imu_only(case.inputs, t=grid))):
                res.setdefault(label, []).append(_metrics(traj, case))
    return results, latency


def _mean(rows: list[dict[str, float]], key: str) -> float:
    return float(np.nanmean([r[key] for r in rows]))


def print_accuracy(results, orientation: str, seeds: int) -> None:
    for scen, res in results.items():
        print(f"\n### Accuracy: {scen}, {seeds} seeds, orientation: {orientation} (mean of per-seed values, mm)")
        print("(streaming rows: the causal live pipeline; -rts rows and imu-only: offline)")
        print(f"{'method':<22}{'RMSE':>9}{'RMSE occl.':>12}{'RMSE outside':>14}{'max':>9}")
        for label in (*STREAMING, *OFFLINE, *BASELINES):
            rows = res[label]
            print(f"{label:<22}" + "".join(f"{1000 * _mean(rows, k):>{w}.1f}" for k, w in
                                            (("rmse", 9), ("rmse_occ", 12), ("rmse_out", 14), ("max", 9))))


def print_targets(results, cost_rows) -> None:
    print("\n### Targets")
    for scen, res in results.items():
        g_occ, g_out = _mean(res["gated-kalman"], "rmse_occ"), _mean(res["gated-kalman"], "rmse_out")
        for base in ("kinect-held", "kinect-interpolated"):
            k_occ, k_out = _mean(res[base], "rmse_occ"), _mean(res[base], "rmse_out")
            print(f"{scen}: gated-kalman RMSE in occlusion {1000 * g_occ:.1f} mm = {g_occ / k_occ:.3f} x {base} "
                  f"({1000 * k_occ:.1f} mm); target <= 0.5: {'met' if g_occ <= 0.5 * k_occ else 'NOT met'}")
            print(f"{scen}: gated-kalman RMSE outside occlusion {1000 * g_out:.1f} mm vs {base} {1000 * k_out:.1f} mm; "
                  f"target no worse: {'met' if g_out <= k_out else 'NOT met'}")
        c_occ = _mean(res["confidence"], "rmse_occ")
        print(f"{scen}: gated-kalman RMSE in occlusion {1000 * g_occ:.1f} mm vs confidence {1000 * c_occ:.1f} mm; "
              f"target below: {'met' if g_occ < c_occ else 'NOT met'}")
    for name, size, ours, bare in cost_rows:
        print(f"cost {name}: {ours / bare:.2f} x bare filterpy; target <= 2: {'met' if ours <= 2 * bare else 'NOT met'}")


def print_latency(latency, orientation: str) -> None:
    print(f"\n### Streaming latency, Kinect sample arrival to fused output (orientation: {orientation})")
    print(f"{'method':<22}{'median ms':>11}{'p95 ms':>9}{'max ms':>9}{'x one frame (max)':>19}{'paper 1.2 s / max':>19}")
    for label, runs in latency.items():
        lat = np.concatenate(runs)
        mx = float(lat.max())
        print(f"{label:<22}{1000 * np.median(lat):>11.3f}{1000 * np.percentile(lat, 95):>9.3f}{1000 * mx:>9.3f}"
              f"{mx / KINECT_FRAME:>19.3f}{PAPER_LATENCY / mx:>19.0f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--orientation", nargs="+", default=["oracle", "adapter"], choices=["oracle", "adapter"])
    parser.add_argument("--scenarios", nargs="+", default=["z-line-occlusion", "wrist-raise"])
    parser.add_argument("--repeats", type=int, default=40)
    args = parser.parse_args(argv)

    cost_rows = cost_table(args.repeats)
    print(f"### Per-sample cost: one predict + update, CPU time (fastest of {args.repeats} interleaved blocks of 250)")
    print(f"{'estimator':<32}{'size':>12}{'µs':>9}{'bare filterpy µs':>18}{'ratio':>8}")
    for name, size, ours, bare in cost_rows:
        print(f"{name:<32}{size:>12}{ours:>9.1f}{bare:>18.1f}{ours / bare:>8.2f}")

    first = None
    for orientation in args.orientation:
        try:
            results, latency = run_accuracy(args.scenarios, args.seeds, orientation)
        except Exception as err:  # report and carry on with the other variant
            print(f"\n### orientation {orientation}: failed: {type(err).__name__}: {err}")
            continue
        print_accuracy(results, orientation, args.seeds)
        print_latency(latency, orientation)
        first = first or (results, orientation)
        print(f"\n(targets for orientation: {orientation})")
        print_targets(results, cost_rows)
    return 0 if first else 1


if __name__ == "__main__":
    sys.exit(main())
