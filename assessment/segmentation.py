"""Movement segmentation of a wrist track: filter, speed, onsets and offsets, movements split at rests.

The pipeline (defaults in ``SegmentationParams``):

1. **Low-pass**: each finite stretch of the positions (K, 3) m is filtered by a Butterworth
   low-pass of order 2 at 6 Hz, run forward and backward (zero phase; the effective order is 4).
   This is the usual choice for reaching kinematics from motion capture (e.g. Murphy et al.,
   "Kinematic variables quantifying upper-extremity performance after stroke during reaching and
   drinking from a glass", Neurorehabil. Neural Repair 25:71 (2011), 6 Hz) and it removes the
   Kinect's frame-to-frame jitter, which a speed would otherwise amplify.
2. **Speed**: ``|d p / dt|`` by central differences of the filtered positions, m/s.
3. **Active stretches, split at rests**: found on the speed of the positions low-passed at
   ``rest_cutoff_hz`` = 2 Hz (the same filter, lower cut-off): a half period of that cut-off is
   ``min_rest_s``, so dips and jitter shorter than a rest are averaged out before the thresholds
   see them (the speed noise of white position noise is 5x smaller there than at 6 Hz). A
   stretch starts when that speed rises above ``enter_speed_mps`` and ends when it falls below
   ``exit_speed_mps`` (hysteresis, so jitter around one threshold does not chop a movement);
   stretches separated by less than ``min_rest_s`` are merged, stretches shorter than
   ``min_duration_s`` are dropped. Each movement owns the samples from the middle of the rest
   before it to the middle of the rest after it. A movement is thus split at rests only: a
   reach and return without a pause, or sub-movements joined by a brief dip, are one movement
   with several velocity peaks. The 2 Hz was compared with 1, 1.5, 4 and 6 Hz on the shipped
   data (BROAD trials 14, 16, 21, 24, 27 and four synthetic scenarios, two seeds, the tracks of
   ``robust``, ``robust-rts``, ``gated-kalman`` and ``kinect-interp`` against the truth's
   movements; ``benchmarks/assessment.py`` section 6, ``docs/assessment.md``): 1-2 Hz found
   91-98 % of the truth's movements on the fused tracks, 6 Hz 71 % on ``robust``; no cut-off in
   1-2 Hz won on every track, and 2 Hz is kept for its tie to ``min_rest_s``.
4. **Onset and offset**: inside its own samples, a movement runs from the first to the last
   sample whose speed (6 Hz) is at least ``fraction`` of the movement's peak speed (``fraction``
   = 0.10, the common choice; the drinking-task protocol of Murphy et al. 2011 uses 0.02,
   ``DRINKING_TASK``). A movement still above that level at the edge of the track or of a gap
   was cut by it; it is dropped and a note says so.
5. **The movement's own cut-off**: a fixed 6 Hz passes speed noise that matters for a slow
   movement (1 mm of white position noise at 100 Hz leaves 6.7 mm/s of speed noise per axis,
   2.4 % of the peak of a 0.3 m reach in 2 s), while a movement of duration T has its speed
   spectrum within about 2/T Hz (the minimum-jerk profile's falls below 0.05 of its DC value at
   1.67/T Hz and its sidelobes stay under it: the first is 0.041 at 2.22/T;
   ``benchmarks/assessment.py`` sections 1 and 2). Each movement's positions are therefore
   low-passed again (same filter) at ``band_factor`` (2.5) times its band edge, at most
   ``cutoff_hz``: the last frequency (at most 10 Hz) where the magnitude spectrum of its 6 Hz
   velocity over its smoothness support (the root of the power summed over the axes, normalised
   to its maximum, zero-padded as SPARC's; ``smoothness.band_edge``) is at least 0.05. For a
   straight reach this is the edge of SPARC's band of its speed; the velocity rather than the
   speed because a long movement going back and forth (a BROAD translation phase) has a speed
   spectrum dominated by its mean speed, whose edge would be far too low, while its velocity's
   spectrum peaks at the back-and-forth rate. The cut-off is rounded up to a multiple of
   ``CUTOFF_STEP_HZ`` (0.25 Hz), and movements sharing one are filtered in one pass; the
   zero-phase filter's gain at the edge is at least 1 / (1 + 0.4^4) = 0.975. A movement with faster sub-movements has a wider band and keeps a
   higher cut-off, so its velocity peaks and SPARC are not smoothed away; a Kinect stream's
   jitter widens the band to the 6 Hz cap. The
   onset, offset and peak are then found again (step 4) on that speed; a minimum-jerk reach
   loses 0.1 % of its peak speed to it.
6. **Smoothness support**: SPARC and LDLJ see the speed profile from the onset and offset
   continued down the flanks while the speed keeps falling, to ``tail_fraction`` (2 %) of the
   peak or the flank's trough (the noise floor). Cutting the profile at 10 % of its peak puts a
   step into its spectrum: a minimum-jerk reach cut at 10 % has SPARC -1.53 instead of -1.40,
   while cut at 5 % or below it keeps -1.400. LDLJ depends on where the profile is cut whatever
   the level (its (t2 - t1)^3 and the end jerk): a 0.3 m minimum-jerk reach in 1.2 s gives -4.76
   as segmented against -5.32 for the whole profile (closed form; ``benchmarks/assessment.py``
   section 1), so compare LDLJ only between tracks segmented alike.

Nothing here modifies its inputs. Positions may hold NaN rows (gaps, untracked samples): the
filter runs on each finite stretch separately and no movement crosses a gap.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from limbtrack.preprocessing.time_offset import low_pass

from .smoothness import band_edge


@dataclass(frozen=True)
class SegmentationParams:
    """How movements are found (see the module docstring).

    cutoff_hz : low-pass cut-off (Hz); filter_order : Butterworth order of each pass.
    fraction : onset/offset at this fraction of the movement's peak speed (0.10; 0.02 for the
        drinking task).
    tail_fraction : the smoothness support (SPARC, LDLJ) continues down the speed's flanks to
        this fraction of the peak or to the flank's trough, whichever comes first (0.02).
    enter_speed_mps, exit_speed_mps : hysteresis thresholds (m/s) of the active stretches. The
        exit threshold sits above the speed noise of a Kinect v2 wrist after the 6 Hz filter
        (about 0.02-0.04 m/s rms), the enter threshold above twice that.
    min_rest_s : s, shorter pauses do not split a movement.
    min_duration_s : s, shorter active stretches are dropped (a jerk of jitter is not a movement).
    sampling_tolerance : largest relative deviation of a sampling interval from the median one.
    band_factor : each movement is filtered again at ``band_factor`` times its velocity's band edge (step 5),
        at most ``cutoff_hz``; 2.5 passes the band with at least 97.5 % of its amplitude. 0 keeps
        the one ``cutoff_hz`` filter for every movement.
    rest_cutoff_hz : Hz, low-pass of the speed on which rests are found (step 3); at or above
        ``cutoff_hz`` the 6 Hz speed itself is used.
    """

    cutoff_hz: float = 6.0
    filter_order: int = 2
    fraction: float = 0.10
    enter_speed_mps: float = 0.10
    exit_speed_mps: float = 0.05
    tail_fraction: float = 0.02
    min_rest_s: float = 0.25
    min_duration_s: float = 0.30
    sampling_tolerance: float = 0.05
    band_factor: float = 2.5
    rest_cutoff_hz: float = 2.0

    def __post_init__(self) -> None:
        if not 0 < self.fraction < 1:
            raise ValueError(f"fraction: the onset level is a fraction of the peak speed in (0, 1), got {self.fraction!r}")
        if not 0 < self.exit_speed_mps <= self.enter_speed_mps:
            raise ValueError(f"exit_speed_mps ({self.exit_speed_mps!r}) must be positive and at most "
                             f"enter_speed_mps ({self.enter_speed_mps!r}) m/s")
        for name in ("cutoff_hz", "min_duration_s", "rest_cutoff_hz"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be positive, got {getattr(self, name)!r}")
        if self.min_rest_s < 0 or self.sampling_tolerance < 0 or self.filter_order < 1 or self.band_factor < 0:
            raise ValueError("min_rest_s, sampling_tolerance and band_factor must be >= 0 and filter_order >= 1")


DEFAULT_PARAMS = SegmentationParams()
DRINKING_TASK = SegmentationParams(fraction=0.02)
"""The drinking-task protocol's onset and offset at 2 % of the peak speed (Murphy et al. 2011)."""


@dataclass(frozen=True)
class Movement:
    """One movement: sample indices of its onset ``start``, offset ``end`` (inclusive) and peak
    speed ``peak``, and of its smoothness support ``tail_start`` ... ``tail_end`` (inclusive): the
    onset and offset continued down the speed's flanks (see ``onsets_offsets``)."""

    start: int
    end: int
    peak: int
    tail_start: int
    tail_end: int


@dataclass(frozen=True)
class Segmentation:
    """A segmented track.

    t : (K,) s; fs : Hz; pos : (K, 3) m low-passed positions (NaN in gaps); speed : (K,) m/s
    (NaN in gaps); movements : in time order; notes : why samples or movements were left out.
    """

    t: np.ndarray
    fs: float
    pos: np.ndarray
    speed: np.ndarray
    movements: tuple[Movement, ...]
    notes: tuple[str, ...] = field(default=())


def sample_rate(t: np.ndarray, tolerance: float = DEFAULT_PARAMS.sampling_tolerance) -> float:
    """The sample rate (Hz) of uniformly sampled times ``t`` (K,) s; a clear ``ValueError`` otherwise."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t: need a 1-D array of at least 2 times, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t: times hold NaN or inf; drop those rows")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise ValueError(f"t: times must increase strictly (sample {i + 1} at {t[i + 1]!r} s); sort and de-duplicate them")
    step = float(np.median(dt))
    spread = float(np.max(np.abs(dt - step)) / step)
    if spread > tolerance:
        raise ValueError(
            f"t: irregular sampling (intervals from {dt.min():.4g} to {dt.max():.4g} s around a median of {step:.4g} s, "
            f"{100 * spread:.0f} % off; at most {100 * tolerance:g} % allowed); resample the track onto a uniform grid "
            "first (limbtrack.assessment.uniform_track, which `limbtrack assess` applies)")
    return 1.0 / step


def finite_runs(valid: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs (stop exclusive) of the runs of True in ``valid`` (K,) bool."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], valid.astype(np.int8), [0]])))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2])]


def smoothed_track(t: np.ndarray, pos: np.ndarray, params: SegmentationParams = DEFAULT_PARAMS
                   ) -> tuple[float, np.ndarray, np.ndarray, list[str]]:
    """(fs, low-passed positions (K, 3) m, speed (K,) m/s, notes) of a uniformly sampled track.

    Each finite stretch is filtered on its own; stretches shorter than ``min_duration_s`` (or the
    filter's 3 samples) stay NaN, and a note counts them.
    """
    fs = sample_rate(t, params.sampling_tolerance)
    p = np.asarray(pos, dtype=float)
    if p.shape != (np.size(t), 3):
        raise ValueError(f"pos: expected shape ({np.size(t)}, 3) m to match t, got {p.shape}")
    if not params.cutoff_hz < fs / 2:
        raise ValueError(f"the track is sampled at {fs:.3g} Hz, too slowly for the {params.cutoff_hz:g} Hz low-pass "
                         f"(it needs more than {2 * params.cutoff_hz:g} Hz); pass a lower cutoff_hz")
    valid = np.all(np.isfinite(p), axis=1)
    if not valid.any():
        raise ValueError("pos: every sample is NaN or inf; nothing to assess")
    out = np.full_like(p, np.nan)
    speed = np.full(p.shape[0], np.nan)
    least = max(3 * (2 * params.filter_order + 1) + 1, int(np.ceil(params.min_duration_s * fs)))
    short = 0
    for a, b in finite_runs(valid):
        if b - a < least:
            short += b - a
            continue
        out[a:b] = low_pass(p[a:b], fs, params.cutoff_hz, order=params.filter_order)
        speed[a:b] = np.linalg.norm(np.gradient(out[a:b], 1.0 / fs, axis=0), axis=1)
    notes = [f"{short} sample(s) in finite stretches shorter than {least} samples were left out"] if short else []
    if not np.isfinite(speed).any():
        raise ValueError(f"the track is too short to assess: no finite stretch reaches {least} samples "
                         f"({least / fs:.2f} s at {fs:.3g} Hz)")
    return fs, out, speed, notes


def active_stretches(speed: np.ndarray, fs: float, params: SegmentationParams = DEFAULT_PARAMS) -> list[tuple[int, int]]:
    """(start, stop) index pairs (stop exclusive) of the active stretches of ``speed`` (K,) m/s (step 3).

    NaN speed (a gap) ends a stretch and is never merged across.
    """
    v = np.asarray(speed, dtype=float)
    finite = np.isfinite(v)
    vv = np.where(finite, v, 0.0)
    above = vv > params.enter_speed_mps
    below = (vv < params.exit_speed_mps) | ~finite
    # hysteresis: state switches on at "above", off at "below", held in between
    events = np.where(above, 1, np.where(below, 0, -1))
    idx = np.where(events >= 0, np.arange(v.size), 0)
    np.maximum.accumulate(idx, out=idx)
    state = np.where(events[idx] >= 0, events[idx], 0).astype(bool)
    state[0] = above[0]
    runs = finite_runs(state)
    merged: list[tuple[int, int]] = []
    gap = params.min_rest_s * fs
    for a, b in runs:
        if merged and a - merged[-1][1] < gap and finite[merged[-1][1]: a].all():
            merged[-1] = (merged[-1][0], b)
        else:
            merged.append((a, b))
    return [(a, b) for a, b in merged if (b - a) / fs >= params.min_duration_s]


def _edge(v: np.ndarray, inside: int, limit: int, level: float, step: int) -> int:
    """From ``inside`` walk by ``step`` (-1 back, +1 forward) while the next sample before ``limit``
    stays at or above ``level``; the last index reached."""
    k = inside
    while k + step != limit and np.isfinite(v[k + step]) and v[k + step] >= level:
        k += step
    return k


def descend_flank(v: np.ndarray, k: int, limit: int, floor: float, step: int) -> int:
    """From index ``k`` of the speed ``v`` walk by ``step`` (-1 back, +1 forward, stopping before
    index ``limit``) down the flank while the speed keeps falling and stays above ``floor``; the
    last index reached."""
    while k + step != limit and np.isfinite(v[k + step]) and floor < v[k + step] < v[k]:
        k += step
    return k


def owned_regions(stretches: list[tuple[int, int]], size: int) -> list[tuple[int, int]]:
    """(lo, hi) index pairs (hi exclusive): each active stretch owns the samples from the middle of
    the rest before it to the middle of the rest after it (the track's ends for the first and last)."""
    bounds = [0] + [(b + a2) // 2 for (_, b), (a2, _) in zip(stretches[:-1], stretches[1:])] + [size]
    return list(zip(bounds[:-1], bounds[1:]))


def movement_in(v: np.ndarray, stretch: tuple[int, int], region: tuple[int, int], fraction: float,
                tail_fraction: float = 0.02) -> Movement | None:
    """The movement of one active ``stretch`` (a, b) of the speed ``v`` (K,) m/s inside its
    ``region`` (lo, hi) (step 4), or None when it is cut by a track edge or a gap.

    The onset is where the speed, followed back from the stretch, falls below ``fraction`` of the
    peak (the first sample at that level inside the stretch when the stretch starts below it); the
    offset likewise forward. The smoothness support (``tail_start``, ``tail_end``) continues down
    the flanks while the speed keeps falling and stays above ``tail_fraction`` of the peak.
    """
    (a, b), (lo, hi) = stretch, region
    peak = a + int(np.nanargmax(v[a:b]))
    level = fraction * v[peak]
    high = a + np.flatnonzero(v[a:b] >= level)
    start = _edge(v, int(high[0]), lo - 1, level, -1)
    end = _edge(v, int(high[-1]), hi, level, +1)
    if start == 0 or not np.isfinite(v[start - 1]) or end == v.size - 1 or not np.isfinite(v[end + 1]):
        return None
    floor = min(fraction, tail_fraction) * v[peak]
    return Movement(start=start, end=end, peak=peak, tail_start=descend_flank(v, start, lo - 1, floor, -1),
                    tail_end=descend_flank(v, end, hi, floor, +1))


def onsets_offsets(speed: np.ndarray, stretches: list[tuple[int, int]], fraction: float,
                   tail_fraction: float = 0.02) -> tuple[list[Movement], int]:
    """Movements from active ``stretches`` (step 4, ``movement_in`` in each stretch's owned region),
    and how many were cut by a track edge or gap."""
    v = np.asarray(speed, dtype=float)
    found = [movement_in(v, s, r, fraction, tail_fraction) for s, r in zip(stretches, owned_regions(stretches, v.size))]
    return [m for m in found if m is not None], sum(m is None for m in found)


def band_cutoff(velocity: np.ndarray, fs: float, params: SegmentationParams = DEFAULT_PARAMS) -> float:
    """Hz, the low-pass cut-off of one movement (step 5): ``band_factor`` times the band edge
    (``smoothness.band_edge``) of its velocity ``velocity`` (N, 3) m/s over its smoothness support,
    rounded up to a multiple of ``CUTOFF_STEP_HZ``, at most ``cutoff_hz``."""
    if params.band_factor <= 0:
        return params.cutoff_hz
    edge = band_edge(velocity, fs)
    if edge <= 0:
        return params.cutoff_hz
    return min(params.cutoff_hz, float(np.ceil(params.band_factor * edge / CUTOFF_STEP_HZ)) * CUTOFF_STEP_HZ)


CUTOFF_STEP_HZ = 0.25
"""Hz, a movement's own cut-off is rounded up to a multiple of this (so its band keeps at least the
stated gain) and movements with the same cut-off are filtered in one pass (``refiltered``)."""
REFILTER_PAD_PERIODS = 3.0
"""Periods of a movement's cut-off filtered on each side of its region beyond it (``refiltered``)."""


def refiltered(pos: np.ndarray, fs: float, pieces: list[tuple[tuple[int, int], tuple[int, int]]], cutoff_hz: float,
               order: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """[(positions (n, 3) m, speed (n,) m/s)] over each ``region`` (lo, hi) of ``pieces``
    [(span, region)] of the raw positions ``pos`` (K, 3) m, low-passed at ``cutoff_hz`` (zero
    phase, Butterworth ``order``; ``preprocessing.time_offset.low_pass``). Each region is cut from
    its ``span`` (the finite stretch holding it) with ``REFILTER_PAD_PERIODS`` periods of the cut-off
    on each side, so the filter's edge transients stay outside the region; the cuts are filtered
    in one pass side by side (a shorter cut continued by its last sample)."""
    pad = int(np.ceil(REFILTER_PAD_PERIODS * fs / cutoff_hz))
    cuts = [(max(span[0], region[0] - pad), min(span[1], region[1] + pad)) for span, region in pieces]
    stack = np.empty((max(b - a for a, b in cuts), 3 * len(cuts)))
    for k, (a, b) in enumerate(cuts):
        stack[: b - a, 3 * k: 3 * k + 3] = pos[a:b]
        stack[b - a:, 3 * k: 3 * k + 3] = pos[b - 1]
    filtered = low_pass(stack, fs, cutoff_hz, order=order)
    velocity = np.gradient(filtered, 1.0 / fs, axis=0)
    out = []
    for k, ((a, _), (_, (lo, hi))) in enumerate(zip(cuts, pieces)):
        rows, cols = slice(lo - a, hi - a), slice(3 * k, 3 * k + 3)
        out.append((filtered[rows, cols], np.linalg.norm(velocity[rows, cols], axis=1)))
    return out


def refine_movements(pos: np.ndarray, filtered: np.ndarray, speed: np.ndarray, fs: float,
                     movements: list[Movement | None], stretches: list[tuple[int, int]],
                     regions: list[tuple[int, int]], params: SegmentationParams = DEFAULT_PARAMS) -> list[Movement | None]:
    """Step 5: re-filter each movement's region (lo, hi) at its own cut-off (``band_cutoff`` of its
    smoothness support) and find its onset, offset and support again on that speed.

    pos : (K, 3) m raw positions; filtered (K, 3) m and speed (K,) m/s of the first pass are
    updated in place over the refined regions (the caller's own arrays, made by
    ``segment_movements``); movements, stretches, regions : one per active stretch (None for a
    movement cut by an edge or gap, left as it is). Returns the movements, a refined one None when
    it is now cut by a gap or edge.
    """
    runs = finite_runs(np.isfinite(speed))
    starts = np.array([a for a, _ in runs])
    groups: dict[float, list[int]] = {}
    for k, m in enumerate(movements):
        if m is not None:
            support = filtered[m.tail_start: m.tail_end + 1]
            cutoff = band_cutoff(np.gradient(support, 1.0 / fs, axis=0), fs, params)
            if cutoff < params.cutoff_hz:
                groups.setdefault(cutoff, []).append(k)
    out = list(movements)
    for cutoff, members in groups.items():
        pieces = []
        for k in members:
            run = runs[int(np.searchsorted(starts, movements[k].peak, "right")) - 1]
            pieces.append((run, (max(regions[k][0], run[0]), min(regions[k][1], run[1]))))
        for k, (_, (lo, hi)), (p, v) in zip(members, pieces, refiltered(pos, fs, pieces, cutoff, params.filter_order)):
            filtered[lo:hi], speed[lo:hi] = p, v
            out[k] = movement_in(speed, (max(stretches[k][0], lo), min(stretches[k][1], hi)), (lo, hi),
                                 params.fraction, params.tail_fraction)
    return out


def segment_movements(t: np.ndarray, pos: np.ndarray, params: SegmentationParams = DEFAULT_PARAMS) -> Segmentation:
    """Find the movements of a uniformly sampled wrist track: ``t`` (K,) s, ``pos`` (K, 3) m (NaN rows = gaps).

    Raises ``ValueError`` for tracks that cannot be assessed (irregular or too slow sampling,
    too short, all NaN); a track without movement gives no movements and a note saying why.
    """
    fs, filtered, speed, notes = smoothed_track(t, pos, params)
    rest_speed = speed if params.rest_cutoff_hz >= params.cutoff_hz else \
        smoothed_track(t, pos, replace(params, cutoff_hz=params.rest_cutoff_hz))[2]
    stretches = active_stretches(rest_speed, fs, params)
    regions = owned_regions(stretches, speed.size)
    first = [movement_in(speed, s, r, params.fraction, params.tail_fraction) for s, r in zip(stretches, regions)]
    movements = refine_movements(np.asarray(pos, dtype=float), filtered, speed, fs, first, stretches, regions, params)
    cut = sum(m is None for m in movements)
    if cut:
        notes.append(f"{cut} movement(s) cut by the start or end of the track or by a gap were left out")
    if not stretches:
        notes.append(f"no movement: the speed never stays above {params.enter_speed_mps:g} m/s for "
                     f"{params.min_duration_s:g} s (its largest value is {np.nanmax(speed):.3g} m/s)")
    return Segmentation(t=np.asarray(t, dtype=float).copy(), fs=fs, pos=filtered, speed=speed,
                        movements=tuple(m for m in movements if m is not None), notes=tuple(notes))


__all__ = ["SegmentationParams", "DEFAULT_PARAMS", "DRINKING_TASK", "Movement", "Segmentation", "sample_rate",
           "finite_runs", "smoothed_track", "descend_flank", "active_stretches", "owned_regions", "movement_in",
           "onsets_offsets", "band_cutoff", "CUTOFF_STEP_HZ", "refiltered", "REFILTER_PAD_PERIODS", "refine_movements",
           "segment_movements"]
