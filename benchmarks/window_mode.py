"""Window-mode benchmark: ns per window of the vector mode (``preprocessing.window_mode_vector``)
against the counting table (``preprocessing.depth_repair_fast.window_mode``, the anchor), for
every side the vector mode handles, on the windows of a synthetic 512x424 Kinect v2 frame; one
thread, both measured in the same run, and checked equal window by window.

    python benchmarks/window_mode.py [--rounds 7]
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from limbtrack.evaluation.depth_protocol import synthetic_frames  # noqa: E402
from limbtrack.preprocessing.depth_repair_fast import DEPTH_LEVELS, window_mode, window_offsets  # noqa: E402
from limbtrack.preprocessing.window_mode_vector import VECTOR_SIDES, row_load_lanes, square_window_mode  # noqa: E402


@njit(cache=True)
def _modes(depth: np.ndarray, side: int, reach: int, vector: bool, increment: int) -> np.ndarray:
    """The mode of every side x side window whose row loads (``reach`` values) fit in the frame;
    ``increment`` = 1, passed at run time as the fast filter does (see ``window_mode_vector``)."""
    rows, cols = depth.shape
    flat = depth.ravel()
    offsets = window_offsets(side // 2, cols)
    counts = np.zeros(DEPTH_LEVELS, np.uint16)
    out = np.empty((rows - side + 1, cols - reach + 1), np.int64)
    for r in range(out.shape[0]):
        for c in range(out.shape[1]):
            corner = np.uint64(r * cols + c)
            if vector:
                out[r, c] = square_window_mode(flat, corner, cols, side, increment)
            else:
                out[r, c] = window_mode(flat, corner, offsets, side * side, counts)
    return out


def _fastest(depth: np.ndarray, side: int, reach: int, vector: bool, rounds: int) -> tuple[float, np.ndarray]:
    """ns per window of the fastest of ``rounds`` runs (after a warm-up) and the modes."""
    modes = _modes(depth, side, reach, vector, 1)
    best = np.inf
    for _ in range(rounds):
        start = time.process_time()
        _modes(depth, side, reach, vector, 1)
        best = min(best, time.process_time() - start)
    return 1e9 * best / modes.size, modes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=7, help="timed runs per method and side (fastest reported)")
    args = parser.parse_args()
    depth = synthetic_frames(1)[0].observed
    print(f"windows of a synthetic {depth.shape[1]}x{depth.shape[0]} frame ({np.mean(depth == 0):.1%} zeros); "
          f"fastest CPU time of {args.rounds} runs")
    print(f"{'side':>6}{'windows':>10}{'table ns':>11}{'vector ns':>11}{'x faster':>10}{'equal':>8}")
    for side in VECTOR_SIDES:
        reach = row_load_lanes(side)
        table_ns, table = _fastest(depth, side, reach, False, args.rounds)
        vector_ns, vector = _fastest(depth, side, reach, True, args.rounds)
        print(f"{side:>6}{table.size:>10}{table_ns:>11.1f}{vector_ns:>11.1f}{table_ns / vector_ns:>10.2f}"
              f"{str(np.array_equal(table, vector)):>8}")


if __name__ == "__main__":
    main()
