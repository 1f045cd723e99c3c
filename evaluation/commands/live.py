"""``limbtrack live``: the causal pipeline on a replayed recording or a line stream, fused samples out as they come.

Sources:

- replay of recordings: ``--imu`` and ``--kinect`` (``--format csv``, ``utd-mhad``, ``skip`` or
  ``broad``, as ``limbtrack fuse``; ``utd-mhad`` and ``skip`` find the joint file beside the IMU
  file when ``--kinect`` is not given) pushed in time order at ``--speed X`` (1 = real time, 0 = as fast as
  possible), through the one replay driver (``evaluation.fusion_runner.stream_replay``, which
  ``fuse`` runs through ``replay``; the live replay keeps no output and no per-frame record, so its
  memory is the tracker's): with the same calibration ``live --speed 0`` writes exactly the file
  ``fuse`` writes;
- a line stream on stdin (``--stdin``), one sample per line: ``imu,t,ax,ay,az,gx,gy,gz`` (s, m/s²,
  rad/s, body frame, IMU clock) or ``kinect,t,x,y,z,state`` (s, m, camera frame, Kinect clock);
  it needs ``--calibration`` (with its IMU rate). Malformed lines are counted, never fatal.

- Lab Streaming Layer inlets (``--lsl-imu NAME --lsl-kinect NAME``, extra ``lsl``:
  ``evaluation.lsl_io``), read until both fall silent for ``--lsl-timeout`` s; needs ``--calibration``.

Sinks: ``--out FILE`` (CSV, t,x,y,z,sx,sy,sz,source: ``evaluation.track_sinks``; without it,
stdout), ``--udp HOST:PORT`` (one datagram per sample, the same row), ``--lsl-out NAME``
(an LSL outlet) and ``--plot`` (a live matplotlib plot of the last ``--plot-window`` s, off by
default; matplotlib is imported only then; ``--plot-save PNG`` keeps its last state, with a PDF
beside it). Ctrl-C (or SIGTERM)
flushes the pipeline into the sinks and closes them: ``--out`` then holds every sample released
before the interrupt and is never half-written. A status line goes to stderr every
``--status-every`` s and at the end: samples/s, Kinect-frame latency p50/p99 (stream wait,
including the rest detector's delay, plus compute), dropped samples, clock jumps.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..cli_io import stop_received
from .fuse import add_fusion_arguments, fusion_params, resolve_calibration
from .recordings import FORMATS, RECORDING_FORMATS, pick_joint, read_recordings


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``live`` parser (its options are added on first use: ``cli_io.CommandParser``)."""
    subparsers.add_parser(
        "live",
        help="run the causal pipeline on a replayed recording, a stdin line stream or LSL inlets; fused samples out live",
        description=__doc__.split("\n\n")[0],
        arguments=add_arguments,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``live`` options."""
    parser.add_argument("--imu", type=Path, default=None, metavar="IMU", help="IMU recording to replay, body frame")
    parser.add_argument("--kinect", type=Path, default=None, metavar="JOINTS", help="Kinect joints to replay, camera frame")
    parser.add_argument("--format", default="csv", choices=FORMATS, help="file format of --imu and --kinect (default csv)")
    parser.add_argument("--joint", default=None, metavar="NAME", help="joint carrying the IMU (default WristRight)")
    parser.add_argument("--stdin", action="store_true", help="read a line stream of imu/kinect samples from stdin")
    parser.add_argument("--speed", type=float, default=1.0, metavar="X",
                        help="replay speed: 1 real time (default), 0 as fast as possible")
    parser.add_argument("--out", type=Path, default=None, metavar="FILE.csv", help="write the fused samples here (default stdout)")
    parser.add_argument("--udp", default=None, metavar="HOST:PORT", help="also send each sample as a UDP datagram")
    parser.add_argument("--status-every", type=float, default=1.0, metavar="S", help="status line period, s (0: only at the end)")
    parser.add_argument("--lsl-imu", default=None, metavar="NAME", help="LSL IMU stream (6 channels) to read (extra lsl)")
    parser.add_argument("--lsl-kinect", default=None, metavar="NAME", help="LSL Kinect stream (x, y, z, state) to read")
    parser.add_argument("--lsl-out", default=None, metavar="NAME", help="also publish the fused samples as an LSL outlet")
    parser.add_argument("--lsl-timeout", type=float, default=5.0, metavar="S",
                        help="LSL: seconds to find the streams, and of silence after which the run ends (default 5)")
    parser.add_argument("--plot", action="store_true", help="show a live plot of the fused track (matplotlib)")
    parser.add_argument("--plot-window", type=float, default=10.0, metavar="S",
                        help="with --plot: seconds of stream shown (default 10)")
    parser.add_argument("--plot-save", type=Path, default=None, metavar="PNG",
                        help="with --plot: save the plot's last state to this PNG (and a PDF beside it) when the run ends")
    parser.add_argument("--reorder-window", type=float, default=0.0, metavar="S",
                        help="hold samples this long to reorder late packets (default 0: no reordering)")
    add_fusion_arguments(parser)
    parser.set_defaults(func=run)


class Status:
    """The status line: samples/s, latency p50/p99, dropped, clock jumps (stderr)."""

    def __init__(self, every: float) -> None:
        self.every = float(every)
        self.tracker = None
        self.start = time.perf_counter()
        self.last = self.start
        self.samples = 0

    def count(self, samples) -> None:
        self.samples += len(samples)
        now = time.perf_counter()
        if self.every > 0 and now - self.last >= self.every:
            self.last = now
            self.print()

    def print(self, final: bool = False) -> None:
        if self.tracker is None:
            return
        stats = self.tracker.stats
        p50, p99 = stats.latency_percentiles()
        rate = self.samples / max(time.perf_counter() - self.start, 1e-9)
        jumps = stats.imu.clock_jumps + stats.kinect.clock_jumps + stats.clock_shifts
        retimed = f" (IMU moved back {stats.clock_shift_s:.3f} s)" if stats.clock_shifts else ""
        print(f"limbtrack live: {'done: ' if final else ''}{self.samples} samples, {rate:.0f} samples/s, latency p50 "
              f"{1e3 * p50:.1f} ms p99 {1e3 * p99:.1f} ms, dropped {stats.dropped}, clock jumps {jumps}{retimed}",
              file=sys.stderr, flush=True)


class Pacer:
    """Sleeps so that stream time advances at ``speed`` x wall time (0: no sleeping)."""

    def __init__(self, speed: float) -> None:
        if not (speed >= 0 and speed < float("inf")):
            raise ValueError(f"--speed: must be a number >= 0 (1 real time, 0 as fast as possible), got {speed}")
        self.speed = float(speed)
        self.t0: float | None = None
        self.wall0 = 0.0

    def __call__(self, t: float) -> None:
        if self.speed == 0:
            return
        if self.t0 is None:
            self.t0, self.wall0 = t, time.perf_counter()
            return
        delay = self.wall0 + (t - self.t0) / self.speed - time.perf_counter()
        if delay > 0:
            time.sleep(delay)


def open_sinks(args: argparse.Namespace) -> list:
    """The sinks the options ask for (file or stdout, and UDP)."""
    from limbtrack.evaluation.track_sinks import CsvFileSink, StreamSink, UdpSink

    from ..cli_io import check_output_file

    sinks: list = []
    if args.plot:
        from limbtrack.evaluation.track_sinks import PlotSink

        sinks.append(PlotSink(window_s=args.plot_window, save_to=args.plot_save, estimator=args.estimator))
    if args.udp is not None:
        sinks.append(UdpSink(args.udp))
    if args.lsl_out is not None:
        from limbtrack.evaluation.lsl_io import LslSink

        sinks.append(LslSink(args.lsl_out))
    if args.out is not None:
        inputs = [p for p in (args.imu, args.kinect) if p is not None]
        sinks.append(CsvFileSink(check_output_file(args.out, inputs=inputs, suffix=".csv")))
    else:
        sinks.append(StreamSink(sys.stdout))
    return sinks


def parse_line(line: str):
    """``("imu", t, acc, gyr)`` or ``("kinect", t, position, state)`` from one stdin line; None if malformed."""
    parts = [p.strip() for p in line.strip().split(",")]
    try:
        if parts[0] == "imu" and len(parts) == 8:
            v = [float(x) for x in parts[1:]]
            return "imu", v[0], v[1:4], v[4:7]
        if parts[0] == "kinect" and len(parts) == 6:
            v = [float(x) for x in parts[1:5]]
            return "kinect", v[0], v[1:4], int(parts[5])
    except ValueError:
        return None
    return None


def stream_tracker(args: argparse.Namespace, source: str):
    """The ``LiveTracker`` of a stream source (stdin or LSL): it needs a calibration file."""
    from limbtrack.sensors.calibration_file import Calibration
    from limbtrack.tracking import LiveTracker

    if args.calibration is None:
        raise ValueError(f"{source}: a live stream cannot be calibrated on the fly; give --calibration CAL.json "
                         "(write it with limbtrack calibrate on a recording of this session)")
    cal = Calibration.load(args.calibration)
    return LiveTracker(cal, estimator=args.estimator, joint=args.joint or cal.joint,
                       estimator_params=fusion_params(args, cal),
                       kinect_latency=args.kinect_latency, reorder_window=args.reorder_window,
                       rest_lookahead=args.rest_lookahead, kinect_outputs=not args.imu_rate_only)


def emitter(sinks: list, status: Status):
    """A function writing released samples to every sink and counting them."""
    def emit(samples):
        if samples:
            for sink in sinks:
                sink.write(samples)
            status.count(samples)
    return emit


def run_lsl(args: argparse.Namespace, sinks: list, status: Status) -> None:
    """The LSL source: both inlets pulled into one ``LiveTracker`` until they fall silent."""
    from limbtrack.evaluation.lsl_io import IMU_CHANNELS, KINECT_CHANNELS, open_inlet, stream_lsl

    tracker = stream_tracker(args, "--lsl-imu/--lsl-kinect")
    status.tracker = tracker
    emit = emitter(sinks, status)
    imu = open_inlet(args.lsl_imu, IMU_CHANNELS, args.lsl_timeout)
    kinect = open_inlet(args.lsl_kinect, KINECT_CHANNELS, args.lsl_timeout)
    try:
        stream_lsl(tracker, imu, kinect, emit, args.lsl_timeout)
    finally:
        emit(tracker.flush())


def run_stdin(args: argparse.Namespace, sinks: list, status: Status) -> None:
    """The line-stream source: every line pushed into one ``LiveTracker``."""
    tracker = stream_tracker(args, "--stdin")
    status.tracker = tracker
    emit = emitter(sinks, status)

    malformed = 0
    try:
        for line in sys.stdin:
            if not line.strip() or line.startswith("#"):
                continue
            parsed = parse_line(line)
            if parsed is None:
                malformed += 1
                continue
            kind, t, a, b = parsed
            emit(tracker.push_imu(t, a, b) if kind == "imu" else tracker.push_kinect(t, a, b))
    finally:
        emit(tracker.flush())
        tracker.stats.unreadable += malformed  # counted with the dropped samples


def run(args: argparse.Namespace) -> int:
    """Replay or stream, write the sinks, print the status; returns 0 (130/143 on an interrupt)."""
    from limbtrack.evaluation.fusion_runner import recording_inputs, stream_replay

    if not args.reorder_window >= 0:
        raise ValueError(f"--reorder-window: must be >= 0 s, got {args.reorder_window}")
    pacer = Pacer(args.speed)
    lsl = args.lsl_imu is not None or args.lsl_kinect is not None
    files = args.imu is not None or args.kinect is not None
    if args.imu is not None and args.kinect is None:  # formats that find their joint file (recordings.py)
        finder = RECORDING_FORMATS[args.format].find_kinect
        if finder is not None:
            args.kinect = finder(args.imu)
    if sum((args.stdin, lsl, files)) != 1:
        raise ValueError("live: give one source: --stdin, --lsl-imu and --lsl-kinect, or --imu and --kinect")
    if files and (args.imu is None or args.kinect is None):
        raise ValueError(f"live: a replay of --format {args.format} needs both --imu and --kinect")
    if lsl and (args.lsl_imu is None or args.lsl_kinect is None):
        raise ValueError("live: an LSL source needs both --lsl-imu and --lsl-kinect")
    if not args.lsl_timeout > 0:
        raise ValueError(f"--lsl-timeout: must be a positive number of seconds, got {args.lsl_timeout}")
    if args.out is not None:  # checked before any work (cli_io); open_sinks opens it once the inputs are read
        from ..cli_io import check_output_file

        check_output_file(args.out, inputs=[p for p in (args.imu, args.kinect) if p is not None], suffix=".csv")
    if args.plot_save is not None or args.plot_window != 10.0:
        if not args.plot:
            raise ValueError("--plot-save/--plot-window: only used with --plot; add --plot")
        if not args.plot_window > 0:
            raise ValueError(f"--plot-window: must be a positive number of seconds, got {args.plot_window}")
    if args.plot_save is not None:
        from ..cli_io import check_output_file

        check_output_file(args.plot_save, option="--plot-save",
                          inputs=[p for p in (args.imu, args.kinect) if p is not None], suffix=".png")
    status = Status(args.status_every)
    if not files:
        sinks = open_sinks(args)
        inputs = None
    else:
        imu, joints, joint = read_recordings(args.imu, args.kinect, args.format, args.joint)
        cal = resolve_calibration(args, imu, joints, pick_joint(joints, joint), "live")
        inputs = recording_inputs(imu, joints, cal, joint=joint, kinect_latency=args.kinect_latency)
        params = fusion_params(args, cal)
        sinks = open_sinks(args)

    def sink(samples):
        for s in sinks:
            s.write(samples)
        status.count(samples)

    try:
        if lsl:
            run_lsl(args, sinks, status)
        elif inputs is None:
            run_stdin(args, sinks, status)
        else:
            stream_replay(args.estimator, inputs, sink, before_push=pacer,
                          tracker_params={"reorder_window": args.reorder_window, "rest_lookahead": args.rest_lookahead,
                                          "kinect_outputs": not args.imu_rate_only},
                          observe=lambda tracker: setattr(status, "tracker", tracker), **params)
    except BaseException as stop:
        stop_received(stop)  # the clean-up below (a plot saved to PNG and PDF) runs to its end
        for s in sinks:
            s.close()  # the pipeline was flushed into them: complete files of what was released
        status.print(final=True)
        raise
    for s in sinks:
        s.close()
    status.print(final=True)
    return 0
