"""Scores of a depth repair: the paper's P (eq. 26) and MSE (eq. 27), and the figures a reader
needs to judge a repair against ground truth, broken down by hole type and by region.

All frames are (rows, columns) uint16 depths, 0 = missing, in millimetres. ``truth`` is the
complete depth where known (0 where unknown: such pixels are counted, never scored).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Mapping

import numpy as np

from .depth_checks import RoiLike, check_same_shape, roi_mask

HOLE_TYPE_NAMES: dict[int, str] = {
    1: "shadow band",
    2: "speckle",
    3: "edge dropout",
    4: "low-reflectance blob",
    5: "vignetting",
    6: "out of range",
}
"""Hole-type codes of the depth renderer and of ``preprocessing.depth_holes`` (0 = no hole)."""

GROSS_ERROR_MM = 100.0
"""A filled depth more than this far from the truth (mm) is a gross error."""


def zero_count(depth: np.ndarray) -> int:
    """P, the number of zero-depth (missing) pixels of a frame (paper eq. 26)."""
    return int(np.count_nonzero(np.asarray(depth) == 0))


def mse(image_i: np.ndarray, image_k: np.ndarray) -> float:
    """MSE = 1/(m n) sum_u sum_v (I(u,v) - K(u,v))^2 over all m x n pixels (paper eq. 27).

    Units: the square of the images' units (mm^2 for depth in mm). Computed in float64.
    """
    i = np.asarray(image_i, dtype=np.float64)
    k = np.asarray(image_k, dtype=np.float64)
    check_same_shape([i, k], ["image_i", "image_k"])
    return float(np.mean((i - k) ** 2))


@dataclass(frozen=True)
class RepairScores:
    """Scores of one repair over one group of pixels (a region or a hole type).

    pixels: pixels in the group. holes: of those, missing in the observed frame. scored: holes
    with ground truth (truth != 0). filled: holes the repair gave a depth. fill_rate:
    filled / holes. mae_mm, rmse_mm: error of the filled, scored pixels against the truth (mm;
    NaN if none). gross_rate: fraction of those off by more than ``GROSS_ERROR_MM``.
    valid_changed: valid observed pixels of the group whose value the repair changed (must be 0).
    zeros_before, zeros_after: P (eq. 26) of the group before and after the repair.
    """

    pixels: int
    holes: int
    scored: int
    filled: int
    fill_rate: float
    mae_mm: float
    rmse_mm: float
    gross_rate: float
    valid_changed: int
    zeros_before: int
    zeros_after: int

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def score_repair(
    truth: np.ndarray,
    observed: np.ndarray,
    repaired: np.ndarray,
    group: np.ndarray | None = None,
    gross_mm: float = GROSS_ERROR_MM,
) -> RepairScores:
    """Score ``repaired`` (the repair of ``observed``) against ``truth`` over the bool mask ``group``
    (all pixels if None). All three frames (rows, columns); see ``RepairScores`` for the fields."""
    truth, observed, repaired = (np.asarray(a) for a in (truth, observed, repaired))
    check_same_shape([truth, observed, repaired], ["truth", "observed", "repaired"])
    group = np.ones(observed.shape, dtype=bool) if group is None else np.asarray(group, dtype=bool)
    check_same_shape([observed, group], ["observed", "group"])
    holes = group & (observed == 0)
    filled = holes & (repaired != 0)
    scored_filled = filled & (truth != 0)
    err = np.abs(repaired[scored_filled].astype(np.float64) - truth[scored_filled].astype(np.float64))
    n_holes = int(holes.sum())
    return RepairScores(
        pixels=int(group.sum()),
        holes=n_holes,
        scored=int((holes & (truth != 0)).sum()),
        filled=int(filled.sum()),
        fill_rate=float(filled.sum() / n_holes) if n_holes else float("nan"),
        mae_mm=float(err.mean()) if err.size else float("nan"),
        rmse_mm=float(np.sqrt(np.mean(err ** 2))) if err.size else float("nan"),
        gross_rate=float(np.mean(err > gross_mm)) if err.size else float("nan"),
        valid_changed=int((group & (observed != 0) & (repaired != observed)).sum()),
        zeros_before=n_holes,
        zeros_after=int((group & (repaired == 0)).sum()),
    )


def outline_band(person_mask: np.ndarray, width_px: int = 4) -> np.ndarray:
    """Pixels within ``width_px`` of the boundary of the bool ``person_mask`` (rows, columns), on
    either side: the person's outline, where shadows and edge dropouts gather."""
    mask = np.asarray(person_mask, dtype=np.uint8)
    import cv2  # here, not at module level: the live pipeline imports this package and never scores depth

    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * width_px + 1, 2 * width_px + 1))
    return (cv2.dilate(mask, kernel) != 0) & (cv2.erode(mask, kernel, borderType=cv2.BORDER_REPLICATE) == 0)


def repair_table(
    truth: np.ndarray,
    observed: np.ndarray,
    repaired: np.ndarray,
    hole_type: np.ndarray | None = None,
    roi: RoiLike = None,
    person_mask: np.ndarray | None = None,
    outline_px: int = 4,
    type_names: Mapping[int, str] = HOLE_TYPE_NAMES,
) -> dict[str, RepairScores]:
    """``score_repair`` for the whole frame ("all"), each hole type present in ``hole_type``
    (uint8 codes, named by ``type_names``), the region of interest ("roi") and the person's
    outline ("person outline", ``outline_band`` of ``person_mask``). Keys in that order."""
    table = {"all": score_repair(truth, observed, repaired)}
    if hole_type is not None:
        hole_type = np.asarray(hole_type)
        for code in sorted(int(c) for c in np.unique(hole_type) if c != 0):
            name = type_names.get(code, f"type {code}")
            table[name] = score_repair(truth, observed, repaired, hole_type == code)
    if roi is not None:
        table["roi"] = score_repair(truth, observed, repaired, roi_mask(roi, np.shape(observed)))
    if person_mask is not None:
        table["person outline"] = score_repair(truth, observed, repaired, outline_band(person_mask, outline_px))
    return table


def format_table(tables: Mapping[str, Mapping[str, RepairScores]], columns: tuple[str, ...] = (
    "holes", "fill_rate", "mae_mm", "rmse_mm", "gross_rate", "valid_changed")) -> str:
    """Plain-text table of several methods' ``repair_table`` results, one line per method and group."""
    header = f"{'method':<16} {'group':<22}" + "".join(f"{c:>14}" for c in columns)
    lines = [header, "-" * len(header)]
    for method, table in tables.items():
        for group, scores in table.items():
            cells = []
            for c in columns:
                v = getattr(scores, c)
                cells.append(f"{v:>14d}" if isinstance(v, int) else f"{v:>14.3f}")
            lines.append(f"{method:<16} {group:<22}" + "".join(cells))
    return "\n".join(lines)
