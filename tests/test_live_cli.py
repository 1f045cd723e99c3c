"""``limbtrack live``: the same bytes as ``fuse`` with one calibration, harness == CLI, UDP, stdin, Ctrl-C."""

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from limbtrack.evaluation.cli import main
from limbtrack.evaluation.fusion_runner import camera_frame_inputs, recording_inputs, replay, stream_replay
from limbtrack.evaluation.track_sinks import HEADER, track_row
from limbtrack.sensors import read_csv
from limbtrack.sensors.calibration_file import Calibration
from limbtrack.sensors.orientation import earth_frame_imu

from sim_recordings import calibrate, write_recording


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """A simulated wrist-raise (IMU and Kinect CSV) and its calibration file."""
    d = tmp_path_factory.mktemp("live")
    write_recording(d, "wrist-raise", 0)
    calibrate(d)
    return d


def _files(d, estimator="gated-kalman"):
    """The replay options; the estimator pinned (a test of the pipeline, not of the default estimator)."""
    return ["--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"), "--calibration", str(d / "cal.json"),
            "--estimator", estimator]


@pytest.mark.parametrize("estimator", ["gated-kalman", "confidence", "robust"])
def test_live_at_speed_0_writes_what_fuse_writes(session, estimator):
    # robust: the CLI default, built with the calibration file's rotation uncertainty as its prior
    # (fuse.fusion_params) on both paths
    d = session
    assert main(["fuse", *_files(d, estimator), "--out", str(d / f"fuse-{estimator}.csv")]) == 0
    assert main(["live", *_files(d, estimator), "--speed", "0", "--status-every", "0",
                 "--out", str(d / f"live-{estimator}.csv")]) == 0
    fused = (d / f"fuse-{estimator}.csv").read_bytes()
    assert fused == (d / f"live-{estimator}.csv").read_bytes()
    assert fused.startswith((HEADER + "\n").encode()) and fused.count(b"\n") > 400


def test_the_kinect_frame_rows_come_between_fuses_imu_rate_rows(session):
    """By default fuse and live write a row per Kinect frame at its arrival between the IMU-rate
    rows; those rows are byte for byte the ones of --imu-rate-only, in fuse and in live."""
    d = session
    assert main(["fuse", *_files(d), "--imu-rate-only", "--out", str(d / "fuse-grid.csv")]) == 0
    assert main(["live", *_files(d), "--speed", "0", "--status-every", "0", "--imu-rate-only",
                 "--out", str(d / "live-grid.csv")]) == 0
    assert main(["live", *_files(d), "--speed", "0", "--status-every", "0", "--out", str(d / "live-eager.csv")]) == 0
    assert (d / "fuse-grid.csv").read_bytes() == (d / "live-grid.csv").read_bytes()
    fused = (d / "fuse-grid.csv").read_text().splitlines()
    eager = (d / "live-eager.csv").read_text().splitlines()
    assert eager[0] == fused[0] == HEADER
    kept = set(fused[1:])
    assert [row for row in eager[1:] if row in kept] == fused[1:]
    kinect_t = pd.read_csv(d / "kinect.csv")["t"].drop_duplicates()
    assert len(eager) - len(fused) > 0.8 * kinect_t.size  # one row per frame (but the start-up's and coincident ones)
    times = [float(row.split(",")[0]) for row in eager[1:]]
    assert times == sorted(times)


def test_the_harness_path_gives_the_cli_bytes(session):
    # the harness builds its inputs with camera_frame_inputs (offline earth frame beside the raw
    # readings) and replays them; the CLI builds them from the files and the calibration: the
    # pipeline sees the same samples, so the rows are the same bytes
    d = session
    cal = Calibration.load(d / "cal.json")
    imu, joints = read_csv(d / "imu.csv"), read_csv(d / "kinect.csv")
    earth = earth_frame_imu(imu)
    earth = replace(earth, t=earth.t + cal.offset)
    inputs = camera_frame_inputs(earth, joints, rotation=cal.rotation, recording=imu, causal_orientation=True,
                                 gyro_bias=cal.gyro_bias)
    run = replay("gated-kalman", inputs)
    from limbtrack.tracking import FusedSample

    rows = [track_row(FusedSample(t, p, c, s)) for t, p, c, s in
            zip(run.trajectory.t, run.trajectory.pos, run.trajectory.cov, run.trajectory.source)]
    assert main(["fuse", *_files(d), "--out", str(d / "cli.csv")]) == 0
    assert (d / "cli.csv").read_text().splitlines() == [HEADER] + rows


def test_the_live_replay_streams_replays_samples_and_keeps_none(session):
    # limbtrack live's driver (stream_replay) hands every sample to its sink and keeps neither the
    # outputs nor a record per Kinect frame (memory bounded over a long recording); replay (fuse,
    # the harness) keeps both: the same samples, value for value
    d = session
    cal = Calibration.load(d / "cal.json")
    inputs = recording_inputs(read_csv(d / "imu.csv"), read_csv(d / "kinect.csv"), cal)
    streamed: list = []
    tracker = stream_replay("gated-kalman", inputs, streamed.extend)
    run = replay("gated-kalman", inputs)
    assert tracker.kinect_records == [] and tracker.decision_times == []
    assert len(run.tracker.kinect_records) > 100 and tracker.stats.outputs == len(streamed) == len(run.trajectory)
    assert [s.t for s in streamed] == run.trajectory.t.tolist()
    assert np.array_equal(np.array([s.position for s in streamed]), run.trajectory.pos)
    assert np.array_equal(np.array([s.cov for s in streamed]), run.trajectory.cov)


def test_udp_datagrams_on_loopback(session):
    d = session
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    # --speed 0 sends the run's ~650 datagrams in a burst while this thread shares the GIL with the
    # sender: with the default 208 KiB receive buffer (about 1 KiB of kernel memory per datagram)
    # the kernel dropped 24 of them under load (counted in /proc/net/snmp as UDP RcvbufErrors); 4 MiB
    # (the machine's rmem_max) holds the whole run
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(2.0)
    port = rx.getsockname()[1]
    got: list[bytes] = []

    def receive():
        try:
            while True:
                got.append(rx.recv(4096))
        except OSError:
            pass

    thread = threading.Thread(target=receive)
    thread.start()
    assert main(["live", *_files(d), "--speed", "0", "--status-every", "0", "--udp", f"127.0.0.1:{port}",
                 "--out", str(d / "udp.csv")]) == 0
    thread.join()
    rx.close()
    lines = (d / "udp.csv").read_text().splitlines()[1:]
    assert [g.decode() for g in got] == lines  # every sample, in order, one datagram each (loopback drops none)


def test_bad_udp_address(session, capsys):
    rc = main(["live", *_files(session), "--speed", "0", "--udp", "nowhere", "--out", str(session / "x.csv")])
    assert rc == 2 and "HOST:PORT" in capsys.readouterr().err


def _stdin_lines(d, cal):
    imu = pd.read_csv(d / "imu.csv")
    kin = pd.read_csv(d / "kinect.csv")
    kin = kin[kin["joint"] == "WristRight"]
    rows = [(t - 0.0, 0, f"imu,{t!r},{ax!r},{ay!r},{az!r},{gx!r},{gy!r},{gz!r}")
            for t, ax, ay, az, gx, gy, gz in imu[["t", "ax", "ay", "az", "gx", "gy", "gz"]].itertuples(index=False)]
    rows += [(t - cal.offset, 1, f"kinect,{t!r},{x!r},{y!r},{z!r},{int(s)}")
             for t, x, y, z, s in kin[["t", "x", "y", "z", "state"]].itertuples(index=False)]
    rows.sort(key=lambda r: (r[0], r[1]))
    return "\n".join(r[2] for r in rows) + "\nnot,a,sample\n"


def test_a_stdin_line_stream_follows_the_replay(session):
    d = session
    cal = Calibration.load(d / "cal.json")
    proc = subprocess.run([sys.executable, "-m", "limbtrack.evaluation.cli", "live", "--stdin", "--calibration",
                           str(d / "cal.json"), "--status-every", "0", "--estimator", "gated-kalman"],
                          input=_stdin_lines(d, cal), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    streamed = pd.read_csv(pd.io.common.StringIO(proc.stdout))
    main(["fuse", *_files(d), "--out", str(d / "ref.csv")])
    ref = pd.read_csv(d / "ref.csv")
    assert list(streamed.columns) == list(ref.columns) and len(streamed) == len(ref)
    # the stream's IMU stamps go through the calibration's offset inside the tracker (the replay adds
    # it up front), so times and positions agree to float rounding, not bit for bit: 1 µs, 1 µm
    np.testing.assert_allclose(streamed["t"], ref["t"], atol=1e-6)
    np.testing.assert_allclose(streamed[["x", "y", "z"]], ref[["x", "y", "z"]], atol=1e-6)
    assert "dropped 1" in proc.stderr  # the malformed line, counted


def test_ctrl_c_flushes_and_closes_the_output(session):
    d = session
    out = d / "interrupted.csv"
    proc = subprocess.Popen([sys.executable, "-m", "limbtrack.evaluation.cli", "live", *_files(d), "--speed", "1",
                             "--status-every", "0", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not any(p.startswith(".interrupted") for p in os.listdir(d)):
        time.sleep(0.05)  # start-up (imports, reading): the sink's temporary file appears when replay begins
    time.sleep(1.5)  # about 1.5 s of the 5 s recording replayed in real time
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    frame = pd.read_csv(out)  # a complete CSV: header, whole rows
    assert main(["fuse", *_files(d), "--out", str(d / "full.csv")]) == 0
    full = pd.read_csv(d / "full.csv")
    assert 0 < len(frame) < len(full) and frame.notna().all().all()
    n = len(frame)
    # what was released before the interrupt equals the full run, except the flushed tail (the
    # rest detector's 0.53 s, 53 samples, decided with its end-of-stream rule)
    pd.testing.assert_frame_equal(frame.iloc[: n - 60], full.iloc[: n - 60])
    leftovers = [p for p in os.listdir(d) if p.startswith(".interrupted")]
    assert leftovers == [] and "interrupted" in err


if __name__ == "__main__":
    sys.exit(pytest.main([__file__]))


def test_live_finds_the_utd_mhad_skeleton_and_writes_what_fuse_writes(tmp_path):
    # a flagged calibration file of the trial (3-5 s cannot guarantee 5 deg, so fuse's own
    # auto calibration refuses; limbtrack calibrate writes it with the flags), then fuse and live
    # (without --kinect: found beside the inertial file) on it, with the utd-mhad noise profile
    from limbtrack.sensors.loaders.utd_mhad import utd_mhad_paths

    paths = utd_mhad_paths("a9_s1_t1")
    cal = tmp_path / "cal.json"
    assert main(["calibrate", "--imu", str(paths.inertial), "--format", "utd-mhad", "--out", str(cal)]) == 0
    assert main(["fuse", "--imu", str(paths.inertial), "--format", "utd-mhad", "--calibration", str(cal),
                 "--out", str(tmp_path / "fuse.csv")]) == 0
    assert main(["live", "--imu", str(paths.inertial), "--format", "utd-mhad", "--calibration", str(cal),
                 "--speed", "0", "--status-every", "0", "--out", str(tmp_path / "live.csv")]) == 0
    assert (tmp_path / "live.csv").read_bytes() == (tmp_path / "fuse.csv").read_bytes()
    assert len(read_csv(tmp_path / "fuse.csv").t) > 100
