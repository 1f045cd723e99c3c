"""Ground-truth scenarios: seeded, reproducible arm motions sampled at 1 kHz in the earth frame.

Each scenario is a subject standing at the earth origin facing the camera (-y; earth frame z up,
see docs/architecture.md) whose right wrist carries the IMU. The truth is built from smooth
minimum-jerk profiles and rigid rotations in closed form (``evaluation.motion_profiles``,
``evaluation.rigid_chain``), so position differentiates exactly to velocity and acceleration and
the orientation differentiates exactly to the body-frame rate.

Scenarios (paper section 4):

- ``"x-move"``: the IMU lies flat (body = earth axes, z up) and slides ``distance`` (300 mm)
  along +x: rest, accelerate for the first half, decelerate for the second, rest (4.1, fig. 3-5).
- ``"z-line"``: the wrist moves ``distance`` along the camera's optical axis (earth -y, toward
  the camera) on a straight line, the hand's orientation almost still (fig. 8).
- ``"z-line-occlusion"``: the same with an occlusion interval in the middle of the move (fig. 9).
- ``"wrist-raise"``: the straight arm hangs, then is raised forward to horizontal about the
  shoulder's lateral axis with a modest forearm pronation; the IMU turns with the forearm
  (fig. 10-11).
- ``"reach-return"``: repeated reaches forward (shoulder flexion with elbow extension) and
  returns, with rests between repetitions.

Seed 0 is the nominal case. Other seeds vary, deterministically, the parameters the caller did
not give: arm lengths and body size (one common scale factor, ±8 % at most), durations (±15 %),
rests (±20 %) and amplitudes (±5 %). Parameters passed explicitly are used exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from limbtrack.sensors.model import Motion

from .motion_profiles import Profile, constant, minimum_jerk, minimum_jerk_bump, piecewise_minimum_jerk
from .rigid_chain import chain

SCENARIO_NAMES = ("x-move", "z-line", "z-line-occlusion", "wrist-raise", "reach-return")

ARM_JOINTS = ("ShoulderRight", "ElbowRight", "WristRight", "HandRight")
"""The moving arm (it carries the IMU at WristRight)."""
BODY_JOINTS = ("Head", "SpineShoulder", "SpineBase", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft")
"""Joints that stay still in every scenario."""

JOINT_NAMES = ("Head", "SpineShoulder", "SpineBase", "ShoulderRight", "ElbowRight", "WristRight", "HandRight",
               "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft")
"""The Kinect v2 joint names in ``Motion.joints``, in this order."""

_SEED_SALT = 0x5CE7
"""Mixed into the seed so scenario draws are independent of the sensor simulators' draws."""

_LATERAL = np.array([-1.0, 0.0, 0.0])
"""Rotation axis of shoulder and elbow flexion: a positive angle swings the hanging arm forward
(toward the camera, earth -y)."""

_WRIST_FROM_FOREARM = np.array([[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])
"""IMU body axes in the forearm frame for the hanging right arm, palm facing the thigh: body x
along the forearm toward the hand (earth -z), body y forward (earth -y), body z out of the back
of the wrist (lateral, earth -x). At rest the accelerometer then reads -g on body x."""

_FORWARD_FLAT = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""IMU body axes for the z-line hand: body x forward (earth -y), body y earth +x, body z up."""

_COMMON_DEFAULTS: dict[str, float] = {
    "fs": 1000.0,            # Hz, truth sample rate
    "upper_arm": 0.30,       # m, shoulder to elbow
    "forearm": 0.27,         # m, elbow to wrist
    "hand": 0.08,            # m, wrist to hand centre (Kinect HandRight)
    "shoulder_height": 1.42,  # m above the floor (earth z = 0)
    "shoulder_half_width": 0.18,  # m, spine to shoulder joint centre
}

_DEFAULTS: dict[str, dict[str, object]] = {
    "x-move": {"distance": 0.30, "move_duration": 2.0, "rest_before": 1.0, "rest_after": 1.5},
    "z-line": {"distance": 0.30, "move_duration": 2.0, "rest_before": 1.0, "rest_after": 1.5,
               "wobble_deg": 2.0},
    "z-line-occlusion": {"distance": 0.30, "move_duration": 2.0, "rest_before": 1.0, "rest_after": 1.5,
                         "wobble_deg": 2.0, "occlusion": (0.3, 0.7)},
    "wrist-raise": {"raise_angle_deg": 90.0, "raise_duration": 2.5, "rest_before": 1.0, "rest_after": 1.5,
                    "pronation_deg": 25.0},
    "reach-return": {"repetitions": 4, "reach_duration": 1.2, "return_duration": 1.2, "hold": 0.3,
                     "rest_between": 1.0, "rest_before": 1.0, "rest_after": 1.0,
                     "shoulder_flexion_deg": (15.0, 75.0), "elbow_flexion_deg": (75.0, 10.0),
                     "pronation_deg": 15.0},
}
"""Per-scenario keyword defaults (s, m, deg). ``occlusion`` is the occluded part of the move as
fractions of its duration; the flexion pairs are (start, target) joint angles."""

_BODY_SIZE = ("upper_arm", "forearm", "hand", "shoulder_height", "shoulder_half_width")
_DURATIONS = ("move_duration", "raise_duration", "reach_duration", "return_duration")
_RESTS = ("rest_before", "rest_after", "rest_between", "hold")
_AMPLITUDES = ("distance", "raise_angle_deg", "pronation_deg", "wobble_deg")


@dataclass(frozen=True)
class Scenario:
    """A ground-truth motion with the intervals an evaluation needs.

    Attributes
    ----------
    name : one of ``SCENARIO_NAMES``.
    motion : 1 kHz truth of the wrist (the IMU's point) in the earth frame; ``motion.joints``
        holds the Kinect v2 joints named in ``ARM_JOINTS`` and ``BODY_JOINTS``.
    rests : intervals (s) in which the wrist is exactly still (zero velocity and rate).
    occlusions : intervals (s) in which the Kinect loses the wrist.
    description : one line with the scenario's key numbers.
    seed : the seed it was built with.
    params : every parameter value used (after seeded variation), by keyword name.
    """

    name: str
    motion: Motion
    rests: tuple[tuple[float, float], ...]
    occlusions: tuple[tuple[float, float], ...]
    description: str
    seed: int
    params: Mapping[str, object] = field(default_factory=dict)


def scenario_defaults(name: str) -> dict[str, object]:
    """The nominal (seed 0) keyword parameters of scenario ``name``."""
    _check_name(name)
    return {**_COMMON_DEFAULTS, **_DEFAULTS[name]}


def make_scenario(name: str, seed: int = 0, **params: object) -> Scenario:
    """Build scenario ``name`` (one of ``SCENARIO_NAMES``) with ``seed`` and keyword overrides.

    Parameters
    ----------
    name : scenario name.
    seed : 0 for the nominal case; other seeds vary the parameters not given in ``params``.
    **params : any key of ``scenario_defaults(name)``: ``fs`` (Hz), body sizes (m), durations
        and rests (s), amplitudes (m or deg).

    Raises ``ValueError`` for an unknown name or parameter, or a pose the arm cannot reach.
    """
    _check_name(name)
    defaults = scenario_defaults(name)
    unknown = sorted(set(params) - set(defaults))
    if unknown:
        raise ValueError(
            f"make_scenario({name!r}): unknown parameter(s) {unknown}; valid ones are {sorted(defaults)}"
        )
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    values = _vary(defaults, int(seed), given=set(params))
    values.update(params)
    builder = _BUILDERS[name]
    motion, rests, occlusions, description = builder(values)
    motion = Motion(t=motion.t, pos=motion.pos, vel=motion.vel, acc=motion.acc, quat=motion.quat,
                    gyr=motion.gyr, joints=motion.joints, name=name)
    return Scenario(name=name, motion=motion, rests=rests, occlusions=occlusions,
                    description=description, seed=int(seed), params=MappingProxyType(dict(values)))


def _check_name(name: str) -> None:
    if name not in SCENARIO_NAMES:
        raise ValueError(f"unknown scenario {name!r}; choose one of: {', '.join(SCENARIO_NAMES)}")


def _vary(defaults: dict[str, object], seed: int, given: set[str]) -> dict[str, object]:
    """Seeded variation of the parameters not in ``given``; seed 0 returns the defaults."""
    values = dict(defaults)
    if seed == 0:
        return values
    rng = np.random.default_rng(np.random.SeedSequence([seed, _SEED_SALT]))
    size = float(np.clip(rng.normal(1.0, 0.04), 0.92, 1.08))
    for key in sorted(values):
        value = values[key]
        if key in _BODY_SIZE:
            factor = size
        elif key in _DURATIONS:
            factor = rng.uniform(0.85, 1.15)
        elif key in _RESTS:
            factor = rng.uniform(0.8, 1.2)
        elif key in _AMPLITUDES:
            factor = rng.uniform(0.95, 1.05)
        else:
            continue
        if key not in given:
            values[key] = float(value) * factor
    return values


# ----------------------------------------------------------------------------------- geometry


@dataclass(frozen=True)
class _Body:
    """The subject's still joints and the right shoulder, earth frame (m)."""

    upper_arm: float
    forearm: float
    hand: float
    shoulder: np.ndarray
    still: dict[str, np.ndarray]

    @classmethod
    def from_params(cls, p: Mapping[str, object]) -> "_Body":
        h = float(p["shoulder_height"])
        w = float(p["shoulder_half_width"])
        l1, l2, lh = float(p["upper_arm"]), float(p["forearm"]), float(p["hand"])
        for key, value in (("upper_arm", l1), ("forearm", l2), ("hand", lh), ("shoulder_height", h),
                           ("shoulder_half_width", w)):
            if not value > 0:
                raise ValueError(f"{key}: expected a positive length in metres, got {value}")
        left = np.array([w, 0.0, h])
        still = {
            "Head": np.array([0.0, 0.0, h + 0.22 * h / 1.42]),
            "SpineShoulder": np.array([0.0, 0.0, h]),
            "SpineBase": np.array([0.0, 0.0, h - 0.48 * h / 1.42]),
            "ShoulderLeft": left,
            "ElbowLeft": left + [0.0, 0.0, -l1],
            "WristLeft": left + [0.0, 0.0, -l1 - l2],
            "HandLeft": left + [0.0, 0.0, -l1 - l2 - lh],
        }
        return cls(upper_arm=l1, forearm=l2, hand=lh, shoulder=np.array([-w, 0.0, h]), still=still)

    def joints(self, n: int, elbow: np.ndarray, wrist: np.ndarray, hand: np.ndarray) -> dict[str, np.ndarray]:
        """All joints, (n, 3) each: the still ones repeated, the right arm as given."""
        joints = {k: np.broadcast_to(v, (n, 3)).copy() for k, v in self.still.items()}
        joints.update(ShoulderRight=np.broadcast_to(self.shoulder, (n, 3)).copy(),
                      ElbowRight=elbow, WristRight=wrist, HandRight=hand)
        return {name: joints[name] for name in JOINT_NAMES}


def _time_grid(total: float, fs: float) -> np.ndarray:
    if not fs > 0:
        raise ValueError(f"fs: expected a positive sample rate in Hz, got {fs}")
    return np.arange(int(round(total * fs)) + 1) / fs


def _elbow_by_inverse_kinematics(body: _Body, wrist: np.ndarray) -> np.ndarray:
    """Elbow positions (N, 3) for wrist positions (N, 3) with fixed bone lengths.

    The elbow lies on the circle of points at ``upper_arm`` from the shoulder and ``forearm``
    from the wrist; of that circle it takes the point nearest a pole below and outside the
    shoulder (the natural elbow-down pose).
    """
    d_vec = wrist - body.shoulder
    d = np.linalg.norm(d_vec, axis=1)
    l1, l2 = body.upper_arm, body.forearm
    reach = 0.98 * (l1 + l2)
    if np.any(d > reach) or np.any(d < abs(l1 - l2) + 0.02):
        far = float(d.max())
        raise ValueError(
            f"the wrist path leaves the arm's reach (shoulder-wrist distance up to {far:.3f} m, arm "
            f"{l1:.3f} + {l2:.3f} m); shorten the move or lengthen upper_arm/forearm"
        )
    u = d_vec / d[:, None]
    a = (l1**2 - l2**2 + d**2) / (2 * d)
    h = np.sqrt(np.maximum(l1**2 - a**2, 0.0))
    pole = np.array([-0.4, 0.0, -1.0])
    n_vec = pole - (u @ pole)[:, None] * u
    n_vec /= np.linalg.norm(n_vec, axis=1)[:, None]
    return body.shoulder + a[:, None] * u + h[:, None] * n_vec


# ---------------------------------------------------------------------------------- builders


def _straight_line(p: Mapping[str, object], direction: np.ndarray, centre_offset: np.ndarray,
                   base: np.ndarray, wobble: float) -> tuple[Motion, list[tuple[float, float]], float, float]:
    """A straight wrist move of ``p['distance']`` along ``direction`` (unit, earth frame) with a
    minimum-jerk profile, centred at ``centre_offset`` from the shoulder (m, for the nominal
    0.57 m arm; scaled with the arm), orientation ``base`` plus a small pitch/roll wobble of
    ``wobble`` rad that is zero at rest. Returns the motion, the rest intervals and the move's
    start and end times (s)."""
    body = _Body.from_params(p)
    r0, dur, r1 = float(p["rest_before"]), float(p["move_duration"]), float(p["rest_after"])
    _check_durations(rest_before=r0, move_duration=dur, rest_after=r1)
    distance = float(p["distance"])
    t = _time_grid(r0 + dur + r1, float(p["fs"]))
    s = minimum_jerk(t, r0, dur, distance)
    scale = (body.upper_arm + body.forearm) / 0.57
    start = body.shoulder + centre_offset * scale - 0.5 * distance * direction
    pos = start + s.value[:, None] * direction
    vel = s.rate[:, None] * direction
    acc = s.accel[:, None] * direction
    factors: list = [base]
    if wobble:
        factors += [((0.0, 1.0, 0.0), minimum_jerk_bump(t, r0, dur, wobble)),
                    ((1.0, 0.0, 0.0), minimum_jerk_bump(t, r0 + 0.25 * dur, 0.5 * dur, -0.5 * wobble))]
    seg = chain(t.size, factors)
    elbow = _elbow_by_inverse_kinematics(body, pos)
    forearm_dir = (pos - elbow) / body.forearm
    joints = body.joints(t.size, elbow, pos.copy(), pos + body.hand * forearm_dir)
    motion = Motion(t=t, pos=pos, vel=vel, acc=acc, quat=seg.quat(), gyr=seg.omega, joints=joints)
    rests = [(0.0, r0), (r0 + dur, float(t[-1]))]
    return motion, rests, r0, r0 + dur


def _x_move(p: Mapping[str, object]):
    motion, rests, t0, t1 = _straight_line(p, np.array([1.0, 0.0, 0.0]),
                                           np.array([0.0, -0.30, -0.34]), np.eye(3), 0.0)
    desc = (f"x-move: IMU flat, {1000 * float(p['distance']):.0f} mm along +x (body x) in "
            f"{float(p['move_duration']):.2f} s, rests {float(p['rest_before']):.2f} s / {float(p['rest_after']):.2f} s")
    return motion, _clean(rests), (), desc


def _z_line(p: Mapping[str, object], occluded: bool = False):
    motion, rests, t0, t1 = _straight_line(p, np.array([0.0, -1.0, 0.0]), np.array([0.0, -0.27, -0.28]),
                                           _FORWARD_FLAT, np.deg2rad(float(p["wobble_deg"])))
    occlusions: tuple[tuple[float, float], ...] = ()
    if occluded:
        f0, f1 = (float(v) for v in p["occlusion"])  # type: ignore[union-attr]
        if not 0.0 <= f0 < f1 <= 1.0:
            raise ValueError(f"occlusion: expected fractions 0 <= start < end <= 1 of the move, got {(f0, f1)}")
        occlusions = ((t0 + f0 * (t1 - t0), t0 + f1 * (t1 - t0)),)
    desc = (f"{'z-line-occlusion' if occluded else 'z-line'}: wrist {1000 * float(p['distance']):.0f} mm toward "
            f"the camera (camera -Z, earth -y) in {float(p['move_duration']):.2f} s"
            + (f", Kinect occluded {occlusions[0][0]:.2f}-{occlusions[0][1]:.2f} s" if occluded else ""))
    return motion, _clean(rests), occlusions, desc


def _planar_arm(p: Mapping[str, object], t: np.ndarray, shoulder: Profile, elbow_flex: Profile,
                pronation: Profile) -> Motion:
    """The right arm in the sagittal plane: shoulder flexion, elbow flexion (rad, about the
    lateral axis) and forearm pronation (rad, about the forearm's long axis)."""
    body = _Body.from_params(p)
    upper = chain(t.size, [(_LATERAL, shoulder)])
    fore = chain(t.size, [(_LATERAL, shoulder), (_LATERAL, elbow_flex)])
    imu = chain(t.size, [(_LATERAL, shoulder), (_LATERAL, elbow_flex), _WRIST_FROM_FOREARM,
                         ((1.0, 0.0, 0.0), pronation)])
    e_off, e_vel, e_acc = upper.point([0.0, 0.0, -body.upper_arm])
    w_off, w_vel, w_acc = fore.point([0.0, 0.0, -body.forearm])
    h_off, _, _ = fore.point([0.0, 0.0, -body.forearm - body.hand])
    elbow = body.shoulder + e_off
    wrist = elbow + w_off
    hand = elbow + h_off
    joints = body.joints(t.size, elbow, wrist.copy(), hand)
    return Motion(t=t, pos=wrist, vel=e_vel + w_vel, acc=e_acc + w_acc, quat=imu.quat(), gyr=imu.omega,
                  joints=joints)


def _wrist_raise(p: Mapping[str, object]):
    r0, dur, r1 = float(p["rest_before"]), float(p["raise_duration"]), float(p["rest_after"])
    _check_durations(rest_before=r0, raise_duration=dur, rest_after=r1)
    t = _time_grid(r0 + dur + r1, float(p["fs"]))
    angle = np.deg2rad(float(p["raise_angle_deg"]))
    motion = _planar_arm(p, t, minimum_jerk(t, r0, dur, angle), constant(t, 0.0),
                         minimum_jerk(t, r0, dur, np.deg2rad(float(p["pronation_deg"]))))
    desc = (f"wrist-raise: straight arm ({float(p['upper_arm']) + float(p['forearm']):.3f} m) raised "
            f"{float(p['raise_angle_deg']):.1f} deg forward in {dur:.2f} s, pronation {float(p['pronation_deg']):.1f} deg")
    return motion, _clean([(0.0, r0), (r0 + dur, float(t[-1]))]), (), desc


def _reach_return(p: Mapping[str, object]):
    reps = int(p["repetitions"])
    if reps < 1:
        raise ValueError(f"repetitions: expected at least 1, got {reps}")
    r0, r1, between = float(p["rest_before"]), float(p["rest_after"]), float(p["rest_between"])
    out, back, hold = float(p["reach_duration"]), float(p["return_duration"]), float(p["hold"])
    _check_durations(rest_before=r0, rest_after=r1, rest_between=between, hold=hold,
                     reach_duration=out, return_duration=back)
    starts, durations, signs, rests = [], [], [], []
    clock = r0
    rests.append((0.0, r0))
    for k in range(reps):
        starts += [clock, clock + out + hold]
        durations += [out, back]
        signs += [1.0, -1.0]
        rests.append((clock + out, clock + out + hold))
        clock += out + hold + back
        pause = between if k < reps - 1 else r1
        rests.append((clock, clock + pause))
        clock += pause
    t = _time_grid(clock, float(p["fs"]))
    sh0, sh1 = (np.deg2rad(float(v)) for v in p["shoulder_flexion_deg"])  # type: ignore[union-attr]
    el0, el1 = (np.deg2rad(float(v)) for v in p["elbow_flexion_deg"])  # type: ignore[union-attr]
    pro = np.deg2rad(float(p["pronation_deg"]))
    motion = _planar_arm(
        p, t,
        piecewise_minimum_jerk(t, starts, durations, [s * (sh1 - sh0) for s in signs], sh0),
        piecewise_minimum_jerk(t, starts, durations, [s * (el1 - el0) for s in signs], el0),
        piecewise_minimum_jerk(t, starts, durations, [s * pro for s in signs], 0.0),
    )
    rests[-1] = (rests[-1][0], float(t[-1]))
    reach = np.linalg.norm(motion.pos - motion.pos[0], axis=1).max()
    desc = (f"reach-return: {reps} reaches of {1000 * reach:.0f} mm ({out:.2f} s out, {hold:.2f} s hold, "
            f"{back:.2f} s back), {between:.2f} s rests")
    return motion, _clean(rests), (), desc


def _check_durations(**durations: float) -> None:
    for key, value in durations.items():
        positive = key.endswith("_duration")
        if not (value > 0 if positive else value >= 0):
            raise ValueError(f"{key}: expected a {'positive' if positive else 'non-negative'} duration "
                             f"in seconds, got {value}")


def _clean(intervals: list[tuple[float, float]]) -> tuple[tuple[float, float], ...]:
    """Drop empty intervals and round the ends to the microsecond."""
    return tuple((round(a, 6), round(b, 6)) for a, b in intervals if b - a > 1e-9)


_BUILDERS: dict[str, Callable] = {
    "x-move": _x_move,
    "z-line": _z_line,
    "z-line-occlusion": lambda p: _z_line(p, occluded=True),
    "wrist-raise": _wrist_raise,
    "reach-return": _reach_return,
}
