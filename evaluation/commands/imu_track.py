"""``limbtrack imu-track``: an IMU recording in, its earth-frame trajectory (t, x, y, z in m) out.

Formats of ``IN`` (``--format``, default ``auto``: told by the file's content,
``sensors.imu_files``): ``csv`` (the project's IMU CSV), ``broad`` (a BROAD trial .mat),
``utd-mhad`` (a UTD-MHAD ``*_inertial.mat``, its skeleton file beside it or in ../Skeleton),
``skip`` (the skip session's ``accgyro_*.mat``, its ``metadata_*.mat`` beside it).

The trajectory is in the earth frame (z up, heading of the first rest), origin at the first
sample (``sensors.imu_tracking.imu_trajectory``). Methods: ``zupt`` (default) needs at least
one rest, ``paper`` (eq. 3-15) a rest at the start and at the end; without rests only ``naive``
runs, and drifts. The rest detector's settings are options (``--rest-threshold``,
``--min-rest``). A track that ends up farther from its start than an arm can reach
(``--max-reach``, default 2 m) is refused with the likely reason, since it has drifted.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..cli_io import check_output_file

if TYPE_CHECKING:  # annotations only: the command module imports no numpy at load time
    import numpy as np

    from limbtrack.sensors import ImuRecording


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``imu-track`` parser (its options on first use, ``cli_io.CommandParser``)."""
    subparsers.add_parser(
        "imu-track",
        help="integrate an IMU recording into a trajectory (CSV t,x,y,z in m)",
        description=__doc__.split("\n\n")[0].replace("``", ""),
        arguments=add_arguments,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``imu-track``."""
    from limbtrack.preprocessing.zero_velocity import ZeroVelocityParams
    from limbtrack.sensors.imu_files import IMU_FORMATS
    from limbtrack.sensors.imu_tracking import METHODS
    from limbtrack.sensors.validation import MAX_ARM_REACH

    rest = ZeroVelocityParams()
    parser.add_argument("input", type=Path, metavar="IN", help="IMU recording file (read only)")
    parser.add_argument("--format", default="auto", choices=IMU_FORMATS,
                        help="format of IN (default auto: told by its content)")
    parser.add_argument("--method", default="zupt", choices=METHODS,
                        help="zupt (zero-velocity updates, needs a rest; default), paper (eq. 3-15, needs a rest "
                             "at both ends) or naive (plain double integral, drifts)")
    parser.add_argument("--out", required=True, type=Path, metavar="OUT.csv", help="output trajectory CSV")
    parser.add_argument("--rest-threshold", type=float, default=rest.threshold, metavar="G",
                        help=f"rest detector: a rest begins where its test statistic is below G (default "
                             f"{rest.threshold:g}; larger finds more rests)")
    parser.add_argument("--min-rest", type=float, default=rest.min_rest, metavar="S",
                        help=f"rest detector: shortest rest in seconds (default {rest.min_rest:g})")
    parser.add_argument("--max-reach", type=float, default=MAX_ARM_REACH, metavar="M",
                        help=f"refuse a track farther than M metres from its start (default {MAX_ARM_REACH:g}: "
                             "beyond an arm's reach the integration has drifted)")
    parser.add_argument("--allow-saturated", action="store_true",
                        help="integrate saturated samples instead of stopping with an error")
    parser.set_defaults(func=run)


def rest_mask(recording: ImuRecording, threshold: float, min_rest: float) -> np.ndarray:
    """(N,) bool: the rests ``imu_trajectory`` finds with these detector settings (its earth-frame pass)."""
    from limbtrack.sensors.orientation import earth_frame_imu

    return earth_frame_imu(recording, threshold=threshold, min_rest=min_rest).rest


def rest_problem(rest: np.ndarray, duration: float, method: str, threshold: float, min_rest: float) -> str | None:
    """Why ``method`` cannot run on a recording of ``duration`` s with rests ``rest`` (N,) bool,
    in command-line terms, or None when the rests are not the problem."""
    settings = f"--rest-threshold {threshold:g}, --min-rest {min_rest:g}"
    looser = f"--rest-threshold {max(20.0, 4 * threshold):g} or --min-rest {min(0.2, min_rest / 2):g}"
    loosen = (f"loosen the detector (e.g. {looser}) if the recording does hold a still "
              "moment; or fuse the IMU with Kinect joints (limbtrack fuse), which anchors the position; --method "
              "naive, a plain double integral without any anchor, runs but drifts metres within seconds (raise "
              "--max-reach to keep such a track)")
    if method == "zupt" and not rest.any():
        return (f"--method zupt needs a rest (a still moment) to anchor the velocity, and the detector ({settings}) "
                f"finds none in these {duration:.1f} s; {loosen}")
    if method == "paper" and not (rest[0] and rest[-1]):
        where = " and ".join(w for w, r in (("start", rest[0]), ("end", rest[-1])) if not r)
        alt = "use --method zupt, which needs only one rest, or " if rest.any() else ""
        return (f"--method paper needs the recording to start and end at rest (the paper's correction assumes v = 0 "
                f"at both ends, eq. 9-12), and the detector ({settings}) finds no rest at its {where}; trim it to a "
                f"still start and end, {alt}" + loosen)
    return None


def rest_runs(rest: np.ndarray, t: np.ndarray) -> tuple[int, float]:
    """(number of rests, longest motion in s) of the rest mask ``rest`` (N,) bool at times ``t`` (N,) s."""
    import numpy as np

    edges = np.diff(np.concatenate([[0], (~rest).astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1  # motion runs, inclusive
    longest = float(max((t[e] - t[s] for s, e in zip(starts, ends)), default=0.0))
    n_rests = int(np.count_nonzero(np.diff(rest.astype(np.int8)) == 1) + rest[0])
    return n_rests, longest


def drift_reason(method: str, duration: float, n_rests: int, longest_motion: float) -> str:
    """The likely reason an integrated track of ``method`` ran away, and what to do."""
    if method == "naive":
        return ("--method naive corrects nothing, so an accelerometer bias of only 0.01 m/s² alone moves the track "
                f"0.5 x 0.01 x T² = {0.005 * duration ** 2:.3g} m in these {duration:.0f} s; use --method zupt "
                "on a recording with rests")
    if method == "paper":
        return ("--method paper anchors the velocity only at the recording's two ends (one correction over all "
                f"{duration:.0f} s), so the drift between them stays"
                + (f"; this recording has {n_rests} rests, which --method zupt uses" if n_rests > 1 else ""))
    return (f"--method zupt anchors the velocity at each of the {n_rests} rest(s), but the longest motion between "
            f"them lasts {longest_motion:.0f} s, over which the drift grows unchecked (or the units or a large "
            "sensor bias are wrong); record shorter motions between still moments, or check the detector "
            "(--rest-threshold, --min-rest) and the units")


def run(args: argparse.Namespace) -> int:
    """Read, integrate, check the reach, write; returns 0."""
    import numpy as np

    from limbtrack.sensors import write_csv
    from limbtrack.sensors.imu_files import read_imu_file
    from limbtrack.sensors.imu_tracking import imu_trajectory
    from limbtrack.sensors.model import Trajectory
    from limbtrack.sensors.validation import farthest_displacement

    if not args.max_reach > 0:
        raise ValueError(f"--max-reach: expected a positive distance in metres, got {args.max_reach:g}")
    out = check_output_file(args.out, inputs=[args.input], suffix=".csv")
    recording = read_imu_file(args.input, args.format)
    settings = (args.rest_threshold, args.min_rest)
    try:
        track = imu_trajectory(recording, args.method, allow_saturated=args.allow_saturated,
                               threshold=args.rest_threshold, min_rest=args.min_rest)
    except ValueError as err:  # said in the command line's terms when the rests are the reason
        problem = rest_problem(rest_mask(recording, *settings), recording.duration, args.method, *settings)
        if problem is None:
            raise
        raise ValueError(f"{args.input}: {problem}") from err
    i, reach = farthest_displacement(track.pos)
    if not np.isfinite(reach) or reach > args.max_reach:
        rest = rest_mask(recording, *settings)
        n_rests, longest = rest_runs(rest, recording.t)
        raise ValueError(
            f"{args.input}: the {args.method} track reaches {reach:.3g} m from its start (at t = {track.t[i]:.1f} s), "
            f"beyond an arm's reach (--max-reach {args.max_reach:g} m), so it has drifted and nothing was written: "
            f"{drift_reason(args.method, recording.duration, n_rests, longest)}. Pass a larger --max-reach to write it anyway"
        )
    write_csv(Trajectory(t=track.t, pos=track.pos, name=track.name), out)
    print(f"{out}: {len(track)} samples, method {args.method}, "
          f"final displacement {1000 * float(np.linalg.norm(track.pos[-1] - track.pos[0])):.1f} mm, "
          f"farthest {1000 * reach:.1f} mm")
    return 0
