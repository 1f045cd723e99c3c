"""Live pipeline benchmark (issue 14): per-sample cost, latency, real-time factor, memory.

Run:  python benchmarks/live.py [--seconds 60] [--hours 1.0] [--depth-seconds 10] [--skip-startup] [--skip-floor]
      [--stages]

The stream is synthetic and procedural (so an hour needs no file): a wrist at rest 1 s, then a
2 s reach of 0.3 m and back, repeated; the IMU sees gravity plus the linear acceleration plus
white noise (BMI160-like, 0.02 m/s², 0.002 rad/s), the Kinect the position plus 5 mm noise at
30 Hz, always tracked. The pipeline's cost does not depend on the motion's realism.

1. Cost and real-time factor, skeleton path, IMU at 100, 200 and 1000 Hz with Kinect at 30 Hz:
   CPU time of every push over ``--seconds`` of stream; µs per IMU sample; real-time factor =
   stream seconds / CPU seconds. Anchor, timed in the same run on the same samples: the
   estimator alone (``GatedKalman``: one predict per IMU sample, one update per Kinect frame),
   so the ratio shows what the pipeline (guards, rest detector, AHRS, ZUPT track, queues) adds.
2. Latency of a Kinect frame, from its push to its fused output: the compute (wall time of its
   own processing, p50/p99/max) and the stream wait. By default (``kinect_outputs=True``) each
   frame is fused at arrival and releases an output of its own: no wait. Beside it the same stream
   with ``kinect_outputs=False`` (outputs at the IMU rate only: the frame waits for the next IMU
   sample, whose output carries it). And of an IMU sample: the wall time of a ``push_imu`` call.
3. Depth path: a rendered 512x424 frame (``sensors.depth_sim``) pushed with ``push_depth``
   (repair ``improved`` + lift + update) at 30 Hz with the IMU at 100 Hz: per-frame cost
   p50/p99/max and the real-time factor, after one frame pushed into another tracker (the depth
   modules are imported, and their numba kernels loaded, at the first ``push_depth``: its cost is
   printed apart).
4. Start-up: ``limbtrack live --speed 0`` as a subprocess on a 3-minute CSV recording (IMU
   100 Hz, Kinect 30 Hz) with a calibration file, with the CLI's default estimator (robust) and
   with gated-kalman: wall time including interpreter start-up and imports, beside ``python -c
   pass``, ``python -c "import limbtrack.tracking"`` and ``python -c "import filterpy"`` (the
   import every filterpy ``KalmanFilter`` subclass pays) in the same run, and which of numba,
   OpenCV, matplotlib and pandas the live command's modules import (no numba cache is involved
   when numba is not imported). The same command on the recording's first 10 s splits the CPU
   time into start-up and cost per IMU sample.
5. Memory over ``--hours`` of stream (RSS from /proc/self/statm, after 5 stream minutes and at the
   end): growth per hour of stream.
6. The floor (``--skip-floor`` leaves it out): the least any filterpy-based pipeline can take for
   section 4's 3-minute stream (18000 IMU samples at 100 Hz, 5400 Kinect frames at 30 Hz), each
   in a fresh subprocess, the best of three: (a) ``python -c pass``; (b) ``import numpy; from
   filterpy.kalman import KalmanFilter``; (c) (b) plus a bare ``KalmanFilter`` of
   ``RobustFusion``'s state size (``dim_x``, ``dim_z=3``) doing one ``predict(u)`` per IMU sample
   and one ``update(z)`` per Kinect frame, in time order, on the stream's samples (read from one
   ``.npz``). Wall and CPU time, real-time factor 180 s / time, and what (c) leaves per IMU sample
   for everything else (reading, AHRS, rest and fault detection, writing) within the 100x budget.

``--stages``: where the cost per IMU sample goes, skeleton path, 100 Hz: the replay of ``--seconds``
of stream under ``cProfile``, each stage's inclusive time as a share of the whole (the profiler's
own overhead inflates every call alike, so the shares, not the times, are the figure); then, without
the profiler, the parts alone on the same samples (rest detector, IMU fault detector, IMU stage,
each estimator) and the tracker with robust, the CLI's default, with and without its fault detector.

Targets (issue 14): Kinect-to-output p99 <= 2 ms (skeleton) and <= 8 ms (depth), 100 Hz IMU,
30 Hz Kinect, one core; replay real-time factor >= 100x including start-up on a 3-minute
recording; memory growth < 1 MB per hour.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from limbtrack.estimators import GatedKalman  # noqa: E402
from limbtrack.sensors.calibration_file import Calibration  # noqa: E402
from limbtrack.tracking import LiveTracker  # noqa: E402

G = 9.80665
P0 = np.array([0.1, 0.2, 2.0])
CYCLE = 5.0  # s: 1 s rest, 2 s reach out, 2 s back


def wrist(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position (N, 3) m, linear acceleration (N, 3) m/s²) of the synthetic reach, camera-like axes."""
    ph = np.mod(t, CYCLE) - 1.0
    moving = (ph > 0) & (ph < 4.0)
    s = np.where(moving, 0.5 * (1 - np.cos(np.pi * ph / 2.0)), 0.0)  # out and back: 0 -> 1 -> 0 over 4 s
    s = np.where(moving & (ph > 2.0), 0.5 * (1 - np.cos(np.pi * (4.0 - ph) / 2.0)), s)
    acc = np.where(moving, 0.5 * (np.pi / 2.0) ** 2 * np.cos(np.pi * ph / 2.0), 0.0)
    pos = P0 + 0.3 * s[:, None] * np.array([1.0, 0.0, 0.0])
    return pos, 0.3 * acc[:, None] * np.array([1.0, 0.0, 0.0])


def events(t0: float, t1: float, imu_fs: float, kinect_fs: float, rng: np.random.Generator):
    """The samples of [t0, t1) merged in time order: (t, kind 0 IMU / 1 Kinect, a, b)."""
    ti = np.arange(np.ceil(t0 * imu_fs), np.ceil(t1 * imu_fs)) / imu_fs
    tk = np.arange(np.ceil(t0 * kinect_fs), np.ceil(t1 * kinect_fs)) / kinect_fs + 1e-4
    _, lin = wrist(ti)
    acc = lin + [0.0, 0.0, G] + rng.normal(0, 0.02, (ti.size, 3))
    gyr = rng.normal(0, 0.002, (ti.size, 3))
    pos = wrist(tk)[0] + rng.normal(0, 0.005, (tk.size, 3))
    out = [(t, 0, a, w) for t, a, w in zip(ti, acc, gyr)] + [(t, 1, p, 2) for t, p in zip(tk, pos)]
    out.sort(key=lambda e: (e[0], e[1]))
    return out


def push_all(tracker: LiveTracker, evs, imu_walls: list | None = None) -> int:
    n = 0
    for t, kind, a, b in evs:
        if kind == 0:
            if imu_walls is not None:
                start = time.perf_counter()
                n += len(tracker.push_imu(t, a, b))
                imu_walls.append(time.perf_counter() - start)
            else:
                n += len(tracker.push_imu(t, a, b))
        else:
            n += len(tracker.push_kinect(t, a, b))
    return n


def estimator_alone(evs, imu_fs: float, cls: type = GatedKalman) -> float:
    """CPU s of the anchor: ``cls`` (default GatedKalman) predict per IMU sample, update per Kinect frame."""
    kf = cls(dt=1.0 / imu_fs, x0=P0)
    start = time.process_time()
    t_prev = None
    for t, kind, a, b in evs:
        if kind == 0:
            if t_prev is not None:
                kf.predict(u=a - [0.0, 0.0, G], dt=t - t_prev)
            t_prev = t
        else:
            kf.update(a, state=2)
    return time.process_time() - start


def cost_and_rtf(seconds: float) -> None:
    print(f"\n### 1. Cost and real-time factor, skeleton path ({seconds:g} s of stream, Kinect 30 Hz, CPU time)")
    print(f"{'IMU Hz':>7}{'us/IMU sample':>15}{'RTF':>9}{'anchor us':>11}{'x anchor':>10}")
    warm = LiveTracker(Calibration.given(fs=100.0))  # first calls (imports done inside, caches) before timing
    push_all(warm, events(0.0, 2.0, 100.0, 30.0, np.random.default_rng(0)))
    for fs in (100.0, 200.0, 1000.0):
        evs = events(0.0, seconds, fs, 30.0, np.random.default_rng(1))
        n_imu = sum(1 for e in evs if e[1] == 0)
        tracker = LiveTracker(Calibration.given(fs=fs))
        start = time.process_time()
        push_all(tracker, evs)
        tracker.flush()
        cpu = time.process_time() - start
        anchor = estimator_alone(evs, fs)
        print(f"{fs:>7.0f}{1e6 * cpu / n_imu:>15.1f}{seconds / cpu:>8.0f}x{1e6 * anchor / n_imu:>11.1f}{cpu / anchor:>9.2f}x")


STAGES = {
    "stream guards": ("stream_guard.py", "push"),
    "sample checks (LiveTracker)": ("live_tracker.py", "_imu_sample"),
    "IMU fault detector": ("imu_faults.py", "push"),
    "rest detector": ("zero_velocity.py", "update"),
    "AHRS + gravity removal": ("imu_stage.py", "_orientation_step"),
    "ZUPT track": ("zupt.py", "step"),
    "estimator, IMU steps (driver + predict)": ("estimator_drivers.py", "imu"),
    "estimator, Kinect frames (driver + update)": ("estimator_drivers.py", "kinect"),
    "outputs (FusedSample)": ("live_tracker.py", "_output"),
}
"""Stage -> (file, function) whose inclusive profiled time is the stage's cost (``--stages``)."""


def stages(seconds: float) -> None:
    import cProfile
    import pstats

    print(f"\n### Where the cost goes: skeleton path, IMU 100 Hz, Kinect 30 Hz, {seconds:g} s, gated-kalman (cProfile shares)")
    evs = events(0.0, seconds, 100.0, 30.0, np.random.default_rng(1))
    tracker = LiveTracker(Calibration.given(fs=100.0))
    prof = cProfile.Profile()
    prof.runcall(push_all, tracker, evs)
    stats = pstats.Stats(prof).stats
    total = sum(v[2] for v in stats.values())  # every function's own time
    for stage, (file, func) in STAGES.items():
        cum = sum(v[3] for (f, _, name), v in stats.items() if f.endswith(file) and name == func)
        print(f"{stage:<45}{100 * cum / total:>6.1f} %")
    print("(the rest: the tracker's and the IMU stage's own bookkeeping, queues and the push calls)")


class TrustEverySample:
    """An IMU fault detector that trusts every sample (the tracker's ``fault_detector``), for timing."""

    def push(self, t: float, acc, gyr) -> bool:
        return True


def per_imu_sample(make, run, n_imu: int) -> float:
    """CPU µs per IMU sample of ``run(make())``, the object made untimed (the best of three, each on a new one)."""
    best = np.inf
    for _ in range(3):
        obj = make()
        start = time.process_time()
        run(obj)
        best = min(best, time.process_time() - start)
    return 1e6 * best / n_imu


def components(seconds: float) -> None:
    """Under ``--stages``: the pipeline's parts timed alone on the same 100 Hz stream, and the tracker
    with robust (the CLI default) with and without its IMU fault detector."""
    from limbtrack.preprocessing.imu_faults import ImuFaultDetector
    from limbtrack.preprocessing.zero_velocity import ZeroLagRestDetector
    from limbtrack.tracking import ESTIMATORS, CausalImuStage

    print(f"\n### The parts alone: IMU 100 Hz, Kinect 30 Hz, {seconds:g} s (CPU µs per IMU sample, best of 3)")
    evs = events(0.0, seconds, 100.0, 30.0, np.random.default_rng(1))
    imu = [(t, a, w) for t, kind, a, w in evs if kind == 0]
    n = len(imu)
    parts = {
        "rest detector (ZeroLagRestDetector.update)":
            (lambda: ZeroLagRestDetector(100.0), lambda d: [d.update(a, w) for _, a, w in imu]),
        "IMU fault detector (ImuFaultDetector.push)":
            (lambda: ImuFaultDetector(100.0), lambda f: [f.push(t, a, w) for t, a, w in imu]),
        "IMU stage (CausalImuStage.push: rest detector, AHRS, gravity, ZUPT)":
            (lambda: CausalImuStage(100.0), lambda st: [st.push(t, a, w) for t, a, w in imu]),
        "tracker, robust":
            (lambda: LiveTracker(Calibration.given(fs=100.0), estimator="robust"), lambda tr: push_all(tr, evs)),
        "tracker, robust, every sample trusted (no fault detector)":
            (lambda: LiveTracker(Calibration.given(fs=100.0), estimator="robust", fault_detector=TrustEverySample()),
             lambda tr: push_all(tr, evs)),
    }
    for label, (make, run) in parts.items():
        print(f"{label:<72}{per_imu_sample(make, run, n):>7.1f}")
    for name in ("gated-kalman", "robust"):
        print(f"{'estimator alone, ' + name + ' (predict per IMU sample, update per frame)':<72}"
              f"{1e6 * min(estimator_alone(evs, 100.0, ESTIMATORS.cls(name)) for _ in range(3)) / n:>7.1f}")


def latency(seconds: float) -> tuple[float, float, float]:
    print(f"\n### 2. Latency, skeleton path (IMU 100 Hz, Kinect 30 Hz, {seconds:g} s)")
    evs = events(0.0, seconds, 100.0, 30.0, np.random.default_rng(2))
    tracker = LiveTracker(Calibration.given(fs=100.0), record_kinect=True, kinect_outputs=False)
    imu_walls: list[float] = []
    push_all(tracker, evs, imu_walls)
    compute = np.array([r.compute for r in tracker.kinect_records])
    wait = np.array([r.wait for r in tracker.kinect_records])
    p = lambda x, q: float(np.percentile(x, q))
    print(f"Kinect frame compute: p50 {1e3 * p(compute, 50):.3f} ms, p99 {1e3 * p(compute, 99):.3f} ms, "
          f"max {1e3 * compute.max():.3f} ms")
    print(f"kinect_outputs=False (IMU-rate outputs only): Kinect frame compute as above; stream wait "
          f"(rest detector delay {tracker.delay_s:.2f} s, then the next IMU sample): p50 {1e3 * p(wait, 50):.1f} ms, "
          f"p99 {1e3 * p(wait, 99):.1f} ms; total p99 {1e3 * p(wait + compute, 99):.1f} ms")
    w = np.array(imu_walls)
    print(f"push_imu call (an IMU sample in, its step out {tracker.delay_s:.2f} s of stream later): p50 "
          f"{1e3 * p(w, 50):.3f} ms, p99 {1e3 * p(w, 99):.3f} ms, max {1e3 * w.max():.3f} ms")
    eager = LiveTracker(Calibration.given(fs=100.0), record_kinect=True)  # the default: kinect_outputs=True
    push_all(eager, evs)
    e_wait = np.array([r.wait for r in eager.kinect_records])
    e_total = e_wait + np.array([r.compute for r in eager.kinect_records])
    print(f"default (kinect_outputs=True: each frame fused at arrival with an output of its own): stream wait p99 "
          f"{1e3 * p(e_wait, 99):.1f} ms; total p50 {1e3 * p(e_total, 50):.3f} ms, p99 {1e3 * p(e_total, 99):.3f} ms, "
          f"max {1e3 * e_total.max():.3f} ms")
    return p(compute, 99), p(wait + compute, 99), p(e_total, 99)


def depth_path(seconds: float) -> float:
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors.camera import KINECT_V2_DEPTH, project
    from limbtrack.sensors.depth_sim import render_depth_frame

    print(f"\n### 3. Depth path: 512x424 repair (improved) + lift + update at 30 Hz, IMU 100 Hz, {seconds:g} s")
    sc = make_scenario("wrist-raise", 0)
    names = tuple(sc.motion.joints)
    frame = render_depth_frame({j: np.asarray(sc.motion.joints[j])[1500] for j in names}, seed=0)
    uv = np.array([project(frame.joints_cam[j], KINECT_V2_DEPTH) for j in names])
    warm = LiveTracker(Calibration.given(fs=100.0), joints=names)  # the depth modules' first call, timed apart
    s = time.perf_counter()
    warm.push_depth(0.0, frame.observed, uv)
    first = time.perf_counter() - s
    tracker = LiveTracker(Calibration.given(fs=100.0), joints=names)
    evs = events(0.0, seconds, 100.0, 30.0, np.random.default_rng(3))
    costs = []
    start_cpu = time.process_time()
    for t, kind, a, b in evs:
        if kind == 0:
            tracker.push_imu(t, a, b)
        else:
            s = time.perf_counter()
            tracker.push_depth(t, frame.observed, uv)
            costs.append(time.perf_counter() - s)
    cpu = time.process_time() - start_cpu
    c = np.array(costs)
    print(f"push_depth (repair + lift + queue/update): p50 {1e3 * np.percentile(c, 50):.2f} ms, p99 "
          f"{1e3 * np.percentile(c, 99):.2f} ms, max {1e3 * c.max():.2f} ms over {c.size} frames "
          f"({tracker.stats.depth_rejected} rejected); real-time factor {seconds / cpu:.1f}x (CPU); before them, "
          f"a tracker's first push_depth in this process (the depth modules imported and their numba kernels "
          f"loaded on first use) {1e3 * first:.0f} ms")
    return float(np.percentile(c, 99))


def write_recording(d: Path, seconds: float, rng: np.random.Generator) -> tuple[Path, Path]:
    """The synthetic reach as CSV recordings in ``d``: IMU 100 Hz (imu_<seconds>.csv), Kinect 30 Hz
    (kinect_<seconds>.csv, WristRight tracked); returns their paths."""
    from limbtrack.sensors import ImuRecording, JointStream, write_csv

    ti = np.arange(int(seconds * 100)) / 100.0
    tk = np.arange(int(seconds * 30)) / 30.0 + 1e-4
    _, lin = wrist(ti)
    imu, kinect = d / f"imu_{seconds:g}.csv", d / f"kinect_{seconds:g}.csv"
    write_csv(ImuRecording(t=ti, acc=lin + [0.0, 0.0, G] + rng.normal(0, 0.02, (ti.size, 3)),
                           gyr=rng.normal(0, 0.002, (ti.size, 3)), name="imu"), imu)
    pos = wrist(tk)[0] + rng.normal(0, 0.005, (tk.size, 3))
    write_csv(JointStream(t=tk, positions=pos[:, None, :], joints=("WristRight",),
                          state=np.full((tk.size, 1), 2)), kinect)
    return imu, kinect


def timed_run(cmd: list[str]) -> tuple[float, float]:
    """(wall s, CPU s) of one run of ``cmd`` to its exit; the CPU is user + sys from the children's rusage."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return elapsed, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def startup(minutes: float = 3.0, short_s: float = 10.0) -> dict[str, float]:
    """Section 4: real-time factors of ``limbtrack live --speed 0`` including start-up, by estimator.

    The same command on the recording's first ``short_s`` s splits the time into start-up (the
    interpreter, imports, reading and calibrating: the short run less its samples) and the cost per
    IMU sample (the two runs' difference over their samples' difference, Kinect frames included)."""
    print(f"\n### 4. Start-up included: limbtrack live --speed 0 on a {minutes:g}-minute CSV recording (wall time)")
    seconds = 60.0 * minutes
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        long_files = write_recording(d, seconds, np.random.default_rng(4))
        short_files = write_recording(d, short_s, np.random.default_rng(4))  # the same reach, its first short_s s
        Calibration.given(fs=100.0).save(d / "cal.json")
        t_pass = timed_run([sys.executable, "-c", "pass"])[0]
        t_import = timed_run([sys.executable, "-c", "import limbtrack.tracking"])[0]
        t_filterpy = timed_run([sys.executable, "-c", "import filterpy"])[0]
        probe = ("import sys, limbtrack.tracking, limbtrack.evaluation.commands.live, limbtrack.evaluation.fusion_runner; "
                 "print(' '.join(m for m in ('numba', 'cv2', 'matplotlib', 'pandas') if m in sys.modules) or 'none')")
        imported = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True).stdout.strip()

        def live(files: tuple[Path, Path], estimator: str) -> tuple[float, float]:
            return timed_run([sys.executable, "-m", "limbtrack.evaluation.cli", "live", "--imu", str(files[0]), "--kinect",
                              str(files[1]), "--calibration", str(d / "cal.json"), "--speed", "0", "--status-every", "0",
                              "--estimator", estimator, "--out", str(d / "out.csv")])

        rtf = {}
        for estimator in ("robust", "gated-kalman"):
            t_live, cpu_live = live(long_files, estimator)
            t_short, cpu_short = live(short_files, estimator)
            per_sample = (cpu_live - cpu_short) / (100.0 * (seconds - short_s))  # CPU s per IMU sample
            rtf[estimator] = seconds / t_live
            print(f"live --estimator {estimator}: {t_live:.2f} s wall -> real-time factor {rtf[estimator]:.0f}x "
                  f"({seconds:g} s of recording); its CPU time {cpu_live:.2f} s -> {seconds / cpu_live:.0f}x "
                  f"(wall exceeds CPU when other jobs hold the cores)")
            print(f"  split: start-up {cpu_short - 100.0 * short_s * per_sample:.2f} s CPU (the {short_s:g}-s "
                  f"recording's run, {cpu_short:.2f} s, less its samples), {1e6 * per_sample:.0f} µs CPU per IMU "
                  f"sample with its Kinect share ({per_sample * 100.0 * seconds:.2f} s for the recording)")
    print(f"python -c pass {t_pass:.2f} s; import limbtrack.tracking {t_import:.2f} s, of which filterpy's own "
          f"import (python -c 'import filterpy': every module of the package, scipy.stats, scipy.linalg and "
          f"scipy.ndimage included) {t_filterpy:.2f} s; of numba, cv2, matplotlib, pandas the live command imports: "
          f"{imported}; 100x needs <= {seconds / 100:.1f} s in all")
    return rtf


FLOOR_FILTER = """
import sys
import numpy as np
from filterpy.kalman import KalmanFilter

data = np.load(sys.argv[1])
u, z, kinds = data["u"][:, :, None], data["z"][:, :, None], data["kinds"].tolist()  # (N, 3, 1), (M, 3, 1)
dim_x, dt = int(sys.argv[2]), 0.01
kf = KalmanFilter(dim_x=dim_x, dim_z=3)
kf.F = np.eye(dim_x)
kf.F[0:3, 3:6] = dt * np.eye(3)  # position <- velocity
kf.B = np.zeros((dim_x, 3))
kf.B[0:3], kf.B[3:6] = 0.5 * dt * dt * np.eye(3), dt * np.eye(3)  # position, velocity <- acceleration
kf.H = np.zeros((3, dim_x))
kf.H[:, 0:3] = np.eye(3)
kf.Q, kf.R, kf.P = 1e-6 * np.eye(dim_x), 0.006 ** 2 * np.eye(3), 0.01 * np.eye(dim_x)
kf.x = np.zeros((dim_x, 1))
kf.x[0:3] = z[0]
i = j = 0
for kind in kinds:
    if kind == 0:
        kf.predict(u=u[i])
        i += 1
    else:
        kf.update(z[j])
        j += 1
assert i == u.shape[0] and j == z.shape[0] and np.all(np.isfinite(kf.x))
"""
"""Floor run (c): a bare filterpy ``KalmanFilter`` over the stream; argv: the ``.npz`` (u (N, 3) m/s²,
z (M, 3) m, kinds (N + M,) 0 IMU / 1 Kinect in time order) and dim_x."""


def floor(minutes: float = 3.0, repeats: int = 3) -> dict[str, tuple[float, float]]:
    """Section 6: (wall s, CPU s) of the floor runs (a), (b), (c), each the best of ``repeats`` fresh
    subprocesses (module docstring); prints them with the real-time factors and what is left."""
    from limbtrack.estimators import RobustFusion

    seconds = 60.0 * minutes
    dim_x = RobustFusion(dt=0.01, x0=P0).dim_x
    evs = events(0.0, seconds, 100.0, 30.0, np.random.default_rng(4))
    kinds = np.array([e[1] for e in evs], dtype=np.int8)
    u = np.array([e[2] for e in evs if e[1] == 0]) - [0.0, 0.0, G]
    z = np.array([e[2] for e in evs if e[1] == 1])
    print(f"\n### 6. Floor: a bare filterpy KalmanFilter over the {minutes:g}-minute stream ({u.shape[0]} IMU samples, "
          f"{z.shape[0]} Kinect frames), fresh subprocess each, best of {repeats}")
    with tempfile.TemporaryDirectory() as d:
        data = Path(d) / "stream.npz"
        np.savez(data, u=u, z=z, kinds=kinds)
        runs = {
            "(a) python -c pass": [sys.executable, "-c", "pass"],
            "(b) import numpy; from filterpy.kalman import KalmanFilter":
                [sys.executable, "-c", "import numpy; from filterpy.kalman import KalmanFilter"],
            f"(c) (b) + KalmanFilter(dim_x={dim_x}, dim_z=3): {u.shape[0]} predict(u), {z.shape[0]} update(z)":
                [sys.executable, "-c", FLOOR_FILTER, str(data), str(dim_x)],
        }
        times = {}
        for label, cmd in runs.items():
            best = [timed_run(cmd) for _ in range(repeats)]
            times[label] = (min(b[0] for b in best), min(b[1] for b in best))
    print(f"{'run':<78}{'wall s':>8}{'CPU s':>8}{'RTF wall':>10}{'RTF CPU':>9}")
    for label, (wall, cpu) in times.items():
        print(f"{label:<78}{wall:>8.2f}{cpu:>8.2f}{seconds / wall:>9.0f}x{seconds / cpu:>8.0f}x")
    (wall_b, cpu_b), (wall_c, cpu_c) = list(times.values())[1:]
    n = u.shape[0]
    budget = seconds / 100.0
    print(f"the filter's own share ((c) - (b)): {1e6 * (cpu_c - cpu_b) / n:.1f} µs CPU per IMU sample with its Kinect "
          f"share; left for everything else (reading, AHRS, rest and fault detection, writing) within the 100x "
          f"budget ({budget:.1f} s): {1e6 * (budget - wall_c) / n:.1f} µs per IMU sample (wall), "
          f"{1e6 * (budget - cpu_c) / n:.1f} µs (CPU)")
    return times


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def memory(hours: float) -> float:
    print(f"\n### 5. Memory over {hours:g} h of stream (IMU 100 Hz, Kinect 30 Hz, RSS)")
    tracker = LiveTracker(Calibration.given(fs=100.0))
    rng = np.random.default_rng(5)
    chunk = 60.0
    marks = {}
    t = 0.0
    end = 3600.0 * hours
    start = time.perf_counter()
    while t < end:
        push_all(tracker, events(t, min(t + chunk, end), 100.0, 30.0, rng))
        t += chunk
        if abs(t - 300.0) < 1e-6:
            marks["5 min"] = rss_mb()
    marks["end"] = rss_mb()
    growth = (marks["end"] - marks["5 min"]) / ((end - 300.0) / 3600.0)
    print(f"RSS after 5 min {marks['5 min']:.1f} MB, after {hours:g} h {marks['end']:.1f} MB: growth "
          f"{growth:+.2f} MB per hour of stream ({time.perf_counter() - start:.0f} s wall; stats kept "
          f"{len(tracker.stats.wait)} latencies, {len(tracker._pending)} Kinect frames queued)")
    return growth


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="stream seconds for cost and latency")
    ap.add_argument("--depth-seconds", type=float, default=10.0)
    ap.add_argument("--hours", type=float, default=1.0, help="stream hours for the memory figure (>= 0.1)")
    ap.add_argument("--skip-startup", action="store_true")
    ap.add_argument("--skip-floor", action="store_true", help="leave out section 6 (the filterpy floor)")
    ap.add_argument("--stages", action="store_true", help="also profile where the cost per IMU sample goes")
    args = ap.parse_args()
    print(f"load average at the start (1, 5, 15 min): {', '.join(f'{v:.2f}' for v in os.getloadavg())} "
          f"on {os.cpu_count()} cores")
    cost_and_rtf(args.seconds)
    if args.stages:
        stages(args.seconds)
        components(args.seconds)
    p99_compute, p99_total, p99_eager = latency(args.seconds)
    p99_depth = depth_path(args.depth_seconds)
    rtf = None if args.skip_startup else startup()
    growth = memory(max(args.hours, 0.1))
    floor_times = None if args.skip_floor else floor()
    print(f"\nload average at the end (1, 5, 15 min): {', '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print("\n### Targets")
    print(f"Kinect -> output p99, skeleton, default (kinect_outputs): {1e3 * p99_eager:.3f} ms (target <= 2 ms: "
          f"{'met' if p99_eager <= 2e-3 else 'NOT met'}); with kinect_outputs=False, compute "
          f"{1e3 * p99_compute:.3f} ms plus the wait for the next IMU output: {1e3 * p99_total:.1f} ms")
    print(f"Kinect -> output p99, depth: compute {1e3 * p99_depth:.2f} ms (target <= 8 ms: "
          f"{'met' if p99_depth <= 8e-3 else 'NOT met'}), plus the same wait")
    if rtf is not None:
        for estimator, value in rtf.items():
            print(f"replay real-time factor incl. start-up, 3-minute recording, {estimator}: {value:.0f}x "
                  f"(target >= 100x: {'met' if value >= 100 else 'NOT met'})")
    print(f"memory growth {growth:+.2f} MB/h (target < 1 MB/h: {'met' if growth < 1.0 else 'NOT met'})")
    if floor_times is not None:
        wall_c, cpu_c = list(floor_times.values())[-1]
        print(f"floor (a bare filterpy KalmanFilter over the 3-minute stream, start-up included): {wall_c:.2f} s wall "
              f"({180.0 / wall_c:.0f}x), {cpu_c:.2f} s CPU ({180.0 / cpu_c:.0f}x)")


if __name__ == "__main__":
    main()
