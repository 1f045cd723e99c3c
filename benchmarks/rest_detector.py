"""What the live pipeline's zero-lag rest detector costs in accuracy, against the look-ahead one.

Run:  python benchmarks/rest_detector.py [--seeds 5] [--estimators gated-kalman robust]
      [--scenarios reach-return-bmi160 wrist-raise-mpu6050 z-line-occlusion-bmi160 x-move-bmi160]

Every case is replayed through ``tracking.LiveTracker`` twice, with ``rest_lookahead=False`` (the
default: ``preprocessing.zero_velocity.ZeroLagRestDetector``, each sample decided as it arrives)
and ``rest_lookahead=True`` (``ZeroVelocityDetector``, the batch decisions, 0.53 s late at 100
Hz): the anchor, measured in the same run on the same cases. Printed per scenario and estimator:
3-D RMSE (mm, mean over seeds) of the fused track against the case's truth at the output times,
the ratio zero-lag / look-ahead, and the median Kinect frame wait (ms) of each, the latency the
look-ahead buys its accuracy with.
"""

from __future__ import annotations

import argparse

import numpy as np

from limbtrack.evaluation.fusion_runner import replay
from limbtrack.evaluation.harness_scenarios import build_case

SCENARIOS = ["reach-return-bmi160", "wrist-raise-mpu6050", "z-line-occlusion-bmi160", "x-move-bmi160"]


def track_rmse(case, run) -> float:
    """mm, 3-D RMSE of the fused track against the truth wherever the truth is defined."""
    truth = case.truth_at(run.trajectory.t)
    ok = np.all(np.isfinite(truth), axis=1)
    return 1e3 * float(np.sqrt(np.mean(np.sum((run.trajectory.pos[ok] - truth[ok]) ** 2, axis=1))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--estimators", nargs="+", default=["gated-kalman", "robust"])
    ap.add_argument("--scenarios", nargs="+", default=SCENARIOS)
    args = ap.parse_args()
    print("| scenario | estimator | look-ahead RMSE mm | zero-lag RMSE mm | zero-lag / look-ahead "
          "| look-ahead wait ms | zero-lag wait ms |")
    print("|---|---|---|---|---|---|---|")
    for scenario in args.scenarios:
        cases = [build_case(scenario, seed) for seed in range(args.seeds)]
        for name in args.estimators:
            rmse = {True: [], False: []}
            wait = {True: [], False: []}
            for case in cases:
                for lookahead in (True, False):
                    run = replay(name, case.inputs, tracker_params={"rest_lookahead": lookahead})
                    rmse[lookahead].append(track_rmse(case, run))
                    wait[lookahead].append(float(np.median(run.wait)))
            la, zl = np.mean(rmse[True]), np.mean(rmse[False])
            print(f"| {scenario} | {name} | {la:.2f} | {zl:.2f} | {zl / la:.2f} | "
                  f"{1e3 * np.median(wait[True]):.0f} | {1e3 * np.median(wait[False]):.1f} |")


if __name__ == "__main__":
    main()
