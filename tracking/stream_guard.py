"""Guard of one input stream: timestamps checked, late samples reordered or dropped, counts kept.

A live sensor stream misbehaves in a few known ways: a sample carries NaN or inf, a timestamp is
repeated, a packet arrives after a later one, the clock jumps. ``StreamGuard`` sits in front of
each of ``LiveTracker``'s streams and never raises for any of them; it releases the accepted
samples in time order and counts the rest:

- ``nonfinite``: the timestamp or the sample's values are not finite (the caller says whether the
  values are: a Kinect joint that is not tracked legitimately carries NaN, an IMU sample never);
- ``duplicate``: a timestamp equal to one already accepted;
- ``late``: older than the newest released sample (with ``reorder_window`` 0 s every sample older
  than the previous one is late: it is dropped, never re-sorted);
- ``clock_jumps``: a step between consecutive accepted timestamps larger than ``clock_jump`` s
  forward (the sample is kept: the stream continues from there, and the estimator's uncertainty
  grows over the gap), or a sample more than ``clock_jump`` s behind the newest one (rejected as
  late as well). Each jump is kept in ``jumps`` as (previous t, new t), bounded.

With ``reorder_window`` w > 0 a sample is held until a sample at least w s newer has arrived
(its latency grows by w), so packets out of order by less than w are released in order
(``reordered`` counts the samples that arrived before an older one). Memory: the held samples
(those within w s of the newest) and the last ``MAX_JUMPS`` jumps.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any

MAX_JUMPS = 64
"""Clock jumps remembered per stream (the count itself is unbounded)."""


@dataclass
class StreamCounts:
    """What a guard accepted and rejected (counts of samples)."""

    accepted: int = 0
    nonfinite: int = 0
    duplicate: int = 0
    late: int = 0
    reordered: int = 0
    clock_jumps: int = 0
    jumps: deque = field(default_factory=lambda: deque(maxlen=MAX_JUMPS))

    @property
    def rejected(self) -> int:
        """Samples not passed on (non-finite, duplicate or late)."""
        return self.nonfinite + self.duplicate + self.late


class StreamGuard:
    """Validates and orders one stream's samples (module docstring).

    Parameters
    ----------
    reorder_window : s, how long a sample is held for older ones to arrive (0: no reordering).
    clock_jump : s, a gap between consecutive timestamps above this counts as a clock jump.
    """

    def __init__(self, reorder_window: float = 0.0, clock_jump: float = 1.0) -> None:
        if not (math.isfinite(reorder_window) and reorder_window >= 0):
            raise ValueError(f"reorder_window: must be a number of seconds >= 0, got {reorder_window}")
        if not (math.isfinite(clock_jump) and clock_jump > 0):
            raise ValueError(f"clock_jump: must be a positive number of seconds, got {clock_jump}")
        self.reorder_window = float(reorder_window)
        self.clock_jump = float(clock_jump)
        self.counts = StreamCounts()
        self._held: list[tuple[float, int, Any]] = []
        self._held_times: set[float] = set()
        self._order = itertools.count()
        self._newest = -math.inf  # newest timestamp accepted
        self._released = -math.inf  # newest timestamp released

    @property
    def newest(self) -> float:
        """s, the newest accepted timestamp (-inf before the first)."""
        return self._newest

    def push(self, t: float, payload: Any, finite: bool = True) -> list[tuple[float, Any]]:
        """Offer one sample; returns the samples released, ``[(t, payload), ...]`` in time order.

        ``finite`` : False when the caller found NaN or inf in the sample's values.
        """
        try:
            t = float(t)
        except (TypeError, ValueError):
            t = math.nan
        c = self.counts
        newest = self._newest
        if (finite and newest < t < math.inf and not self._held and self.reorder_window == 0.0
                and (t - newest <= self.clock_jump or newest == -math.inf)):
            # the common case, in order and no jump: what the checks below conclude for it, without them
            self._newest = self._released = t
            c.accepted += 1
            return [(t, payload)]
        if not (math.isfinite(t) and finite):
            c.nonfinite += 1
            return []
        if t in self._held_times or t == self._released:
            c.duplicate += 1
            return []
        if t < self._released or t < self._newest - self.clock_jump:
            if t < self._newest - self.clock_jump:
                self._jump(self._newest, t)
            c.late += 1
            return []
        if t < self._newest:
            c.reordered += 1
        elif self._newest > -math.inf and t - self._newest > self.clock_jump:
            self._jump(self._newest, t)
        self._newest = max(self._newest, t)
        c.accepted += 1
        if not self._held and self.reorder_window == 0.0:  # nothing to reorder: released at once
            self._released = t
            return [(t, payload)]
        heapq.heappush(self._held, (t, next(self._order), payload))
        self._held_times.add(t)
        return self._release(self._newest - self.reorder_window)

    def flush(self) -> list[tuple[float, Any]]:
        """Every held sample, in time order (end of stream)."""
        return self._release(math.inf)

    def _release(self, up_to: float) -> list[tuple[float, Any]]:
        out = []
        while self._held and self._held[0][0] <= up_to:
            t, _, payload = heapq.heappop(self._held)
            self._held_times.discard(t)
            self._released = t
            out.append((t, payload))
        return out

    def _jump(self, before: float, after: float) -> None:
        self.counts.clock_jumps += 1
        self.counts.jumps.append((before, after))


__all__ = ["MAX_JUMPS", "StreamCounts", "StreamGuard"]
