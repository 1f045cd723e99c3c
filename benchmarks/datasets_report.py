"""Print what every loader reports on the real recordings shipped in ``datasets/``.

Run: ``python benchmarks/datasets_report.py``. Rates, durations, clipped samples, optical gaps,
clock offsets and depth-frame statistics, read from the files (nothing here is typed in by hand).
"""

from __future__ import annotations

import numpy as np

from limbtrack.sensors import dataset_path
from limbtrack.sensors.loaders import (
    broad_trial_path,
    load_broad_trial,
    load_skip_session,
    load_utd_mhad_depth,
    load_utd_mhad_trial,
    read_depth_png,
    read_nyu_depth,
    read_sun_depth,
    read_tum_depth,
    shipped_utd_mhad_trials,
)


def utd_mhad() -> None:
    stems = shipped_utd_mhad_trials()
    rows = []
    for stem in stems:
        imu, skel = load_utd_mhad_trial(stem)
        rows.append((stem, len(imu), imu.fs, imu.duration, len(skel), skel.fs, int(imu.saturated.sum())))
    n_imu = np.array([r[1] for r in rows])
    rates = np.array([r[5] for r in rows])
    print(f"UTD-MHAD: {len(rows)} wrist trials; IMU {n_imu.min()}-{n_imu.max()} samples at {rows[0][2]:.0f} Hz "
          f"({min(r[3] for r in rows):.2f}-{max(r[3] for r in rows):.2f} s); skeleton "
          f"{min(r[4] for r in rows)}-{max(r[4] for r in rows)} frames at {rates.min():.2f}-{rates.max():.2f} fps "
          f"(median {np.median(rates):.2f})")
    clipped = [(r[0], r[6]) for r in rows if r[6]]
    print(f"  samples at the ±8 g / ±1000 deg/s clip: {sum(c for _, c in clipped)} in {len(clipped)} trials: "
          + ", ".join(f"{s} {c}" for s, c in clipped))
    for path in sorted(dataset_path("utd-mhad", "Depth").glob("*_depth.mat")):
        clip = load_utd_mhad_depth(path)
        nz = clip[clip > 0]
        print(f"  depth {path.stem}: {clip.shape} {clip.dtype}, {nz.min()}-{nz.max()} mm, "
              f"{100 * np.mean(clip == 0):.1f}% zero")


def broad() -> None:
    for number in (14, 16):
        print("BROAD " + load_broad_trial(broad_trial_path(number)).report())


def skip() -> None:
    session = load_skip_session()
    print("skip session: " + session.report().replace("\n", "\n  "))
    states = session.joints.state
    print(f"  joint states: {int((states == 2).sum())} tracked, {int((states == 1).sum())} inferred, "
          f"{int((states == 0).sum())} not tracked")


def depth_frames() -> None:
    other = dataset_path("rgbd-frames", "TestData", "RGBD", "other_formats")
    frames = {
        "TUM": read_tum_depth(other / "TUM_depth.png"),
        "SUN": read_sun_depth(other / "SUN_depth.png"),
        "NYU": read_nyu_depth(other / "NYU_depth.pgm"),
        "RGBD/00000": read_depth_png(dataset_path("rgbd-frames", "TestData", "RGBD", "depth", "00000.png")),
    }
    for name, depth in frames.items():
        nz = depth[depth > 0]
        print(f"depth {name}: {depth.shape} {depth.dtype}, {nz.min()}-{nz.max()} mm, {100 * np.mean(depth == 0):.1f}% zero")


if __name__ == "__main__":
    utd_mhad()
    broad()
    skip()
    depth_frames()
