"""Multiple-model comparison on real UTD-MHAD (issue 13): filterpy's ``IMMEstimator`` against ``robust``.

Run:  python benchmarks/imm_comparison.py [--seeds 3] [--trials a9_s1_t1 ...]
      [--utd-root DIR [--not-shipped]] [--grid 10,20,0.95 40,60,0.9 ...]

The issue asked whether a multiple-model form (an IMU-driven mode and a Kinect-only
constant-velocity mode, sharing the state) should be the design. This script answers it by
measurement: ``ImuOrConstantVelocity`` is ``filterpy.kalman.IMMEstimator`` over two 9-state
``estimators.KalmanBaseline`` filters (position, velocity, acceleration bias per axis):

- mode ``imu``: the camera-frame linear acceleration as the control input, white control error
  ``accel_std`` (m/s²);
- mode ``cv``: the control ignored, the arm's unknown acceleration ``cv_accel_std`` (m/s²);

with the Markov matrix ``[[p, 1 - p], [1 - p, p]]`` (``p`` the probability of staying in a mode
per IMU step). A dropped or untracked Kinect frame skips the IMM update (no ``update(None)``,
which would reweight the modes with a stale innovation covariance); an IMU sample the fault
detector distrusts is predicted with zero control in both modes. Both it and the anchors run
through the live pipeline (``evaluation.fusion_runner.replay``: the causal AHRS, the same
calibration) on the harness's real cases (``evaluation.harness_scenarios.utd_case``: two held-out
0.4 s Kinect stretches per seed, the held-out samples are the truth). The Kinect's measurement
noise and the bias walk are the ``"utd-mhad"`` profile's.

Printed: per configuration, the median over trials of the held-out RMSE (mean over seeds) as a
multiple of ``kinect-hold``, the share of trials below it and the worst trial's multiple;
``robust`` and ``kalman`` beside,
from the same run. The UTD-MHAD cases have no Kinect latency; the IMM here does not roll back
for a delayed frame, so it is not run on the BROAD cases (simulated 60 ms latency).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from filterpy.kalman import IMMEstimator

from limbtrack.estimators import KalmanBaseline
from limbtrack.estimators.robust_profiles import ROBUST_PROFILES
from limbtrack.evaluation.estimator_runs import EstimatorResult, run_estimator
from limbtrack.evaluation.fusion_runner import replay
from limbtrack.evaluation.harness_scenarios import utd_case
from limbtrack.evaluation.metrics import paired
from limbtrack.sensors.loaders import shipped_utd_mhad_trials
from limbtrack.sensors.loaders.utd_mhad import WRIST_ACTIONS, parse_stem
from limbtrack.tracking.estimator_drivers import ESTIMATORS, EstimatorKind, KalmanDriver
from real_fusion import rms  # benchmarks/: the held-out RMSE as real_fusion.py scores it

GRID = ((10.0, 20.0, 0.95), (20.0, 30.0, 0.9), (40.0, 60.0, 0.9), (60.0, 100.0, 0.9), (60.0, 200.0, 0.9),
        (100.0, 150.0, 0.9))
"""(accel_std m/s², cv_accel_std m/s², p) configurations tried."""


class ConstantVelocityMode(KalmanBaseline):
    """``KalmanBaseline`` that ignores the control input: the IMM's Kinect-only mode."""

    def predict(self, u: np.ndarray | None = None, **kwargs) -> None:
        super().predict(u=None, **kwargs)


class ImuOrConstantVelocity:
    """IMM of an IMU-driven and a constant-velocity ``KalmanBaseline`` (module docstring), driven
    by ``tracking.KalmanDriver`` like the Kalman estimators (``predict(u, dt, imu_ok)``,
    ``update(z)``); state (9, 1) as ``KalmanBaseline``'s, position ``x[pos_index]`` m."""

    accepts_imu_faults = True

    def __init__(self, dt: float, x0: np.ndarray, accel_std: float = 10.0, cv_accel_std: float = 20.0,
                 p_stay: float = 0.95, meas_std: float = 0.02, bias_walk: float = 0.5) -> None:
        self.modes = [KalmanBaseline(dt=dt, accel_std=accel_std, meas_std=meas_std, bias_walk=bias_walk, x0=x0),
                      ConstantVelocityMode(dt=dt, accel_std=cv_accel_std, meas_std=meas_std, bias_walk=bias_walk, x0=x0)]
        M = np.array([[p_stay, 1.0 - p_stay], [1.0 - p_stay, p_stay]])
        self.imm = IMMEstimator(self.modes, np.array([0.5, 0.5]), M)
        self.dt = float(dt)
        self.pos_index, self.vel_index = self.modes[0].pos_index, self.modes[0].vel_index

    @property
    def x(self) -> np.ndarray:
        return self.imm.x

    @property
    def P(self) -> np.ndarray:
        return self.imm.P

    @property
    def position(self) -> np.ndarray:
        return self.imm.x[self.pos_index, 0].copy()

    @property
    def position_cov(self) -> np.ndarray:
        return self.imm.P[np.ix_(self.pos_index, self.pos_index)].copy()

    def predict(self, u: np.ndarray | None = None, dt: float | None = None, imu_ok: bool = True) -> None:
        if dt is not None:
            for mode in self.modes:
                mode.set_dt(dt)
            self.dt = float(dt)
        control = np.zeros((3, 1)) if (u is None or not imu_ok) else np.asarray(u, dtype=float).reshape(3, 1)
        self.imm.predict(u=control)

    def update(self, z: np.ndarray | None) -> None:
        if z is None:
            return  # a dropped frame: no IMM update, the mode probabilities keep the prediction's
        self.imm.update(np.asarray(z, dtype=float).reshape(3, 1))


ESTIMATORS.register("imm", ImuOrConstantVelocity, EstimatorKind(
    make=lambda dt, x0, **p: ImuOrConstantVelocity(dt, x0, **p), driver=KalmanDriver))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=3, help="seeds per trial (default 3)")
    parser.add_argument("--trials", nargs="+", default=None, help="UTD-MHAD stems (default every shipped right-wrist trial)")
    parser.add_argument("--utd-root", default=None, help="a UTD-MHAD folder to read the trials from (default the shipped ones)")
    parser.add_argument("--not-shipped", action="store_true", help="with --utd-root: only the trials the project does not ship")
    parser.add_argument("--grid", nargs="+", default=None, metavar="A,C,P",
                        help="configurations accel_std,cv_accel_std,p_stay (default GRID)")
    args = parser.parse_args()
    try:
        grid = GRID if args.grid is None else tuple(tuple(float(v) for v in g.split(",")) for g in args.grid)
    except ValueError:
        parser.error("--grid: give each configuration as three numbers accel_std,cv_accel_std,p_stay, e.g. 40,60,0.9")
    if any(len(g) != 3 for g in grid):
        parser.error("--grid: give each configuration as three numbers accel_std,cv_accel_std,p_stay, e.g. 40,60,0.9")
    if args.not_shipped and args.utd_root is None:
        parser.error("--not-shipped: give --utd-root, the folder whose trials are compared with the shipped ones")
    shipped = set(shipped_utd_mhad_trials())
    trials = args.trials or [s for s in shipped_utd_mhad_trials(args.utd_root) if parse_stem(s)[0] in WRIST_ACTIONS
                             and not (args.not_shipped and s in shipped)]
    profile = ROBUST_PROFILES["utd-mhad"]
    common = {"meas_std": profile["meas_std"], "bias_walk": profile["bias_walk"]}
    rows = ["kinect-hold", "kalman", "robust"] + [f"imm {a:g} / {c:g} m/s², p {p:g}" for a, c, p in grid]
    err: dict[str, dict[str, list[float]]] = {r: {} for r in rows}
    t0 = time.time()
    for stem in trials:
        for seed in range(args.seeds):
            case = utd_case(stem, seed, root=args.utd_root)
            for name in rows[:3]:
                err[name].setdefault(stem, []).append(rms(paired(case, run_estimator(name, case)).error))
            for row, (a, c, p) in zip(rows[3:], grid):
                traj = replay("imm", case.inputs, accel_std=a, cv_accel_std=c, p_stay=p, **common).trajectory
                err[row].setdefault(stem, []).append(rms(paired(case, EstimatorResult("imm", traj)).error))
    hold = np.array([np.mean(err["kinect-hold"][s]) for s in trials])
    print(f"## IMM against robust: UTD-MHAD, {len(trials)} right-wrist trials x {args.seeds} seeds "
          f"({time.time() - t0:.0f} s)\n")
    print("| estimator | median x kinect-hold | below kinect-hold | worst trial |")
    print("|---|---|---|---|")
    above = {}
    for row in rows[1:]:
        ratio = np.array([np.mean(err[row][s]) for s in trials]) / hold
        worst = int(np.argmax(ratio))
        above[row] = ", ".join(f"{trials[k]} {ratio[k]:.2f}" for k in np.argsort(-ratio) if ratio[k] >= 1)
        print(f"| {row} | {np.median(ratio):.3f} | {np.mean(ratio < 1):.0%} | {trials[worst]} {ratio[worst]:.2f}x |")
    print("\nTrials at or above kinect-hold (x kinect-hold):\n")
    for row, text in above.items():
        print(f"- {row}: {text or 'none'}")


if __name__ == "__main__":
    main()
