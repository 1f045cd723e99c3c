"""One behaviour for every ``limbtrack`` command (evaluation.cli_io), checked on real CLI runs.

Every registered command is run in a subprocess with an output it cannot write, and must refuse
in one line before doing the work; user errors never show a traceback or numpy reprs; help texts
carry no reStructuredText markup; building the command line imports nothing heavy.
"""

from __future__ import annotations

import errno
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from limbtrack.evaluation import cli
from limbtrack.evaluation.cli_io import error_message, plain_numbers

LIMBTRACK = str(Path(sys.executable).with_name("limbtrack"))

COMMAND_ARGS = {
    # command -> its arguments; {dir} is an output folder, {file} an output file stem, the rest inputs
    "simulate": ["--scenario", "x-move", "--out", "{dir}"],
    "fuse": ["--imu", "{imu}", "--kinect", "{kinect}", "--out", "{file}.csv"],
    "calibrate": ["--imu", "{imu}", "--kinect", "{kinect}", "--out", "{file}.json"],
    "live": ["--imu", "{imu}", "--kinect", "{kinect}", "--calibrate", "auto", "--speed", "0", "--out", "{file}.csv"],
    "imu-track": ["{imu}", "--out", "{file}.csv"],
    "compare": ["--scenario", "x-move-bmi160", "--seeds", "1", "--out", "{dir}"],
    "repair-depth": ["{png}", "--out", "{file}.png"],
    "assess": ["{traj}", "--out", "{dir}"],
}
"""A valid invocation of every registered command; a new command adds its line here."""


def registered_commands() -> list[str]:
    """Command names of ``cli.COMMANDS`` (module ``imu_track`` is command ``imu-track``)."""
    return [name.replace("_", "-") for name in cli.COMMANDS]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> dict[str, str]:
    """Valid inputs: a simulated wrist-raise (IMU, Kinect, truth CSV; motion enough to calibrate) and a depth PNG."""
    from limbtrack.evaluation.scenarios import make_scenario
    from limbtrack.sensors import simulate_imu, simulate_kinect, write_csv

    folder = tmp_path_factory.mktemp("inputs")
    scenario = make_scenario("wrist-raise")
    imu, _ = simulate_imu(scenario.motion, "bmi160")
    kinect, _ = simulate_kinect(scenario.motion, "v2", scenario.occlusions)
    depth = np.full((48, 64), 1500, dtype=np.uint16)
    depth[10:14, 20:30] = 0
    cv2.imwrite(str(folder / "depth.png"), depth)
    return {"imu": str(write_csv(imu, folder / "imu.csv")), "kinect": str(write_csv(kinect, folder / "kinect.csv")),
            "traj": str(write_csv(scenario.motion.truth(), folder / "truth.csv")), "png": str(folder / "depth.png")}


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([LIMBTRACK, *args], capture_output=True, text=True, timeout=timeout)


def invocation(command: str, inputs: dict[str, str], out_root: Path) -> list[str]:
    fill = {**inputs, "dir": str(out_root / "out"), "file": str(out_root / "out")}
    return [command, *(a.format(**fill) for a in COMMAND_ARGS[command])]


def assert_one_clean_line(result: subprocess.CompletedProcess, command: str) -> str:
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and lines[0].startswith(f"limbtrack {command}: error: "), result.stderr
    assert "Traceback" not in result.stderr and "np.float" not in result.stderr
    return lines[0]


def test_every_registered_command_has_a_valid_invocation_here():
    assert sorted(registered_commands()) == sorted(COMMAND_ARGS)


UNWRITABLE = Path("/sys/limbtrack-unwritable")  # sysfs: mkdir there fails (EACCES/EPERM) even for root


def sys_is_unwritable() -> bool:
    try:
        UNWRITABLE.mkdir()
    except OSError:
        return True
    UNWRITABLE.rmdir()
    return False


@pytest.mark.skipif(not sys_is_unwritable(), reason="needs a folder nobody can write to (/sys)")
@pytest.mark.parametrize("command", list(COMMAND_ARGS))
def test_unwritable_output_is_refused_before_any_work(command, inputs):
    result = run(*invocation(command, inputs, UNWRITABLE))
    line = assert_one_clean_line(result, command)
    assert "cannot write there" in line and str(UNWRITABLE) in line
    assert result.stdout == ""  # nothing was computed or reported as written


@pytest.mark.parametrize("command", list(COMMAND_ARGS))
def test_output_below_a_file_is_refused_in_one_line(command, inputs, tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    assert cli.main(invocation(command, inputs, blocker)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"limbtrack {command}: error: --out ")
    assert f"{blocker} is a file, not a folder" in err


def test_simulate_into_an_existing_file_is_a_clean_error():
    readme = Path(__file__).resolve().parents[1] / "README.md"
    before = readme.read_bytes()
    line = assert_one_clean_line(run("simulate", "--scenario", "x-move", "--out", str(readme)), "simulate")
    assert "is a file, not a folder" in line and readme.read_bytes() == before


def test_a_read_only_file_system_met_during_work_is_one_line(monkeypatch, tmp_path, capsys, inputs):
    """An OSError a command meets after the checks (here EROFS while writing) is still one line."""
    import limbtrack.sensors as sensors

    def read_only(obj, path):
        raise OSError(errno.EROFS, "Read-only file system", f"{path}.part")

    monkeypatch.setattr(sensors, "write_csv", read_only)
    out = tmp_path / "t.csv"
    assert cli.main(["imu-track", inputs["imu"], "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err == (f"limbtrack imu-track: error: {out}.part: cannot write there (Read-only file system); "
                   "pick a folder you can write to\n")


def test_error_messages_show_plain_numbers(tmp_path):
    assert plain_numbers("got np.float64(0.54) and np.int64(3)") == "got 0.54 and 3"
    assert error_message(KeyError("joint 'X' not in this stream")) == "joint 'X' not in this stream"  # no quotes
    dup = tmp_path / "dup.csv"
    dup.write_text("t,x,y,z\n0.5,0,0,1\n0.54,0,0,1\n0.54,0,0,1\n")
    line = assert_one_clean_line(run("assess", str(dup), "--out", str(tmp_path / "a")), "assess")
    assert "duplicated timestamp 0.54 " in line


def test_help_texts_carry_no_restructuredtext_markup():
    top = cli.build_parser()
    assert "``" not in top.format_help()
    for command in registered_commands():
        with pytest.raises(SystemExit):
            cli.main([command, "--help"])


def test_help_of_each_command_in_a_subprocess_is_plain():
    for command in ("compare", "imu-track"):
        result = run(command, "--help")
        assert result.returncode == 0 and "``" not in result.stdout and "--out" in result.stdout


def test_version():
    from limbtrack import __version__

    result = run("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"limbtrack {__version__}"


def test_building_the_command_line_imports_nothing_heavy():
    """``limbtrack --help`` stays fast because no command module imports numpy & co at module level
    (their options load on first use: cli_io.CommandParser). Timing: benchmarks/cli_startup.py."""
    code = ("import sys; from limbtrack.evaluation import cli; cli.build_parser(); "
            "print(' '.join(m for m in ('numpy', 'scipy', 'pandas', 'matplotlib', 'numba', 'cv2') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == ""
    assert "COMMAND" in run("--help").stdout


def test_one_folder_rule_a_missing_output_folder_is_created(tmp_path, inputs, capsys):
    """Every command creates a missing output folder (repair-depth used to refuse it)."""
    png = tmp_path / "new" / "deeper" / "o.png"
    assert cli.main(["repair-depth", inputs["png"], "--out", str(png)]) == 0 and png.is_file()
    track = tmp_path / "other" / "t.csv"
    assert cli.main(["imu-track", inputs["imu"], "--out", str(track)]) == 0 and track.is_file()
    folder = tmp_path / "sim" / "run"
    assert cli.main(["simulate", "--scenario", "x-move", "--out", str(folder)]) == 0 and (folder / "imu.csv").is_file()


def test_a_folder_given_for_an_output_file_is_refused(tmp_path, inputs, capsys):
    assert cli.main(["repair-depth", inputs["png"], "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "must end in .png" in err  # the suffix is checked first; with it, the folder test:
    folder = tmp_path / "x.png"
    folder.mkdir()
    assert cli.main(["repair-depth", inputs["png"], "--out", str(folder)]) == 2
    assert f"--out {folder}: is a folder; give a file name in it" in capsys.readouterr().err


def test_main_works_off_the_main_thread(capsys):
    """A notebook or a GUI may call cli.main from a worker thread, where signals cannot be handled."""
    import threading

    codes = []
    worker = threading.Thread(target=lambda: codes.append(cli.main(["repair-depth", "none.png", "--out", "o.png"])))
    worker.start()
    worker.join()
    assert codes == [2] and "none.png: no such file" in capsys.readouterr().err


def test_os_errors_read_as_the_file_and_the_fix():
    assert error_message(OSError(errno.EACCES, "Permission denied", "/data/in.csv")) == (
        "/data/in.csv: Permission denied; check its permissions or pick another path")
    assert error_message(OSError(errno.ENOSPC, "No space left on device", "/out/r.csv")) == (
        "/out/r.csv: No space left on device; free some space or pick another folder")
    assert error_message(FileNotFoundError("x.csv: no such file")) == "x.csv: no such file"


def test_a_stop_whose_interrupt_is_swallowed_is_sent_again():
    """Code that clears the ``Interrupted`` (as some C callbacks do, silently) cannot lose the stop:
    LOST_STOP_AFTER s later the signal comes again and ends the block."""
    import os
    import signal
    import time

    from limbtrack.evaluation.cli_io import LOST_STOP_AFTER, Interrupted, interrupt_signals

    swallowed = 0
    start = time.monotonic()
    with pytest.raises(Interrupted):
        with interrupt_signals():
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.5)  # the handler raises here ...
            except BaseException:
                swallowed += 1  # ... and this code drops it
            while time.monotonic() - start < 10 * LOST_STOP_AFTER:
                time.sleep(0.01)
    assert swallowed == 1
    assert LOST_STOP_AFTER <= time.monotonic() - start < LOST_STOP_AFTER + 1.0


def test_a_clean_up_that_holds_the_stop_is_not_cut_short():
    """Clean-up code that says it caught the stop (``stop_received``) runs past LOST_STOP_AFTER
    without the signal coming again (``limbtrack live`` saving its plot to PNG and PDF under load)."""
    import os
    import signal
    import time

    from limbtrack.evaluation.cli_io import LOST_STOP_AFTER, Interrupted, interrupt_signals, stop_received

    cleaned = False
    with pytest.raises(Interrupted):
        with interrupt_signals():
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.5)
            except BaseException as stop:
                stop_received(stop)
                end = time.monotonic() + LOST_STOP_AFTER + 0.5
                while time.monotonic() < end:  # a clean-up longer than the watchdog's delay
                    time.sleep(0.01)
                cleaned = True
                raise
    assert cleaned
