"""Ctrl-C and SIGTERM stop a real ``limbtrack compare`` at once, cleanly, keeping what was done.

Each test starts ``limbtrack compare`` in its own session (so its process group holds it and its
workers only), waits on its progress bar until at least one case has finished, sends real signals,
and checks: exit code 128 + signal, within ``STOP_WITHIN`` s, one line on stderr after the bar,
no traceback, no process of the group left (a /proc scan), an earlier ``results.csv`` untouched,
and the finished cases in ``results.partial.csv``.
"""

from __future__ import annotations

import functools
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

STOP_WITHIN = 2.0
"""s from the (last) signal to the exit: the issue's bound."""
ANY_COMMAND_STOP_WITHIN = 10.0
"""s, the bound for a command interrupted inside its own computation (see the test)."""
START_TIMEOUT = 120.0
"""s to wait for the first finished case (imports and the first case, on two busy shared cores)."""
SCENARIOS = ["x-move-bmi160", "z-line-bmi160"]
SEEDS = "6"  # 12 cases of about 1 s each on two workers: the run is still going when the signal comes


def group_members(pgid: int) -> list[int]:
    """Pids of the live processes whose process group is ``pgid`` (from /proc/PID/stat)."""
    members = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()  # state, ppid, pgrp, ...
        if int(fields[2]) == pgid and fields[0] != "Z":
            members.append(int(entry))
    return members


class Run:
    """A ``limbtrack compare`` subprocess whose stderr is collected by a thread."""

    def __init__(self, out: Path, *extra: str) -> None:
        cmd = [str(Path(sys.executable).with_name("limbtrack")), "compare", "--scenario", *SCENARIOS,
               "--seeds", SEEDS, "--no-figures", "--out", str(out), *extra]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
        self.err = b""
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self) -> None:
        while chunk := self.proc.stderr.read1(4096):
            self.err += chunk

    def wait_for_cases(self, n: int = 1) -> None:
        """Block until the progress bar shows ``n`` finished cases."""
        deadline = time.monotonic() + START_TIMEOUT
        while time.monotonic() < deadline:
            done = [int(m) for m in re.findall(rb"\] (\d+)/\d+", self.err)]
            if done and max(done) >= n:
                return
            if self.proc.poll() is not None:
                pytest.fail(f"compare ended before any case finished: {self.err.decode()}")
            time.sleep(0.05)
        pytest.fail("no case finished in time")

    def stop(self, signals: list[tuple[int, float]], group: bool = False) -> float:
        """Send each (signal, pause s); returns s from the last signal to the exit."""
        for signum, pause in signals:
            (os.killpg if group else os.kill)(self.proc.pid, signum)
            last = time.monotonic()
            time.sleep(pause)
        try:
            self.proc.wait(timeout=30)
        finally:
            if self.proc.poll() is None:
                os.killpg(self.proc.pid, signal.SIGKILL)
        self.reader.join(5)
        return time.monotonic() - last

    def message_lines(self) -> list[str]:
        """stderr without the progress bar's redrawn lines."""
        text = self.err.decode()
        return [line.split("\r")[-1] for line in text.splitlines() if line.split("\r")[-1].strip()
                and not line.split("\r")[-1].startswith("compare [")]


@functools.lru_cache(maxsize=None)
def whole_case(scenario: str, seed: int) -> set[tuple[str, str]]:
    """The (estimator, metric) pairs of one case run to its end in this process."""
    from limbtrack.evaluation.compare import run_case
    from limbtrack.evaluation.estimator_runs import HARNESS_ESTIMATORS

    rows, _ = run_case(scenario, seed, HARNESS_ESTIMATORS)
    return {(r[2], r[3]) for r in rows}


CASES = {
    "ctrl-c": ([(signal.SIGINT, 0.0)], False, 130, "SIGINT"),
    "two ctrl-c 0.3 s apart": ([(signal.SIGINT, 0.3), (signal.SIGINT, 0.0)], False, 130, "SIGINT"),
    "process-group ctrl-c": ([(signal.SIGINT, 0.0)], True, 130, "SIGINT"),
    "sigterm": ([(signal.SIGTERM, 0.0)], False, 143, "SIGTERM"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_signal_stops_compare_cleanly_and_keeps_the_finished_cases(tmp_path, case):
    signals, group, code, name = CASES[case]
    out = tmp_path / "run"
    out.mkdir()
    earlier = out / "results.csv"
    earlier.write_text("scenario,seed,estimator,metric,value\nearlier,0,kinect-hold,rmse_mm,1\n")
    before = earlier.read_bytes()
    run = Run(out, "--workers", "2")
    run.wait_for_cases(1)
    elapsed = run.stop(signals, group)
    assert run.proc.returncode == code, run.err.decode()
    assert elapsed < STOP_WITHIN, f"{elapsed:.2f} s"
    lines = run.message_lines()
    assert len(lines) == 1 and lines[0].startswith(f"limbtrack compare: interrupted ({name})"), lines
    assert "Traceback" not in run.err.decode() and "KeyboardInterrupt" not in run.err.decode()
    assert group_members(run.proc.pid) == []  # no worker outlives the run
    assert earlier.read_bytes() == before
    partial = pd.read_csv(out / "results.partial.csv")
    assert list(partial.columns) == ["scenario", "seed", "estimator", "metric", "value"]
    cases = partial[["scenario", "seed"]].drop_duplicates()
    assert 1 <= len(cases) < len(SCENARIOS) * int(SEEDS)
    assert f"the {len(cases)} of {len(SCENARIOS) * int(SEEDS)} case(s) finished" in lines[0]
    # a finished case is whole: the same (estimator, metric) pairs as the case run here in full
    scenario, seed = cases.iloc[0]
    saved = partial[(partial.scenario == scenario) & (partial.seed == seed)]
    assert set(zip(saved.estimator, saved.metric)) == whole_case(scenario, int(seed))
    assert not list(out.glob(".*tmp*"))  # no temporary file left behind


def test_serial_run_stops_too(tmp_path):
    out = tmp_path / "serial"
    run = Run(out, "--workers", "1")
    run.wait_for_cases(1)
    elapsed = run.stop([(signal.SIGINT, 0.0)])
    assert run.proc.returncode == 130 and elapsed < STOP_WITHIN, run.err.decode()
    assert len(run.message_lines()) == 1 and "Traceback" not in run.err.decode()
    assert len(pd.read_csv(out / "results.partial.csv")[["scenario", "seed"]].drop_duplicates()) >= 1


def test_a_complete_run_removes_an_earlier_partial_table(tmp_path):
    from limbtrack.evaluation import cli

    out = tmp_path / "run"
    out.mkdir()
    (out / "results.partial.csv").write_text("scenario,seed,estimator,metric,value\n")
    assert cli.main(["compare", "--scenario", "utd-a9_s1_t1", "--seeds", "1", "--workers", "1", "--estimator",
                     "kinect-hold", "--out", str(out), "--quiet", "--no-figures"]) == 0
    assert not (out / "results.partial.csv").exists() and (out / "results.csv").exists()


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_ctrl_c_on_a_dask_cluster_stops_compare_and_cancels_its_tasks(tmp_path):
    distributed = pytest.importorskip("distributed")
    dask = str(Path(sys.executable).with_name("dask"))
    address = f"tcp://127.0.0.1:{free_port()}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "start_new_session": True}
    scheduler = subprocess.Popen([dask, "scheduler", "--port", address.rsplit(":", 1)[1], "--no-dashboard"], **quiet)
    worker = subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard"], **quiet)
    try:
        with distributed.Client(address, timeout="60s") as client:
            client.wait_for_workers(1, timeout=60)
            run = Run(tmp_path / "dask", "--scheduler", address)
            run.wait_for_cases(1)
            elapsed = run.stop([(signal.SIGINT, 0.0)])
            assert run.proc.returncode == 130 and elapsed < STOP_WITHIN, run.err.decode()
            lines = run.message_lines()
            assert len(lines) == 1 and lines[0].startswith("limbtrack compare: interrupted (SIGINT); the ")
            assert not re.search(rb"\] 12/12", run.err)  # the bar stopped with the run, cancelled tasks not counted
            time.sleep(1.0)
            assert all(not tasks for tasks in client.processing().values())  # nothing left running on the cluster
    finally:
        for proc in (worker, scheduler):
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(30)


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_any_command_interrupted_says_so_in_one_line(tmp_path, signum, code):
    """Not only compare: a signal during another command's work (here imu-track integrating BROAD
    trial 14 four times over, 13 minutes at 286 Hz) ends it with one line and 128 + signal, and
    writes no output."""
    from limbtrack.sensors import broad_trial_path, load_broad, write_csv

    imu = load_broad(broad_trial_path(14))[0]
    frame = imu.to_frame()
    span = float(imu.t[-1] - imu.t[0]) + 1.0 / imu.fs
    long = pd.concat([frame.assign(t=frame.t + k * span) for k in range(4)], ignore_index=True)
    src = tmp_path / "long_imu.csv"
    long.to_csv(src, index=False)
    work = tmp_path / "out"
    out = work / "t.csv"
    proc = subprocess.Popen([str(Path(sys.executable).with_name("limbtrack")), "imu-track", str(src),
                             "--out", str(out), "--max-reach", "1e6"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.monotonic() + START_TIMEOUT
    while not work.is_dir() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)  # the output folder is made by the check that precedes the work
    time.sleep(1.0)  # inside the reading or the integration (about 10 s of work)
    if proc.poll() is not None:
        pytest.skip("imu-track ended before the signal")
    os.kill(proc.pid, signum)
    sent = time.monotonic()
    _, err = proc.communicate(timeout=30)
    # Python runs a signal handler between bytecodes, so the stop waits for the C call it lands in
    # (numba compiling a kernel takes seconds on a busy machine): bounded here by ANY_COMMAND_STOP_WITHIN;
    # the 2 s bound is compare's (tested above), whose main process only waits on its workers
    assert proc.returncode == code and time.monotonic() - sent < ANY_COMMAND_STOP_WITHIN, err.decode()
    assert err.decode().strip().splitlines() == [f"limbtrack imu-track: interrupted ({signal.Signals(signum).name})"]
    assert not out.exists() and not list(work.iterdir())


def test_an_interrupt_swallowed_by_a_c_callback_is_delivered_again(capsys):
    """A signal handled while the main thread runs a C callback into Python (numba compiling
    through llvmlite's) raises where Python cannot propagate it; it must not be lost or printed."""
    import ctypes

    from limbtrack.evaluation.cli_io import Interrupted, interrupt_signals

    callback = ctypes.CFUNCTYPE(None)(lambda: signal.raise_signal(signal.SIGINT))
    reached = []
    try:
        with pytest.raises(Interrupted) as info:
            with interrupt_signals():
                callback()  # the handler's Interrupted dies inside the callback (an unraisable exception)
                reached.append("after the callback")
                for _ in range(1000):  # delivered again at the next Python step
                    time.sleep(0.001)
                reached.append("never")
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # the block leaves both ignored
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    assert info.value.signum == signal.SIGINT and "never" not in reached
    assert capsys.readouterr().err == ""  # no "Exception ignored ... Traceback" on stderr
