"""``limbtrack fuse --format utd-mhad`` over every trial of a UTD-MHAD folder: what a user feeding
the whole data set gets.

Run:  python benchmarks/fuse_folder.py [--utd-root ../shared/datasets/utd-mhad] [--estimator robust]

Each trial runs through the command itself (``limbtrack.evaluation.cli.main``, in this process,
its output to a temporary folder) with its defaults (``--calibrate auto``). Printed: per group
(wrist-worn IMU, actions 1-21; thigh-worn, 22-27) how many trials were fused, how many of those
drew the warning that the track disagrees with its own Kinect input, and how many were refused,
by reason: the worn-on-the-thigh check (``evaluation.commands.recordings.check_utd_mhad_joint``),
or the calibration (its offset at the edge of the search, ``Calibration.offset_at_edge``; its
rotation σ above the estimator's ``max_rotation_prior_deg``; or flagged for an estimator without
a rotation state), told from the calibration itself (``sensors.calibration_file``), the same fit
``fuse`` makes. The refused trials' σ range is printed beside. Nothing is scored against a truth
here: ``benchmarks/real_fusion.py`` does that on held-out stretches.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import tempfile
import time
from pathlib import Path

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.commands.fuse import calibration_rotation_std, rotation_prior_limit
from limbtrack.evaluation.commands.recordings import RECORDING_FORMATS, THIGH_JOINTS
from limbtrack.sensors.calibration_file import estimate_calibration
from limbtrack.sensors.loaders import load_utd_mhad_trial, shipped_utd_mhad_trials
from limbtrack.sensors.loaders.utd_mhad import WRIST_ACTIONS, parse_stem, utd_mhad_paths
from limbtrack.tracking.estimator_drivers import ESTIMATORS, RECOMMENDED_ESTIMATOR

DISAGREEMENT_WARNING = "from its own Kinect input"
"""The words of ``fuse``'s disagreement warning (``evaluation.commands.fuse.warn_if_disagreeing``)."""


def refusal_reason(stem: str, root: str, estimator: str) -> tuple[str, float]:
    """(why ``fuse`` refused trial ``stem``, the calibration's rotation σ deg) from the objects ``fuse``
    builds: the placement, then the calibration ``--calibrate auto`` fits."""
    if parse_stem(stem)[0] not in WRIST_ACTIONS:
        return f"thigh-worn IMU (not {' / '.join(THIGH_JOINTS)})", float("nan")
    imu, joints = load_utd_mhad_trial(stem, root)
    cal = estimate_calibration(imu, joints, joint="WristRight", **RECORDING_FORMATS["utd-mhad"].calibration_kwargs())
    std = calibration_rotation_std(cal)
    limit = rotation_prior_limit(ESTIMATORS.cls(estimator))
    if cal.reliable:
        return "other (a reliable calibration)", std
    if limit is None:
        return "flagged calibration, no rotation state", std
    if cal.offset_at_edge:
        return "offset at the edge of the search", std
    return f"rotation σ over {limit:g} deg", std


def main_() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--utd-root", default="../shared/datasets/utd-mhad", help="a UTD-MHAD folder (Inertial/, Skeleton/)")
    parser.add_argument("--estimator", default=RECOMMENDED_ESTIMATOR, choices=ESTIMATORS.names)
    args = parser.parse_args()
    stems = shipped_utd_mhad_trials(args.utd_root)
    counts: dict[tuple[str, str], int] = {}
    sigmas: dict[str, list[float]] = {}
    t0 = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        for stem in stems:
            group = "wrist" if parse_stem(stem)[0] in WRIST_ACTIONS else "thigh"
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                rc = main(["fuse", "--format", "utd-mhad", "--imu", str(utd_mhad_paths(stem, args.utd_root).inertial),
                           "--estimator", args.estimator, "--out", str(Path(tmp) / f"{stem}.csv")])
            if rc == 0:
                outcome = "fused, disagreement warning" if DISAGREEMENT_WARNING in err.getvalue() else "fused"
            else:
                outcome, std = refusal_reason(stem, args.utd_root, args.estimator)
                outcome = f"refused: {outcome}"
                sigmas.setdefault(outcome, []).append(std)
            counts[(group, outcome)] = counts.get((group, outcome), 0) + 1
    print(f"## limbtrack fuse --format utd-mhad --estimator {args.estimator} over {len(stems)} trials of "
          f"{args.utd_root} ({time.time() - t0:.0f} s)\n")
    print("| IMU worn on | outcome | trials | calibration σ deg (refused) |")
    print("|---|---|---|---|")
    for (group, outcome), n in sorted(counts.items()):
        s = [v for v in sigmas.get(outcome, []) if v == v]
        span = f"{min(s):.1f}-{max(s):.1f}" if s and group == "wrist" else "–"
        print(f"| {group} | {outcome} | {n} | {span} |")


if __name__ == "__main__":
    main_()
