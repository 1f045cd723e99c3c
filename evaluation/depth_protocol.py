"""The depth-repair evaluation protocol: the repairs compared, the frames they are scored on, and
the pooled score tables (``preprocessing.depth_metrics``).

Frames, none of which needs a perfect camera:
- **synthetic**: Kinect v2 frames (512x424) of the ``wrist-raise`` scenario rendered by
  ``sensors.depth_sim`` with their true depth, hole causes, person mask and region of interest;
- **punched real**: the real TUM, SUN RGB-D and Redwood frames of ``datasets/rgbd-frames`` with
  extra Kinect-shaped holes punched into their valid pixels (``preprocessing.depth_holes``),
  scored on those pixels, with their own holes counted but not scored;
- **UTD-MHAD**: person silhouettes (background removed) whose interior holes are counted.

Repairs (``REPAIRS``): the paper's filter (fast and reference forms), the improved repair, and the
anchors ``cv2.inpaint`` (Telea, Navier-Stokes) and nearest-valid fill.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import cv2
import numpy as np

from limbtrack.preprocessing.depth_holes import PunchedFrame, punch_holes
from limbtrack.preprocessing.depth_metrics import RepairScores, outline_band, score_repair, HOLE_TYPE_NAMES
from limbtrack.preprocessing.depth_repair import repair_depth
from limbtrack.sensors.datasets import dataset_path
from limbtrack.sensors.depth_sim import DepthFrame, render_depth_frame
from limbtrack.sensors.loaders.depth_frames import load_utd_mhad_depth, read_depth_png

from .scenarios import make_scenario

Repair = Callable[[np.ndarray, object, float], np.ndarray]
"""``repair(observed, roi, parallax_px_m) -> repaired``: (rows, columns) uint16 mm in and out;
``parallax_px_m`` (focal length in px times emitter baseline in m) sizes the shadow bands."""

BASELINE_M = 0.075
"""Emitter-sensor baseline of the Kinect (m), as the renderer and the hole punching use it."""

INPAINT_RADIUS_PX = 3
"""Neighbourhood radius of ``cv2.inpaint`` (px)."""

PAPER_TABLE_2 = {"zeros_before": 31601, "zeros_after": 15363, "mse_before": 22.677, "mse_after": 3.067}
"""The paper's table 2 (one Kinect v2 frame, 512x424): zero-pixel count P (eq. 26) and MSE (eq. 27)
before and after the variable-parameter pixel filter. The paper does not say what its MSE compares."""


def nearest_fill(depth: np.ndarray) -> np.ndarray:
    """Every zero of ``depth`` (rows, columns) uint16 takes the depth of its nearest non-zero pixel
    (Euclidean distance transform with pixel labels, OpenCV's 5x5 mask); a new array."""
    missing = (depth == 0).astype(np.uint8)
    if not missing.any():
        return depth.copy()
    _, labels = cv2.distanceTransformWithLabels(missing, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL)
    lookup = np.zeros(int(labels.max()) + 1, dtype=np.uint16)
    valid = missing == 0
    lookup[labels[valid]] = depth[valid]
    return lookup[labels]


def inpaint(depth: np.ndarray, flags: int) -> np.ndarray:
    """``cv2.inpaint`` of the zero pixels of a uint16 depth map (OpenCV inpaints 16-bit images)."""
    return cv2.inpaint(depth, (depth == 0).astype(np.uint8), INPAINT_RADIUS_PX, flags)


REPAIRS: dict[str, Repair] = {
    "paper-fast": lambda d, roi, px: repair_depth(d, "paper", roi),
    "paper-reference": lambda d, roi, px: repair_depth(d, "paper", roi, implementation="reference"),
    "improved": lambda d, roi, px: repair_depth(d, "improved", roi, parallax_px_m=px),
    "telea": lambda d, roi, px: inpaint(d, cv2.INPAINT_TELEA),
    "ns": lambda d, roi, px: inpaint(d, cv2.INPAINT_NS),
    "nearest": lambda d, roi, px: nearest_fill(d),
}
"""Every repair the benchmark and the notebook compare, by name."""


@dataclass(frozen=True)
class ScoredFrame:
    """One frame to repair and score. truth may hold 0 where the true depth is unknown; roi is
    ``(x0, y0, x1, y1)`` or None; person_mask is None when there is no person to outline."""

    name: str
    truth: np.ndarray
    observed: np.ndarray
    hole_type: np.ndarray
    roi: tuple[int, int, int, int] | None
    person_mask: np.ndarray | None
    parallax_px_m: float


def synthetic_frames(n: int = 4, seed: int = 0, **hole_params: float) -> list[ScoredFrame]:
    """``n`` Kinect v2 frames of the ``wrist-raise`` scenario at evenly spaced times (about 14 %
    holes with the renderer's defaults), frame k rendered with seed ``seed + k``."""
    motion = make_scenario("wrist-raise").motion
    frames = []
    for k, i in enumerate(np.linspace(0, len(motion.t) - 1, n).astype(int)):
        joints = {name: track[i] for name, track in motion.joints.items()}
        f: DepthFrame = render_depth_frame(joints, seed=seed + k, frame_index=k, **hole_params)
        frames.append(ScoredFrame(f"synthetic t={motion.t[i]:.2f}s", f.true, f.observed, f.hole_type, f.roi,
                                  f.person_mask, f.intrinsics.fx * BASELINE_M))
    return frames


REAL_FRAMES = {
    "TUM": ("TestData/RGBD/other_formats/TUM_depth.png", "tum", 525.0),
    "SUN": ("TestData/RGBD/other_formats/SUN_depth.png", "sun", 525.0),
    "Redwood": ("TestData/RGBD/depth/00000.png", "mm", 525.0),
}
"""Real 640x480 frames in ``datasets/rgbd-frames``: path, encoding, focal length (px)."""


def real_frame(name: str) -> np.ndarray:
    """A real frame of ``REAL_FRAMES`` as (480, 640) uint16 mm."""
    path, encoding, _ = REAL_FRAMES[name]
    return read_depth_png(dataset_path("rgbd-frames", path), encoding)


def punched_frames(seed: int = 0) -> list[ScoredFrame]:
    """The real frames with Kinect-shaped holes punched in (``punch_holes``, shadow width from
    each frame's focal length and a 75 mm baseline); scored on the punched pixels."""
    frames = []
    for name, (_, _, focal) in REAL_FRAMES.items():
        p: PunchedFrame = punch_holes(real_frame(name), seed=seed, focal_px=focal, baseline_mm=1000 * BASELINE_M)
        frames.append(ScoredFrame(f"{name} punched", p.truth, p.observed, p.hole_type, None, None, focal * BASELINE_M))
    return frames


UTD_FOCAL_PX = 285.63
"""Kinect v1 depth focal length at 320x240 (px), the camera of the UTD-MHAD clips."""


def utd_frames(step: int = 10) -> list[np.ndarray]:
    """Every ``step``-th frame of the shipped UTD-MHAD depth clips, (240, 320) uint16 mm each."""
    frames = []
    for path in sorted(dataset_path("utd-mhad", "Depth").glob("*_depth.mat")):
        clip = load_utd_mhad_depth(path)
        frames.extend(clip[::step])
    return frames


def silhouette_interior(depth: np.ndarray, close_px: int = 7) -> np.ndarray:
    """Bool mask of the person's silhouette with its holes closed: the morphological closing of
    ``depth != 0`` with a ``close_px`` disc, holes of its outer contours filled."""
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (close_px, close_px))
    pad = close_px  # closed on a zero-padded copy, so the frame's border is background, not foreground
    padded = np.pad((depth != 0).astype(np.uint8), pad)
    closed = np.ascontiguousarray(cv2.morphologyEx(padded, cv2.MORPH_CLOSE, kernel)[pad:-pad, pad:-pad])
    contours, _ = cv2.findContours(closed, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    filled = np.zeros_like(closed)
    cv2.drawContours(filled, contours, -1, 1, thickness=-1)
    return filled != 0


def utd_table(repairs: Mapping[str, Repair], frames: Sequence[np.ndarray]) -> dict[str, dict[str, float]]:
    """Per repair, over the UTD-MHAD frames: holes inside the silhouettes before and after, the
    share of them filled, and the background pixels (outside the silhouettes) given a depth."""
    out = {}
    for name, repair in repairs.items():
        before = after = leaked = 0
        for depth in frames:
            inside = silhouette_interior(depth)
            rep = repair(depth, None, UTD_FOCAL_PX * BASELINE_M)
            before += int(np.count_nonzero(inside & (depth == 0)))
            after += int(np.count_nonzero(inside & (rep == 0)))
            leaked += int(np.count_nonzero(~inside & (rep != 0) & (depth == 0)))
        out[name] = {"interior_holes_before": before, "interior_holes_after": after,
                     "interior_fill_rate": 1.0 - after / before if before else float("nan"),
                     "background_filled": leaked}
    return out


def pooled_table(
    frames: Sequence[ScoredFrame], repaired: Sequence[np.ndarray], outline_px: int = 4
) -> dict[str, RepairScores]:
    """``score_repair`` over all ``frames`` at once (their pixels pooled): "all", each hole type,
    "roi" and "person outline" when the frames have them."""
    stack = lambda arrays: np.concatenate([np.asarray(a).reshape(-1) for a in arrays])  # noqa: E731
    truth = stack(f.truth for f in frames)
    observed = stack(f.observed for f in frames)
    rep = stack(repaired)
    hole_type = stack(f.hole_type for f in frames)
    table = {"all": score_repair(truth, observed, rep)}
    for code in sorted(int(c) for c in np.unique(hole_type) if c):
        table[HOLE_TYPE_NAMES.get(code, f"type {code}")] = score_repair(truth, observed, rep, hole_type == code)
    if all(f.roi is not None for f in frames):
        roi = []
        for f in frames:
            m = np.zeros(f.observed.shape, dtype=bool)
            x0, y0, x1, y1 = f.roi
            m[y0:y1, x0:x1] = True
            roi.append(m)
        table["roi"] = score_repair(truth, observed, rep, stack(roi))
    if all(f.person_mask is not None for f in frames):
        table["person outline"] = score_repair(
            truth, observed, rep, stack(outline_band(f.person_mask, outline_px) for f in frames))
    return table


def evaluate(
    repairs: Mapping[str, Repair], frames: Sequence[ScoredFrame], extra_groups: bool = True
) -> dict[str, dict[str, RepairScores]]:
    """Repair every frame with every repair; the pooled table per repair. With ``extra_groups``,
    each table also scores the pixels the paper's filter fills ("paper-filled"), if "paper-fast"
    is among the repairs."""
    results = {name: [repair(f.observed, f.roi, f.parallax_px_m) for f in frames] for name, repair in repairs.items()}
    tables = {name: pooled_table(frames, reps) for name, reps in results.items()}
    if extra_groups and "paper-fast" in results:
        stack = lambda arrays: np.concatenate([np.asarray(a).reshape(-1) for a in arrays])  # noqa: E731
        paper_filled = stack(r != 0 for r in results["paper-fast"]) & stack(f.observed == 0 for f in frames)
        truth, observed = stack(f.truth for f in frames), stack(f.observed for f in frames)
        for name, reps in results.items():
            tables[name]["paper-filled"] = score_repair(truth, observed, stack(reps), paper_filled)
    return tables
