"""Start-up time of the command line: ``limbtrack --help`` against ``python -c pass``.

Run: ``python benchmarks/cli_startup.py [--repeats 15]``.

Times, alternately in one run so that the machine's load falls on all alike, each of

- ``python -c pass`` (the anchor: the interpreter alone),
- ``limbtrack --help`` (the console script: the facade, the parser, every command registered),
- ``limbtrack compare --help`` (one command's options, which import its modules: not bound by
  the target, shown for contrast),

as fresh processes, and prints the median and the fastest wall time of each, and the ratio of the
medians to the anchor. Target (issue 16): ``limbtrack --help`` under 0.5 s. The help must not
import numpy, scipy, pandas, matplotlib or numba; this is also checked here (``-X importtime``).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGET_S = 0.5
"""s, the issue's bound on ``limbtrack --help``."""
HEAVY = ("numpy", "scipy", "pandas", "matplotlib", "numba")


def script() -> str:
    """The ``limbtrack`` console script of this interpreter's environment."""
    return str(Path(sys.executable).with_name("limbtrack"))


def wall(cmd: list[str]) -> float:
    """Wall time (s) of one run of ``cmd`` to its exit (output discarded)."""
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - start


def heavy_imports() -> list[str]:
    """Heavy top-level packages that building ``limbtrack --help`` imports."""
    code = "from limbtrack.evaluation import cli; cli.build_parser(); import sys; print(' '.join(sys.modules))"
    loaded = set(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split())
    return [m for m in HEAVY if m in loaded]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=15, help="runs of each command (default 15)")
    args = parser.parse_args()
    commands = {
        "python -c pass": [sys.executable, "-c", "pass"],
        "limbtrack --help": [script(), "--help"],
        "limbtrack compare --help": [script(), "compare", "--help"],
    }
    times: dict[str, list[float]] = {name: [] for name in commands}
    for name, cmd in commands.items():  # one untimed warm-up each (file-system caches)
        wall(cmd)
    for _ in range(args.repeats):
        for name, cmd in commands.items():
            times[name].append(wall(cmd))
    anchor = statistics.median(times["python -c pass"])
    print(f"{'command':<26} {'median s':>9} {'fastest s':>10} {'x anchor':>9}")
    for name, values in times.items():
        med = statistics.median(values)
        print(f"{name:<26} {med:9.3f} {min(values):10.3f} {med / anchor:9.1f}")
    help_median = statistics.median(times["limbtrack --help"])
    verdict = "meets" if help_median < TARGET_S else "MISSES"
    print(f"limbtrack --help: median {help_median:.3f} s, {verdict} the {TARGET_S} s target; "
          f"{help_median - anchor:.3f} s above the bare interpreter")
    heavy = heavy_imports()
    print("heavy modules imported by --help: " + (", ".join(heavy) if heavy else "none"))


if __name__ == "__main__":
    main()
