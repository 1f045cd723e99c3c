"""Per-movement kinematic metrics of the stroke-rehabilitation core set (Kwakkel et al., Int J
Stroke 14:783 (2019); Schwarz et al., JNER 19:1 (2022), doi 10.1186/s12984-021-00979-0).

For one movement of a ``Segmentation`` (low-passed positions, speed, onset and offset):

- ``duration_s``: offset time minus onset time (movement time), s;
- ``path_length_m``: ``Σ |p[k+1] - p[k]|`` of the low-passed positions from onset to offset, m;
- ``path_ratio``: path length over the straight line from the onset to the offset position
  (1 for a straight reach; left undefined, NaN, when the movement ends within
  ``MIN_STRAIGHT_LINE_M`` of where it started, e.g. a reach and return, whose ratio means nothing);
- ``peak_speed_mps``: the largest speed, m/s;
- ``time_to_peak_pct``: time from onset to the peak speed as a percentage of the duration;
- ``n_velocity_peaks`` (onset to offset), ``sparc``, ``ldlj`` (on the movement's smoothness
  support, ``assessment.segmentation`` step 6): ``assessment.smoothness``.
"""

from __future__ import annotations

import numpy as np

from .segmentation import Movement, Segmentation
from .smoothness import ldlj, n_velocity_peaks, sparc

METRICS = ("duration_s", "path_length_m", "path_ratio", "peak_speed_mps", "time_to_peak_pct",
           "n_velocity_peaks", "sparc", "ldlj")
"""The per-movement metrics, in the column order of ``movements.csv``."""
MIN_STRAIGHT_LINE_M = 0.02
"""m, shortest start-to-end line for which a path ratio is reported."""


def movement_metrics(seg: Segmentation, movement: Movement) -> dict[str, float]:
    """``METRICS`` of one movement of ``seg``: {name: value}; NaN only where a metric is undefined
    (``path_ratio`` of a movement that returns to its start)."""
    a, b = movement.start, movement.end + 1
    p, fs = seg.pos[a:b], seg.fs
    profile = seg.speed[movement.tail_start: movement.tail_end + 1]
    duration = (b - 1 - a) / fs
    path = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    straight = float(np.linalg.norm(p[-1] - p[0]))
    return {
        "duration_s": duration,
        "path_length_m": path,
        "path_ratio": path / straight if straight >= MIN_STRAIGHT_LINE_M else float("nan"),
        "peak_speed_mps": float(seg.speed[movement.peak]),
        "time_to_peak_pct": 100.0 * (movement.peak - a) / max(b - 1 - a, 1),
        "n_velocity_peaks": float(n_velocity_peaks(seg.speed[a:b], fs)),
        "sparc": sparc(profile, fs),
        "ldlj": ldlj(profile, fs),
    }


__all__ = ["METRICS", "MIN_STRAIGHT_LINE_M", "movement_metrics"]


def metric_array(seg: Segmentation) -> tuple[np.ndarray, np.ndarray]:
    """Every movement of ``seg``: (intervals (n, 2) onset and offset times s, values (n, len(METRICS)))."""
    intervals = np.array([[seg.t[m.start], seg.t[m.end]] for m in seg.movements], dtype=float).reshape(-1, 2)
    rows = [movement_metrics(seg, m) for m in seg.movements]
    values = np.array([[row[k] for k in METRICS] for row in rows], dtype=float).reshape(-1, len(METRICS))
    return intervals, values


__all__ += ["metric_array"]
