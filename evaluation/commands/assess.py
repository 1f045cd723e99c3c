"""``limbtrack assess``: movements and clinical kinematic metrics of a wrist track.

Input: ``TRAJ.csv``, a ``limbtrack fuse`` / ``live`` output (t, x, y, z and, when present, the
1-sigma columns sx, sy, sz in m, which add each metric's spread), a Kinect joint CSV (the wrist's
tracked samples only; ``--joint`` picks the joint) or any t, x, y, z CSV (m). An irregularly sampled
track (dropped Kinect frames) is put on a uniform grid first, bridging gaps up to 0.1 s.
``--skeleton JOINTS.csv`` (Kinect joints, camera frame, the track's clock) adds elbow and shoulder
angles and trunk displacement per movement, each with its spread from the joints' noise
(``--joint-sigma`` mm, or estimated from the skeleton's own jitter).
Output in ``--out DIR``: ``movements.csv`` (one row per movement), ``report.md`` (session summary,
definitions) and ``figures/`` (speed profiles with onsets and offsets, metrics per movement).

Which track: to assess a recorded session, feed the offline smoothed track (``limbtrack fuse
--smooth``, robust's run RTS-smoothed over the whole recording): on semi-real BROAD it met every
issue-15 target where the causal track's peak speeds were 14-72 % off, made by its corrections when
the Kinect comes back after an occlusion (``docs/assessment.md``). With a ``source`` column (any
``fuse`` output) a movement whose peak speed lies within 1/6 s of a sample without a Kinect
measurement is flagged (``peak_without_kinect``).
"""

from __future__ import annotations

import argparse
from pathlib import Path


from ..cli_io import check_output_folder, write_atomic


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``assess`` parser; its options (and the heavy modules) load only when it runs."""
    subparsers.add_parser(
        "assess", help="movements and clinical metrics (SPARC, LDLJ, peak speed, ...) of a wrist track",
        description=__doc__.split("\n\n")[0], arguments=add_arguments)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``limbtrack assess``."""
    parser.add_argument("track", type=Path, metavar="TRAJ.csv",
                        help="fused track (for a recorded session: limbtrack fuse --smooth), Kinect joints, "
                             "or t,x,y,z CSV (m)")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR", help="output folder")
    parser.add_argument("--skeleton", type=Path, default=None, metavar="JOINTS.csv",
                        help="Kinect joints (camera frame) for the angles and trunk displacement")
    parser.add_argument("--joint", default=None, metavar="NAME",
                        help="joint of a joint CSV to assess (default WristRight, or the only joint)")
    parser.add_argument("--side", default=None, choices=("right", "left"),
                        help="arm for the skeleton angles (default: from the joint's name, else right)")
    parser.add_argument("--fraction", type=float, default=0.10,
                        help="onset/offset at this fraction of each movement's peak speed (0.10; 0.02 drinking task)")
    parser.add_argument("--error-correlation", type=float, default=None, metavar="S",
                        help="correlation time (s) of the track's error for the spreads (default 0.25)")
    parser.add_argument("--draws", type=int, default=40, help="draws for each metric's spread (default 40)")
    parser.add_argument("--joint-sigma", type=float, default=None, metavar="MM",
                        help="1-sigma (mm) of the skeleton's joint noise for the angles' spread "
                             "(default: estimated from the skeleton's own jitter)")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.set_defaults(func=run)


def load_track(path: Path, joint: str | None = None):
    """(t, pos, sigma or None, description, notes, joint name or None, Kinect support or None) of the
    track in ``path``; the support (K,) bool is True where a fused track's ``source`` is ``both`` or
    ``kinect`` (None without a source column)."""
    import numpy as np

    from limbtrack.sensors import ImuRecording, JointStream, read_csv
    from limbtrack.sensors.model import TRACKED

    from .recordings import pick_joint

    data = read_csv(path)
    if isinstance(data, ImuRecording):
        raise ValueError(f"{path}: an IMU recording, not a track; make one with `limbtrack fuse` or `limbtrack imu-track`")
    if isinstance(data, JointStream):
        name = pick_joint(data, joint)
        j = data.index(name)
        tracked = data.state[:, j] == TRACKED
        if not tracked.any():
            raise ValueError(f"{path}: joint {name} is never tracked (state 2); nothing to assess")
        pos = data.positions[tracked, j]
        notes = [f"{name}: {int(tracked.sum())} tracked of {tracked.size} frames used"]
        return data.t[tracked], pos, None, f"Kinect joint {name} from `{path.name}`", notes, name, None
    if joint is not None:
        raise ValueError(f"--joint: {path} is a trajectory (t, x, y, z), not a joint file")
    sigma = data.sigma
    if sigma is None and data.cov is not None:
        sigma = np.sqrt(np.clip(np.einsum("kii->ki", data.cov), 0, None))
    notes = []
    if data.source is not None:
        labels, counts = np.unique(data.source, return_counts=True)
        notes.append("samples by source: " + ", ".join(f"{lab} {100 * c / data.source.size:.0f} %"
                                                       for lab, c in zip(labels, counts)))
    kind = "track with 1-sigma" if sigma is not None else "track without uncertainty (no sx, sy, sz columns)"
    support = None if data.source is None else np.isin(data.source, ("both", "kinect"))
    return data.t, data.pos, sigma, f"{kind} from `{path.name}`", notes, None, support


def load_skeleton(path: Path):
    """(t (M,), {joint: (M, 3) m, NaN where not tracked}) of a Kinect joint CSV."""
    import numpy as np

    from limbtrack.sensors import JointStream, read_csv
    from limbtrack.sensors.model import TRACKED

    data = read_csv(path)
    if not isinstance(data, JointStream):
        raise ValueError(f"--skeleton: {path} is not a joint file (expected columns t, joint, x, y, z, state)")
    pos = np.where((data.state == TRACKED)[:, :, None], data.positions, np.nan)
    return data.t, {name: pos[:, j] for j, name in enumerate(data.joints)}


def run(args: argparse.Namespace) -> int:
    """Assess the track and write ``movements.csv``, ``report.md`` and ``figures/``; returns 0."""
    import numpy as np

    from limbtrack.assessment import SegmentationParams, assess_track, uniform_track
    from limbtrack.assessment.uncertainty import DEFAULT_ERROR_CORRELATION_S

    from ..assessment_report import metrics_figure, report_markdown, speed_figure, write_movements_csv

    if not args.track.is_file():
        raise FileNotFoundError(f"{args.track}: no such file")
    if args.draws < 2:
        raise ValueError(f"--draws: need at least 2 draws for a spread, got {args.draws}")
    params = SegmentationParams(fraction=args.fraction)
    tau = DEFAULT_ERROR_CORRELATION_S if args.error_correlation is None else args.error_correlation
    if not tau >= 0:
        raise ValueError(f"--error-correlation: a correlation time in s >= 0, got {tau}")
    if args.joint_sigma is not None and not args.joint_sigma >= 0:
        raise ValueError(f"--joint-sigma: a 1-sigma in mm >= 0, got {args.joint_sigma}")
    if args.joint_sigma is not None and args.skeleton is None:
        raise ValueError("--joint-sigma: only with --skeleton JOINTS.csv (it sets the angles' spread)")
    out = check_output_folder(args.out, subfolders=() if args.no_figures else ("figures",))
    t_in, pos, sigma, source, notes, joint, support = load_track(args.track, args.joint)
    t, pos, sigma, note = uniform_track(t_in, pos, sigma)
    if support is not None and not (t.shape == t_in.shape and np.array_equal(t, t_in)):
        # on the grid, a point is supported when both samples it is interpolated between are
        support = np.interp(t, t_in, support.astype(float)) > 1.0 - 1e-9
    if note:
        notes.append(note)
    skeleton_t = skeleton = None
    if args.skeleton is not None:
        skeleton_t, skeleton = load_skeleton(args.skeleton)
    side = args.side or ("left" if joint and joint.endswith("Left") else "right")
    result = assess_track(t, pos, sigma=sigma, params=params, skeleton=skeleton, skeleton_t=skeleton_t, side=side,
                          correlation_time_s=tau, n_draws=args.draws,
                          joint_sigma=None if args.joint_sigma is None else args.joint_sigma / 1000.0,
                          kinect_support=support)
    write_movements_csv(result.movements, out / "movements.csv")
    figures = []
    if not args.no_figures:
        speed_figure(result, out / "figures" / "speed_profiles.png")
        figures.append("figures/speed_profiles.png")
        if len(result.movements):
            metrics_figure(result, out / "figures" / "movement_metrics.png")
            figures.append("figures/movement_metrics.png")
    text = report_markdown(result, source, params, notes, figures)
    write_atomic(out / "report.md", lambda tmp: tmp.write_text(text))
    why = "" if len(result.movements) else f" ({'; '.join(result.notes)})"
    print(f"limbtrack assess: {len(result.movements)} movement(s){why}; written to {out}")
    return 0
