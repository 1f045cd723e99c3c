"""The windows and thresholds of the paper's two-window pixel filter (eq. 16).

Its own module so that the filter's reference form (``depth_repair``) and its fast form
(``depth_repair_fast``) both import it one way, without an import circle.
"""

from __future__ import annotations

from dataclasses import dataclass

from .depth_checks import check_count_threshold, check_odd_window


@dataclass(frozen=True)
class PixelFilterParams:
    """Windows and thresholds of the two-window pixel filter (paper eq. 16).

    inner, outer: odd side lengths (pixels) of the square windows centred on the candidate,
        3 <= inner < outer.
    t1, t2: thresholds on n1, n2, the counts of valid (non-zero) pixels in the inner and outer
        window; the candidate is filled when n1 >= t1 or n2 >= t2. 1 <= t1 <= inner**2 - 1 and
        1 <= t2 <= outer**2 - 1 (the centre itself is missing).
    """

    inner: int
    outer: int
    t1: int
    t2: int

    def __post_init__(self) -> None:
        inner = check_odd_window(self.inner, "inner")
        outer = check_odd_window(self.outer, "outer")
        if inner >= outer:
            raise ValueError(
                f"inner window {inner} must be smaller than the outer window {outer} (paper eq. 16 "
                "nests the inner window inside the outer one)"
            )
        check_count_threshold(self.t1, "t1", inner)
        check_count_threshold(self.t2, "t2", outer)
