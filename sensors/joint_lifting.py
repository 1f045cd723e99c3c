"""Lift 2-D joint detections into 3-D with a depth frame: a robust patch depth, a tracking state
and a per-joint measurement variance (the Kinect skeleton that repaired depth makes usable,
paper sections 2 and 4.2).

Per joint, given its pixel ``(u, v)`` (column, row; ``sensors.camera`` conventions) and a depth
frame (uint16 mm, 0 = hole):

1. **Patch depth.** The valid depths in a ``patch`` x ``patch`` window around the pixel are
   sorted and split into clusters wherever two consecutive depths differ by more than
   ``cluster_gap`` m. A joint on a limb in front of a wall sees a near cluster (the limb) and a
   far one (the wall, or a limb behind): clusters with at least ``min_support`` pixels are the
   candidates, nearest first (the foreground preference). A repaired frame comes with a mask of
   the pixels the sensor measured (``measured``, e.g. ``raw > 0``; without one every valid pixel
   counts as measured, which is what raw depth is): a cluster with at least ``min_support``
   measured pixels is *measured* and its depth is the median of its measured depths, otherwise
   it is *repaired-only* and its depth is the median of all its depths. The joint lies behind
   the visible skin: a per-joint offset (``SURFACE_OFFSETS``, about the body part's half depth:
   3 cm at the wrist, 10 cm on the trunk) is added to the depth.
2. **Plausibility: bone length and continuity.** Joints are lifted from the torso outward
   (``BONES``). When a joint's parent (the neighbour nearer the torso) was lifted and a bone
   length is known, a candidate is plausible only if its distance to the parent is within
   ``bone_tolerance`` (relative, at least ``bone_tolerance_min`` m) of that length, and, in a
   sequence, within ``max_speed`` times the time elapsed of the joint's last tracked position.
   Measured candidates are tried first (nearest first: an occluder in front of the joint is the
   near cluster, the joint the far one); one that does not hold the joint's own measured pixel
   (a neighbour's surface: an occluder, the torso behind) must also lie within ``max_speed``
   times the time since the previous frame of the joint's last lifted position, whatever its
   state. A repaired-only candidate is evidence of the repair's
   guess, not of the joint: a shadow filled with what lies behind the joint (a torso behind a
   forearm that points at the camera) sits on the far intersection of the joint's ray with the
   bone's sphere and passes the bone check. It is taken only when it also continues the joint's
   path: within ``max_speed`` times the time since the previous frame of the joint's position
   there (its last lifted position, whatever its state) and, when the bone's sphere is known, no
   more than ``path_margin`` farther from that position than the sphere's intersection nearest
   to it; without a previous position it is taken as it is. If nothing fits, the joint is hidden
   (behind its own hand, or in a shadow filled with what lies behind it): it is put on its
   pixel's ray at the bone's length from the parent (of the two intersections, the one nearest
   its last lifted position, else its last tracked one, or without either the first behind the
   measured surface, ``ray_sphere_depth``), else at its last depth, and marked inferred. A
   *rigid* joint (``RIGID_JOINTS``: the trunk, neck, head and shoulder girdle, which move with
   their parent) takes instead the intersection nearest its parent's position plus the offset
   from the parent it had when both were last tracked. A shoulder hidden behind its raised upper
   arm has a ray nearly across its bone, so the two intersections lie a few cm on either side of
   it; choosing by the last lifted position let one guess in front of the shoulder pull every
   later one to the near side, and the elbow and wrist with it (wrist-raise benchmark, raw
   depth, the 99 frames after 2.8 s with the shoulder inferred: median shoulder error 52 mm and
   wrist error 79 mm that way, 28 and 30 mm with the last tracked offset).
3. **Tracking state** (Kinect's meaning): 2 tracked when the joint's own pixel holds a
   *measured* depth inside the chosen measured cluster and the checks passed (or could not be
   made); 1 inferred when the depth came only from the patch around a hole, from repaired
   pixels, or from the hidden-joint rule; 0 not tracked when the pixel is outside the image,
   missing (NaN), or the patch holds no valid depth (position NaN). Only tracked joints become
   the ``max_speed`` reference of ``lift_sequence``, so a repaired guess never anchors it.
4. **Variance** (m², isotropic, the ``JointStream.variance`` convention of
   ``sensors.kinect_sim``): the mean of the per-axis variances of the Kinect noise model
   ``KinectSpec.noise_std(z)`` (axial a + b z², lateral a + c z), plus the lateral spread of
   the 2-D detector's pixel noise ``(pixel_std z / f)²`` on two of the three axes; inferred
   joints scale the standard deviation by ``KinectSpec.inferred_noise_factor``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, NamedTuple, Sequence

import numpy as np

from .camera import CameraIntrinsics, back_project
from .kinect_sim import KINECT_PRESETS, KinectSpec
from .model import INFERRED, NOT_TRACKED, TRACKED, JointStream

BONES: tuple[tuple[str, str], ...] = (
    # Kinect v2 names (the scenarios and the skip session)
    ("SpineBase", "SpineMid"), ("SpineMid", "SpineShoulder"), ("SpineBase", "SpineShoulder"),
    ("SpineShoulder", "Neck"), ("Neck", "Head"), ("SpineShoulder", "Head"),
    ("SpineShoulder", "ShoulderRight"), ("SpineShoulder", "ShoulderLeft"),
    # Kinect v1 names (UTD-MHAD)
    ("HipCenter", "Spine"), ("Spine", "ShoulderCenter"), ("ShoulderCenter", "Head"),
    ("ShoulderCenter", "ShoulderRight"), ("ShoulderCenter", "ShoulderLeft"),
    # arms, both sensors
    ("ShoulderRight", "ElbowRight"), ("ElbowRight", "WristRight"), ("WristRight", "HandRight"),
    ("ShoulderLeft", "ElbowLeft"), ("ElbowLeft", "WristLeft"), ("WristLeft", "HandLeft"),
)
"""(parent, child) pairs, parents nearer the torso; a joint's parent is its first listed parent
present in the stream."""


RIGID_JOINTS: frozenset[str] = frozenset({
    "SpineMid", "SpineShoulder", "Neck", "Head", "ShoulderRight", "ShoulderLeft",
    "Spine", "ShoulderCenter",
})
"""Joints held rigidly to their parent (the trunk, the neck and head, the shoulder girdle): a hidden
one takes the bone-sphere intersection nearest its parent plus its last tracked offset from it
(``lift_sequence``, module docstring step 2)."""


SURFACE_OFFSETS: dict[str, float] = {
    "Head": 0.09, "Neck": 0.05,
    "SpineShoulder": 0.10, "SpineMid": 0.10, "SpineBase": 0.10,
    "ShoulderCenter": 0.10, "Spine": 0.10, "HipCenter": 0.10,
    "ShoulderRight": 0.05, "ShoulderLeft": 0.05, "ElbowRight": 0.04, "ElbowLeft": 0.04,
    "WristRight": 0.03, "WristLeft": 0.03, "HandRight": 0.03, "HandLeft": 0.03,
}
"""m from the skin facing the camera to each joint's centre: about half the body part's depth
(adult head about 19 cm front to back, trunk about 20 cm, upper arm about 10 cm, elbow 8 cm,
wrist and hand 5-6 cm), for a subject facing the camera."""


@dataclass(frozen=True)
class LiftParams:
    """Parameters of the lift (see the module docstring).

    patch : odd side of the depth window, px. cluster_gap : m between depth clusters.
    min_support : pixels a cluster needs to be a candidate. surface_offsets : joint name -> m
    added to the surface depth (visible skin to joint centre, about the body part's radius);
    joints not listed get ``default_offset``. bone_tolerance : relative bone-length tolerance,
    and bone_tolerance_min : m, its floor (a short bone, spine to shoulder 0.18 m, would
    otherwise allow 2.7 cm, less than the surface offsets' uncertainty of about 2 cm plus three
    standard deviations of two joints' lateral pixel noise, 3 √2 · 1 px · 2.5 m / 365 px ≈ 3 cm).
    max_speed : m/s, the fastest a joint may move between frames (arm movements in reaching and
    rehabilitation stay below about 2-3 m/s at the wrist). path_margin : m, how much farther from
    the joint's previous position a repaired-only surface may lie than the bone sphere's
    intersection nearest to it and still be taken (a few cm: the fill's own error at a correctly
    repaired limb, 4-7 cm early in the benchmark's wrist-raise shadow; there, improved repair,
    hole frames, 3, 5 and 12 cm give a 22.5, 23.1 and 23.2 mm median (p90 42-58 mm), while 2 cm
    lets one of three seeds follow the torso fill for part of the raise (median 26.7 mm, p90
    437 mm), and 0 most of them (226 mm). On the z-line-occlusion hole frames 3 cm gives 34.8 mm
    and 5-12 cm 42.8 mm).
    pixel_std : px, standard deviation of the 2-D detections. spec : the Kinect noise model.
    """

    patch: int = 7
    cluster_gap: float = 0.05
    min_support: int = 3
    surface_offsets: Mapping[str, float] = field(default_factory=lambda: dict(SURFACE_OFFSETS))
    default_offset: float = 0.04
    bone_tolerance: float = 0.15
    bone_tolerance_min: float = 0.05
    max_speed: float = 4.0
    path_margin: float = 0.05
    pixel_std: float = 1.0
    spec: KinectSpec = field(default_factory=lambda: KINECT_PRESETS["v2"])

    def __post_init__(self) -> None:
        if int(self.patch) != self.patch or self.patch < 1 or self.patch % 2 == 0:
            raise ValueError(f"LiftParams.patch: an odd number of pixels >= 1, got {self.patch!r}")
        if not self.cluster_gap > 0 or not self.bone_tolerance > 0 or not self.bone_tolerance_min >= 0:
            raise ValueError("LiftParams: cluster_gap (m) and bone_tolerance (relative) must be positive, "
                             "bone_tolerance_min (m) >= 0")
        if int(self.min_support) != self.min_support or self.min_support < 1:
            raise ValueError(f"LiftParams.min_support: a whole number of pixels >= 1, got {self.min_support!r}")
        if any(v < 0 for v in self.surface_offsets.values()) or self.default_offset < 0 or self.pixel_std < 0:
            raise ValueError("LiftParams: surface offsets (m) and pixel_std (px) must be >= 0")
        if not self.path_margin >= 0 or not self.max_speed > 0:
            raise ValueError("LiftParams: path_margin (m) must be >= 0 and max_speed (m/s) positive")

    def offset(self, joint: str) -> float:
        """m from the visible surface to ``joint``'s centre."""
        return float(self.surface_offsets.get(joint, self.default_offset))


@dataclass(frozen=True)
class LiftedFrame:
    """One frame's lift: positions (J, 3) m camera frame (NaN where not tracked), state (J,)
    int8, variance (J,) m² (NaN where not tracked), joints (J,) names."""

    positions: np.ndarray
    state: np.ndarray
    variance: np.ndarray
    joints: tuple[str, ...]


class Candidate(NamedTuple):
    """One depth cluster in a joint's patch: ``depth`` m (the median of its measured depths when
    it is measured, else of all its depths), ``own`` whether the joint's own pixel holds a
    measured depth inside it, ``measured`` how many of its pixels the sensor measured."""

    depth: float
    own: bool
    measured: int


def depth_candidates(depth_mm: np.ndarray, u: float, v: float, params: LiftParams = LiftParams(),
                     measured: np.ndarray | None = None) -> list[Candidate]:
    """Candidate surface depths in the patch around pixel (u, v), nearest first.

    depth_mm (H, W) uint16 mm, 0 = hole. measured : (H, W) bool, the pixels the sensor measured
    (``raw > 0`` for a repaired frame); None: every valid pixel is measured. Returns one
    ``Candidate`` per cluster with at least ``min_support`` valid pixels; empty when there is none.
    A cluster with at least ``min_support`` measured pixels takes the median of those.
    """
    col, row = int(round(u)), int(round(v))
    h = params.patch // 2
    rows, cols = slice(max(row - h, 0), row + h + 1), slice(max(col - h, 0), col + h + 1)
    window = depth_mm[rows, cols]
    valid = window > 0
    if not valid.any():
        return []
    seen = valid if measured is None else valid & measured[rows, cols]
    depths = window[valid]
    order = np.argsort(depths, kind="stable")
    values = (depths[order].astype(float) / 1000.0).tolist()  # ascending: each cluster is a sorted run
    is_measured = seen[valid][order].tolist()
    centre = float(depth_mm[row, col]) / 1000.0
    centre_measured = centre > 0 and (measured is None or bool(measured[row, col]))
    gap = params.cluster_gap
    edges = [0, *(k + 1 for k in range(len(values) - 1) if values[k + 1] - values[k] > gap), len(values)]
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        if b - a >= params.min_support:
            cluster, meas = values[a:b], is_measured[a:b]
            n_meas = sum(meas)
            use = [x for x, m in zip(cluster, meas) if m] if n_meas >= params.min_support else cluster
            own = centre_measured and cluster[0] - 1e-9 <= centre <= cluster[-1] + 1e-9
            out.append(Candidate(_sorted_median(use), bool(own), n_meas))
    return out


def _sorted_median(values: list[float]) -> float:
    """The median of ascending ``values`` (not empty): ``np.median``'s value, the middle one or the
    mean of the two middle ones, without its sort."""
    n = len(values)
    mid = n // 2
    return values[mid] if n % 2 else (values[mid - 1] + values[mid]) / 2


def ray_sphere_depth(u: float, v: float, centre: np.ndarray, radius: float, z_surface: float,
                     intrinsics: CameraIntrinsics) -> float:
    """Depth z (m) of the point on pixel (u, v)'s ray at distance ``radius`` m from ``centre`` (3,) m.

    A hidden joint lies behind whatever hides it, so of the two intersections the nearest one
    at or behind ``z_surface`` (the depth measured on the pixel) is returned, else the farther
    one; a ray that misses the sphere gives the point of the ray closest to ``centre``. With
    ``d`` the ray at z = 1, the point ``s d`` solves ``s² |d|² - 2 s d·c + |c|² - r² = 0``.
    """
    near, far = ray_sphere_roots(u, v, centre, radius, intrinsics)
    return float(near if near >= z_surface else far)


def ray_sphere_roots(u: float, v: float, centre: np.ndarray, radius: float,
                     intrinsics: CameraIntrinsics) -> tuple[float, float]:
    """Both depths (near, far), m, where pixel (u, v)'s ray meets the sphere; twice the depth of
    the ray's point closest to ``centre`` when it misses."""
    d = back_project(u, v, 1.0, intrinsics)[0]
    c = np.asarray(centre, dtype=float)
    a, b = d @ d, d @ c
    disc = b * b - a * (c @ c - radius**2)
    if disc < 0:
        return float(b / a), float(b / a)
    return float((b - np.sqrt(disc)) / a), float((b + np.sqrt(disc)) / a)


def kinect_noise_variance(z: np.ndarray, state: np.ndarray, spec: KinectSpec) -> np.ndarray:
    """Isotropic variance (m²) of Kinect joints at depth ``z`` (...) m with ``state``: the mean of
    the per-axis variances of ``spec.noise_std(z)``, the standard deviation scaled by
    ``spec.inferred_noise_factor`` for inferred joints (the convention of ``simulate_kinect``)."""
    z = np.asarray(z, dtype=float)
    std = spec.noise_std(z)
    std = np.where((np.asarray(state) == INFERRED)[..., None], std * spec.inferred_noise_factor, std)
    return np.mean(std**2, axis=-1)


def lift_variance(z: np.ndarray, intrinsics: CameraIntrinsics, state: np.ndarray,
                  params: LiftParams = LiftParams()) -> np.ndarray:
    """Isotropic measurement variance (m²) of lifted joints at depth ``z`` (...) m with ``state``:
    ``kinect_noise_variance`` plus the 2-D detector's pixel noise on the two lateral axes."""
    z = np.asarray(z, dtype=float)
    focal = 0.5 * (intrinsics.fx + intrinsics.fy)
    pixel = (params.pixel_std * z / focal) ** 2
    return kinect_noise_variance(z, state, params.spec) + 2.0 / 3.0 * pixel


def lift_frame(
    uv: np.ndarray,
    depth_mm: np.ndarray,
    intrinsics: CameraIntrinsics,
    joints: Sequence[str],
    bone_lengths: Mapping[tuple[str, str], float] | None = None,
    params: LiftParams = LiftParams(),
    previous: np.ndarray | None = None,
    elapsed: np.ndarray | float | None = None,
    *,
    measured: np.ndarray | None = None,
    recent: np.ndarray | None = None,
    recent_elapsed: np.ndarray | float | None = None,
    limbs: np.ndarray | None = None,
) -> LiftedFrame:
    """Lift the 2-D joints ``uv`` (J, 2) px of one frame with its depth ``depth_mm`` (H, W) uint16 mm.

    joints : the J names (``BONES`` gives their parents). bone_lengths : (parent, child) -> m;
    None skips the plausibility check. previous : (J, 3) m, the joints' last *tracked* positions
    (NaN: none) and elapsed : s since then, (J,) or scalar; a candidate farther from its previous
    position than ``params.max_speed * elapsed`` is implausible too. measured : (H, W) bool, the
    pixels of ``depth_mm`` the sensor measured (``raw > 0`` when ``depth_mm`` is a repaired
    frame); None means every valid pixel is measured (raw depth). recent : (J, 3) m, the joints'
    positions in the previous frame whatever their state (NaN: none), and recent_elapsed : s
    since that frame; they decide whether a repaired-only surface continues the joint's path and
    which of the two bone-sphere intersections a hidden joint takes (module docstring, step 2).
    limbs : (J, 3) m, each joint's offset from its parent when both were last tracked (NaN: none,
    or a joint that is not rigid); where given, a hidden joint takes the intersection nearest its
    parent's position plus that offset instead.
    A joint whose pixel is NaN or outside the image is not tracked. Raises ``ValueError`` for a
    depth frame that does not match ``intrinsics``, a non-uint16 frame, a ``measured`` mask of
    another shape, or a ``uv`` of the wrong shape.
    """
    joints = tuple(joints)
    n = len(joints)
    uv = np.asarray(uv, dtype=float)
    _check_frame(depth_mm, intrinsics)
    if uv.shape != (n, 2):
        raise ValueError(f"uv: expected ({n}, 2) pixel coordinates [u, v], one row per joint, got {uv.shape}")
    if measured is not None:
        measured = np.asarray(measured)
        if measured.shape != depth_mm.shape or measured.dtype != bool:
            raise ValueError(f"measured: expected a bool mask of the depth frame's shape {depth_mm.shape}, got "
                             f"{measured.dtype} {measured.shape}; pass raw_depth > 0 for a repaired frame")
    prev = _positions_or_nan(previous, n, "previous")
    last = _positions_or_nan(recent, n, "recent")
    limb = _positions_or_nan(limbs, n, "limbs")
    reach = _reach(elapsed, params.max_speed, n)
    step_reach = _reach(recent_elapsed, params.max_speed, n)
    pos = np.full((n, 3), np.nan)
    state = np.full(n, NOT_TRACKED, dtype=np.int8)
    parents = _parents(joints)
    for j in _torso_first(joints, parents):
        u, v = uv[j]
        if not (np.isfinite(u) and np.isfinite(v)) or not _inside(u, v, intrinsics):
            continue
        candidates = depth_candidates(depth_mm, u, v, params, measured)
        if not candidates:
            continue
        parent = parents.get(j)
        length = None
        if parent is not None and bone_lengths is not None and state[parent] != NOT_TRACKED:
            length = bone_lengths.get((joints[parent], joints[j]))
        offset = params.offset(joints[j])
        tolerance = None if length is None else max(params.bone_tolerance * length, params.bone_tolerance_min)

        def point(c: Candidate) -> np.ndarray:
            return back_project(u, v, c.depth + offset, intrinsics)[0]

        def plausible(c: Candidate) -> bool:
            p = point(c)
            if length is not None and abs(float(np.linalg.norm(p - pos[parent])) - length) > tolerance:
                return False
            return not (np.all(np.isfinite(prev[j])) and np.linalg.norm(p - prev[j]) > reach[j])

        def distance_to_path(z: float) -> float:
            return float(np.linalg.norm(back_project(u, v, z, intrinsics)[0] - last[j]))

        has_path = bool(np.all(np.isfinite(last[j])))
        hidden_reference = last[j] if has_path else prev[j]
        sphere = pos[parent] if length is not None else None
        measured_fits = [c for c in candidates if c.measured >= params.min_support and plausible(c)]
        if has_path:   # a neighbour's surface must continue the joint's path
            measured_fits = [c for c in measured_fits if c.own or distance_to_path(c.depth + offset) <= step_reach[j]]
        repaired_fits = [c for c in candidates if c.measured < params.min_support and plausible(c)]
        if has_path:
            # a repaired guess must continue the joint's path, and better than the bone's sphere does
            repaired_fits = [c for c in repaired_fits if distance_to_path(c.depth + offset) <= step_reach[j]]
            if repaired_fits and sphere is not None:
                z_sphere = _hidden_depth(u, v, candidates[0].depth, last[j], sphere, length, intrinsics, offset)
                repaired_fits = [c for c in repaired_fits
                                 if distance_to_path(c.depth + offset) <= distance_to_path(z_sphere) + params.path_margin]
        if measured_fits or repaired_fits:
            chosen = (measured_fits or repaired_fits)[0]
            z = chosen.depth + offset
            state[j] = TRACKED if (chosen.own and chosen.measured >= params.min_support) else INFERRED
        else:
            # no surface fits: the joint is hidden (behind its own hand, in a shadow filled with
            # what lies behind it). Put it on its pixel's ray at the bone's length from the parent,
            # or where it was; the nearest surface is the last resort.
            if sphere is not None and np.all(np.isfinite(limb[j])):
                hidden_reference = sphere + limb[j]     # a rigid joint: where its last tracked offset puts it
            z = _hidden_depth(u, v, candidates[0].depth, hidden_reference, sphere, length, intrinsics, offset)
            state[j] = INFERRED
        pos[j] = back_project(u, v, z, intrinsics)[0]
    variance = np.where(state != NOT_TRACKED, lift_variance(pos[:, 2], intrinsics, state, params), np.nan)
    return LiftedFrame(positions=pos, state=state, variance=variance, joints=joints)


def _positions_or_nan(positions: np.ndarray | None, n: int, name: str) -> np.ndarray:
    if positions is None:
        return np.full((n, 3), np.nan)
    out = np.asarray(positions, dtype=float)
    if out.shape != (n, 3):
        raise ValueError(f"{name}: expected ({n}, 3) positions in m (NaN where unknown), got {out.shape}")
    return out


def _reach(elapsed: np.ndarray | float | None, max_speed: float, n: int) -> np.ndarray:
    """(n,) m a joint may have moved in ``elapsed`` s (inf without a time)."""
    if elapsed is None:
        return np.full(n, np.inf)
    return np.broadcast_to(max_speed * np.asarray(elapsed, dtype=float), (n,))


def lift_sequence(
    t: np.ndarray,
    uv: np.ndarray,
    depth_frames: Sequence[np.ndarray] | np.ndarray,
    intrinsics: CameraIntrinsics,
    joints: Sequence[str],
    bone_lengths: Mapping[tuple[str, str], float] | None = None,
    params: LiftParams = LiftParams(),
    name: str = "",
    calibration_time: float = 1.0,
    measured: Sequence[np.ndarray] | np.ndarray | None = None,
) -> JointStream:
    """Lift a sequence: ``t`` (M,) s, ``uv`` (M, J, 2) px, ``depth_frames`` M frames (H, W) uint16 mm.

    measured : M bool masks (H, W) of the pixels the sensor measured, when ``depth_frames`` are
    repaired (``raw > 0`` of each raw frame); None: every valid pixel is measured (raw depth).
    Without ``bone_lengths`` they are measured on the first ``calibration_time`` s (the subject
    standing in view with the arms relaxed, as recordings usually begin; later poses can hide
    joints behind limbs, which biases lengths measured there): a lift without the check, then
    the median over those frames of each bone whose two joints are tracked
    (``measure_bone_lengths``). The whole sequence is then lifted with the check, with the
    continuity check of ``lift_frame`` against each joint's last *tracked* position (inferred
    positions never become that reference, so one wrong guess cannot lock the joint), and with
    each joint's last lifted position (tracked or inferred) as ``recent``: the path a
    repaired-only surface must continue and the side of the bone's sphere a hidden joint stays
    on, and, for the ``RIGID_JOINTS``, each one's offset from its parent in the last frame both
    were tracked as ``limbs``. Returns a ``JointStream`` with states and variances.
    """
    uv = np.asarray(uv, dtype=float)
    joints = tuple(joints)
    if uv.ndim != 3 or uv.shape[1:] != (len(joints), 2):
        raise ValueError(f"uv: expected (M, {len(joints)}, 2) pixel coordinates, got {uv.shape}")
    if len(depth_frames) != uv.shape[0]:
        raise ValueError(f"depth_frames: {len(depth_frames)} frames for {uv.shape[0]} rows of uv; give one per frame")
    if measured is not None and len(measured) != uv.shape[0]:
        raise ValueError(f"measured: {len(measured)} masks for {uv.shape[0]} frames; give one per frame (raw > 0)")
    t = np.asarray(t, dtype=float)
    if t.shape != (uv.shape[0],):
        raise ValueError(f"t: expected ({uv.shape[0]},) seconds, one per frame, got {t.shape}")
    masks = [None] * uv.shape[0] if measured is None else measured
    if bone_lengths is None:
        early = np.flatnonzero(t <= t[0] + calibration_time)
        first = [lift_frame(uv[k], depth_frames[k], intrinsics, joints, None, params, measured=masks[k])
                 for k in early]
        bone_lengths = measure_bone_lengths(np.stack([f.positions for f in first]),
                                            np.stack([f.state for f in first]), joints)
    frames = []
    n = len(joints)
    tracked_pos, tracked_t = np.full((n, 3), np.nan), np.full(n, np.nan)   # last *tracked* position
    lifted_pos, lifted_t = np.full((n, 3), np.nan), np.full(n, np.nan)     # last lifted, any state
    limbs = np.full((n, 3), np.nan)        # joint - parent when both were last tracked together
    parents = _parents(joints)
    rigid = {c: p for c, p in parents.items() if joints[c] in RIGID_JOINTS}
    child, parent_of = np.array(list(rigid), dtype=int), np.array(list(rigid.values()), dtype=int)
    for k in range(uv.shape[0]):
        frame = lift_frame(uv[k], depth_frames[k], intrinsics, joints, bone_lengths, params,
                           previous=tracked_pos, elapsed=np.where(np.isfinite(tracked_t), t[k] - tracked_t, np.inf),
                           measured=masks[k], recent=lifted_pos,
                           recent_elapsed=np.where(np.isfinite(lifted_t), t[k] - lifted_t, np.inf), limbs=limbs)
        seen = frame.state == TRACKED
        tracked_pos[seen], tracked_t[seen] = frame.positions[seen], t[k]
        both = (frame.state[child] == TRACKED) & (frame.state[parent_of] == TRACKED)
        limbs[child[both]] = frame.positions[child[both]] - frame.positions[parent_of[both]]
        lifted = frame.state != NOT_TRACKED
        lifted_pos[lifted], lifted_t[lifted] = frame.positions[lifted], t[k]
        frames.append(frame)
    return JointStream(t=t, positions=np.stack([f.positions for f in frames]), joints=joints,
                       state=np.stack([f.state for f in frames]), variance=np.stack([f.variance for f in frames]),
                       name=name)


def measure_bone_lengths(positions: np.ndarray, state: np.ndarray, joints: Sequence[str]) -> dict[tuple[str, str], float]:
    """Median length (m) of each ``BONES`` pair over the frames where both joints are tracked.

    positions (M, J, 3) m, state (M, J). Bones never seen tracked are left out.
    """
    joints = tuple(joints)
    out = {}
    for parent, child in BONES:
        if parent in joints and child in joints:
            p, c = joints.index(parent), joints.index(child)
            both = (state[:, p] == TRACKED) & (state[:, c] == TRACKED)
            if both.any():
                out[(parent, child)] = float(np.median(np.linalg.norm(positions[both, c] - positions[both, p], axis=1)))
    return out


def _hidden_depth(u: float, v: float, z_surface: float, previous: np.ndarray, parent: np.ndarray | None,
                  length: float | None, intrinsics: CameraIntrinsics, offset: float) -> float:
    """Depth of a joint no surface explains: on the bone's sphere (the root nearest the previous
    position, else the one behind the surface), else the previous depth, else the surface's."""
    have_prev = bool(np.all(np.isfinite(previous)))
    if parent is not None and length is not None:
        if have_prev:
            roots = ray_sphere_roots(u, v, parent, length, intrinsics)
            return float(min(roots, key=lambda z: np.linalg.norm(back_project(u, v, z, intrinsics)[0] - previous)))
        return ray_sphere_depth(u, v, parent, length, z_surface, intrinsics)
    if have_prev:
        return float(previous[2])
    return z_surface + offset


def _parents(joints: tuple[str, ...]) -> dict[int, int]:
    out: dict[int, int] = {}
    for parent, child in BONES:
        if parent in joints and child in joints and joints.index(child) not in out:
            out[joints.index(child)] = joints.index(parent)
    return out


def _torso_first(joints: tuple[str, ...], parents: dict[int, int]) -> list[int]:
    """Joint indices ordered so every parent comes before its children."""
    depth = {}
    for j in range(len(joints)):
        d, k, seen = 0, j, set()
        while k in parents and k not in seen:
            seen.add(k)
            k = parents[k]
            d += 1
        depth[j] = d
    return sorted(range(len(joints)), key=lambda j: depth[j])


def _inside(u: float, v: float, intrinsics: CameraIntrinsics) -> bool:
    col, row = round(u), round(v)
    return 0 <= col < intrinsics.width and 0 <= row < intrinsics.height


def _check_frame(depth_mm: np.ndarray, intrinsics: CameraIntrinsics) -> None:
    depth_mm = np.asarray(depth_mm)
    if depth_mm.dtype != np.uint16:
        raise ValueError(f"depth frame: expected uint16 millimetres (Kinect raw depth), got {depth_mm.dtype}")
    if depth_mm.shape != intrinsics.shape:
        raise ValueError(
            f"depth frame: shape {depth_mm.shape} does not match the intrinsics' {intrinsics.shape} "
            f"({intrinsics.name or 'camera'}); use the intrinsics of the camera that took it "
            "(e.g. KINECT_V1_DEPTH for 320x240, KINECT_V2_DEPTH for 512x424) or CameraIntrinsics.scaled"
        )


__all__ = [
    "BONES",
    "RIGID_JOINTS",
    "Candidate",
    "LiftParams",
    "LiftedFrame",
    "depth_candidates",
    "kinect_noise_variance",
    "lift_variance",
    "lift_frame",
    "lift_sequence",
    "measure_bone_lengths",
]
