"""Depth-repair benchmark: time per 512x424 Kinect v2 frame and repair quality, for the paper's
pixel filter (fast and reference forms), the improved repair and the anchors cv2.inpaint (Telea,
Navier-Stokes) and nearest-valid fill (cv2.distanceTransformWithLabels), all in one run, on one
thread. Prints the paper's table 2 beside our figures.

    python benchmarks/depth_repair.py [--runs 20] [--frames 4]

Targets (issue 4): paper-fast <= 2 ms per frame and >= 8x faster than Telea in the same run;
improved <= 5 ms; improved MAE on the pixels the paper's filter fills no worse than nearest's;
shadow-band MAE <= 100 mm; 100 % of holes filled; 0 valid pixels changed.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"  # before numba is imported

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from limbtrack.evaluation.depth_protocol import (  # noqa: E402
    PAPER_TABLE_2,
    REPAIRS,
    evaluate,
    punched_frames,
    synthetic_frames,
    utd_frames,
    utd_table,
)
from limbtrack.preprocessing.depth_metrics import format_table, mse, zero_count  # noqa: E402

DISPLAY_SCALE = 255.0 / 4500.0
"""8-bit display units per mm (0-4.5 m mapped to 0-255), one guess at the paper's MSE units."""

COLUMNS = ("holes", "fill_rate", "mae_mm", "rmse_mm", "gross_rate", "valid_changed")


def time_per_frame(repair, frame, runs: int) -> tuple[float, float, float]:
    """The median wall time, the median CPU time of this process and the fastest CPU time (ms) of
    ``runs`` consecutive repairs of ``frame`` after one warm-up run. On a shared machine the CPU
    time is the fairer figure (it leaves out the time the process waited for a core) and the
    fastest run the machine's floor."""
    repair(frame.observed, frame.roi, frame.parallax_px_m)
    wall, cpu = [], []
    for _ in range(runs):
        w0, c0 = time.perf_counter(), time.process_time()
        repair(frame.observed, frame.roi, frame.parallax_px_m)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return 1000.0 * statistics.median(wall), 1000.0 * statistics.median(cpu), 1000.0 * min(cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=20, help="timed runs per method (median reported; at least 20)")
    parser.add_argument("--frames", type=int, default=4, help="synthetic frames scored")
    args = parser.parse_args()
    if args.runs < 20:
        parser.error("--runs: the targets are stated for the median of at least 20 runs")
    cv2.setNumThreads(1)

    frames = synthetic_frames(args.frames)
    f0 = frames[0]
    print(f"Synthetic Kinect v2 frames: {len(frames)} x {f0.observed.shape[1]}x{f0.observed.shape[0]}, "
          f"holes {np.mean([np.mean(f.observed == 0) for f in frames]):.1%} of pixels on average")
    print(f"threads: cv2 {cv2.getNumThreads()}, numba {os.environ['NUMBA_NUM_THREADS']}; "
          f"median of {args.runs} runs on frame 0 ({zero_count(f0.observed)} holes)\n")

    load = os.getloadavg()
    timed = {name: time_per_frame(repair, f0, args.runs) for name, repair in REPAIRS.items()}
    times = {name: cpu for name, (_, cpu, _) in timed.items()}
    telea = times["telea"]
    print(f"load average at the start: {', '.join(f'{x:.2f}' for x in load)}, at the end: "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    print(f"{'method':<18}{'wall ms/frame':>15}{'CPU ms/frame':>14}{'fastest CPU ms':>16}{'x faster than telea (CPU)':>28}")
    for name, (wall, cpu, fastest) in timed.items():
        print(f"{name:<18}{wall:>15.2f}{cpu:>14.2f}{fastest:>16.2f}{telea / cpu:>28.1f}")
    print("targets (median CPU time): paper-fast <= 2 ms and >= 8x telea; improved <= 5 ms\n")

    print("Quality on the synthetic frames (pooled; errors in mm against the rendered truth;")
    print("'paper-filled' = the holes the paper's filter fills):")
    tables = evaluate(REPAIRS, frames)
    print(format_table({k: v for k, v in tables.items() if k != "paper-reference"}, COLUMNS))
    same = all(np.array_equal(REPAIRS["paper-fast"](f.observed, f.roi, 0), REPAIRS["paper-reference"](f.observed, f.roi, 0))
               for f in frames)
    print(f"paper-fast bit-identical to paper-reference on these frames: {same}\n")

    print("Table 2 of the paper beside ours (paper: one real Kinect v2 frame; ours: synthetic frame 0, "
          "MSE against its true depth):")
    paper_out = REPAIRS["paper-fast"](f0.observed, f0.roi, 0)
    improved_out = REPAIRS["improved"](f0.observed, f0.roi, f0.parallax_px_m)
    p_before, p_after, p_improved = zero_count(f0.observed), zero_count(paper_out), zero_count(improved_out)
    m_before, m_after, m_improved = (mse(f0.truth, x) for x in (f0.observed, paper_out, improved_out))
    print(f"{'':<34}{'untreated':>14}{'pixel filter':>14}{'improved':>14}")
    print(f"{'P, zero pixels (eq. 26), paper':<34}{PAPER_TABLE_2['zeros_before']:>14,}{PAPER_TABLE_2['zeros_after']:>14,}{'':>14}")
    print(f"{'P, zero pixels (eq. 26), ours':<34}{p_before:>14,}{p_after:>14,}{p_improved:>14,}")
    print(f"{'P reduction, paper / ours':<34}{'':>14}"
          f"{1 - PAPER_TABLE_2['zeros_after'] / PAPER_TABLE_2['zeros_before']:>8.1%} / {1 - p_after / p_before:.1%}")
    print(f"{'MSE (eq. 27), paper':<34}{PAPER_TABLE_2['mse_before']:>14.3f}{PAPER_TABLE_2['mse_after']:>14.3f}{'':>14}")
    print(f"{'MSE vs truth, ours (mm^2)':<34}{m_before:>14.0f}{m_after:>14.0f}{m_improved:>14.0f}")
    print(f"{'MSE vs truth, ours (8-bit units)':<34}{m_before * DISPLAY_SCALE**2:>14.1f}"
          f"{m_after * DISPLAY_SCALE**2:>14.1f}{m_improved * DISPLAY_SCALE**2:>14.1f}")
    print("(the paper does not say what its MSE compares or in which units)\n")

    print("Real frames (TUM, SUN RGB-D, Redwood) with Kinect-shaped holes punched in, scored on the punched pixels:")
    real = punched_frames()
    real_tables = evaluate({k: v for k, v in REPAIRS.items() if k != "paper-reference"}, real)
    print(format_table(real_tables, COLUMNS))
    own = sum(int(np.count_nonzero((f.observed == 0) & (f.truth == 0))) for f in real)
    print(f"their own holes (counted, not scored): {own}\n")

    print("UTD-MHAD depth clips (person silhouettes, background removed), every 10th frame:")
    clips = utd_frames(10)
    rows = utd_table({k: v for k, v in REPAIRS.items() if k != "paper-reference"}, clips)
    print(f"{'method':<18}{'interior holes before':>22}{'after':>10}{'filled':>10}{'background filled':>20}")
    for name, r in rows.items():
        print(f"{name:<18}{r['interior_holes_before']:>22}{r['interior_holes_after']:>10}"
              f"{r['interior_fill_rate']:>10.1%}{r['background_filled']:>20}")

    print("\nTargets:")
    imp, near = tables["improved"], tables["nearest"]
    checks = [
        ("paper-fast <= 2 ms per frame (CPU)", times["paper-fast"] <= 2.0, f"{times['paper-fast']:.2f} ms"),
        ("paper-fast >= 8x faster than telea", telea / times["paper-fast"] >= 8.0, f"{telea / times['paper-fast']:.1f}x"),
        ("improved <= 5 ms per frame (CPU)", times["improved"] <= 5.0, f"{times['improved']:.2f} ms"),
        ("improved MAE on paper-filled <= nearest's", imp["paper-filled"].mae_mm <= near["paper-filled"].mae_mm,
         f"{imp['paper-filled'].mae_mm:.1f} vs {near['paper-filled'].mae_mm:.1f} mm"),
        ("improved shadow-band MAE <= 100 mm", imp["shadow band"].mae_mm <= 100.0, f"{imp['shadow band'].mae_mm:.1f} mm"),
        ("improved fills 100 % of holes", imp["all"].fill_rate == 1.0, f"{imp['all'].fill_rate:.2%}"),
        ("improved changes 0 valid pixels", imp["all"].valid_changed == 0, f"{imp['all'].valid_changed}"),
    ]
    for text, ok, value in checks:
        print(f"  [{'met' if ok else 'MISSED'}] {text}: {value}")


if __name__ == "__main__":
    main()
