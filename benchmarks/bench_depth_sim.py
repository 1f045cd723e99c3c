"""Time the Kinect v2 depth-frame renderer against an anchor measured in the same run.

Run: ``python benchmarks/bench_depth_sim.py [--frames N]``. Prints the median time per
512x424 frame with holes and without, the anchor (a float64 sort of one frame's 217,088
pixels), their ratio, and the default frame's hole fraction by cause.
"""

from __future__ import annotations

import argparse
import time
import numpy as np

from limbtrack.sensors.camera import KINECT_V2_DEPTH
from limbtrack.sensors.depth_sim import render_depth_frame
from limbtrack.sensors.kinect_sim import default_camera_pose

POSE = default_camera_pose()  # camera 2.5 m in front of the subject at 1.0 m height
JOINTS = {k: np.array(v) for k, v in {
    "Head": [0.0, 0.0, 1.65], "SpineShoulder": [0.0, 0.0, 1.42], "SpineBase": [0.0, 0.0, 0.95],
    "ShoulderRight": [-0.18, 0.0, 1.40], "ElbowRight": [-0.20, 0.0, 1.12],
    "WristRight": [-0.21, 0.0, 0.88], "HandRight": [-0.21, 0.0, 0.80],
    "ShoulderLeft": [0.18, 0.0, 1.40], "ElbowLeft": [0.20, -0.2, 1.18],
    "WristLeft": [0.20, -0.4, 1.20], "HandLeft": [0.20, -0.48, 1.21],
}.items()}


def _median_seconds(fn, repeats: int) -> float:
    times = []
    for i in range(repeats):
        t0 = time.perf_counter()
        fn(i)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=20, help="frames to time per case")
    args = parser.parse_args()

    render_depth_frame(JOINTS, POSE)  # warm-up (imports, caches)
    pixels = np.random.default_rng(0).random(KINECT_V2_DEPTH.width * KINECT_V2_DEPTH.height)
    anchor = _median_seconds(lambda i: np.sort(pixels), args.frames)
    with_holes = _median_seconds(lambda i: render_depth_frame(JOINTS, POSE, seed=i), args.frames)
    no_holes = _median_seconds(lambda i: render_depth_frame(JOINTS, POSE, holes=False), args.frames)

    print(f"anchor: np.sort of {pixels.size} float64     {anchor * 1e3:8.2f} ms")
    print(f"render 512x424 with holes (median of {args.frames}) {with_holes * 1e3:8.2f} ms  "
          f"= {with_holes / anchor:6.1f} x anchor")
    print(f"render 512x424 without holes             {no_holes * 1e3:8.2f} ms  = {no_holes / anchor:6.1f} x anchor")
    fractions = []
    for seed in range(args.frames):
        frame = render_depth_frame(JOINTS, POSE, seed=seed)
        fractions.append([frame.hole_fraction, *frame.hole_fraction_by_type().values()])
    mean = np.mean(fractions, axis=0)
    names = ["all", *frame.hole_fraction_by_type().keys()]
    print(f"default hole fraction, mean of {args.frames} seeds:")
    for name, value in zip(names, mean):
        print(f"  {name:16s} {100 * value:6.2f} %")


if __name__ == "__main__":
    main()
