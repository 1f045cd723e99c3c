"""A session's IMU-to-Kinect calibration as a record and a versioned JSON file.

``Calibration`` holds what the live pipeline and ``limbtrack fuse`` need from a calibration: the
time offset (s, ``t_kinect = t_imu + offset``), ``R_cam←earth`` (the IMU's earth frame, z up,
to the camera frame), the accelerometer bias fitted with the rotation, the gyro bias at rest
(the rest detector's, rad/s), their uncertainties, the IMU's nominal rate, and the quality flags
of the fit. ``Calibration.from_fit`` builds it from ``sensors.calibration.calibrate_imu_to_kinect``'s
result; ``Calibration.given`` from a known rotation and offset (no fit). One calibration is
meant to be reused for a session's later recordings (``limbtrack calibrate`` once, then
``fuse --calibration`` / ``live --calibration``).

File format (``CALIBRATION_FORMAT``, ``version`` ``CALIBRATION_VERSION``): a JSON object with
``format``, ``version``, ``offset_s``, ``rotation`` (3 rows of 3), ``acc_bias_mps2`` and
``acc_bias_std_mps2`` (3 numbers or null), ``gyro_bias_radps`` (3 numbers), ``fs_hz`` (number or
null), ``rotation_std_deg`` (3 numbers or null), ``rotation_bound_deg`` (number or null, 95 %),
``offset_peak_r`` (number or null), ``offset_at_edge`` (true when the offset search's best lag lay
at the edge of its range: the offset is then not determined; optional, false when missing),
``joint``, ``domain``, ``method`` ("estimated" or "given"), ``problems`` (list of strings; empty =
reliable), ``session_recordings`` (optional, 0 when missing: how many of the session's other
recordings set the rotation's tilt, ``sensors.session_calibration``; 0 when none did) and
``session_z2`` (optional, null: the session prior's chi-square(2) innovation, also when it was
refused) and ``offset_refined_s`` (optional, null: the shift, s, that the refinement by the
fusion's innovations added to the fitted offset, ``evaluation.offset_refinement``; null when it
was not refined). ``load`` names the field at fault and the fix.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

CALIBRATION_FORMAT = "limbtrack-calibration"
CALIBRATION_VERSION = 1


def _vector(value: Any, name: str, optional: bool = True) -> np.ndarray | None:
    if value is None:
        if optional:
            return None
        raise ValueError(f"{name}: required, got null")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected 3 numbers, got {value!r}") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected 3 finite numbers, got {value!r}")
    return arr


def check_rotation(value: Any, name: str = "rotation") -> np.ndarray:
    """(3, 3) proper rotation from ``value``; ``ValueError`` naming ``name`` otherwise."""
    try:
        rot = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected 3 rows of 3 numbers, got {value!r}") from None
    if rot.shape != (3, 3) or not np.all(np.isfinite(rot)):
        raise ValueError(f"{name}: expected 3 rows of 3 finite numbers, got shape {rot.shape}")
    if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6) or np.linalg.det(rot) < 0:
        raise ValueError(f"{name}: not a rotation matrix (rows must be orthonormal, det +1); re-run limbtrack calibrate")
    return rot


@dataclass(frozen=True, eq=False)
class Calibration:
    """A session's calibration (module docstring). Units: s, m/s², rad/s, deg, Hz."""

    offset: float = 0.0
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    gyro_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))
    acc_bias: np.ndarray | None = None
    acc_bias_std: np.ndarray | None = None
    fs: float | None = None
    rotation_std_deg: np.ndarray | None = None
    rotation_bound_deg: float | None = None
    offset_peak_r: float | None = None
    offset_at_edge: bool = False
    joint: str = "WristRight"
    domain: str = ""
    method: str = "given"
    problems: tuple[str, ...] = ()
    session_recordings: int = 0
    session_z2: float | None = None
    offset_refined_s: float | None = None

    def __post_init__(self) -> None:
        if not math.isfinite(float(self.offset)):
            raise ValueError(f"offset_s: must be a finite number of seconds, got {self.offset}")
        object.__setattr__(self, "offset", float(self.offset))
        object.__setattr__(self, "rotation", check_rotation(self.rotation))
        object.__setattr__(self, "gyro_bias", _vector(self.gyro_bias, "gyro_bias_radps", optional=False))
        object.__setattr__(self, "acc_bias", _vector(self.acc_bias, "acc_bias_mps2"))
        object.__setattr__(self, "acc_bias_std", _vector(self.acc_bias_std, "acc_bias_std_mps2"))
        object.__setattr__(self, "rotation_std_deg", _vector(self.rotation_std_deg, "rotation_std_deg"))
        if self.fs is not None and not (math.isfinite(float(self.fs)) and float(self.fs) > 0):
            raise ValueError(f"fs_hz: must be a positive number of Hz or null, got {self.fs}")
        if self.method not in ("estimated", "given"):
            raise ValueError(f"method: must be 'estimated' or 'given', got {self.method!r}")
        object.__setattr__(self, "problems", tuple(str(p) for p in self.problems))
        if isinstance(self.session_recordings, bool) or not isinstance(self.session_recordings, (int, np.integer)) \
                or self.session_recordings < 0:
            raise ValueError(f"session_recordings: must be a whole number >= 0, got {self.session_recordings!r}")
        if self.session_z2 is not None:
            if isinstance(self.session_z2, bool) or not isinstance(self.session_z2, (int, float)) \
                    or not math.isfinite(float(self.session_z2)) or self.session_z2 < 0:
                raise ValueError(f"session_z2: must be a number >= 0 or null, got {self.session_z2!r}")
            object.__setattr__(self, "session_z2", float(self.session_z2))
        object.__setattr__(self, "session_recordings", int(self.session_recordings))
        if self.offset_refined_s is not None:
            if isinstance(self.offset_refined_s, bool) or not isinstance(self.offset_refined_s, (int, float)) \
                    or not math.isfinite(float(self.offset_refined_s)):
                raise ValueError(f"offset_refined_s: must be a finite number of seconds or null, got {self.offset_refined_s!r}")
            object.__setattr__(self, "offset_refined_s", float(self.offset_refined_s))

    @property
    def reliable(self) -> bool:
        """True when the fit raised no quality flag (a given calibration always is)."""
        return not self.problems

    @classmethod
    def given(cls, rotation: np.ndarray | None = None, offset: float = 0.0, gyro_bias: np.ndarray | None = None,
              fs: float | None = None, joint: str = "WristRight") -> "Calibration":
        """A calibration stated by the user (no fit, no uncertainty)."""
        return cls(offset=offset, rotation=np.eye(3) if rotation is None else rotation,
                   gyro_bias=np.zeros(3) if gyro_bias is None else gyro_bias, fs=fs, joint=joint, method="given")

    @classmethod
    def from_fit(cls, fit: Any, gyro_bias: np.ndarray, fs: float, confidence: float = 0.95,
                 session: Any = None) -> "Calibration":
        """From an ``ImuKinectCalibration`` (``calibrate_imu_to_kinect``) and the rest gyro bias (3,) rad/s;
        ``session``: the ``SessionUpdate`` that gave ``fit`` (``sensors.session_calibration``), if any."""
        frame = fit.frame
        return cls(
            offset=fit.offset, rotation=fit.rotation, gyro_bias=gyro_bias, acc_bias=fit.acc_bias,
            acc_bias_std=fit.acc_bias_std, fs=fs,
            rotation_std_deg=None if frame is None else np.degrees(np.asarray(frame.angle_std, dtype=float)),
            rotation_bound_deg=None if frame is None else float(frame.angle_bound_deg(confidence)),
            offset_peak_r=float(fit.time.peak), offset_at_edge=bool(fit.time.at_edge), joint=fit.joint,
            domain=fit.domain, method="estimated",
            problems=tuple(fit.problems),
            session_recordings=session.recordings if session is not None and session.applied else 0,
            session_z2=None if session is None else float(session.z2),
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of the file format (module docstring)."""
        def listed(v):
            return None if v is None else [float(x) for x in np.ravel(v)]

        def number(v):
            return None if v is None or not math.isfinite(float(v)) else float(v)

        return {
            "format": CALIBRATION_FORMAT, "version": CALIBRATION_VERSION, "offset_s": self.offset,
            "rotation": [[float(x) for x in row] for row in self.rotation], "gyro_bias_radps": listed(self.gyro_bias),
            "acc_bias_mps2": listed(self.acc_bias), "acc_bias_std_mps2": listed(self.acc_bias_std),
            "fs_hz": number(self.fs), "rotation_std_deg": listed(self.rotation_std_deg),
            "rotation_bound_deg": number(self.rotation_bound_deg), "offset_peak_r": number(self.offset_peak_r),
            "offset_at_edge": bool(self.offset_at_edge), "joint": self.joint, "domain": self.domain, "method": self.method, "problems": list(self.problems),
            "session_recordings": int(self.session_recordings), "session_z2": number(self.session_z2),
            "offset_refined_s": number(self.offset_refined_s),
        }

    def save(self, path: str | Path) -> Path:
        """Write the JSON file (to a temporary name, then renamed: never half-written); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".part")
        tmp.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        tmp.replace(path)
        return path

    @classmethod
    def from_dict(cls, data: Any, where: str = "calibration") -> "Calibration":
        """Validate a JSON object of the file format; ``ValueError`` names the field at fault."""
        if not isinstance(data, dict):
            raise ValueError(f"{where}: expected a JSON object, got {type(data).__name__}")
        if data.get("format") != CALIBRATION_FORMAT:
            raise ValueError(f"{where}: field 'format' must be {CALIBRATION_FORMAT!r}, got {data.get('format')!r}; "
                             "write the file with limbtrack calibrate")
        if data.get("version") != CALIBRATION_VERSION:
            raise ValueError(f"{where}: field 'version' is {data.get('version')!r}, this limbtrack reads version "
                             f"{CALIBRATION_VERSION}; re-run limbtrack calibrate")
        for key in ("offset_s", "rotation", "gyro_bias_radps"):
            if key not in data:
                raise ValueError(f"{where}: field {key!r} is missing; re-run limbtrack calibrate")
        if isinstance(data["offset_s"], bool) or not isinstance(data["offset_s"], (int, float)):
            raise ValueError(f"{where}: field 'offset_s' must be a number of seconds, got {data['offset_s']!r}")
        at_edge = data.get("offset_at_edge", False)
        if not isinstance(at_edge, bool):
            raise ValueError(f"{where}: field 'offset_at_edge' must be true or false, got {at_edge!r}")
        problems = data.get("problems", [])
        if not isinstance(problems, list):
            raise ValueError(f"{where}: field 'problems' must be a list of strings, got {problems!r}")
        try:
            return cls(
                offset=data["offset_s"], rotation=data["rotation"], gyro_bias=data["gyro_bias_radps"],
                acc_bias=data.get("acc_bias_mps2"), acc_bias_std=data.get("acc_bias_std_mps2"), fs=data.get("fs_hz"),
                rotation_std_deg=data.get("rotation_std_deg"), rotation_bound_deg=data.get("rotation_bound_deg"),
                offset_peak_r=data.get("offset_peak_r"), offset_at_edge=at_edge, joint=str(data.get("joint", "WristRight")),
                domain=str(data.get("domain", "")), method=str(data.get("method", "estimated")), problems=problems,
                session_recordings=data.get("session_recordings", 0), session_z2=data.get("session_z2"),
                offset_refined_s=data.get("offset_refined_s"),
            )
        except ValueError as err:
            raise ValueError(f"{where}: field {err}") from None

    @classmethod
    def load(cls, path: str | Path) -> "Calibration":
        """Read a calibration file; ``FileNotFoundError`` / ``ValueError`` name the file and the field."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such calibration file; write one with limbtrack calibrate --out {path}")
        try:
            data = json.loads(path.read_text())
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            raise ValueError(f"{path}: not a JSON calibration file ({err}); write one with limbtrack calibrate") from None
        return cls.from_dict(data, where=str(path))





def estimate_calibration(imu: Any, joints: Any, joint: str = "WristRight", max_rotation_error_deg: float | None = None,
                         session: Any = None, **params: Any) -> Calibration:
    """Fit a session's calibration on an ``ImuRecording`` and a ``JointStream`` (the offline step).

    The offset and rotation come from ``sensors.calibration.calibrate_imu_to_kinect`` on the
    earth frame with its accelerometer-bias response (the bias fitted with the rotation); the
    rotation error bound is checked against ``max_rotation_error_deg`` (default
    ``FUSION_MAX_ROTATION_ERROR_DEG``, 5 deg: the calibration feeds the fusion). The gyro bias
    is that of the recording's quietest windows (``estimate_rest_reference``), the rest
    detector's reference. Quality problems are kept in ``problems`` (not raised). ``session``: a
    ``sensors.session_calibration.SessionGravity`` of the session's other recordings, whose
    camera-frame gravity then refines the rotation's tilt (``apply_session_gravity``; refused,
    with ``session_z2`` above its gate and ``session_recordings`` 0, when this recording disagrees).
    """
    bound = _error_bound(max_rotation_error_deg)
    return _record(imu, _fit(imu, joints, joint, bound, params), session, bound)


def calibrate_session(recordings: Sequence[tuple[Any, Any]], joint: str = "WristRight",
                      max_rotation_error_deg: float | None = None, **params: Any) -> list[Calibration]:
    """Calibrate each of a session's recordings (``(ImuRecording, JointStream)`` pairs, one fixed
    camera) with the camera-frame gravity of all the others: each recording is fitted once
    (``estimate_calibration``'s fit), then refined with the others' ``SessionGravity``
    (leave-one-out: a recording never informs its own prior). Returns one ``Calibration`` per
    recording, in order, each what ``estimate_calibration(..., session=<the others>)`` gives;
    ``session_recordings`` says whether the prior was applied. At least
    ``MIN_SESSION_RECORDINGS + 1`` recordings; ``params`` go to the fit."""
    from .session_calibration import MIN_SESSION_RECORDINGS, SessionGravity

    if len(recordings) < MIN_SESSION_RECORDINGS + 1:
        raise ValueError(f"calibrate_session: {len(recordings)} recording(s); a leave-one-out session prior needs at "
                         f"least {MIN_SESSION_RECORDINGS + 1} (each one's prior comes from the others)")
    bound = _error_bound(max_rotation_error_deg)
    fits = [_fit(imu, joints, joint, bound, params) for imu, joints in recordings]
    return [_record(imu, fit, SessionGravity.from_rotations([f.rotation for j, f in enumerate(fits) if j != i]), bound)
            for i, ((imu, _), fit) in enumerate(zip(recordings, fits))]


def _error_bound(max_rotation_error_deg: float | None) -> float:
    from .calibration import FUSION_MAX_ROTATION_ERROR_DEG

    return FUSION_MAX_ROTATION_ERROR_DEG if max_rotation_error_deg is None else max_rotation_error_deg


def _fit(imu: Any, joints: Any, joint: str, bound: float, params: dict) -> Any:
    """``calibrate_imu_to_kinect`` on the recording's earth frame with its bias response; refused
    when no rotation could be estimated."""
    from .calibration import calibrate_imu_to_kinect
    from .orientation import earth_frame_imu

    earth = earth_frame_imu(imu, bias_response=True)
    fit = calibrate_imu_to_kinect(earth, joints, joint=joint, max_rotation_error_deg=bound, **params)
    if not np.all(np.isfinite(fit.rotation)):
        raise ValueError("calibration: the rotation could not be estimated (" + "; ".join(fit.problems)
                         + "); record several seconds of varied wrist motion in view of the Kinect")
    return fit


def _record(imu: Any, fit: Any, session: Any, bound: float) -> Calibration:
    """The ``Calibration`` of a fit, refined by ``session`` (a ``SessionGravity``) when given, with
    the recording's rest gyro bias."""
    from limbtrack.preprocessing.zero_velocity import estimate_rest_reference

    update = None
    if session is not None:
        from .session_calibration import apply_session_gravity

        update = apply_session_gravity(fit, session, max_rotation_error_deg=bound)
        fit = update.calibration
    gyro_bias = estimate_rest_reference(np.asarray(imu.acc, dtype=float), np.asarray(imu.gyr, dtype=float), float(imu.fs))[1]
    return Calibration.from_fit(fit, gyro_bias=gyro_bias, fs=float(imu.fs), session=update)


__all__ = ["CALIBRATION_FORMAT", "CALIBRATION_VERSION", "Calibration", "calibrate_session", "check_rotation",
           "estimate_calibration"]
