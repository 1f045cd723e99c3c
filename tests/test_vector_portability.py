"""The code generated as LLVM vectors (``preprocessing.window_mode_vector``,
``preprocessing.filter_candidates_vector``) compiled for CPUs without AVX-512: haswell (AVX2) and
generic x86-64 (SSE2) lower the vectors to narrower registers and the masked stores to scalar
ones; each is compiled in a fresh process with its own numba cache and must give exactly what the
plain references give."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

_CHECK = """
import numpy as np
from tests.test_window_mode_vector import _every_window, _expected
from limbtrack.preprocessing.depth_repair import PixelFilterParams, repair_depth
from limbtrack.preprocessing.window_mode_vector import VECTOR_SIDES, row_load_lanes
rng = np.random.default_rng(5)
for side in VECTOR_SIDES:
    frame = rng.choice(np.array([0, 800, 801, 1500, 65535], np.uint16), size=(side + 6, row_load_lanes(side) + 8))
    got = _every_window(frame, side)
    assert np.array_equal(got, _expected(frame, side, got.shape)), side
for case in range(4):
    rows, cols = int(rng.integers(9, 40)), int(rng.integers(9, 53))
    d = rng.choice(np.array([800, 801, 1500, 4000], np.uint16), size=(rows, cols))
    d[rng.random(d.shape) < 0.4] = 0
    d[0, 0] = 1
    params = dict(inside=PixelFilterParams(5, 9, 3, 10), outside=PixelFilterParams(3, 5, 2, 6))
    roi = (cols // 3, rows // 4, cols, rows)
    fast = repair_depth(d, "paper", roi, **params)
    assert np.array_equal(fast, repair_depth(d, "paper", roi, implementation="reference", **params)), case
print("exact")
"""


@pytest.mark.parametrize("cpu", ["haswell", "generic"])
def test_vector_code_is_exact_when_compiled_for_cpus_without_avx512(cpu, tmp_path):
    env = dict(os.environ, NUMBA_CPU_NAME=cpu, NUMBA_CACHE_DIR=str(tmp_path))
    run = subprocess.run([sys.executable, "-c", _CHECK], env=env, capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parents[1], timeout=600)
    assert run.returncode == 0 and run.stdout.strip() == "exact", run.stderr[-2000:]
