"""Running the ``limbtrack`` console script in a subprocess, for the CLI tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

LIMBTRACK = str(Path(sys.executable).with_name("limbtrack"))
"""The console script of the environment running the tests."""


def run(*args: str) -> subprocess.CompletedProcess:
    """``limbtrack ARGS...`` with captured text output (5 min at most)."""
    return subprocess.run([LIMBTRACK, *args], capture_output=True, text=True, timeout=300)


def one_error_line(result: subprocess.CompletedProcess, command: str) -> str:
    """The single ``limbtrack COMMAND: error: ...`` line of a refused run (exit 2, no traceback)."""
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert lines[0].startswith(f"limbtrack {command}: error: ") and "Traceback" not in result.stderr
    return lines[0]
