"""``limbtrack live`` over Lab Streaming Layer, inside a network namespace of its own.

The test runs one script under ``unshare -rn`` (a user and network namespace: only a loopback
of its own, brought up first) with an ``lsl_api.cfg`` that keeps discovery on the machine. The
script publishes the IMU and Kinect streams of a simulated wrist-raise as LSL outlets, runs
``limbtrack live --lsl-imu --lsl-kinect --lsl-out`` as a subprocess and reads its fused outlet.
Skipped where pylsl or user namespaces are not available.
"""

import json
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("pylsl")

from limbtrack.evaluation.cli import main  # noqa: E402
from sim_recordings import calibrate, write_recording  # noqa: E402

LSL_CFG = "[ports]\nIPv6 = disable\n[multicast]\nResolveScope = machine\n[log]\nlevel = -2\n"
SHIFT = 1000.0  # s added to every LSL time stamp (LSL reads a stamp of 0.0 as "now")


def _namespaces_work() -> bool:
    if shutil.which("unshare") is None:
        return False
    return subprocess.run(["unshare", "-rn", "true"], capture_output=True).returncode == 0


pytestmark = pytest.mark.skipif(not _namespaces_work(), reason="user network namespaces (unshare -rn) not available")

SCRIPT = textwrap.dedent('''
    import json, subprocess, sys, time
    import numpy as np, pandas as pd, pylsl
    cfg = json.loads(sys.argv[1])
    imu = pd.read_csv(cfg["imu"]); kin = pd.read_csv(cfg["kinect"]); kin = kin[kin["joint"] == "WristRight"]
    out_imu = pylsl.StreamOutlet(pylsl.StreamInfo("t-imu", "IMU", 6, 100, "double64", "t-imu"))
    out_kin = pylsl.StreamOutlet(pylsl.StreamInfo("t-kinect", "Mocap", 4, 30, "double64", "t-kinect"))
    live = subprocess.Popen([sys.executable, "-m", "limbtrack.evaluation.cli", "live", "--lsl-imu", "t-imu",
                             "--lsl-kinect", "t-kinect", "--lsl-out", "t-fused", "--calibration", cfg["cal"],
                             "--estimator", "gated-kalman", "--lsl-timeout", "4", "--status-every", "0",
                             "--out", cfg["out"]], stderr=open(cfg["out"] + ".err", "w"), text=True)
    assert out_imu.wait_for_consumers(60) and out_kin.wait_for_consumers(60)
    fused = pylsl.StreamInlet(pylsl.resolve_byprop("name", "t-fused", timeout=60)[0], max_buflen=60, recover=False)
    fused.open_stream(timeout=10)
    got = []

    def pull():  # read the fused outlet while live runs; it ends when the outlet goes away
        try:
            while True:
                chunk, stamps = fused.pull_chunk(timeout=0.5)
                got.extend([t] + list(c) for t, c in zip(stamps, chunk))
        except pylsl.LostError:
            pass

    import threading
    reader = threading.Thread(target=pull, daemon=True)
    reader.start()
    time.sleep(2.0)  # every inlet connected and subscribed before the first sample (LSL delivers from then on)
    rows = [(t + cfg["shift"], 0, [ax, ay, az, gx, gy, gz]) for t, ax, ay, az, gx, gy, gz in
            imu[["t", "ax", "ay", "az", "gx", "gy", "gz"]].itertuples(index=False)]
    rows += [(t + cfg["shift"] - cfg["offset"], 1, [x, y, z, s]) for t, x, y, z, s in
             kin[["t", "x", "y", "z", "state"]].itertuples(index=False)]
    rows.sort(key=lambda r: (r[0], r[1]))
    for n, (t, kind, values) in enumerate(rows):
        (out_imu if kind == 0 else out_kin).push_sample(values, t + (cfg["offset"] if kind == 1 else 0.0))
        if n % 20 == 0:
            time.sleep(0.01)  # about 10x real time
    live.wait(timeout=120)
    reader.join(timeout=10)
    err = open(cfg["out"] + ".err").read()
    print(json.dumps({"rc": live.returncode, "err": err, "fused": got}), flush=True)
    import os
    os._exit(0)  # liblsl's threads may otherwise hold the interpreter at exit
''')


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    d = tmp_path_factory.mktemp("lsl")
    write_recording(d, "wrist-raise", 0)
    calibrate(d)
    (d / "lsl_api.cfg").write_text(LSL_CFG)
    (d / "run.py").write_text(SCRIPT)
    return d


def test_live_over_lsl_follows_the_replay(session):
    d = session
    cal = json.loads((d / "cal.json").read_text())
    cfg = {"imu": str(d / "imu.csv"), "kinect": str(d / "kinect.csv"), "cal": str(d / "cal.json"),
           "out": str(d / "lsl.csv"), "shift": SHIFT, "offset": cal["offset_s"]}
    cmd = f"ip link set lo up && LSLAPICFG={d / 'lsl_api.cfg'} {sys.executable} {d / 'run.py'} '{json.dumps(cfg)}'"
    proc = subprocess.run(["unshare", "-rn", "sh", "-c", cmd], capture_output=True, text=True, timeout=200)
    assert proc.returncode == 0, proc.stderr[-2000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["rc"] == 0, result["err"][-2000:]
    assert main(["fuse", "--estimator", "gated-kalman", "--imu", str(d / "imu.csv"), "--kinect", str(d / "kinect.csv"),
                 "--calibration", str(d / "cal.json"), "--out", str(d / "ref.csv")]) == 0
    ref = pd.read_csv(d / "ref.csv")
    streamed = pd.read_csv(d / "lsl.csv")
    assert len(streamed) == len(ref)
    # the LSL stamps carry SHIFT s more: 1000.xxxxx written with the CSV's 9 significant digits keeps
    # 10 µs (the tolerance on t); the positions agree to float rounding (1 µm)
    np.testing.assert_allclose(streamed["t"] - SHIFT, ref["t"], atol=1e-5)
    np.testing.assert_allclose(streamed[["x", "y", "z"]], ref[["x", "y", "z"]], atol=1e-6)
    fused = np.array(result["fused"])
    assert fused.shape == (len(ref), 8)  # the outlet: stamp, x, y, z, sx, sy, sz, source code
    np.testing.assert_allclose(fused[:, 0] - SHIFT, ref["t"], atol=1e-6)
    np.testing.assert_allclose(fused[:, 1:4], ref[["x", "y", "z"]], atol=1e-6)
