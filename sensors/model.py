"""The data model: small frozen dataclasses over numpy arrays, SI units, time in seconds.

Frames
------
- IMU *body* frame: the sensor's own axes (``ImuRecording.acc``, ``.gyr``).
- *Earth* (world) frame: right-handed, z up; at rest the specific force rotated into it is
  ``[0, 0, +g]``. Ground-truth scenarios (``Motion``) live in this frame.
- Kinect *camera* frame: x to the camera's left-right, y up, z along the optical axis away from
  the camera (metres). ``JointStream`` positions live in this frame.

Every object validates once at construction, copies its arrays (the caller's arrays are never
modified) and stores them read-only. ``to_frame()`` / ``from_frame()`` convert to and from
pandas at the edges, in the CSV conventions of ``sensors.csv_io``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from .validation import (
    as_array,
    as_time,
    check_acceleration_units,
    check_position_units,
    check_rate_units,
    check_time_units,
    frozen_copy,
)

TRACKED, INFERRED, NOT_TRACKED = 2, 1, 0
"""Kinect joint tracking states, as the Kinect SDK numbers them."""


def _set(obj: object, name: str, value: object) -> None:
    object.__setattr__(obj, name, value)


def nominal_rate(t: np.ndarray) -> float:
    """Sample rate in Hz from the median interval of timestamps ``t`` (N,), s; NaN if N < 2."""
    return float(1.0 / np.median(np.diff(t))) if t.size > 1 else float("nan")


@dataclass(frozen=True, eq=False)
class ImuRecording:
    """An inertial recording in the sensor's body frame.

    Attributes
    ----------
    t : (N,) s, strictly increasing, from the start of the recording.
    acc : (N, 3) m/s², specific force *including* gravity.
    gyr : (N, 3) rad/s.
    mag : (N, 3) any unit (µT for most loaders) or None.
    fs : Hz, nominal rate; the median-interval rate when not given.
    saturated : (N,) bool, samples where any axis sits at the sensor's full-scale limit.
    name : free text label.
    """

    t: np.ndarray
    acc: np.ndarray
    gyr: np.ndarray
    mag: np.ndarray | None = None
    fs: float | None = None
    saturated: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        t = as_time(self.t)
        check_time_units(t)
        n = t.size
        acc = as_array(self.acc, "acc", (3,), n)
        gyr = as_array(self.gyr, "gyr", (3,), n)
        check_acceleration_units(acc)
        check_rate_units(gyr, acc=acc, t=t)
        _set(self, "t", t)
        _set(self, "acc", acc)
        _set(self, "gyr", gyr)
        if self.mag is not None:
            _set(self, "mag", as_array(self.mag, "mag", (3,), n))
        if self.saturated is None:
            _set(self, "saturated", frozen_copy(np.zeros(n, dtype=bool), dtype=bool))
        else:
            sat = frozen_copy(self.saturated, dtype=bool)
            if sat.shape != (n,):
                raise ValueError(f"saturated: expected shape ({n},), got {sat.shape}")
            _set(self, "saturated", sat)
        fs = nominal_rate(t) if self.fs is None else float(self.fs)
        if not (np.isnan(fs) or fs > 0):
            raise ValueError(f"fs: sample rate must be positive, got {fs}")
        _set(self, "fs", fs)

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def duration(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.t[-1] - self.t[0])

    def to_frame(self) -> pd.DataFrame:
        """Columns t, ax, ay, az (m/s²), gx, gy, gz (rad/s), then mx, my, mz with a magnetometer and
        saturated when any sample is flagged."""
        data = {"t": self.t}
        data.update({f"a{c}": self.acc[:, i] for i, c in enumerate("xyz")})
        data.update({f"g{c}": self.gyr[:, i] for i, c in enumerate("xyz")})
        if self.mag is not None:
            data.update({f"m{c}": self.mag[:, i] for i, c in enumerate("xyz")})
        if self.saturated.any():
            data["saturated"] = self.saturated
        return pd.DataFrame(data)

    @classmethod
    def from_frame(cls, frame: pd.DataFrame, name: str = "", fs: float | None = None) -> "ImuRecording":
        """Build from a frame with the columns of ``to_frame``."""
        _require_columns(frame, ["t", "ax", "ay", "az", "gx", "gy", "gz"], "IMU")
        mag = frame[["mx", "my", "mz"]].to_numpy() if {"mx", "my", "mz"} <= set(frame.columns) else None
        sat = frame["saturated"].to_numpy(dtype=bool) if "saturated" in frame.columns else None
        return cls(
            t=frame["t"].to_numpy(),
            acc=frame[["ax", "ay", "az"]].to_numpy(),
            gyr=frame[["gx", "gy", "gz"]].to_numpy(),
            mag=mag,
            fs=fs,
            saturated=sat,
            name=name,
        )

    def slice(self, start: float, stop: float) -> "ImuRecording":
        """Samples with ``start <= t < stop`` (s), as a new recording."""
        keep = (self.t >= start) & (self.t < stop)
        return replace(
            self,
            t=self.t[keep],
            acc=self.acc[keep],
            gyr=self.gyr[keep],
            mag=None if self.mag is None else self.mag[keep],
            saturated=self.saturated[keep],
        )


@dataclass(frozen=True, eq=False)
class JointStream:
    """Skeleton joints in the Kinect camera frame.

    Attributes
    ----------
    t : (M,) s, strictly increasing.
    positions : (M, J, 3) m. NaN is allowed only where ``state`` is 0 (not tracked).
    joints : J joint names, in the column order of ``positions``.
    state : (M, J) int8 with Kinect's meaning: 2 tracked, 1 inferred, 0 not tracked.
        All 2 when not given.
    variance : (M, J) m², optional per-joint measurement variance (isotropic).
    name : free text label.
    """

    t: np.ndarray
    positions: np.ndarray
    joints: Sequence[str]
    state: np.ndarray | None = None
    variance: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        t = as_time(self.t)
        check_time_units(t)
        m = t.size
        joints = tuple(str(j) for j in self.joints)
        if len(set(joints)) != len(joints):
            raise ValueError(f"joints: names must be unique, got {joints}")
        pos = as_array(self.positions, "positions", (len(joints), 3), m, allow_nan=True)
        if self.state is None:
            state = np.full((m, len(joints)), TRACKED, dtype=np.int8)
        else:
            state = np.array(self.state, copy=True)
            if state.shape != (m, len(joints)):
                raise ValueError(f"state: expected shape ({m}, {len(joints)}), got {state.shape}")
            if not np.isin(state, (NOT_TRACKED, INFERRED, TRACKED)).all():
                raise ValueError("state: values must be 0 (not tracked), 1 (inferred) or 2 (tracked)")
            state = state.astype(np.int8)
        state.setflags(write=False)
        bad = ~np.all(np.isfinite(pos), axis=2) & (state != NOT_TRACKED)
        if bad.any():
            i, j = (int(v) for v in np.argwhere(bad)[0])
            raise ValueError(
                f"positions: sample {i}, joint {joints[j]!r} is NaN/inf but its state is {int(state[i, j])}; "
                "mark missing joints with state 0 (not tracked) or drop those samples"
            )
        check_position_units(pos, "positions")
        _set(self, "t", t)
        _set(self, "positions", pos)
        _set(self, "joints", joints)
        _set(self, "state", state)
        if self.variance is not None:
            var = as_array(self.variance, "variance", (len(joints),), m, allow_nan=True)
            _set(self, "variance", var)

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def fs(self) -> float:
        """Median-interval frame rate, Hz."""
        return nominal_rate(self.t)

    def index(self, joint: str) -> int:
        """Column of ``joint`` in ``positions``; the error lists the known names."""
        try:
            return self.joints.index(joint)
        except ValueError:
            raise KeyError(f"joint {joint!r} not in this stream; known joints: {', '.join(self.joints)}") from None

    def joint(self, joint: str) -> "JointStream":
        """A one-joint stream holding only ``joint``."""
        j = self.index(joint)
        var = None if self.variance is None else self.variance[:, j : j + 1]
        return replace(self, positions=self.positions[:, j : j + 1], joints=(joint,),
                       state=self.state[:, j : j + 1], variance=var)

    def to_frame(self) -> pd.DataFrame:
        """Long format: columns t, joint, x, y, z (m), state [, var] (m²); one row per joint per frame."""
        m, nj = self.state.shape
        data = {
            "t": np.repeat(self.t, nj),
            "joint": np.tile(np.array(self.joints, dtype=object), m),
            "x": self.positions[:, :, 0].ravel(),
            "y": self.positions[:, :, 1].ravel(),
            "z": self.positions[:, :, 2].ravel(),
            "state": self.state.ravel(),
        }
        if self.variance is not None:
            data["var"] = self.variance.ravel()
        return pd.DataFrame(data)

    @classmethod
    def from_frame(cls, frame: pd.DataFrame, name: str = "") -> "JointStream":
        """Build from the long format of ``to_frame``; without a ``joint`` column, one joint
        called ``"joint"``; without ``state``, every sample tracked."""
        _require_columns(frame, ["t", "x", "y", "z"], "joint")
        frame = frame.copy()
        if "joint" not in frame.columns:
            frame["joint"] = "joint"
        if "state" not in frame.columns:
            frame["state"] = TRACKED
        joints = list(dict.fromkeys(frame["joint"].astype(str)))
        frame["joint"] = pd.Categorical(frame["joint"].astype(str), categories=joints)
        if frame.duplicated(["t", "joint"]).any():
            row = frame.loc[frame.duplicated(["t", "joint"])].iloc[0]
            raise ValueError(f"t: duplicated timestamp {float(row['t']):.9g} for joint {str(row['joint'])!r}; "
                             "drop the duplicate rows")
        wide = frame.pivot(index="t", columns="joint", values=["x", "y", "z", "state"])
        # pivot sorts by t; refuse unsorted input rather than reorder it silently
        t_in = pd.unique(frame["t"].to_numpy())
        as_time(t_in)
        t = wide.index.to_numpy(dtype=float)
        pos = np.stack([wide[c].to_numpy(dtype=float) for c in "xyz"], axis=2)
        if wide["state"].isna().any().any():
            raise ValueError("joint: every frame needs a row for every joint (some (t, joint) rows are missing)")
        state = wide["state"].to_numpy().astype(np.int8)
        var = None
        if "var" in frame.columns:
            var = frame.pivot(index="t", columns="joint", values="var").to_numpy(dtype=float)
        return cls(t=t, positions=pos, joints=joints, state=state, variance=var, name=name)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A position track, estimated or true.

    Attributes
    ----------
    t : (K,) s, strictly increasing.
    pos : (K, 3) m.
    cov : (K, 3, 3) m², optional position covariance.
    quat : (K, 4) optional orientation quaternion [w, x, y, z] (body to reference frame).
    name : label (estimator or source name).
    sigma : (K, 3) m, optional 1-sigma per axis (>= 0), as ``limbtrack fuse`` writes it (sx, sy, sz).
    source : (K,) optional str per sample, which sensors the estimate rests on: one of
        ``TRAJECTORY_SOURCES`` ("both", "imu", "kinect", "none").
    """

    t: np.ndarray
    pos: np.ndarray
    cov: np.ndarray | None = None
    quat: np.ndarray | None = None
    name: str = ""
    sigma: np.ndarray | None = None
    source: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = as_time(self.t)
        k = t.size
        # no millimetre heuristic here: an estimated track may drift far (a naive double
        # integral reaches kilometres), unlike Kinect joints, whose range bounds them
        pos = as_array(self.pos, "pos", (3,), k)
        _set(self, "t", t)
        _set(self, "pos", pos)
        if self.cov is not None:
            _set(self, "cov", as_array(self.cov, "cov", (3, 3), k))
        if self.quat is not None:
            quat = as_array(self.quat, "quat", (4,), k)
            norm = np.linalg.norm(quat, axis=1)
            if np.any(np.abs(norm - 1.0) > 1e-3):
                raise ValueError("quat: quaternions must have unit norm ([w, x, y, z]); normalise them first")
            _set(self, "quat", quat)
        if self.sigma is not None:
            sigma = as_array(self.sigma, "sigma", (3,), k)
            if np.any(sigma < 0):
                raise ValueError("sigma: 1-sigma values must be >= 0 m (standard deviations, not variances or signed errors)")
            _set(self, "sigma", sigma)
        if self.source is not None:
            source = np.array(self.source, dtype=object)
            if source.shape != (k,):
                raise ValueError(f"source: expected {k} labels, one per sample, got shape {source.shape}")
            bad = sorted({str(v) for v in source if v not in TRAJECTORY_SOURCES})
            if bad:
                raise ValueError(f"source: unknown label(s) {', '.join(bad)}; use {', '.join(TRAJECTORY_SOURCES)}")
            source = source.astype(str)
            source.flags.writeable = False
            _set(self, "source", source)

    def __len__(self) -> int:
        return int(self.t.size)

    def to_frame(self) -> pd.DataFrame:
        """Columns t, x, y, z (m), then cxx, cxy, cxz, cyy, cyz, czz (m²) with a covariance, qw, qx,
        qy, qz with an orientation, sx, sy, sz (m) with a sigma and source with a source."""
        data = {"t": self.t, "x": self.pos[:, 0], "y": self.pos[:, 1], "z": self.pos[:, 2]}
        if self.cov is not None:
            for a, b in _COV_PAIRS:
                data[f"c{'xyz'[a]}{'xyz'[b]}"] = self.cov[:, a, b]
        if self.quat is not None:
            data.update({f"q{c}": self.quat[:, i] for i, c in enumerate("wxyz")})
        if self.sigma is not None:
            data.update({f"s{c}": self.sigma[:, i] for i, c in enumerate("xyz")})
        if self.source is not None:
            data["source"] = self.source
        return pd.DataFrame(data)

    @classmethod
    def from_frame(cls, frame: pd.DataFrame, name: str = "") -> "Trajectory":
        """Build from a frame with the columns of ``to_frame``."""
        _require_columns(frame, ["t", "x", "y", "z"], "trajectory")
        cov = None
        cov_cols = [f"c{'xyz'[a]}{'xyz'[b]}" for a, b in _COV_PAIRS]
        if set(cov_cols) <= set(frame.columns):
            cov = np.zeros((len(frame), 3, 3))
            for (a, b), col in zip(_COV_PAIRS, cov_cols):
                cov[:, a, b] = cov[:, b, a] = frame[col].to_numpy(dtype=float)
        quat = frame[["qw", "qx", "qy", "qz"]].to_numpy() if {"qw", "qx", "qy", "qz"} <= set(frame.columns) else None
        sigma = frame[["sx", "sy", "sz"]].to_numpy(dtype=float) if {"sx", "sy", "sz"} <= set(frame.columns) else None
        source = frame["source"].to_numpy(dtype=object) if "source" in frame.columns else None
        return cls(t=frame["t"].to_numpy(), pos=frame[["x", "y", "z"]].to_numpy(), cov=cov, quat=quat, name=name,
                   sigma=sigma, source=source)

    def at(self, t: np.ndarray) -> np.ndarray:
        """Positions linearly interpolated at times ``t`` (Q,), s -> (Q, 3) m; NaN outside the span."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, self.t, self.pos[:, i], left=np.nan, right=np.nan) for i in range(3)], axis=1)


TRAJECTORY_SOURCES = ("both", "imu", "kinect", "none")
"""``Trajectory.source`` labels: both sensors, the IMU alone, the Kinect alone, neither (prediction only)."""
_COV_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


@dataclass(frozen=True, eq=False)
class Motion:
    """Ground-truth kinematics of the sensor point (the wrist) in the earth frame (z up).

    Attributes
    ----------
    t : (N,) s, finely sampled (1 kHz for the shipped scenarios).
    pos, vel, acc : (N, 3) m, m/s, m/s² of the IMU's origin in the earth frame.
    quat : (N, 4) body-to-earth orientation [w, x, y, z].
    gyr : (N, 3) rad/s, true angular rate in the *body* frame.
    joints : name -> (N, 3) m, other true points of the arm in the earth frame (shoulder, elbow...).
    name : scenario name.
    """

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    quat: np.ndarray
    gyr: np.ndarray
    joints: Mapping[str, np.ndarray] = field(default_factory=dict)
    name: str = ""

    def __post_init__(self) -> None:
        t = as_time(self.t)
        n = t.size
        _set(self, "t", t)
        for f in ("pos", "vel", "acc", "gyr"):
            _set(self, f, as_array(getattr(self, f), f, (3,), n))
        quat = as_array(self.quat, "quat", (4,), n)
        if np.any(np.abs(np.linalg.norm(quat, axis=1) - 1.0) > 1e-6):
            raise ValueError("quat: quaternions must have unit norm ([w, x, y, z])")
        _set(self, "quat", quat)
        _set(self, "joints", {str(k): as_array(v, f"joints[{k!r}]", (3,), n) for k, v in self.joints.items()})

    def __len__(self) -> int:
        return int(self.t.size)

    def truth(self) -> Trajectory:
        """The true sensor-point trajectory (with orientation) as a ``Trajectory``."""
        return Trajectory(t=self.t, pos=self.pos, quat=self.quat, name=f"{self.name} truth".strip())


def _require_columns(frame: pd.DataFrame, columns: list[str], kind: str) -> None:
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(
            f"{kind} table: missing column(s) {missing}; expected {columns} "
            f"(got {list(frame.columns)})"
        )
    if len(frame) == 0:
        raise ValueError(f"{kind} table: empty input (a header but no rows)")


__all__ = [
    "ImuRecording",
    "JointStream",
    "Trajectory",
    "Motion",
    "TRACKED",
    "INFERRED",
    "NOT_TRACKED",
    "nominal_rate",
]
