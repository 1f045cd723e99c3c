"""``limbtrack simulate``: a scenario's truth and simulated sensor streams as CSV, plus an overview plot.

Writes into ``--out``:

- ``truth.csv``: the true wrist trajectory (``Trajectory``: t, x, y, z, qw..qz; earth frame, 1 kHz);
- ``imu.csv``: the simulated IMU (``ImuRecording``: t, ax..az m/s², gx..gz rad/s, sensor frame);
- ``kinect.csv``: the simulated Kinect joints (``JointStream`` long format, camera frame, with
  state and variance);
- ``overview.png``: true trajectory, IMU acceleration and rate, Kinect wrist against the
  truth, occlusions shaded;
- ``scenario.json``: name, seed, description, parameters, rest and occlusion intervals (s),
  the sensor presets and the Kinect latency (s).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..cli_io import check_output_folder, write_atomic


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` parser (its options on first use, ``cli_io.CommandParser``)."""
    subparsers.add_parser(
        "simulate",
        help="write a scenario's truth and simulated IMU and Kinect streams (CSV) and an overview plot",
        description="Write a scenario's true trajectory and its simulated IMU and Kinect streams as CSV, "
                    "an overview plot (PNG) and the scenario's intervals (JSON) into DIR.",
        arguments=add_arguments,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``simulate``."""
    from limbtrack.sensors import IMU_PRESETS

    from ..scenarios import SCENARIO_NAMES

    parser.add_argument("--scenario", required=True, metavar="NAME",
                        help=f"one of: {', '.join(SCENARIO_NAMES)}")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR", help="output folder (created)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the scenario and both sensors (default 0)")
    parser.add_argument("--imu-preset", default="bmi160", metavar="P",
                        help=f"IMU part: {', '.join(sorted(IMU_PRESETS))} (default bmi160)")
    parser.add_argument("--imu-rate", type=float, default=100.0, metavar="HZ", help="IMU rate (default 100)")
    parser.add_argument("--kinect-preset", default="v2", metavar="V", help="Kinect version: v1 or v2 (default v2)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Simulate and write the five files; returns 0."""
    from limbtrack.sensors import IMU_PRESETS, KINECT_PRESETS, simulate_imu, simulate_kinect, write_csv

    from ..overview_plot import plot_overview
    from ..scenarios import SCENARIO_NAMES, make_scenario

    if args.scenario not in SCENARIO_NAMES:
        raise ValueError(f"unknown scenario {args.scenario!r}; choose one of: {', '.join(SCENARIO_NAMES)}")
    if args.kinect_preset not in KINECT_PRESETS:
        raise ValueError(f"unknown Kinect preset {args.kinect_preset!r}; choose one of: {', '.join(KINECT_PRESETS)}")
    if args.imu_preset not in IMU_PRESETS:
        raise ValueError(f"unknown IMU preset {args.imu_preset!r}; choose one of: {', '.join(sorted(IMU_PRESETS))}")
    if args.seed < 0:
        raise ValueError(f"--seed: expected a non-negative integer, got {args.seed}")
    if not args.imu_rate > 0:
        raise ValueError(f"--imu-rate: expected a positive rate in Hz, got {args.imu_rate:g}")
    out: Path = check_output_folder(args.out)
    scenario = make_scenario(args.scenario, seed=args.seed)
    imu, _ = simulate_imu(scenario.motion, args.imu_preset, fs=args.imu_rate, seed=args.seed)
    kinect, kinect_truth = simulate_kinect(scenario.motion, args.kinect_preset, scenario.occlusions, seed=args.seed)
    write_csv(scenario.motion.truth(), out / "truth.csv")
    write_csv(imu, out / "imu.csv")
    write_csv(kinect, out / "kinect.csv")
    plot_overview(scenario, imu, kinect, kinect_truth, out / "overview.png")
    meta = {
        "scenario": scenario.name, "seed": scenario.seed, "description": scenario.description,
        "params": dict(scenario.params), "rests": scenario.rests, "occlusions": scenario.occlusions,
        "imu_preset": args.imu_preset, "imu_rate": args.imu_rate, "kinect_preset": args.kinect_preset,
        "kinect_latency": kinect_truth.latency,
    }
    write_atomic(out / "scenario.json", lambda tmp: tmp.write_text(json.dumps(meta, indent=2) + "\n"))
    print(f"{scenario.description}\nwrote {out / 'truth.csv'}, {out / 'imu.csv'}, {out / 'kinect.csv'}, "
          f"{out / 'overview.png'}, {out / 'scenario.json'}")
    return 0
